//! Dam break 2D against Martin & Moyce (1952): surge-front position on the floor.
//!
//! Set-up: the benchmark geometry of `cases/dam_break_2d.json` (column a = 1 m wide, 2a high,
//! tank 4 m × 3 m) at dp = a/50. Reference: `cases/reference/martin_moyce_1952_surge_front_pysph.csv`
//! (Phil. Trans. R. Soc. A 244:312, Fig. 3, both columns with n² = 2, digitised by the PySPH
//! developers), Z = z/a against T = t·sqrt(2g/a), interpolated linearly in the a = 2.25 in
//! series (the larger model, least affected by surface tension) and, for the report, the
//! a = 1.125 in series. Tolerance 15 % at T = 1.0, 1.5, 2.0, 2.5, as the issue sets it
//! (inviscid SPH runs ahead of the experiment, whose gate release delays the early front;
//! PySPH 1.0b2 on this set-up at dp = 0.02 m is +12.6 % to +15 %).

use splashdown::sph::integrator::Integrator;
use splashdown::{Case, Simulation};

fn reference(series: &str) -> Vec<(f64, f64)> {
    include_str!("../cases/reference/martin_moyce_1952_surge_front_pysph.csv")
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("case"))
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0] == series).then(|| (f[2].parse().unwrap(), f[3].parse().unwrap()))
        })
        .collect()
}

fn interp(curve: &[(f64, f64)], t: f64) -> f64 {
    // Before the first digitised point, interpolate from the start (T = 0, Z = 1).
    let mut prev = (0.0, 1.0);
    for &(x, y) in curve {
        if t <= x {
            return prev.1 + (y - prev.1) * (t - prev.0) / (x - prev.0);
        }
        prev = (x, y);
    }
    panic!("T = {t} beyond the reference curve");
}

/// Surge front: the largest x of fluid particles in contact with the floor layer (y < 2dp
/// above the bottom), ignoring particles with fewer than 3 fluid neighbours (spray).
fn front(sim: &Simulation<2>, a: f64) -> f64 {
    let p = &sim.particles;
    let dp = sim.params.dp;
    let cut2 = (2.0 * sim.params.h).powi(2);
    let fluid: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i].is_fluid()).collect();
    let mut best = 0.0f64;
    for &i in &fluid {
        let x = p.pos[i];
        if x[1] > 2.0 * dp || x[0] <= best {
            continue;
        }
        let near = fluid
            .iter()
            .filter(|&&j| j != i && (p.pos[j] - x).norm_squared() < cut2)
            .count();
        if near >= 3 {
            best = x[0];
        }
    }
    best / a
}

fn surge_front(integrator: Integrator) {
    let mut case = Case::from_json(include_str!("../cases/dam_break_2d.json")).unwrap();
    case.time_step.integrator = integrator;
    let a = 1.0;
    case.particle_spacing = a / 50.0;
    let mut sim = Simulation::<2>::from_case(&case).unwrap();
    let g = 9.81;
    let scale = (2.0 * g / a).sqrt();
    let big = reference("a2.25");
    let small = reference("a1.125");
    let mut worst = 0.0f64;
    for t_star in [1.0, 1.5, 2.0, 2.5] {
        let t = t_star / scale;
        while sim.time < t - 1e-12 {
            sim.dt = sim.dt.min(t - sim.time);
            sim.step().unwrap();
        }
        let z = front(&sim, a);
        let (zr, zs) = (interp(&big, t_star), interp(&small, t_star));
        let err = (z - zr) / zr;
        println!(
            "{integrator:?}, T = {t_star}: front Z = {z:.3}; Martin & Moyce a=2.25in {zr:.3} ({:+.1} %), a=1.125in {zs:.3} ({:+.1} %)",
            100.0 * err,
            100.0 * (z - zs) / zs
        );
        worst = worst.max(err.abs());
        assert!(
            err.abs() < 0.15,
            "T = {t_star}: Z = {z} vs {zr} ({:+.1} %)",
            100.0 * err
        );
    }
    println!("{integrator:?}: largest deviation {:.1} %", 100.0 * worst);
}

#[test]
fn dam_break_surge_front_follows_martin_moyce_symplectic() {
    surge_front(Integrator::Symplectic);
}

#[test]
fn dam_break_surge_front_follows_martin_moyce_leapfrog() {
    surge_front(Integrator::Leapfrog);
}
