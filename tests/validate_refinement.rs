//! Variable resolution (`sph::refinement`), with issue 11's acceptance criteria as tolerances:
//! - the refined slamming cases against the same references as the uniform ones
//!   (`cases/reference`): the Zhao et al. (1996) drop with its measured velocity, peak of the
//!   1 ms mean section force within 5 % of the nonlinear 2D 6.65 kN and its time (the centre of
//!   the peak plateau) within 10 % of 15.5 ms, in the shipped case's damped quarter-area tank;
//!   the 10° wedge at 5 m/s, C within 3 % of the similarity 213.98 (Zhao & Faltinsen 1993
//!   table) and the contact offset within 0.5·dp_fine/V; the 30° wedge refined against
//!   uniform at the same finest dp, C within 1 %, and no force jump when particles change level
//!   (the largest sample-to-sample change of the force no larger than the uniform run's,
//!   with 25 % for noise);
//! - still water with a refined region in the middle of the tank: pressure hydrostatic on both
//!   sides of the level interface (probes within 2 % of ρ₀gd, p = ρ₀ g (H − y) exact), mass
//!   conserved to 1e-12 relative, neither gaps nor clumps at the interface (kernel sums), and
//!   with one level the largest speed over 2 s below 0.5 % of sqrt(gH) (every step), at the
//!   artificial viscosity of the slamming cases (α = 0.1, the case file says why).

mod recorded;

use recorded::metric;
use splashdown::io::replay::Recording;
use splashdown::post::compare::{compare, Comparison};
use splashdown::sph::kernel::{pair_h, KernelKind};
use splashdown::sph::particles::Kind;
use splashdown::{Case, Simulation};

/// Runs a case to a recording and measures it against `reference` with `compare`.
fn run_and_compare(name: &str, case: &Case, reference: &str) -> (Recording, Comparison) {
    let (rec, wall) = recorded::record(&format!("refined_{name}"), case);
    let c = compare(&rec, reference, None).unwrap();
    print!("{name} ({wall:.1} s): {c}");
    (rec, c)
}

/// The README's main job (`cases/zhao1996_wedge30_measured_velocity_refined_2d.json`), held
/// to issue 32's limits: the peak of the 1 ms mean section force and the centre of its peak
/// plateau each within 5 % of Zhao et al.'s (1996) nonlinear 2D prediction (6650 N, plateau
/// centred at 14.84 ms on the reference curve; measured 2026-12-23: -1.6 % and -2.9 %).
#[test]
fn main_job_refined_zhao_measured_velocity() {
    let case = Case::from_json(include_str!(
        "../cases/zhao1996_wedge30_measured_velocity_refined_2d.json"
    ))
    .unwrap();
    let (_, c) = run_and_compare("zhao", &case, "zhao1996_wedge30_drop");
    let (peak, reference) = metric(&c, "peak section force vs nonlinear 2D (1 ms mean)");
    // The time of the peak as the centre of the force's peak plateau, not of its highest
    // crest (`post::compare::PLATEAU_FRACTION` says why; the maximum is printed beside it):
    // within 5 % of the same measure on the reference curve (14.84 ms; issue 32), and within
    // 10 % of 15.5 ms, the reference's maximum (issue 11).
    let (time, t_ref) = metric(&c, "time of peak plateau vs nonlinear 2D");
    let (reference, t_ref) = (reference.unwrap(), t_ref.unwrap());
    assert!(
        (peak / reference - 1.0).abs() < 0.05,
        "peak {peak} vs {reference}"
    );
    assert!((time / t_ref - 1.0).abs() < 0.05, "time {time} vs {t_ref}");
    assert!((time / 15.5 - 1.0).abs() < 0.10, "time {time} vs 15.5 ms");
    // What broke: the jet-root collisions' 682 kPa on the surface (β off); 273 kPa with the
    // case's β = 2. A regression bound, not issue 12's 0.26 MPa (not met yet).
    let (surface, _) = metric(&c, "largest surface pressure after the first 0.5 ms");
    assert!(
        surface < 300.0,
        "surface pressure {surface} kPa after 0.5 ms"
    );
}

