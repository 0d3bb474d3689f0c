//! Every kernel and every optional term can be switched on from the case and keeps still water
//! still: the hydrostatic tank of `cases/hydrostatic_tank_2d.json` run for 0.3 s with each.
//!
//! Tolerance: the issue's hydrostatic acceptance of 2 % of ρ₀g(1 − y) at every probe
//! (reference `cases/reference/hydrostatic_column.csv`) and the largest speed below 1 % of
//! sqrt(g·1 m). At 0.3 s the column still rings at its acoustic period 4H/c₀ ≈ 0.064 s (about
//! ±1 % at the bottom), so the probe pressure is averaged over t ∈ [0.15, 0.3] s, more than two
//! periods, instead of read at one instant as the 2 s test does.
//!
//! Still water and the XSPH check run on every SIMD path this CPU has (the portable one always).
//!
//! Still water cannot show a wrong XSPH or thermal-energy term (every velocity is zero), so
//! those two are also checked on a moving patch of water against their formulas (below).

use splashdown::config::Case;
use splashdown::io::record::McapRecorder;
use splashdown::run::{run_simulation, RunOptions};
use splashdown::sph::kernel::KernelKind;
use splashdown::sph::lanes::SimdPath;
use splashdown::sph::math::Vect;
use splashdown::sph::physics::density_diffusion::DensityDiffusion;
use splashdown::Simulation;

/// The SIMD paths this CPU can run.
fn paths() -> impl Iterator<Item = SimdPath> {
    SimdPath::ALL.into_iter().filter(|p| p.available())
}

fn still_water(edit: impl FnOnce(&mut Case), label: &str) {
    let mut case = Case::from_json(include_str!("../cases/hydrostatic_tank_2d.json")).unwrap();
    edit(&mut case);
    for path in paths() {
        still_water_on(&case, &format!("{label}, {path}"), path);
    }
}

fn still_water_on(case: &Case, label: &str, path: SimdPath) {
    let mut sim = Simulation::<2>::from_case(case).unwrap();
    sim.params.simd = path;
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
    still_water(|c| c.sph.viscosity_beta = 2.0, "Monaghan's β = 2");
    still_water(
        |c| c.sph.density_diffusion = DensityDiffusion::MolteniColagrossi { delta: 0.1 },
        "Molteni-Colagrossi",
    );
    still_water(
        |c| c.sph.density_diffusion = DensityDiffusion::Antuono { delta: 0.1 },
        "Antuono",
    );
    still_water(
        |c| c.sph.density_diffusion = DensityDiffusion::None,
        "no diffusion",
    );
}

/// A free square patch of water, 0.4 m across at dp = 0.02 m (400 particles), in the middle of
/// a 1 m tank with gravity off: no wall particle is within the kernel support of the fluid, so
/// only fluid–fluid pairs act. c₀ = 20 m/s, no density diffusion (it changes ρ without work).
fn moving_patch(alpha: f64) -> (String, Case) {
    let text = format!(
        r#"{{ "name": "moving_patch", "dimension": 2, "particle_spacing": 0.02, "end_time": 0.01,
             "gravity": [0.0, 0.0],
             "fluid": {{ "blocks": [ {{ "min": [0.3, 0.3], "max": [0.7, 0.7] }} ] }},
             "tank": {{ "min": [0.0, 0.0], "max": [1.0, 1.0] }},
             "sph": {{ "kernel": "wendland", "sound_speed": {{ "rule": "explicit", "value": 20.0 }},
                      "viscosity_alpha": {alpha}, "density_diffusion": {{ "model": "none" }} }},
             "output": {{ "snapshots": false }} }}"#
    );
    let case = Case::from_json(&text).unwrap();
    (text, case)
}

/// Wendland C2 in 2D, W = 7/(4πh²) (1 − q/2)⁴ (2q + 1) for q = r/h < 2 [Wendland 1995],
/// written out here so that the check does not use the code's kernel.
fn wendland_2d(r: f64, h: f64) -> f64 {
    let q = r / h;
    if q >= 2.0 {
        return 0.0;
    }
    7.0 / (4.0 * std::f64::consts::PI * h * h) * (1.0 - 0.5 * q).powi(4) * (2.0 * q + 1.0)
}

