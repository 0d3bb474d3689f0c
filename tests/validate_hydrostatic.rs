//! Still water stays still: the hydrostatic tank of `cases/hydrostatic_tank_2d.json`
//! (1.0 m deep, dp = 1/40 m) after 2 s of simulated time, with each wall model.
//!
//! Reference: p = ρ₀ g (H − y), `cases/reference/hydrostatic_column.csv` (exact).
//! Tolerances from the issue's acceptance criteria: every probe within 2 % of ρ₀g(1 − y), and
//! the largest particle speed below 1 % of sqrt(g·1 m). Then 10 s (issues 14 and 12): the
//! speed over the last second below 0.1 % of sqrt(gH), the probes within 1 %, and the free
//! surface within 0.5 dp of its start, with the case's options and with Antuono δ-SPH.

use splashdown::sph::integrator::Integrator;
use splashdown::sph::walls::WallModel;
use splashdown::{Case, Simulation};

/// The tank of `cases/hydrostatic_tank_2d.json`: ρ₀ (kg/m³), g (m/s²), water depth H and tank
/// width (m).
const RHO0: f64 = 1000.0;
const G: f64 = 9.81;
const DEPTH: f64 = 1.0;
const WIDTH: f64 = 1.0;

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
    let (rho0, g, depth) = (RHO0, G, DEPTH);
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

/// Mean height of the fluid's free surface: in every column of the lattice (width dp) the
/// highest fluid particle, averaged over the columns at least 3 dp from the side walls.
fn surface_level(sim: &Simulation<2>, dp: f64, width: f64) -> f64 {
    let columns = (width / dp).round() as usize;
    let mut top = vec![f64::NEG_INFINITY; columns];
    let p = &sim.particles;
    for i in 0..p.len() {
        if p.kind[i].is_fluid() {
            let c = ((p.pos[i][0] / dp).floor().max(0.0) as usize).min(columns - 1);
            top[c] = top[c].max(p.pos[i][1]);
        }
    }
    let inner = &top[3..columns - 3];
    inner.iter().sum::<f64>() / inner.len() as f64
}

/// What a 10 s run of the still-water tank measured.
struct TenSeconds {
    /// Largest fluid speed over the last second (m/s).
    vmax_late: f64,
    /// Each probe's mean relative error over the last second.
    means: Vec<(String, f64)>,
    /// The free surface's mean height at the start and at 10 s (m).
    level: (f64, f64),
}

fn ten_seconds(case: &Case, label: &str) -> TenSeconds {
    let mut sim = Simulation::<2>::from_case(case).unwrap();
    let (rho0, g, depth, width) = (RHO0, G, DEPTH, WIDTH);
    let dp = case.particle_spacing;
    let level_start = surface_level(&sim, dp, width);
    let (mut vmax_all, mut vmax_late) = (0.0f64, 0.0f64);
    let mut by_second = Vec::new();
    let mut worst_probe = 0.0f64;
    let mut sums = vec![(0.0, 0usize); sim.probes.len()];
    let mut p = Vec::new();
    while sim.time < 10.0 {
        sim.step().unwrap();
        let v = sim.max_fluid_speed();
        vmax_all = vmax_all.max(v);
        if sim.time > 9.0 {
            vmax_late = vmax_late.max(v);
        }
        if by_second.len() < sim.time as usize {
            by_second.push(v);
        }
        if sim.time > 9.0 && sim.step_count.is_multiple_of(50) {
            sim.probe_pressures(&mut p);
            for (k, (probe, p)) in sim.probes.iter().zip(&p).enumerate() {
                let exact = rho0 * g * (depth - probe.position[1]);
                let p = p.expect("wet");
                worst_probe = worst_probe.max((p - exact).abs() / exact);
                sums[k].0 += p;
                sums[k].1 += 1;
            }
        }
    }
    let level_end = surface_level(&sim, dp, width);
    let means: Vec<(String, f64)> = sim
        .probes
        .iter()
        .zip(&sums)
        .map(|(probe, (sum, n))| {
            let exact = rho0 * g * (depth - probe.position[1]);
            (probe.name.clone(), (sum / *n as f64 - exact) / exact)
        })
        .collect();
    println!(
        "{label}, 10 s: largest speed over the last second {vmax_late:.5} m/s, over the run \
         {vmax_all:.5}; at each whole second {:?}; probes' mean error over the last second {:?}, \
         worst single reading {:.3} %; free surface {level_start:.5} m at the start, \
         {level_end:.5} m at 10 s ({:+.3} dp)",
        by_second
            .iter()
            .map(|v| format!("{v:.5}"))
            .collect::<Vec<_>>(),
        means
            .iter()
            .map(|(n, e)| format!("{n} {:+.3} %", 100.0 * e))
            .collect::<Vec<_>>(),
        100.0 * worst_probe,
        (level_end - level_start) / dp,
    );
    TenSeconds {
        vmax_late,
        means,
        level: (level_start, level_end),
    }
}

