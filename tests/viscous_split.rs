//! The split of a body's load into its pressure and viscous parts
//! (`Simulation::split_body_wrenches`, recorded as `force_pressure` and `force_viscous`):
//! - against the pair loop itself: on one state of the 30° wedge at 5 m/s, 3 ms after contact,
//!   the force evaluated with the case's viscosity less the force evaluated with α = β = 0 is
//!   the split's viscous part, within 1e-6 of the force (the pair loop adds Π into the pressure
//!   bracket in f32, the split sums Π alone, from the same packed state; measured 2.6e-8);
//! - without viscosity the viscous part is zero.

use splashdown::{Case, Simulation};

fn wedge() -> Case {
    let mut case = Case::from_json(include_str!(
        "../cases/wedge30_constant_speed_damped_2d.json"
    ))
    .unwrap();
    case.end_time = 0.005;
    case
}

#[test]
fn viscous_part_is_what_the_viscosity_adds_to_the_pair_loops_force() {
    let case = wedge();
    let mut sim = Simulation::<2>::from_case(&case).unwrap();
    while sim.time < case.end_time {
        sim.step().unwrap();
    }
    sim.evaluate().unwrap();
    sim.split_body_wrenches();
    let with = sim.bodies[0].force;
    let viscous = sim.bodies[0].force_viscous.unwrap();
    assert!(
        viscous.y > 0.02 * with.y,
        "a body entering at 5 m/s with α = 0.1 has a viscous part: {viscous:?} of {with:?}"
    );
    sim.params.viscosity_alpha = 0.0;
    sim.params.viscosity_beta = 0.0;
    sim.evaluate().unwrap();
    let without = sim.bodies[0].force;
    let error = (with - without - viscous).norm() / with.norm();
    eprintln!(
        "force {:.3} N/m, viscous {:.3}, without viscosity {:.3}: mismatch {error:.2e}",
        with.y, viscous.y, without.y
    );
    assert!(error < 1e-6, "mismatch {error:.2e}");
    sim.split_body_wrenches();
    assert_eq!(sim.bodies[0].force_viscous.unwrap().norm(), 0.0);
}