/// XSPH on a moving flow: the patch carries the non-linear field v = U (sin ky', cos kx')
/// (x', y' from its centre), for which the XSPH sum does not vanish inside the fluid, unlike
/// still water or a linear field on a lattice. One leapfrog step of fixed dt with ε = 0.5 and
/// one without: the drift r += (v + ½dt a + ε S_i) dt differs only by ε dt S_i, where
/// S_i = Σ_j (m_j/ρ̄_ij)(v_j − v_i) W_ij, ρ̄_ij = (ρ_i + ρ_j)/2 over fluid neighbours (seed
/// eq. 6-22), computed here by brute force over all pairs from the state before the step.
///
/// Tolerance 1e-6 of max |S| (0.037 m/s): S is recovered from a position difference of
/// ε dt S ≈ 2e-6 m on positions of order 0.5 m, whose round-off, 1e-16 m / (ε dt) ≈ 2e-12 m/s,
/// is what was measured. A sign error is off by 2 |S|, a missing ½ in ρ̄ by |S| (shown with the
/// sign of `xsph_weight` flipped: the test failed).
#[test]
fn xsph_moves_particles_by_its_formula_on_a_moving_flow() {
    for path in paths() {
        xsph_on(path);
    }
}

fn xsph_on(path: SimdPath) {
    let (eps, dt, u, k) = (0.5, 1e-4, 0.5, std::f64::consts::PI / 0.2);
    let step = |xsph: bool| {
        let (_, mut case) = moving_patch(0.1);
        case.sph.xsph_epsilon = xsph.then_some(eps);
        case.time_step.fixed = Some(dt);
        let mut sim = Simulation::<2>::from_case(&case).unwrap();
        sim.params.simd = path;
        let p = &mut sim.particles;
        for i in 0..p.len() {
            if p.kind[i].is_fluid() {
                let (x, y) = (p.pos[i][0] - 0.5, p.pos[i][1] - 0.5);
                p.vel[i] = [u * (k * y).sin(), u * (k * x).cos()].into();
            }
        }
        let before = sim.particles.clone();
        sim.step().unwrap();
        (before, sim)
    };
    let (p0, with) = step(true);
    let (_, without) = step(false);
    let h = with.params.h;
    let fluid: Vec<usize> = (0..p0.len()).filter(|&i| p0.kind[i].is_fluid()).collect();
    let index_of = |sim: &Simulation<2>| {
        let mut at = vec![0; sim.particles.len()];
        for (i, &id) in sim.particles.id.iter().enumerate() {
            at[id as usize] = i;
        }
        at
    };
    let (at_with, at_without) = (index_of(&with), index_of(&without));
    let (mut err, mut scale) = (0.0f64, 0.0f64);
    for &i in &fluid {
        let mut s = Vect::<2>::zeros();
        for &j in &fluid {
            let r = (p0.pos[i] - p0.pos[j]).norm();
            if j != i && r < 2.0 * h {
                let wgt = p0.mass[j] / (0.5 * (p0.rho[i] + p0.rho[j])) * wendland_2d(r, h);
                s += (p0.vel[j] - p0.vel[i]) * wgt;
            }
        }
        let id = p0.id[i] as usize;
        let moved =
            (with.particles.pos[at_with[id]] - without.particles.pos[at_without[id]]) / (eps * dt);
        for d in 0..2 {
            err = err.max((moved[d] - s[d]).abs());
            scale = scale.max(s[d].abs());
        }
    }
    println!("XSPH, {path}: max |S| = {scale:.4} m/s, largest deviation {err:.2e} m/s");
    assert!(scale > 0.01 * u, "the XSPH sum is not negligible: {scale}");
    assert!(
        err < 1e-6 * scale,
        "XSPH displacement off its formula by {err} m/s"
    );
}

/// Elastic energy per unit mass of the Tait fluid, e(ρ) = ∫_{ρ₀}^{ρ} P/ρ'² dρ' with
/// P = B((ρ/ρ₀)^γ − 1): B [(ρ^{γ−1} − ρ₀^{γ−1}) / ((γ − 1) ρ₀^γ) + 1/ρ − 1/ρ₀].
fn tait_elastic_energy(rho: f64, rho0: f64, b: f64, gamma: f64) -> f64 {
    b * ((rho.powf(gamma - 1.0) - rho0.powf(gamma - 1.0)) / ((gamma - 1.0) * rho0.powf(gamma))
        + 1.0 / rho
        - 1.0 / rho0)
}

/// One step of the compression history: (t, kinetic energy, Σ m u, Σ m e(ρ)), J/m.
type EnergySample = (f64, f64, f64, f64);