/// Issue 14's limits on the largest speed over the last second (0.1 % of sqrt(gH)) and issue
/// 12's on the free surface (within 0.5 dp of where it started: no option may inflate or
/// sink the surface).
fn assert_still(r: &TenSeconds, dp: f64) {
    let limit = 0.001 * (G * DEPTH).sqrt();
    assert!(r.vmax_late < limit, "speed {} ≥ {limit}", r.vmax_late);
    let moved = (r.level.1 - r.level.0) / dp;
    assert!(moved.abs() < 0.5, "free surface moved {moved:+.3} dp");
}

/// Long run (issue 14): the same tank for 10 s with the shipped options. Issue 14's limits:
/// the largest speed below 0.1 % of sqrt(gH) and every probe within 1 % of ρ₀g(H − y). The
/// speed is taken over the last second, after the start's transient has decayed (the
/// lattice's first settling is a start-up effect, checked by the 2 s tests above); the
/// largest speed over the whole run is printed.
///
/// Also issue 12's limit on the free surface: its mean height within 0.5 dp of the start.
///
/// 28–100 s. Last run: speed over the last second 0.00052 m/s (limit 0.00313); the probes'
/// means over the last second +0.19 to +0.44 %, no single reading beyond 0.45 %; the free
/// surface +0.003 dp.
///
/// What broke: without the case's `gradient_correction: lattice` the probes read +0.95 to
/// +1.19 % and fail. The bias is the kernel's, not the resolution's (+0.83 to +1.32 % at
/// dp = 1/80 m): on the lattice, the Wendland second moment κ_L = −Σ_j V_j F x_j² is 0.9922 at
/// h = √2 dp, so the SPH pressure gradient is κ_L times the true one and still water stands
/// on a gradient 1/κ_L too steep (+0.78 %). The rest, growing with depth, is a
/// compressibility term: the deep particles' volumes m/ρ are short of their lattice cells
/// by ρ/ρ₀ − 1 (0.2 % at the bottom); it falls with a larger c₀. Masses set from the
/// hydrostatic density instead (m/ρ = the cell) were tried: +0.84 to +0.90 % here, but the
/// floating box's 20 s draft went from −1.94 % to −2.60 %, so they are not in.
#[test]
fn hydrostatic_tank_ten_seconds() {
    let case = Case::from_json(include_str!("../cases/hydrostatic_tank_2d.json")).unwrap();
    let r = ten_seconds(&case, "Fourtakas δ = 0.1 (the case's)");
    assert_still(&r, case.particle_spacing);
    // A probe's reading is its mean over the last second: the single readings also carry the
    // tank's acoustic oscillation (its lowest mode, period 4H/c₀ ≈ 0.06 s).
    for (name, e) in &r.means {
        assert!(e.abs() < 0.01, "probe {name}: {:+.3} %", 100.0 * e);
    }
}

