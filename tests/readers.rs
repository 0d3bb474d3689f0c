//! Reading a shipped wedge run with other people's readers: the reference Python `mcap`
//! package (CRC validation, every message decoded; runs in CI) and Rerun's CLI converting the
//! Foxglove protobuf scene topics (opt-in: rerun-sdk is ~100 MB).
//!
//! The Python packages are pinned in `tools/python/requirements*.txt` and installed into a venv
//! under cargo's target directory the first time a test needs them (`SPLASHDOWN_PYTHON` names
//! an interpreter that already has them).

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
const STEPS: u64 = 120;

/// A venv with the given requirements, created once per target directory.
fn venv(name: &str, requirements: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let python = dir.join("bin/python");
    let stamp = dir.join("installed.txt");
    let wanted = std::fs::read_to_string(Path::new(ROOT).join(requirements)).unwrap();
    if std::fs::read_to_string(&stamp).ok().as_deref() != Some(wanted.as_str()) {
        let ok = Command::new("python3")
            .args(["-m", "venv"])
            .arg(&dir)
            .status()
            .expect("python3 is needed for the reader tests")
            .success();
        assert!(ok, "python3 -m venv {} failed", dir.display());
        let ok = Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
                "-r",
            ])
            .arg(Path::new(ROOT).join(requirements))
            .status()
            .unwrap()
            .success();
        assert!(ok, "pip install -r {requirements} failed");
        std::fs::write(&stamp, wanted).unwrap();
    }
    python
}

fn python() -> PathBuf {
    match std::env::var_os("SPLASHDOWN_PYTHON") {
        Some(p) => p.into(),
        None => venv("python-venv", "tools/python/requirements.txt"),
    }
}

/// The 30° constant-speed wedge, first STEPS steps, recorded once for this test binary.
fn wedge_run() -> &'static Path {
    static RUN: OnceLock<PathBuf> = OnceLock::new();
    RUN.get_or_init(|| {
        let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("readers_wedge30.mcap");
        let status = Command::new(env!("CARGO_BIN_EXE_splashdown"))
            .args(["run", "cases/wedge30_constant_speed_2d.json", "--max-steps"])
            .arg(STEPS.to_string())
            .arg("--out")
            .arg(&out)
            .current_dir(ROOT)
            .status()
            .unwrap();
        assert!(status.success());
        out
    })
}

