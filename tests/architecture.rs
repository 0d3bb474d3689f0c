//! The module arrows point one way (src/lib.rs draws them): each top-level module may use only
//! the modules listed for it here, and the rapier/parry/glam types stay in one file. A `use` that
//! adds a back-reference (say `sph` reaching into `bodies`) fails this test.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Module → the modules it may use. Keep in step with the diagram in src/lib.rs.
const ALLOWED: &[(&str, &[&str])] = &[
    ("error", &[]),
    ("sph", &["error"]),
    ("theory", &["sph"]),
    ("geometry", &["sph"]),
    ("config", &["sph", "theory", "geometry", "error"]),
    ("bodies", &["config", "geometry", "sph", "error"]),
    ("setup", &["bodies", "config", "sph", "error"]),
    ("io", &["config", "sph", "error"]),
    ("post", &["io", "config", "theory", "geometry", "error"]),
    ("sweep", &["post", "io", "config", "error", "sph"]),
    ("parallel", &["sph", "error"]),
    (
        "run",
        &["io", "setup", "config", "sph", "parallel", "error"],
    ),
];

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The `crate::<module>` names used in a file's code (comments left out).
fn crate_uses(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(k) = rest.find("crate::") {
            let tail = &rest[k + 7..];
            let name: String = tail
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            out.insert(name);
            rest = tail;
        }
    }
    out
}

fn module_of(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).unwrap();
    let first = rel
        .components()
        .next()
        .unwrap()
        .as_os_str()
        .to_string_lossy();
    first.trim_end_matches(".rs").to_string()
}

#[test]
fn module_arrows_point_one_way() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let allowed: BTreeMap<&str, &[&str]> = ALLOWED.iter().cloned().collect();
    let mut violations = Vec::new();
    for f in &files {
        let module = module_of(&src, f);
        // The binary's modules (main and its helpers) may use everything.
        if module == "lib" || module == "main" || module.ends_with("_cli") {
            continue;
        }
        let Some(may) = allowed.get(module.as_str()) else {
            violations.push(format!(
                "{}: module {module} is not in ALLOWED",
                f.display()
            ));
            continue;
        };
        let text = std::fs::read_to_string(f).unwrap();
        for used in crate_uses(&text) {
            // The kernel dispatch macro is exported at the crate root by sph.
            if used == module || (module == "sph" && used == "with_kernel") {
                continue;
            }
            if !may.contains(&used.as_str()) {
                violations.push(format!("{}: {module} uses crate::{used}", f.display()));
            }
        }
    }
    assert!(violations.is_empty(), "{}", violations.join("\n"));
}

#[test]
fn the_allowed_arrows_have_no_cycle() {
    // Depth-first search over ALLOWED: a module met again on the current path is a cycle.
    let graph: BTreeMap<&str, &[&str]> = ALLOWED.iter().cloned().collect();
    fn visit<'a>(
        m: &'a str,
        g: &BTreeMap<&'a str, &'a [&'a str]>,
        path: &mut Vec<&'a str>,
        done: &mut BTreeSet<&'a str>,
    ) {
        assert!(!path.contains(&m), "cycle: {path:?} -> {m}");
        if done.contains(m) {
            return;
        }
        path.push(m);
        for &d in g.get(m).copied().unwrap_or(&[]) {
            visit(d, g, path, done);
        }
        path.pop();
        done.insert(m);
    }
    let mut done = BTreeSet::new();
    for &m in graph.keys() {
        visit(m, &graph, &mut Vec::new(), &mut done);
    }
}

#[test]
fn rapier_parry_and_glam_stay_in_the_edge_module() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let edge = src.join("bodies").join("rapier_edge.rs");
    let mut found = Vec::new();
    for f in files.iter().filter(|f| **f != edge) {
        let text = std::fs::read_to_string(f).unwrap();
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            if ["rapier3d", "parry3d", "glam"]
                .iter()
                .any(|w| code.contains(w))
            {
                found.push(format!("{}:{}: {}", f.display(), n + 1, line.trim()));
            }
        }
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
}
