//! Constant-speed entry of a 30° wedge (`cases/wedge30_constant_speed_2d.json`, V = 5 m/s,
//! dp = 5 mm) and a 10° one: in the self-similar phase, before the jet reaches the knuckles, the vertical
//! force grows linearly, F = C ρ V³ (t − t₀).
//!
//! The run is recorded to MCAP and measured from the recording with `compare`'s
//! `wedge_constant_speed` metrics (the same numbers `splashdown compare` prints), and drawn
//! with `plot`.
//!
//! References (cases/reference): the similarity solution of Dobrovol'skaya (1969) as tabulated
//! by Zhao & Faltinsen (1993), C(30°) = 14.139 (`zhao_faltinsen_1993_similarity_table.csv`,
//! quoted with ±10 % provenance uncertainty), and Wagner's bound 23.25
//! (`wedge_constant_speed_theory.csv`). Tolerances as the issue sets them: C within 10 % of the
//! similarity value and below Wagner's; the apparent contact time t₀ within 0.5·dp/V of the
//! geometric one (a wall model that leaves a gap of about h in front of the body fails this).

mod recorded;

use recorded::metric;
use splashdown::post::compare::compare;
use splashdown::Case;

/// Runs a constant-speed wedge case, checks C against the similarity value at its deadrise
/// (within 10 %, below Wagner's) and the contact offset t₀ (within 0.5·dp/V).
fn check_constant_speed_wedge(name: &str, text: &str, similarity_expected: f64) {
    // The histories are what is measured; particle snapshots (hundreds of MB here) are
    // checked by tests/readers.rs.
    let (rec, _) = recorded::record(&format!("validate_{name}"), &Case::from_json(text).unwrap());
    let c = compare(&rec, "wedge_constant_speed", None).unwrap();
    print!("{c}");
    let (coefficient, similarity) = metric(&c, "force coefficient C vs similarity solution");
    let similarity = similarity.unwrap();
    let (_, wagner) = metric(&c, "C vs Wagner");
    let (t0, _) = metric(&c, "apparent contact offset t0");
    let (limit, _) = metric(&c, "offset limit 0.5 dp/V");
    assert!(
        (similarity - similarity_expected).abs() < 1e-9,
        "table value read"
    );
    assert!(
        (coefficient / similarity - 1.0).abs() < 0.10,
        "C = {coefficient} vs {similarity}"
    );
    assert!(coefficient < wagner.unwrap());
    assert!(
        t0.abs() < limit,
        "t0 − t_contact = {t0} ms (limit {limit} ms)"
    );

    // The figure for the report.
    let png = rec.path.with_extension("png");
    splashdown::post::plot::plot(&c, &png).unwrap();
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
}

/// Opt-in (`cargo test --release --test validate_wedge -- --ignored`): the full scene in the
/// 2.6 m tank, 135k particles. The suite checks the same entry on the damped half scene
/// (`tests/validate_surface_pressure.rs`: C within 2 %), which `tests/validate_damping.rs`
/// holds to this tank's force.
#[test]
#[ignore]
fn wedge30_constant_speed_force_coefficient() {
    check_constant_speed_wedge(
        "wedge30",
        include_str!("../cases/wedge30_constant_speed_2d.json"),
        14.139,
    );
}

/// 10°, run as a half scene (`cases/wedge10_constant_speed_2d.json`, dp = 1.25 mm, 367k
/// particles, 4,139 steps, about 6 minutes here). Similarity C(10°) = 213.98, Wagner 249.3.
/// Measured with α = 0.1: C = 216.1 (+1.0 %), t₀ = −0.058 ms (limit 0.125 ms); with α = 0.02
/// it was −3.6 % and −0.075 ms. At dp = 2.5 mm, α = 0.1 gives C −4.2 % but t₀ −0.26 ms
/// against 0.25 ms (with α = 0.02: −14.1 % and −0.41 ms). The nearly flat bottom feels the
/// water about 0.8 dp early, and at 10° that offset is a large part of the fit window.
/// Opt-in (`-- --ignored`): the suite runs the refined 10° case instead
/// (`tests/validate_refinement.rs`, C within 3 %, t₀ within 0.125 ms).
#[test]
#[ignore]
fn wedge10_constant_speed_force_coefficient() {
    check_constant_speed_wedge(
        "wedge10",
        include_str!("../cases/wedge10_constant_speed_2d.json"),
        213.98,
    );
}