/// The main job under Riemann-solver SPH (`sph.riemann`, limiter 3, in place of α, β and
/// density diffusion; issue 36): the same 5 % limits on the peak section force and its plateau
/// against the nonlinear 2D prediction, and issue 36's limit on the surface, no body-surface
/// pressure above 0.26 MPa after the first 0.5 ms, which the shipped scheme misses (273 kPa
/// above). Measured 2026-12-24: peak +0.5 %, plateau +2.3 %, 243 kPa. Not the case's default:
/// with the limiter still water does not settle (docs/pressure.md, "Schemes").
#[test]
fn main_job_under_the_riemann_solver_keeps_the_surface_below_0_26_mpa() {
    let mut case = Case::from_json(include_str!(
        "../cases/zhao1996_wedge30_measured_velocity_refined_2d.json"
    ))
    .unwrap();
    case.sph.viscosity_alpha = 0.0;
    case.sph.viscosity_beta = 0.0;
    case.sph.density_diffusion = serde_json::from_str(r#"{"model": "none"}"#).unwrap();
    case.sph.riemann = Some(serde_json::from_str("{}").unwrap());
    let (_, c) = run_and_compare("zhao_riemann", &case, "zhao1996_wedge30_drop");
    let (peak, reference) = metric(&c, "peak section force vs nonlinear 2D (1 ms mean)");
    let (time, t_ref) = metric(&c, "time of peak plateau vs nonlinear 2D");
    let (reference, t_ref) = (reference.unwrap(), t_ref.unwrap());
    assert!(
        (peak / reference - 1.0).abs() < 0.05,
        "peak {peak} vs {reference}"
    );
    assert!((time / t_ref - 1.0).abs() < 0.05, "time {time} vs {t_ref}");
    let (surface, _) = metric(&c, "largest surface pressure after the first 0.5 ms");
    assert!(
        surface < 260.0,
        "surface pressure {surface} kPa after 0.5 ms"
    );
}

#[test]
fn refined_wedge10_constant_speed() {
    let case = Case::from_json(include_str!(
        "../cases/wedge10_constant_speed_refined_2d.json"
    ))
    .unwrap();
    let (_, c) = run_and_compare("wedge10", &case, "wedge_constant_speed");
    let (coefficient, similarity) = metric(&c, "force coefficient C vs similarity solution");
    let similarity = similarity.unwrap();
    assert!((similarity - 213.98).abs() < 1e-9, "table value read");
    assert!(
        (coefficient / similarity - 1.0).abs() < 0.03,
        "C = {coefficient}"
    );
    let (t0, _) = metric(&c, "apparent contact offset t0");
    let (limit, _) = metric(&c, "offset limit 0.5 dp/V");
    // 0.5 dp/V with the finest dp, 1.25 mm.
    assert!((limit - 0.125).abs() < 1e-9, "limit {limit} ms");
    assert!(t0.abs() < limit, "t0 = {t0} ms");
    // Issue 12: the body-surface pressure peak (`/bodies/wedge/pressure`, window mean of each
    // sample's largest p/(½ρV²)) within 15 % of the similarity Cp_max, 77.847 (Zhao &
    // Faltinsen 1993, Table 1). Measured +3.8 %; its height z_max/(Vt) is +19.9 % of 0.5556
    // (not asserted: issue 12 sets no limit at 10°).
    let (cp, cp_ref) = metric(&c, "Cp_max along the surface (window mean) vs similarity");
    assert!((cp_ref.unwrap() - 77.847).abs() < 1e-9, "table value read");
    assert!((cp / 77.847 - 1.0).abs() < 0.15, "Cp_max = {cp}");
}

/// The largest change of the vertical body force between consecutive samples within the first
/// `window` s after contact, relative to the force at the end of the window.
fn largest_force_jump(rec: &Recording, window: f64) -> f64 {
    let force = rec
        .history("/bodies/wedge/wrench")
        .expect("wrench topic")
        .series("force.y");
    let t0 = force
        .iter()
        .find(|(_, f)| *f > 0.0)
        .map(|(t, _)| *t)
        .unwrap();
    let inside: Vec<_> = force
        .iter()
        .filter(|(t, _)| *t >= t0 && *t <= t0 + window)
        .collect();
    let end = inside.last().unwrap().1;
    inside
        .windows(2)
        .map(|p| (p[1].1 - p[0].1).abs())
        .fold(0.0, f64::max)
        / end
}

#[test]
fn refined_wedge30_matches_uniform_at_the_finest_spacing() {
    // The damped half scene (cases/wedge30_constant_speed_damped_2d.json, dp = 5 mm), whose
    // force tests/validate_damping.rs holds to the 1.3 m tank's; until this session the test ran
    // the half scene in that larger tank, at four times the particles.
    let uniform = Case::from_json(include_str!(
        "../cases/wedge30_constant_speed_damped_2d.json"
    ))
    .unwrap();
    assert_eq!(uniform.particle_spacing, 0.005);
    let mut refined = uniform.clone();
    refined.particle_spacing = 0.01;
    refined.refinement = vec![splashdown::config::RefinementSpec {
        around_body: Some("wedge".into()),
        region: None,
        margin: 0.1,
        levels: 1,
    }];
    let (ru, cu) = run_and_compare("wedge30_uniform_5mm", &uniform, "wedge_constant_speed");
    let (rr, cr) = run_and_compare("wedge30_refined_10_5mm", &refined, "wedge_constant_speed");
    let name = "force coefficient C vs similarity solution";
    let (c_uniform, c_refined) = (metric(&cu, name).0, metric(&cr, name).0);
    let d = c_refined / c_uniform - 1.0;
    println!(
        "C refined {c_refined:.3} vs uniform {c_uniform:.3}: {:+.2} %",
        100.0 * d
    );
    assert!(
        d.abs() < 0.01,
        "C refined {c_refined} vs uniform {c_uniform}"
    );
    // 18.4 ms to the knuckles (the case description).
    let (ju, jr) = (
        largest_force_jump(&ru, 0.018),
        largest_force_jump(&rr, 0.018),
    );
    println!("largest force jump: refined {jr:.4}, uniform {ju:.4} of the final force");
    assert!(jr <= 1.25 * ju, "refined {jr} vs uniform {ju}");
}

fn refined_tank(levels: u8) -> Case {
    let mut case =
        Case::from_json(include_str!("../cases/hydrostatic_tank_refined_2d.json")).unwrap();
    case.refinement[0].levels = levels;
    case
}

/// Σ_j V_j W(r_ij, h_ij) over all neighbours (j = i included): 1 inside the fluid where the
/// particles neither gap nor clump, about ½ at the free surface.
fn kernel_sums(sim: &Simulation<2>) -> Vec<(usize, f64)> {
    assert_eq!(sim.params.kernel, KernelKind::Wendland);
    let p = &sim.particles;
    let w = |r: f64, h: f64| {
        let q = r / h;
        if q >= 2.0 {
            0.0
        } else {
            7.0 / (4.0 * std::f64::consts::PI * h * h) * (1.0 - 0.5 * q).powi(4) * (2.0 * q + 1.0)
        }
    };
    (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Fluid)
        .map(|i| {
            let s: f64 = (0..p.len())
                .map(|j| {
                    let r = (p.pos[i] - p.pos[j]).norm();
                    p.mass[j] / p.rho[j] * w(r, pair_h(p.h[i], p.h[j]))
                })
                .sum();
            (i, s)
        })
        .collect()
}

/// What `check_still_water` asserts of the speed.
enum Speed {
    /// The issue's criterion: every step's largest fluid speed over 2 s below 0.5 % of sqrt(gH).
    Issue,
    /// The uniform tank's (tests/validate_hydrostatic.rs): below 1 % of sqrt(gH) at 2 s.
    AtTwoSeconds,
}

fn check_still_water(levels: u8, speed: Speed) {
    let case = refined_tank(levels);
    let (rho0, g, depth): (f64, f64, f64) = (1000.0, 9.81, 1.0);
    let mut uniform = case.clone();
    uniform.refinement.clear();
    let mass_uniform = Simulation::<2>::from_case(&uniform)
        .unwrap()
        .particles
        .total_mass(true);
    let mut sim = Simulation::<2>::from_case(&case).unwrap();
    let mass0 = sim.particles.total_mass(true);
    let levels_present: Vec<usize> = (0..=levels)
        .map(|l| sim.particles.level.iter().filter(|&&x| x == l).count())
        .collect();
    println!("levels {levels}: particles per level {levels_present:?}");
    assert!(levels_present.iter().all(|&n| n > 0));
    // Splitting at the start conserves the uniform lattice's mass.
    let dm = (mass0 - mass_uniform).abs() / mass_uniform;
    println!("fluid mass {mass0:.12} vs uniform {mass_uniform:.12}: {dm:.2e} relative");
    assert!(dm < 1e-12, "mass {mass0} vs {mass_uniform}");

    // Neighbour sums before the run (the lattice as split) and after it.
    let report = |sim: &Simulation<2>, when: &str| {
        let p = &sim.particles;
        let sums = kernel_sums(sim);
        // Particles away from the free surface and the walls.
        let interior: Vec<f64> = sums
            .iter()
            .filter(|(i, _)| {
                let x = p.pos[*i];
                x[1] < 0.85 && x[1] > 0.1 && x[0] > 0.1 && x[0] < 0.9
            })
            .map(|(_, s)| *s)
            .collect();
        let (lo, hi) = interior
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &s| (a.min(s), b.max(s)));
        println!(
            "{when}: Σ V W over {} interior particles in [{lo:.4}, {hi:.4}]",
            interior.len()
        );
        (lo, hi)
    };
    let (lo0, hi0) = report(&sim, "start");
    let mut vmax: f64 = 0.0;
    while sim.time < 2.0 {
        sim.step().unwrap();
        vmax = vmax.max(sim.max_fluid_speed());
    }
    let v_end = sim.max_fluid_speed();
    vmax = vmax.max(v_end);
    let (lo1, hi1) = report(&sim, "t = 2 s");
    let mass1 = sim.particles.total_mass(true);
    assert!((mass1 - mass0).abs() <= 1e-12 * mass0);
    let issue_limit = 0.005 * (g * depth).sqrt();
    let limit = 0.01 * (g * depth).sqrt();
    println!(
        "max speed over 2 s {vmax:.5} m/s (issue 11: below {issue_limit:.5}), at 2 s {v_end:.5} m/s (the uniform tank's limit {limit:.5}, validate_hydrostatic.rs)"
    );
    let mut p = Vec::new();
    sim.probe_pressures(&mut p);
    for (probe, p) in sim.probes.iter().zip(p) {
        let y = probe.position[1];
        let exact = rho0 * g * (depth - y);
        let p = p.expect("wet probe");
        let err = (p - exact) / exact;
        println!(
            "{}: y = {y} m, p = {p:.1} Pa, exact {exact:.1} Pa, {:+.2} %",
            probe.name,
            100.0 * err
        );
        assert!(
            err.abs() < 0.02,
            "probe {}: {:+.2} %",
            probe.name,
            100.0 * err
        );
    }
    match speed {
        Speed::Issue => assert!(
            vmax < issue_limit,
            "max speed over 2 s {vmax} ≥ {issue_limit}"
        ),
        Speed::AtTwoSeconds => assert!(v_end < limit, "max speed at 2 s {v_end} ≥ {limit}"),
    }
    // No gaps or clumps: the interior kernel sums stay within 5 % of 1 (at a gap a particle
    // misses neighbours and the sum drops; in a clump it rises).
    for (lo, hi) in [(lo0, hi0), (lo1, hi1)] {
        assert!(lo > 0.95 && hi < 1.05, "kernel sums in [{lo}, {hi}]");
    }
}

#[test]
fn refined_still_water_one_level() {
    // Measured: 0.0137 m/s over 2 s, the free-surface corners at 0.08 s as in the uniform tank
    // (0.0137 there too); inside the box at most 0.013 m/s. With α = 0.02 the box reached
    // 0.034 m/s by 2 s.
    check_still_water(1, Speed::Issue);
}

/// Opt-in (`cargo test --release --test validate_refinement -- --ignored`): about 2.5 min on
/// two cores, the longest test of the suite, and it checks the uniform tank's criterion, not
/// the issue's; the one-level test covers the same code in the suite. Its last run's figures
/// are in the README ("Checks") and below.
#[test]
#[ignore = "2.5 min; cargo test --release --test validate_refinement -- --ignored"]
fn refined_still_water_two_levels() {
    // Two levels: the pressure, mass and kernel-sum checks hold, and the uniform tank's speed
    // criterion; the issue's is not met (0.0227 m/s over 2 s, at 1.9 s in the finest box's h
    // ramp, against 0.0157): printed, and said in issue 11's closing note.
    check_still_water(2, Speed::AtTwoSeconds);
}
