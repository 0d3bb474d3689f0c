//! Every kernel and every optional term can be switched on from the case and keeps still water
//! still: the hydrostatic tank of `cases/hydrostatic_tank_2d.json` run for 0.3 s with each.
//!
//! Tolerance: the hydrostatic acceptance of 2 % of ρ₀g(1 − y) at every probe
//! (reference `cases/reference/hydrostatic_column.csv`) and the largest speed below 1 % of
//! sqrt(g·1 m). At 0.3 s the column still rings at its acoustic period 4H/c₀ ≈ 0.064 s (about
//! ±1 % at the bottom), so the probe pressure is averaged over t ∈ [0.15, 0.3] s, more than two
//! periods, instead of read at one instant as the 2 s test does.

use splashdown::config::Case;
use splashdown::sph::kernel::KernelKind;
use splashdown::sph::physics::density_diffusion::DensityDiffusion;
use splashdown::Simulation;

fn still_water(edit: impl FnOnce(&mut Case), label: &str) {
    let mut case = Case::from_json(include_str!("../cases/hydrostatic_tank_2d.json")).unwrap();
    edit(&mut case);
    let mut sim = Simulation::<2>::from_case(&case).unwrap();
    let mut sum = vec![0.0; sim.probes.len()];
    let mut samples = 0;
    let mut p = Vec::new();
    while sim.time < 0.3 {
        sim.step().unwrap();
        if sim.time >= 0.15 && sim.step_count.is_multiple_of(10) {
            sim.probe_pressures(&mut p);
            for (s, p) in sum.iter_mut().zip(&p) {
                *s += p.expect("wet probe");
            }
            samples += 1;
        }
    }
    for (probe, s) in sim.probes.iter().zip(&sum) {
        let exact = 1000.0 * 9.81 * (1.0 - probe.position[1]);
        let p = s / samples as f64;
        let err = (p - exact) / exact;
        println!(
            "{label}: {} {p:.1} Pa vs {exact:.1} Pa ({:+.2} %)",
            probe.name,
            100.0 * err
        );
        assert!(
            err.abs() < 0.02,
            "{label}: probe {} {p} Pa vs {exact} Pa",
            probe.name
        );
    }
    let vmax = sim.max_fluid_speed();
    assert!(vmax < 0.01 * 9.81f64.sqrt(), "{label}: max speed {vmax}");
}

#[test]
fn each_kernel_keeps_still_water_still() {
    // Each kernel at its default h/dp.
    for k in [
        KernelKind::Wendland,
        KernelKind::CubicSpline,
        KernelKind::Quadratic,
        KernelKind::Gaussian,
    ] {
        still_water(|c| c.sph.kernel = k, &format!("{k:?}"));
    }
}

#[test]
fn optional_terms_keep_still_water_still() {
    still_water(|c| c.sph.shepard_every = Some(30), "Shepard every 30");
    still_water(|c| c.sph.xsph_epsilon = Some(0.5), "XSPH 0.5");
    still_water(|c| c.sph.thermal_energy = true, "thermal energy");
    still_water(
        |c| c.sph.density_diffusion = DensityDiffusion::MolteniColagrossi { delta: 0.1 },
        "Molteni-Colagrossi",
    );
    still_water(
        |c| c.sph.density_diffusion = DensityDiffusion::None,
        "no diffusion",
    );
}
