//! The `/energy` topic (issue 14 item 1, `sph::energy`): the bookkeeping checked where the
//! answer is known, and the total falling where only dissipation acts.
//! - Still water at t = 0: the fluid's potential energy is ρ₀ g W H²/2 (to 1e-9: the lattice's
//!   particles carry ρ₀dp² each at the cell centres, whose sum of heights is exact), no kinetic
//!   energy, elastic energy ≥ 0; over 0.2 s the total does not rise beyond round-off.
//! - The Zhao drop in free fall is checked in tests/validate_zhao1996.rs, which runs that
//!   recording anyway (`free_fall_energy`, called by `zhao1996_free_fall_coupling_and_velocity`).
//! - A prescribed wedge: the work it does on the fluid grows and the total (fluid less that
//!   work) never rises by more than the same 0.5 % of the work done.

mod recorded;

use splashdown::io::replay::Recording;
use splashdown::Case;

/// The case recorded (tests/recorded: without snapshots, read back undamaged).
fn record(name: &str, case: &Case) -> Recording {
    recorded::record(&format!("energy_{name}"), case).0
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
