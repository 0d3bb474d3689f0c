//! Shared by the validation tests that measure a recording: run a case to an MCAP file under
//! the target directory and read it back, and look a metric up in a comparison.

#![allow(dead_code)]

use splashdown::io::record::McapRecorder;
use splashdown::io::replay::Recording;
use splashdown::post::compare::Comparison;
use splashdown::run::{run_case, RunOptions};
use splashdown::Case;
use std::path::Path;

/// Runs `case` without particle snapshots (the histories are what is measured; snapshots are
/// checked by tests/readers.rs) to `<target tmp>/<file>.mcap` and reads it back, undamaged;
/// also returns the wall time (s).
pub fn record(file: &str, case: &Case) -> (Recording, f64) {
    let mut case = case.clone();
    case.output.snapshots = false;
    let text = serde_json::to_string(&case).unwrap();
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{file}.mcap"));
    let mut recorder = McapRecorder::create(&out).unwrap();
    let t = std::time::Instant::now();
    run_case(
        &case,
        &text,
        &mut recorder,
        &RunOptions::default(),
        &mut |_| {},
    )
    .unwrap();
    let wall = t.elapsed().as_secs_f64();
    let rec = Recording::read(&out).unwrap();
    assert_eq!(rec.damage, None);
    (rec, wall)
}

/// The value of the metric `name` and its reference value.
pub fn metric(c: &Comparison, name: &str) -> (f64, Option<f64>) {
    let m = c
        .metrics
        .iter()
        .find(|m| m.name == name)
        .unwrap_or_else(|| panic!("no metric {name}"));
    (m.value, m.reference)
}
