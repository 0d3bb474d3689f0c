//! The `/energy` topic (issue 14 item 1, `sph::energy`): the bookkeeping checked where the
//! answer is known, and the total falling where only dissipation acts.
//! - Still water at t = 0: the fluid's potential energy is ρ₀ g W H²/2 (to 1e-9: the lattice's
//!   particles carry ρ₀dp² each at the cell centres, whose sum of heights is exact), no kinetic
//!   energy, elastic energy ≥ 0; over 0.2 s the total does not rise beyond round-off.
//! - The Zhao drop in free fall: before keel contact the body's kinetic plus potential energy is
//!   constant (rapier's integrator, to 1e-6 of its kinetic energy); over the whole impact the
//!   total never rises above its start by more than 0.5 % of the body's initial kinetic energy
//!   (the light-body bound, applied here to the shipped drop), and it does fall.
//! - A prescribed wedge: the work it does on the fluid grows and the total (fluid less that
//!   work) never rises by more than the same 0.5 % of the work done.

use splashdown::io::record::McapRecorder;
use splashdown::io::replay::Recording;
use splashdown::run::{run_case, RunOptions};
use splashdown::Case;
use std::path::Path;

fn record(name: &str, case: &Case) -> Recording {
    let mut case = case.clone();
    case.output.snapshots = false;
    let text = serde_json::to_string(&case).unwrap();
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("energy_{name}.mcap"));
    let mut recorder = McapRecorder::create(&out).unwrap();
    run_case(
        &case,
        &text,
        &mut recorder,
        &RunOptions::default(),
        &mut |_| {},
    )
    .unwrap();
    Recording::read(&out).unwrap()
}

fn series(rec: &Recording, column: &str) -> Vec<(f64, f64)> {
    rec.history("/energy")
        .expect("/energy topic")
        .series(column)
}

#[test]
fn still_water_starts_with_the_lattice_potential_energy() {
    let mut case = Case::from_json(include_str!("../cases/hydrostatic_tank_2d.json")).unwrap();
    case.end_time = 0.2;
    let rec = record("still", &case);
    let (rho0, g, w, h) = (1000.0, 9.81, 1.0, 1.0);
    let pe = series(&rec, "fluid_potential");
    let exact = rho0 * g * w * h * h / 2.0;
    println!(
        "fluid potential at t = 0: {:.3} J/m, ρ₀gWH²/2 = {exact:.3}",
        pe[0].1
    );
    assert!((pe[0].1 / exact - 1.0).abs() < 1e-9);
    assert_eq!(series(&rec, "fluid_kinetic")[0].1, 0.0);
    assert!(series(&rec, "fluid_elastic").iter().all(|(_, e)| *e >= 0.0));
    let total = series(&rec, "total");
    let rise = total
        .iter()
        .map(|(_, e)| e - total[0].1)
        .fold(f64::MIN, f64::max);
    println!("total rises at most {rise:.3e} J/m over 0.2 s");
    // Still water has nothing to give: the total may not rise beyond round-off of its size.
    assert!(rise <= 1e-9 * total[0].1, "rise {rise}");
}

#[test]
fn free_fall_keeps_the_body_energy_until_contact_and_the_total_falls() {
    let case = Case::from_json(include_str!("../cases/zhao1996_wedge30_drop_2d.json")).unwrap();
    let rec = record("zhao_free_fall", &case);
    let ke = series(&rec, "bodies.wedge.kinetic");
    let pe = series(&rec, "bodies.wedge.potential");
    let force = rec
        .history("/bodies/wedge/wrench")
        .unwrap()
        .series("force.y");
    // Before the fluid pushes on it (force still zero), the body falls freely.
    let contact = force.iter().find(|(_, f)| *f != 0.0).unwrap().0;
    let e0 = ke[0].1 + pe[0].1;
    let dry: Vec<f64> = ke
        .iter()
        .zip(&pe)
        .filter(|((t, _), _)| *t < contact)
        .map(|((_, k), (_, p))| k + p - e0)
        .collect();
    assert!(dry.len() > 10, "{} samples before contact", dry.len());
    let drift = dry.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    println!(
        "body energy before contact ({} samples) within {drift:.3e} J/m",
        dry.len()
    );
    assert!(drift < 1e-6 * ke[0].1);
    let total = series(&rec, "total");
    let rise = total
        .iter()
        .map(|(_, e)| e - total[0].1)
        .fold(f64::MIN, f64::max);
    let fall = total[0].1 - total.last().unwrap().1;
    println!(
        "total: start {:.1}, largest rise {rise:.3e}, fallen by {fall:.1} J/m at the end",
        total[0].1
    );
    assert!(rise <= 0.005 * ke[0].1, "rise {rise}");
    assert!(fall > 0.0);
}

#[test]
fn prescribed_wedge_work_and_total() {
    let mut case =
        Case::from_json(include_str!("../cases/wedge30_constant_speed_2d.json")).unwrap();
    case.particle_spacing = 0.01;
    let rec = record("wedge30", &case);
    let work = series(&rec, "bodies.wedge.work_on_fluid");
    let done = work.last().unwrap().1;
    assert!(done > 0.0 && work.windows(2).all(|w| w[1].1 >= w[0].1 - 1e-9 * done));
    let total = series(&rec, "total");
    let rise = total
        .iter()
        .map(|(_, e)| e - total[0].1)
        .fold(f64::MIN, f64::max);
    let fluid_gain = series(&rec, "fluid_kinetic").last().unwrap().1;
    println!("work on the fluid {done:.1} J/m, fluid kinetic energy {fluid_gain:.1}, total rise {rise:.3e}");
    assert!(rise <= 0.005 * done, "rise {rise}");
    // The fluid keeps part of the work as kinetic energy.
    assert!(fluid_gain > 0.3 * done && fluid_gain < done);
}
