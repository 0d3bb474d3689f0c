//! A second 3D entry against an experiment (issue 33): the free drops of Boom, Truscott, Fish &
//! Habtour (2024), a cone-nosed cylinder (R = 26 mm, cone half-angle 60°, i.e. deadrise 30°,
//! 0.5896 kg) dropped from 1.0 m (U₀ = √(2gH) = 4.43 m/s) into still water. Reference:
//! `cases/reference/boom_2024_rigid_cone_drop_tests.csv` (the authors' raw accelerometer records,
//! processed here; its header the provenance and confidence): the peak of the water's force,
//! mean of the repeats' peaks 55.32 N (sd 3.8 %) at 3.10 ms after their t = 0.
//!
//! The run (`cases/boom2024_cone60_drop_3d.json`, a quarter scene refined near the body) is
//! recorded to MCAP and measured from the recording with `compare --reference
//! boom2024_cone_drop`.

mod recorded;

use splashdown::post::compare::{compare, Comparison};
use splashdown::Case;

/// Runs the case (`recorded::record`: no snapshots, read back undamaged), checks it ran to its
/// end time, and compares the recording with `boom2024_cone_drop`.
fn run(name: &str, text: &str) -> Comparison {
    let (rec, _) = recorded::record(name, &Case::from_json(text).unwrap());
    assert_eq!(
        rec.metadata["splashdown.summary"]["exit_reason"], "end_time",
        "{name} stopped early"
    );
    let comparison = compare(&rec, "boom2024_cone_drop", None).unwrap();
    print!("{name}: {comparison}");
    comparison
}

/// The criterion: the peak force within the experiment's stated uncertainty, 10 % as
/// it states none that we could read (the paper's text was not reachable; the repeats scatter
/// by 3.8 % sd at the peak). The shipped case itself, about 5 minutes on two cores since the
/// symmetry planes' ghosts (37 min before them, when this test was opt-in). Measured
/// 2026-12-24: the shipped R/20 reads −7.4 % (51.2 N), R/10 +16.3 % (docs/validation.md; not
/// converged, so the pass says less than its bound suggests).
#[test]
fn boom2024_cone60_drop_peak_force_against_the_measurement() {
    let c = run(
        "boom2024_cone60_drop_3d",
        include_str!("../cases/boom2024_cone60_drop_3d.json"),
    );
    let (f, measured) = recorded::metric(&c, "peak force vs measured (0.25 ms mean)");
    let measured = measured.expect("a measured peak");
    assert!(
        (f / measured - 1.0).abs() < 0.10,
        "peak {f} N against the measured {measured} N"
    );
}
