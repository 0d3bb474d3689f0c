//! The drop test of Zhao, Faltinsen & Aarsnes (1996) as it was built (issue 33): the 30° wedge
//! of breadth 0.50 m and length 1.0 m (a 0.2 m measuring section between two 0.4 m dummies), one
//! rigid body of 241 kg in free heave, meeting the water at 6.15 m/s, run in 3D as the quarter
//! x ≥ 0, z ≥ 0 of the symmetric scene. The force measured is the measuring section's
//! (`bodies[].sections`, name `measuring`), which `compare --reference zhao1996_wedge30_drop`
//! takes in 3D. Reference: `cases/reference/zhao_faltinsen_aarsnes_1996_wedge30_drop_digitised.csv`
//! (Fig. 15 of the paper, digitised by eye, ±250 N and ±0.05 m/s): the measured section force,
//! peak 5.15 kN at 14.5 ms, and the measured drop velocity.
//!
//! Each run is recorded to MCAP and measured from the recording with `compare`'s metrics.

mod recorded;

use splashdown::post::compare::{compare, Comparison};
use splashdown::Case;

/// Runs the case (`recorded::record`: no snapshots, read back undamaged), checks it ran to its
/// end time, and compares the recording with `zhao1996_wedge30_drop`.
fn run(name: &str, text: &str) -> Comparison {
    let (rec, _) = recorded::record(name, &Case::from_json(text).unwrap());
    assert_eq!(
        rec.metadata["splashdown.summary"]["exit_reason"], "end_time",
        "{name} stopped early"
    );
    let comparison = compare(&rec, "zhao1996_wedge30_drop", None).unwrap();
    print!("{name}: {comparison}");
    comparison
}

/// The run's value of a metric.
fn metric(c: &Comparison, name: &str) -> f64 {
    recorded::metric(c, name).0
}

/// Measured velocity at t after keel contact (m/s), from the reference file's measured curve
/// as `compare` reads it.
fn measured(c: &Comparison, name: &str) -> f64 {
    recorded::metric(c, name)
        .1
        .unwrap_or_else(|| panic!("no reference value for {name}"))
}

/// The shipped rig against the measurement, the criteria: the peak of the measuring
/// section's 1 ms mean force within 10 % of the measured 5150 N, its time within 10 % of the
/// measured 14.5 ms, and the drop velocity at 10 and 20 ms within 0.15 m/s of the measured
/// curve. Figures and cost are in the case's description and docs/validation.md; it is
/// opt-in for its length: `cargo test --release --test validate_zhao1996_3d -- --ignored`.
#[test]
#[ignore = "long (the shipped 3D rig; its wall time is in the case description)"]
fn zhao1996_rig_3d_against_the_measurement() {
    let c = run(
        "zhao1996_rig_3d",
        include_str!("../cases/zhao1996_wedge30_drop_3d.json"),
    );
    let f_peak = metric(&c, "peak section force vs measured");
    let t_peak = metric(&c, "time of peak vs measured");
    assert!((f_peak / 5150.0 - 1.0).abs() < 0.10, "peak {f_peak} N");
    assert!((t_peak / 14.5 - 1.0).abs() < 0.10, "peak at {t_peak} ms");
    for name in [
        "velocity at 10 ms vs measured",
        "velocity at 20 ms vs measured",
    ] {
        let (v, m) = (metric(&c, name), measured(&c, name));
        assert!((v - m).abs() < 0.15, "{name}: {v} m/s against {m} m/s");
    }
}

/// The coarse rig (`cases/zhao1996_wedge30_drop_3d_coarse.json`, dp = 20 mm everywhere, the
/// shipped rig's tank dp without its refinement) as a regression check in CI.
///
/// It is far from the measurement (docs/validation.md: its force starts before contact and
/// peaks near 8 ms, since a 20 mm particle is a tenth of the wetted half-width at the peak).
/// Its figures are pinned, with bounds sized from measured shifts: a run is bit-identical at
/// any thread count (tests/conservation.rs), so the bound is what a harmless change of the
/// time step moves (CFL 0.19 instead of 0.20, measured 2026-12-24 with the symmetry planes'
/// ghost images: see each line), doubled, and never under 0.1 % of the value. Shown to fail on
/// a planted error, the body 2 % heavier (246 kg): peak 6481.0 N (+33.7 N against a bound of
/// 9.4), L2 35.97 % (+0.17 against 0.11), v(10 ms) 5.4485 and v(20 ms) 4.8379 m/s (+0.0135 and
/// +0.0224 against 0.0054 and 0.0048); the peak's time did not move. (The images moved the
/// figures pinned with the interpolated mirror walls before them: peak 6580.8 -> 6447.3 N,
/// its time 8.04 -> 7.95 ms, L2 35.99 -> 35.80 %, v(10 ms) 5.4396 -> 5.4350 m/s.)
#[test]
fn zhao1996_rig_3d_coarse_regression() {
    let c = run(
        "zhao1996_rig_3d_coarse",
        include_str!("../cases/zhao1996_wedge30_drop_3d_coarse.json"),
    );
    for (name, pinned, tol) in COARSE_PINNED {
        let v = metric(&c, name);
        assert!(
            (v - pinned).abs() <= *tol,
            "{name}: {v} against the pinned {pinned} (bound ±{tol})"
        );
    }
}

/// (metric, value at CFL 0.20, bound): the bound is max(2 × the shift to CFL 0.19, 0.1 %).
const COARSE_PINNED: &[(&str, f64, f64)] = &[
    // 6442.6073 at CFL 0.19: shift 4.69 N.
    ("peak section force vs measured", 6447.2971, 9.4),
    // 7.9290 ms: shift 0.020 ms.
    ("time of peak vs measured", 7.9490, 0.04),
    // 7.9110 ms: shift 0.0009 ms, so the 0.1 % floor.
    ("time of peak plateau vs nonlinear 2D", 7.9101, 0.0079),
    // 35.7469 %: shift 0.054 points.
    ("relative L2 of force vs measured, 0-20 ms", 35.8007, 0.108),
    // 5.4349 m/s: shift 0.0001 m/s, so the 0.1 % floor.
    ("velocity at 10 ms vs measured", 5.4350, 0.0054),
    // 4.8155 m/s: no shift at four decimals, so the 0.1 % floor.
    ("velocity at 20 ms vs measured", 4.8155, 0.0048),
];

/// `check` proposes a refinement for a uniform 3D impact case as it does in 2D: the coarse
/// rig at dp = 5 mm everywhere (the shipped rig's finest spacing; about 3.6 M particles as a
/// quarter) gets a region around the wedge, a coarser tank and a fraction of the particles.
#[test]
fn check_proposes_refinement_for_the_uniform_3d_rig() {
    let mut case = Case::from_json(include_str!(
        "../cases/zhao1996_wedge30_drop_3d_coarse.json"
    ))
    .unwrap();
    case.particle_spacing = 0.005;
    let p = case
        .refinement_proposal()
        .expect("a proposal for the 3D rig");
    assert_eq!(p.body, "wedge");
    // The rule (splashdown::config::PROPOSED_COARSE_FRACTION): tank dp at most b/20 with the
    // wetted half-width b = 0.25 m, so 10 mm from 5 mm, one level.
    assert_eq!(p.levels, 1);
    assert!((p.particle_spacing - 0.01).abs() < 1e-12, "{p}");
    assert!(p.particles < 0.5 * p.particles_now, "{p}");
}