/// Issue 12: the tank with the option that issue shipped on, Antuono et al. (2010) δ-SPH
/// with its renormalised density gradient (δ = 0.1), 10 s: the same limits on the speed and
/// the free surface. Last run: 0.00052 m/s over the last second, the surface +0.005 dp, the
/// probes +0.22 to +0.52 %. (Particle shifting is not a fluid option: it runs at refinement
/// interfaces only, where `validate_refinement.rs` holds still water still.)
#[test]
fn hydrostatic_tank_ten_seconds_with_antuono_delta_sph() {
    let mut case = Case::from_json(include_str!("../cases/hydrostatic_tank_2d.json")).unwrap();
    case.sph.density_diffusion =
        serde_json::from_str(r#"{"model": "antuono", "delta": 0.1}"#).expect("the option parses");
    let r = ten_seconds(&case, "Antuono δ-SPH, δ = 0.1");
    assert_still(&r, case.particle_spacing);
}

/// Issue 36: the tank under Riemann-solver SPH (`sph.riemann` without its limiter, no
/// artificial viscosity, no density diffusion), 10 s: the same limits on the speed and the
/// free surface, and the probes within 1 % (issue 36's still-water criterion). Last run:
/// 0.00030 m/s over the last second, probes +0.33 to +0.38 %. With Zhang et al.'s limiter
/// (η = 3) the tank does not settle: 0.014 m/s (0.007 at η = 300), so that variant is not
/// for long still-water runs.
#[test]
fn hydrostatic_tank_ten_seconds_with_the_riemann_solver() {
    let mut case = Case::from_json(include_str!("../cases/hydrostatic_tank_2d.json")).unwrap();
    case.sph.viscosity_alpha = 0.0;
    case.sph.density_diffusion = serde_json::from_str(r#"{"model": "none"}"#).unwrap();
    case.sph.riemann = Some(serde_json::from_str(r#"{"limiter": null}"#).unwrap());
    let r = ten_seconds(&case, "Riemann solver, no limiter");
    assert_still(&r, case.particle_spacing);
    for (name, e) in &r.means {
        assert!(e.abs() < 0.01, "probe {name}: {:+.3} %", 100.0 * e);
    }
}

/// Issue 36: the tank under δ⁺-SPH (Antuono δ = 0.1, `sph.shifting` of every fluid particle,
/// α = 0.02), 10 s: the same limits on the speed and the free surface, the probes within 1 %.
/// Last run: 0.00183 m/s over the last second (0.00054 without the shifting), probes +0.28 to
/// +0.71 %.
#[test]
fn hydrostatic_tank_ten_seconds_with_delta_plus_sph() {
    let mut case = Case::from_json(include_str!("../cases/hydrostatic_tank_2d.json")).unwrap();
    case.sph.viscosity_alpha = 0.02;
    case.sph.density_diffusion =
        serde_json::from_str(r#"{"model": "antuono", "delta": 0.1}"#).unwrap();
    case.sph.shifting = Some(serde_json::from_str("{}").unwrap());
    let r = ten_seconds(&case, "δ⁺-SPH");
    assert_still(&r, case.particle_spacing);
    for (name, e) in &r.means {
        assert!(e.abs() < 0.01, "probe {name}: {:+.3} %", 100.0 * e);
    }
}

/// A transducer's face (`probes[].diameter`) on the known field p = ρ₀g(H − y) of the tank
/// at rest (t = 0, densities set hydrostatic): a 0.2 m face across the gradient (normal
/// along x, the face vertical) reads its centre's value, the mean of a linear field, and so
/// does one along the gradient's level (normal along y): both within 1e-4 of ρ₀g(H − y) and
/// within 1e-5 of the point reading at the same centre (measured: below 1e-6 for both; the
/// face's 40 points each interpolate the full lattice, and the linear part averages out).
#[test]
fn a_transducer_face_reads_the_mean_of_the_hydrostatic_field() {
    let mut case = Case::from_json(include_str!("../cases/hydrostatic_tank_2d.json")).unwrap();
    let probe = |name: &str, normal: Option<[f64; 2]>| {
        let mut v = serde_json::json!({"name": name, "position": [0.5, 0.4]});
        if let Some(n) = normal {
            v["diameter"] = 0.2.into();
            v["normal"] = serde_json::json!(n);
        }
        serde_json::from_value(v).unwrap()
    };
    case.probes = vec![
        probe("point", None),
        probe("vertical_face", Some([1.0, 0.0])),
        probe("level_face", Some([0.0, 1.0])),
    ];
    let mut sim = Simulation::<2>::from_case(&case).unwrap();
    sim.refresh_cells();
    let mut p = Vec::new();
    sim.probe_pressures(&mut p);
    let exact = RHO0 * G * (DEPTH - 0.4);
    let point = p[0].unwrap();
    for (k, name) in [(1, "vertical"), (2, "level")] {
        let face = p[k].expect("wet");
        println!(
            "{name} face {face:.2} Pa, point {point:.2} Pa, exact {exact:.2} Pa ({:+.3} %)",
            100.0 * (face / exact - 1.0)
        );
        assert!(
            (face / exact - 1.0).abs() < 1e-4,
            "{name}: {face} vs {exact}"
        );
        assert!(
            (face / point - 1.0).abs() < 1e-5,
            "{name}: {face} vs {point}"
        );
    }
}
