//! Pair forces are antisymmetric: with gravity off and no wall in reach, the fluid's total
//! linear and angular momentum stay constant to round-off while pressure and viscosity (both
//! of Monaghan's terms, α and β) act, and likewise under Riemann-solver SPH (`sph.riemann`:
//! the star pressure on both sides of each pair), on every SIMD path this CPU has (the
//! portable one always).

use splashdown::sph::lanes::SimdPath;
use splashdown::sph::math::Vect;
use splashdown::{Case, Simulation};

fn case(dim: usize, xsph: bool, riemann: bool) -> Case {
    let (min, max, tmax) = if dim == 2 {
        ("[0.4, 0.4]", "[0.6, 0.6]", "[1.0, 1.0]")
    } else {
        ("[0.4, 0.4, 0.4]", "[0.52, 0.52, 0.52]", "[1.0, 1.0, 1.0]")
    };
    let zeros = if dim == 2 {
        "[0.0, 0.0]"
    } else {
        "[0.0, 0.0, 0.0]"
    };
    Case::from_json(&format!(
        r#"{{ "name": "momentum", "dimension": {dim}, "particle_spacing": 0.02, "end_time": 1.0,
             "gravity": {zeros},
             "fluid": {{ "blocks": [ {{ "min": {min}, "max": {max} }} ] }},
             "tank": {{ "min": {zeros}, "max": {tmax} }},
             "sph": {{ "sound_speed": {{ "rule": "explicit", "value": 20.0 }}, {terms} {xsph} }} }}"#,
        xsph = if xsph { r#", "xsph_epsilon": 0.5"# } else { "" },
        terms = if riemann {
            r#""riemann": {}, "viscosity_alpha": 0.0, "density_diffusion": {"model": "none"}"#
        } else {
            r#""viscosity_alpha": 0.1, "viscosity_beta": 2.0, "thermal_energy": true"#
        }
    ))
    .unwrap()
}

fn check<const D: usize>(xsph: bool) {
    for path in SimdPath::ALL.into_iter().filter(|p| p.available()) {
        check_on::<D>(xsph, false, path);
        check_on::<D>(xsph, true, path);
    }
}

fn check_on<const D: usize>(xsph: bool, riemann: bool, path: SimdPath) {
    let mut sim = Simulation::<D>::from_case(&case(D, xsph, riemann)).unwrap();
    sim.params.simd = path;
    // Stir the fluid: pseudo-random velocities and densities so pressure and viscosity act.
    let mut s = 7u64;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let p = &mut sim.particles;
    for i in 0..p.len() {
        if p.kind[i].is_fluid() {
            p.vel[i] = Vect::<D>::from_fn(|_, _| 0.5 * rnd());
            p.rho[i] = 1000.0 * (1.0 + 0.01 * rnd());
        }
    }
    let momentum = |sim: &Simulation<D>| sim.fluid_momentum();
    let angular = |sim: &Simulation<D>| {
        let p = &sim.particles;
        (0..p.len())
            .filter(|&i| p.kind[i].is_fluid())
            .map(|i| p.mass[i] * (p.pos[i][0] * p.vel[i][1] - p.pos[i][1] * p.vel[i][0]))
            .sum::<f64>()
    };
    let scale: f64 = {
        let p = &sim.particles;
        (0..p.len())
            .filter(|&i| p.kind[i].is_fluid())
            .map(|i| p.mass[i] * p.vel[i].norm())
            .sum()
    };
    let (m0, l0) = (momentum(&sim), angular(&sim));
    for _ in 0..200 {
        sim.step().unwrap();
    }
    let (m1, l1) = (momentum(&sim), angular(&sim));
    let dm = (m1 - m0).norm() / scale;
    let dl = (l1 - l0).abs() / scale;
    println!(
        "{D}D, XSPH {xsph}, Riemann {riemann}, {path}: relative drift of linear momentum {dm:.2e}, angular (about z) {dl:.2e}"
    );
    // Round-off: each pair's two sides are exact negations, but since 22 December the pair
    // loop adds them into f32 sums (ε ≈ 6e-8), whose roundings differ between the two
    // particles: 200 steps × two evaluations of sums of O(1e2) terms drift by about 1e-9 of
    // Σm|v| (measured at most 2.9e-9 in 2D, 1.1e-9 in 3D, on every path; 1e-13 with the f64
    // sums before). A term missing on one side of a pair drifts by O(1) of it.
    assert!(dm < 1e-7, "linear momentum drifted by {dm:e} of Σm|v|");
    // XSPH moves particles with a smoothed velocity, so r × v is conserved only without it.
    if !xsph {
        assert!(dl < 1e-7, "angular momentum drifted by {dl:e}");
    }
    // The stirring really moved the particles (the test is not vacuous).
    assert!(sim.max_fluid_speed() > 0.05);
}

#[test]
fn momentum_is_conserved_2d() {
    check::<2>(false);
    check::<2>(true);
}

#[test]
fn momentum_is_conserved_3d() {
    check::<3>(false);
    check::<3>(true);
}
