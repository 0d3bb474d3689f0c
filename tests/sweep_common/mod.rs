//! The small sweep of tests/sweep.rs and tests/slurm.rs: the 30° wedge half scene at coarse
//! spacings (seconds a point), its third point stopped by a tight density guard.

#![allow(dead_code)]

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub const EXE: &str = env!("CARGO_BIN_EXE_splashdown");

/// A fresh scratch directory under the target directory.
pub fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes `base.json` (the shipped 30° wedge case) and `small.json`, the sweep, into `dir`;
/// returns the sweep's path.
pub fn small_sweep(dir: &Path) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::fs::copy(
        root.join("cases/wedge30_constant_speed_2d.json"),
        dir.join("base.json"),
    )
    .unwrap();
    let sweep = serde_json::json!({
        "name": "small",
        "case": "base.json",
        "reference": "wedge_constant_speed",
        "body": "wedge",
        "set": {
            "/symmetry": {"plane_x": 0.0},
            "/tank/min/0": 0.0,
            "/fluid/blocks/0/min/0": 0.0,
            "/output/snapshots": false
        },
        "axes": {
            "/particle_spacing": [0.02, 0.01, 0.02],
            "/guards/density_band": [[0.7, 1.3], [0.7, 1.3], [0.999, 1.001]]
        },
        "combine": "zip"
    });
    let path = dir.join("small.json");
    std::fs::write(&path, serde_json::to_string_pretty(&sweep).unwrap()).unwrap();
    path
}

pub fn splashdown(args: &[&str]) -> Output {
    Command::new(EXE)
        .args(args)
        .output()
        .expect("running splashdown")
}

pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// `DIR/results.json`, by point id.
pub fn rows(dir: &Path) -> std::collections::BTreeMap<String, Value> {
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("results.json")).unwrap()).unwrap();
    v.as_array()
        .unwrap()
        .iter()
        .map(|r| (r["id"].as_str().unwrap().to_string(), r.clone()))
        .collect()
}

/// A row without what depends on timing.
pub fn timeless(row: &Value) -> Value {
    let mut r = row.clone();
    let o = r.as_object_mut().unwrap();
    o.remove("wall_time_s");
    o.remove("particle_steps_per_s");
    r
}
