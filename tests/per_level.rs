//! Per-level time stepping (`time_step.per_level`; hierarchical time bins,
//! `sph::integrator::level_kick_drift`):
//! - the thread count: the refined 10° wedge (three levels, a prescribed body) reaches the same
//!   state to the bit on one thread and on two (the pair loop's slabs, the skipped half shells
//!   and the taking of the ended particles' rates do not depend on it);
//! - momentum and mass across levels: with gravity off and no wall in reach, a stirred blob
//!   refined in its middle (dp 20 mm, 10 mm in the box, so the coarse particles step twice the
//!   fine dt) keeps its mass to the last bit and its linear momentum within 1e-4 of Σm|v| over
//!   200 steps. Not to round-off as in tests/conservation.rs: a pair whose particles end their
//!   steps at different times applies its two sides over different steps (each side exact over
//!   its own). Measured 9.1e-6 here, against 6.3e-10 at one time step (asserted below 1e-7 as
//!   there); the bound is ten times the measured drift, and a side left out would be O(1);
//! - against one time step: the same refined wedge's force over its last 100 of 600 steps
//!   within 2 % of the run at the finest dt (measured 8401.4 against 8401.7 N/m, −0.005 %;
//!   the bound is the refined cases' own tolerance against the similarity solution).

use splashdown::sph::math::Vect;
use splashdown::{Case, Simulation};

fn wedge(per_level: bool) -> Case {
    let mut case = Case::from_json(include_str!(
        "../cases/wedge10_constant_speed_refined_2d.json"
    ))
    .unwrap();
    case.time_step.per_level = per_level;
    case
}

/// Positions, velocities and densities by particle id after `steps` steps, and the body
/// force after each step.
fn run(case: &Case, threads: usize, steps: usize) -> (Vec<f64>, Vec<f64>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut sim = Simulation::<2>::from_case(case).unwrap();
        let mut force = Vec::new();
        for _ in 0..steps {
            sim.step().unwrap();
            force.push(sim.bodies[0].force[1]);
        }
        let p = &sim.particles;
        let mut at = vec![0; p.len()];
        for (i, &id) in p.id.iter().enumerate() {
            at[id as usize] = i;
        }
        let state = at
            .iter()
            .flat_map(|&i| [p.pos[i][0], p.pos[i][1], p.vel[i][0], p.vel[i][1], p.rho[i]])
            .collect();
        (state, force)
    })
}

#[test]
fn per_level_results_do_not_depend_on_the_thread_count() {
    let case = wedge(true);
    let (one, f1) = run(&case, 1, 120);
    let (two, f2) = run(&case, 2, 120);
    assert_eq!(one.len(), two.len());
    assert!(one == two, "states differ between 1 and 2 threads");
    assert!(f1 == f2, "forces differ between 1 and 2 threads");
}

#[test]
fn per_level_force_follows_the_finest_time_step() {
    let steps = 600;
    let (_, fine) = run(&wedge(false), 2, steps);
    let (_, levels) = run(&wedge(true), 2, steps);
    let mean = |f: &[f64]| f[steps - 100..].iter().sum::<f64>() / 100.0;
    let (a, b) = (mean(&fine), mean(&levels));
    println!("mean force over the last 100 steps: one dt {a:.2} N/m, per level {b:.2} N/m");
    assert!(a.abs() > 100.0, "the wedge is in the water ({a} N/m)");
    assert!(
        (b / a - 1.0).abs() < 0.02,
        "per level {b} against one dt {a}"
    );
}

fn blob(per_level: bool) -> Case {
    let mut case = Case::from_json(
        r#"{ "name": "momentum_levels", "dimension": 2, "particle_spacing": 0.02, "end_time": 1.0,
             "gravity": [0.0, 0.0],
             "fluid": { "blocks": [ { "min": [0.3, 0.3], "max": [0.7, 0.7] } ] },
             "tank": { "min": [0.0, 0.0], "max": [1.0, 1.0] },
             "refinement": [ { "region": { "min": [0.42, 0.42], "max": [0.58, 0.58] }, "levels": 1 } ],
             "sph": { "sound_speed": { "rule": "explicit", "value": 20.0 }, "viscosity_alpha": 0.1 } }"#,
    )
    .unwrap();
    case.time_step.per_level = per_level;
    case
}

/// The drift of the fluid's linear momentum over 200 steps of the stirred blob, as a fraction
/// of Σm|v|, and the change of its mass (relative).
fn drifts(per_level: bool) -> (f64, f64) {
    let mut sim = Simulation::<2>::from_case(&blob(per_level)).unwrap();
    let mut s = 11u64;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let p = &mut sim.particles;
    for i in 0..p.len() {
        if p.kind[i].is_fluid() {
            p.vel[i] = Vect::<2>::new(0.3 * rnd(), 0.3 * rnd());
        }
    }
    let levels: std::collections::BTreeSet<u8> = p.level.iter().copied().collect();
    assert!(levels.len() == 2, "two levels in the blob: {levels:?}");
    let scale: f64 = {
        let p = &sim.particles;
        (0..p.len())
            .filter(|&i| p.kind[i].is_fluid())
            .map(|i| p.mass[i] * p.vel[i].norm())
            .sum()
    };
    let (m0, mass0) = (sim.fluid_momentum(), sim.particles.total_mass(true));
    for _ in 0..200 {
        sim.step().unwrap();
    }
    assert!(sim.max_fluid_speed() > 0.02, "the stirring moved the fluid");
    let dm = (sim.fluid_momentum() - m0).norm() / scale;
    let dmass = (sim.particles.total_mass(true) / mass0 - 1.0).abs();
    (dm, dmass)
}

#[test]
fn per_level_keeps_mass_and_momentum_across_levels() {
    let (one, one_mass) = drifts(false);
    let (levels, levels_mass) = drifts(true);
    println!(
        "linear momentum drift over 200 steps: one dt {one:.2e}, per level {levels:.2e} of Σm|v|"
    );
    // Mass: the same particles with the same masses (summed in the order of the last sort).
    assert!(
        one_mass < 1e-14 && levels_mass < 1e-14,
        "mass {one_mass:e}, {levels_mass:e}"
    );
    assert!(
        one < 1e-7,
        "one dt: linear momentum drifted by {one:e} of Σm|v|"
    );
    assert!(
        levels < 1e-4,
        "per level: linear momentum drifted by {levels:e} of Σm|v|"
    );
}