fn json_of(cmd: &mut Command) -> Value {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{:?} failed:\n{}",
        cmd,
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn python_mcap_reader_reads_every_topic_of_a_wedge_run() {
    let run = wedge_run();
    let report = json_of(
        Command::new(python())
            .arg(Path::new(ROOT).join("tools/python/read_run.py"))
            .arg(run),
    );
    let topics = report["topics"].as_object().unwrap();
    let names: Vec<&str> = topics.keys().map(String::as_str).collect();
    let mut expected = vec![
        "/probes/bottom",
        "/probes/wedge_face",
        "/bodies/wedge/wrench",
        "/bodies/wedge/state",
        "/bodies/wedge/frame",
        "/bodies/wedge/shape",
        "/bodies/wedge/pressure",
        "/scene/particles",
        "/scene/walls",
        "/energy",
    ];
    expected.sort();
    let mut got = names.clone();
    got.sort();
    assert_eq!(got, expected);
    let count = |t: &str| topics[t]["count"].as_u64().unwrap();
    // Every message was read, and the summary's statistics agree.
    for t in &names {
        assert_eq!(report["statistics"][*t].as_u64(), Some(count(t)), "{t}");
    }
    // Body histories, frames and the energy every step (steps + the initial state).
    for t in [
        "/bodies/wedge/wrench",
        "/bodies/wedge/state",
        "/bodies/wedge/frame",
        "/energy",
    ] {
        assert_eq!(count(t), STEPS + 1, "{t}");
    }
    assert_eq!(count("/scene/walls"), 1);
    assert_eq!(count("/bodies/wedge/shape"), 1);
    // Snapshots every end_time/200 = 0.11 ms of simulated time: one per interval started.
    let summary: Value = serde_json::from_str(
        report["metadata"]["splashdown.summary"]["json"]
            .as_str()
            .unwrap(),
    )
    .unwrap();
    let t_end = summary["simulated_time"].as_f64().unwrap();
    let interval = 0.022 / 200.0;
    assert_eq!(
        count("/scene/particles"),
        (t_end / interval).floor() as u64 + 1
    );
    // Probes every 0.1 ms, and the surface pressure with them (its default interval).
    assert_eq!(count("/probes/bottom"), (t_end / 1e-4).floor() as u64 + 1);
    assert_eq!(count("/bodies/wedge/pressure"), count("/probes/bottom"));
    // Points: every fluid and body particle in the snapshots, every wall particle once.
    let points = |t: &str| topics[t]["points"].as_u64().unwrap();
    let (fluid, boundary) = (
        summary["fluid_particles"].as_u64().unwrap(),
        summary["boundary_particles"].as_u64().unwrap(),
    );
    assert_eq!(
        points("/scene/particles") + points("/scene/walls"),
        fluid + boundary
    );
    assert_eq!(
        topics["/scene/particles"]["fields"],
        serde_json::json!(["x", "y", "z", "pressure", "speed", "density", "kind"])
    );
    assert_eq!(topics["/bodies/wedge/frame"]["child"], "wedge");
    assert_eq!(topics["/bodies/wedge/frame"]["parent"], "world");
    assert!(
        topics["/bodies/wedge/shape"]["triangle_points"]
            .as_u64()
            .unwrap()
            >= 9
    );
    assert_eq!(summary["exit_reason"], "max_steps");
    assert!(report["attachments"]
        .as_array()
        .unwrap()
        .iter()
        .any(|a| a == "case.json"));
}

/// Opt-in (`cargo test --release --test readers -- --ignored`): installs rerun-sdk into a venv.
#[test]
#[ignore = "opt-in: installs rerun-sdk (~100 MB); run with --ignored"]
fn rerun_converts_points_and_transforms() {
    let run = wedge_run();
    let py = venv("rerun-venv", "tools/python/requirements-rerun.txt");
    let rerun = py.with_file_name("rerun");
    let rrd = run.with_extension("rrd");
    let rows = json_of(
        Command::new(&py)
            .arg(Path::new(ROOT).join("tools/python/check_rerun.py"))
            .arg(&rerun)
            .arg(run)
            .arg(&rrd),
    );
    let python_report = json_of(
        Command::new(python())
            .arg(Path::new(ROOT).join("tools/python/read_run.py"))
            .arg(run),
    );
    let count = |t: &str| python_report["topics"][t]["count"].as_u64().unwrap();
    println!("rerun rows: {rows:#}");
    assert_eq!(
        rows["/scene/particles"]["Points3D:positions"].as_u64(),
        Some(count("/scene/particles")),
        "every snapshot becomes a Points3D row"
    );
    assert_eq!(rows["/scene/walls"]["Points3D:positions"].as_u64(), Some(1));
    assert_eq!(
        rows["/bodies/wedge/frame"]["Transform3D:translation"].as_u64(),
        Some(count("/bodies/wedge/frame")),
        "every FrameTransform becomes a Transform3D row"
    );
}

/// The report commands on the same short run: `export` writes every history, `compare` says
/// the body never touched the water (120 steps end before contact), an unknown reference
/// lists the known ones.
#[test]
fn report_commands_on_a_short_wedge_run() {
    let run = wedge_run();
    let bin = env!("CARGO_BIN_EXE_splashdown");
    let dir = run.with_extension("csv.d");
    let _ = std::fs::remove_dir_all(&dir);
    let o = Command::new(bin)
        .arg("export")
        .arg(run)
        .arg("--csv")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let wrench = std::fs::read_to_string(dir.join("bodies_wedge_wrench.csv")).unwrap();
    assert!(
        wrench.starts_with("time [s],force.x [N/m],force.y [N/m]"),
        "{wrench:.80}"
    );
    assert_eq!(
        wrench.lines().count() as u64,
        STEPS + 2,
        "header + one row a step + t = 0"
    );

    let o = Command::new(bin)
        .arg("compare")
        .arg(run)
        .args(["--reference", "wedge_constant_speed", "--json"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("never reaches the still-water level"), "{e}");

    let o = Command::new(bin)
        .arg("compare")
        .arg(run)
        .args(["--reference", "nonsense"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("zhao1996_wedge30_drop") && e.contains("wedge_constant_speed"),
        "{e}"
    );
}
