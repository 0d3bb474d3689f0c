//! Still water stays still: the hydrostatic tank of `cases/hydrostatic_tank_2d.json`
//! (1.0 m deep, dp = 1/40 m) after 2 s of simulated time, with each wall model.
//!
//! Reference: p = ρ₀ g (H − y), `cases/reference/hydrostatic_column.csv` (exact).
//! Tolerances from the acceptance criteria: every probe within 2 % of ρ₀g(1 − y), and
//! the largest particle speed below 1 % of sqrt(g·1 m).

use splashdown::sph::integrator::Integrator;
use splashdown::sph::walls::WallModel;
use splashdown::{Case, Simulation};

fn run_tank(model: WallModel, integrator: Integrator) -> (Vec<(String, f64, f64)>, f64) {
    let mut case = Case::from_json(include_str!("../cases/hydrostatic_tank_2d.json")).unwrap();
    case.sph.wall_model = model;
    case.time_step.integrator = integrator;
    assert!((case.particle_spacing - 1.0 / 40.0).abs() < 1e-12);
    let mut sim = Simulation::<2>::from_case(&case).unwrap();
    while sim.time < 2.0 {
        sim.step().unwrap();
    }
    let mut p = Vec::new();
    sim.probe_pressures(&mut p);
    let rows = sim
        .probes
        .iter()
        .zip(p)
        .map(|(probe, p)| {
            (
                probe.name.clone(),
                probe.position[1],
                p.expect("probe is wet"),
            )
        })
        .collect();
    (rows, sim.max_fluid_speed())
}

fn check(model: WallModel, integrator: Integrator) {
    let (rows, vmax) = run_tank(model, integrator);
    let (rho0, g, depth) = (1000.0, 9.81, 1.0);
    for (name, y, p) in &rows {
        let exact = rho0 * g * (depth - y);
        let err = (p - exact) / exact;
        println!(
            "{model:?} {name}: y = {y} m, p = {p:.1} Pa, exact {exact:.1} Pa, error {:+.2} %",
            100.0 * err
        );
        assert!(
            err.abs() < 0.02,
            "{model:?} probe {name}: {p} Pa vs {exact} Pa ({:+.2} %)",
            100.0 * err
        );
    }
    let limit = 0.01 * (g * depth).sqrt();
    println!("{model:?}, {integrator:?}: max speed {vmax:.5} m/s (limit {limit:.5})");
    assert!(
        vmax < limit,
        "{model:?}: max speed {vmax} m/s ≥ {limit} m/s"
    );
}

#[test]
fn hydrostatic_tank_extrapolated_walls() {
    check(WallModel::Extrapolated, Integrator::Symplectic);
    check(WallModel::Extrapolated, Integrator::Leapfrog);
}

#[test]
fn hydrostatic_tank_dynamic_boundary_particles() {
    check(WallModel::Dynamic, Integrator::Symplectic);
    check(WallModel::Dynamic, Integrator::Leapfrog);
}
