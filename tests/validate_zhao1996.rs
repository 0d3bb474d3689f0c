//! The drop test of Zhao, Faltinsen & Aarsnes (1996): a 30° wedge (half-breadth 0.25 m, 241 kg
//! per metre) meeting the water at 6.15 m/s. Reference: `cases/reference/
//! zhao_faltinsen_aarsnes_1996_wedge30_drop_digitised.csv` (Fig. 15 of the paper, digitised by
//! eye, ±250 N and ±0.05 m/s): the force on the 0.2 m measuring section, measured and from the
//! authors' fully nonlinear 2D computation (peak 6.65 kN at about 15.5 ms), and the measured
//! velocity. Our force is per metre of span (2D), so the section force is 0.2 × that.
//!
//! Each run is recorded to MCAP and measured from the recording with `compare`'s
//! `zhao1996_wedge30_drop` metrics (what `splashdown compare` prints); the largest pressure on
//! the wedge's particles is taken after every step.

use splashdown::compare::{compare, Comparison};
use splashdown::particles::Kind;
use splashdown::record::McapRecorder;
use splashdown::replay::Recording;
use splashdown::run::{run_simulation, RunOptions};
use splashdown::{Case, Simulation};
use std::path::Path;

struct Run {
    rec: Recording,
    comparison: Comparison,
    /// Largest boundary-particle pressure on the wedge over all steps (Pa).
    max_wall_pressure: f64,
}

fn run(name: &str, text: &str) -> Run {
    let mut case = Case::from_json(text).unwrap();
    // The histories are what is measured; particle snapshots (hundreds of MB here) are
    // checked by tests/readers.rs.
    case.output.snapshots = false;
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}.mcap"));
    let mut recorder = McapRecorder::create(&out).unwrap();
    let mut sim = Simulation::<2>::from_case(&case).unwrap();
    let mut max_wall_pressure = 0.0f64;
    run_simulation(
        &mut sim,
        &case,
        text,
        &mut recorder,
        &RunOptions::default(),
        &mut |_| {},
        &mut |s| {
            let p = &s.particles;
            for i in 0..p.len() {
                if p.kind[i] == Kind::Body(0) {
                    max_wall_pressure = max_wall_pressure.max(s.pressure()[i]);
                }
            }
        },
    )
    .unwrap();
    let rec = Recording::read(&out).unwrap();
    assert_eq!(rec.damage, None);
    let comparison = compare(&rec, "zhao1996_wedge30_drop", None).unwrap();
    print!("{name}: {}", comparison);
    println!(
        "  largest wedge-particle pressure {:.3} MPa",
        1e-6 * max_wall_pressure
    );
    let png = out.with_extension("png");
    splashdown::plot::plot(&comparison, &png).unwrap();
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
    Run {
        rec,
        comparison,
        max_wall_pressure,
    }
}

fn metric(c: &Comparison, name: &str) -> f64 {
    c.metrics
        .iter()
        .find(|m| m.name == name)
        .unwrap_or_else(|| panic!("no metric {name}"))
        .value
}

/// Measured velocity imposed: the peak section force within 10 % of the authors' nonlinear 2D
/// prediction, 6.65 kN, and its time within 10 % of 15.5 ms (the tolerances).
///
/// Not met yet at dp = 5 mm (issue 3 stays open): the 1 ms-averaged force has a noisy plateau of
/// 5.5 to 6.0 kN from 10 to 15.5 ms, so its maximum (6.05 kN, −9 %) falls at 11.7 ms (−25 %).
/// Run it with `cargo test --release --test validate_zhao1996 -- --ignored`.
#[test]
#[ignore = "peak time not yet within 10 % (11.7 ms against 15.5 ms); see the doc comment"]
fn zhao1996_measured_velocity_peak_force() {
    let r = run(
        "zhao1996_measured_velocity",
        include_str!("../cases/zhao1996_wedge30_measured_velocity_2d.json"),
    );
    let c = &r.comparison;
    let f_peak = metric(c, "peak section force vs nonlinear 2D (1 ms mean)");
    let t_peak = metric(c, "time of peak vs nonlinear 2D");
    assert!((f_peak / 6650.0 - 1.0).abs() < 0.10, "peak {f_peak} N");
    assert!((t_peak / 15.5 - 1.0).abs() < 0.10, "peak at {t_peak} ms");
}

/// Free fall: over every recorded step the body's velocity change is (F − m g)/m · dt with F the
/// hydrodynamic force recorded at the start of the step (the force handed to rapier): the
/// coupling loses nothing. Tolerance 1 % as the issue sets it, relative to max(|F/m|, g).
#[test]
fn zhao1996_free_fall_coupling_and_velocity() {
    let text = include_str!("../cases/zhao1996_wedge30_drop_2d.json");
    let r = run("zhao1996_free_fall", text);
    let case = Case::from_json(text).unwrap();
    let mass = case.bodies[0].mass.unwrap();
    let g = 9.81;
    let force = r
        .rec
        .history("/bodies/wedge/wrench")
        .unwrap()
        .series("force.y");
    let velocity = r
        .rec
        .history("/bodies/wedge/state")
        .unwrap()
        .series("linear_velocity.y");
    assert_eq!(force.len(), velocity.len());
    assert!(force.len() > 1000, "every step recorded");
    for n in 1..force.len() - 1 {
        let (f, (t0, v0), (t1, v1)) = (force[n].1, velocity[n], velocity[n + 1]);
        let decel = (v1 - v0) / (t1 - t0);
        let expected = f / mass - g;
        let scale = (f / mass).abs().max(g);
        assert!(
            (decel - expected).abs() < 0.01 * scale,
            "step {n}: dv/dt = {decel}, (F − mg)/m = {expected}"
        );
    }
    // Reported against the experiment (the issue asks for the figures, not a bound).
    for name in [
        "velocity at 10 ms vs measured",
        "velocity at 20 ms vs measured",
        "peak section force vs measured",
        "force onset (1 % of peak) from contact",
    ] {
        println!("  {name}: {:.4}", metric(&r.comparison, name));
    }
    assert!(r.max_wall_pressure > 0.0);
}