/// The patch squeezed by the converging velocity v = −β (x − c), β = 5 /s, to t = 10 ms (the
/// compression peaks near 5 ms), run through `run_simulation` with thermal energy on; returns
/// the history and the run summary's `thermal_energy_j`.
fn squeezed_patch(alpha: f64) -> (Vec<EnergySample>, Option<f64>) {
    let (text, mut case) = moving_patch(alpha);
    case.sph.thermal_energy = true;
    let mut sim = Simulation::<2>::from_case(&case).unwrap();
    let p = &mut sim.particles;
    for i in 0..p.len() {
        if p.kind[i].is_fluid() {
            p.vel[i] = (p.pos[i] - Vect::<2>::new(0.5, 0.5)) * -5.0;
        }
    }
    let eos = sim.params.eos;
    let energies = |s: &Simulation<2>| {
        let p = &s.particles;
        let (mut kin, mut el) = (0.0, 0.0);
        for i in (0..p.len()).filter(|&i| p.kind[i].is_fluid()) {
            kin += 0.5 * p.mass[i] * p.vel[i].norm_squared();
            el += p.mass[i] * tait_elastic_energy(p.rho[i], eos.rho0, eos.b, eos.gamma);
        }
        (s.time, kin, s.particles.thermal_energy().unwrap(), el)
    };
    let mut history = vec![energies(&sim)];
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("squeezed_patch.mcap");
    let mut recorder = McapRecorder::create(&out).unwrap();
    let summary = run_simulation(
        &mut sim,
        &case,
        &text,
        &mut recorder,
        &RunOptions::default(),
        &mut |_| {},
        &mut |s| history.push(energies(s)),
    )
    .unwrap();
    (history, summary.thermal_energy_j)
}

/// Thermal energy (seed eq. 6-25) on a compression, where it is not zero. With continuity
/// density and fluid–fluid pairs only, Σ_i m_i du_i/dt of the pressure part equals
/// Σ_i m_i (P_i/ρ_i²) dρ_i/dt exactly (swap i and j in the symmetric sum), so without viscosity
/// Σ m u must follow the Tait compression work Σ m e(ρ), computed here analytically from the
/// densities; with viscosity, kinetic plus thermal energy is conserved (the Π_ij term heats what
/// it brakes). Both hold to the integrator's error.
///
/// Tolerance 1 % of the initial kinetic energy E₀ at every step: the leapfrog's energy error is
/// O((c₀dt/h)²) of the energy exchanged, measured 0.06 % (α = 0) and 0.11 % (α = 0.1) of E₀ here
/// (CFL 0.2, 41 steps); a missing ½
/// in eq. 6-25 doubles Σ m u, an error of about 80 % of E₀ at the peak of the compression (shown
/// with the ½ dropped from `energy::thermal_energy`: at α = 0 the first step past 1 % failed,
/// Σ m u = 1.73 J/m against Σ m e(ρ) = 0.86 J/m at 0.56 ms). The compression
/// must take at least a third of E₀, so the check is not vacuous. The run summary's
/// `thermal_energy_j` closes the balance at the end with the same tolerance.
#[test]
fn thermal_energy_is_the_compression_work() {
    for alpha in [0.0, 0.1] {
        let (history, summary_u) = squeezed_patch(alpha);
        let e0 = history[0].1;
        let (mut worst, mut peak_u) = (0.0f64, 0.0f64);
        for &(t, kin, u, el) in &history {
            // α = 0: Σ m u against the elastic energy; α = 0.1: kinetic + thermal conserved.
            let err = if alpha == 0.0 { u - el } else { kin + u - e0 };
            assert!(
                err.abs() < 0.01 * e0,
                "α = {alpha}, t = {t}: Σmu = {u}, Σme(ρ) = {el}, E_kin = {kin}, E₀ = {e0}"
            );
            worst = worst.max(err.abs());
            peak_u = peak_u.max(u);
        }
        let &(_, kin_end, u_end, _) = history.last().unwrap();
        println!(
            "α = {alpha}: {} steps, E₀ = {e0:.4e} J/m, peak Σmu = {peak_u:.4e} J/m, worst \
             deviation {:.3} % of E₀, summary thermal energy {summary_u:?}",
            history.len() - 1,
            100.0 * worst / e0
        );
        assert!(peak_u > e0 / 3.0, "the compression took {peak_u} of {e0}");
        let summary_u = summary_u.expect("thermal energy in the summary");
        assert_eq!(summary_u, u_end, "the summary holds the final Σ m u");
        if alpha > 0.0 {
            assert!((kin_end + summary_u - e0).abs() < 0.01 * e0);
        }
    }
}
