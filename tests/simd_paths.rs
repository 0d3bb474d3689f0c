//! Every SIMD path this CPU has against the portable one, on short runs of the shipped cases
//! that exercise each monomorphisation of the pair loop: the 2D dam break (fluid, dynamic
//! walls, Fourtakas diffusion), the 3D dam break, the refined 10° wedge (per-pair h, interface
//! sums, a prescribed body) and the 30° wedge half scene (extrapolated walls, a body force).
//!
//! - AVX2 does the portable path's IEEE operations lane by lane in the same order, so its
//!   results must be bit-identical (`src/sph/lanes.rs`).
//! - AVX-512 takes sixteen candidates a lane group (so the per-lane sums group the neighbours
//!   differently) and refines hardware estimates for 1/x and √x to within an ulp or two; its
//!   results differ by round-off, amplified by the flow over the steps run. Since 22 December
//!   the pair loop runs in f32 (ε ≈ 6e-8; `src/sph/lanes.rs`), so that round-off is single
//!   precision's. Tolerance: 1e-3 of dp in position, 1e-4 of the largest speed in velocity,
//!   1e-6 of ρ₀ in density and 1e-5 of the largest body force, where the measured differences
//!   (printed) are at most 3.1e-5 dp (the refined wedge after 450 steps; 6e-8 dp
//!   elsewhere), 2.0e-7, 3.3e-9 and 1.6e-7
//!   (with the f64 pair loop before: 1e-13 and smaller against bounds of 1e-9); a wrong lane
//!   or term is orders above.

use splashdown::sph::lanes::SimdPath;
use splashdown::{Case, Simulation};

/// The state after `steps` steps on `path`, by particle id: (position, velocity, density), and
/// the force on each body.
type State = (Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<f64>, Vec<Vec<f64>>);

fn run<const D: usize>(case: &Case, path: SimdPath, steps: usize) -> State {
    let mut sim = Simulation::<D>::from_case(case).unwrap();
    sim.params.simd = path;
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let p = &sim.particles;
    let n = p.len();
    let mut at = vec![0; n];
    for (i, &id) in p.id.iter().enumerate() {
        at[id as usize] = i;
    }
    let forces = sim
        .bodies
        .iter()
        .map(|b| b.force.iter().copied().collect())
        .collect();
    (
        at.iter()
            .map(|&i| p.pos[i].iter().copied().collect())
            .collect(),
        at.iter()
            .map(|&i| p.vel[i].iter().copied().collect())
            .collect(),
        at.iter().map(|&i| p.rho[i]).collect(),
        forces,
    )
}

fn largest_difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(u, v)| (u - v).abs()))
        .fold(0.0, f64::max)
}

fn compare<const D: usize>(file: &str, steps: usize) {
    compare_with::<D>(file, steps, |_| {});
}

/// [`compare`] on the case of `file` as `edit` changes it.
fn compare_with<const D: usize>(file: &str, steps: usize, edit: impl Fn(&mut Case)) {
    let mut case = Case::load(std::path::Path::new(&format!(
        "{}/cases/{file}",
        env!("CARGO_MANIFEST_DIR")
    )))
    .unwrap();
    edit(&mut case);
    let dp = case.particle_spacing;
    let rho0 = case.fluid.density;
    let want = run::<D>(&case, SimdPath::Portable, steps);
    let speed = want
        .1
        .iter()
        .map(|v| v.iter().map(|c| c * c).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    assert!(speed > 0.0, "{file}: nothing moved in {steps} steps");
    let f_scale = want.3.iter().flatten().map(|f| f.abs()).fold(0.0, f64::max);
    assert!(
        want.3.is_empty() || f_scale > 0.0,
        "{file}: the body is still dry after {steps} steps"
    );
    for path in [SimdPath::Avx2, SimdPath::Avx512] {
        if !path.available() {
            println!("{file}: this CPU has no {path}; not compared");
            continue;
        }
        let got = run::<D>(&case, path, steps);
        let dx = largest_difference(&got.0, &want.0);
        let dv = largest_difference(&got.1, &want.1);
        let drho = got
            .2
            .iter()
            .zip(&want.2)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let df = largest_difference(&got.3, &want.3);
        println!(
            "{file}, {path} against portable after {steps} steps: |Δx| {:.1e} dp, |Δv| {:.1e} of \
             {speed:.3} m/s, |Δρ| {:.1e} ρ₀, |ΔF| {:.1e} of {f_scale:.1} N",
            dx / dp,
            dv / speed,
            drho / rho0,
            df / f_scale.max(f64::MIN_POSITIVE)
        );
        if path == SimdPath::Avx2 {
            assert!(
                dx == 0.0 && dv == 0.0 && drho == 0.0 && df == 0.0,
                "{file}: AVX2 is not bit-identical to the portable path"
            );
        } else {
            assert!(
                dx < 1e-3 * dp,
                "{file}, {path}: positions differ by {dx:e} m"
            );
            assert!(
                dv < 1e-4 * speed,
                "{file}, {path}: velocities differ by {dv:e} m/s"
            );
            assert!(
                drho < 1e-6 * rho0,
                "{file}, {path}: densities differ by {drho:e}"
            );
            assert!(
                df <= 1e-5 * f_scale,
                "{file}, {path}: body forces differ by {df:e} N"
            );
        }
    }
}

#[test]
fn simd_paths_agree_on_the_2d_dam_break() {
    compare::<2>("dam_break_2d.json", 40);
}

#[test]
fn simd_paths_agree_on_the_3d_dam_break() {
    compare::<3>("dam_break_3d.json", 20);
}

#[test]
fn simd_paths_agree_on_the_refined_wedge() {
    // 1.25 mm above the water at 5 m/s: wet after about 350 steps.
    compare::<2>("wedge10_constant_speed_refined_2d.json", 450);
}

/// The same under Riemann-solver SPH (`sph.riemann`), whose pair term has a division and
/// limiter of its own.
#[test]
fn simd_paths_agree_on_the_wedge_half_scene_with_the_riemann_solver() {
    compare_with::<2>("wedge30_constant_speed_2d.json", 320, |case| {
        case.sph.viscosity_alpha = 0.0;
        case.sph.density_diffusion = serde_json::from_str(r#"{"model": "none"}"#).unwrap();
        case.sph.riemann = Some(serde_json::from_str("{}").unwrap());
    });
}

#[test]
fn simd_paths_agree_on_the_wedge_half_scene() {
    // 10 mm above the water at 5 m/s: wet after about 210 steps.
    compare::<2>("wedge30_constant_speed_2d.json", 320);
}
