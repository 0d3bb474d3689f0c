//! Issue 11, item 3: an absorbing far field. The 30° wedge at a constant 5 m/s
//! (`cases/wedge30_constant_speed_2d.json`, dp = 5 mm, as the half x ≥ 0 with a symmetry plane)
//! in three tanks:
//!
//! - (a) large: 1.3 m of water beside and below the body, beyond c₀T/2 = 1.25 m (c₀ = 136 m/s,
//!   T = 18.4 ms, Wagner's time for the wetted half-width to reach the knuckles), so no
//!   reflection returns within the impact;
//! - (b) half that size, 0.65 m, damped on `x_max` and `y_min` by layers 0.2 m wide
//!   (`cases/wedge30_constant_speed_damped_2d.json`, as shipped);
//! - (c) the same small tank undamped.
//!
//! Tolerance, as the issue sets it: the vertical force of (b) within 3 % of (a) in relative L2
//! over the impact, from keel contact to T after it, and (c) not (the undamped small tank must
//! show its reflections). Relative L2 = sqrt(∫(F − F_a)² dt / ∫F_a² dt), the per-step forces
//! interpolated linearly onto a common 10 µs grid (the runs take their own variable steps); no
//! filter.
//!
//! Measured (release, 2 threads): (b) vs (a) 1.11 %, (c) vs (a) 13.65 %; 71k, 19k and 19k
//! particles, about 2,016 steps each, 45 to 50 s in all. At dp = 10 mm: 1.66 % and 16.5 %.
//! With the textbook matched layer (velocity and density damped at the same rate, β = 6c₀/W)
//! (b) was 6.3 % at 5 mm, with velocity damping alone 22 % at 10 mm: see
//! `sph::physics::damping`.

use splashdown::{Case, Simulation};

const DAMPED: &str = include_str!("../cases/wedge30_constant_speed_damped_2d.json");

/// The wedge's entry speed (m/s), as shipped.
const V: f64 = 5.0;

/// The shipped damped case resized to `size` m of water beside and below the body (keel 2 dp
/// above the surface, 0.5 m of tank above it), with or without its damping layers.
fn case(size: f64, damped: bool) -> Case {
    let mut v: serde_json::Value = serde_json::from_str(DAMPED).unwrap();
    let dp = v["particle_spacing"].as_f64().unwrap();
    v["fluid"]["blocks"][0]["max"] = serde_json::json!([size, size]);
    v["tank"]["max"] = serde_json::json!([size, size + 0.5]);
    v["bodies"][0]["position"] = serde_json::json!([0.0, size + 2.0 * dp]);
    if !damped {
        v["tank"].as_object_mut().unwrap().remove("damping");
    }
    Case::from_json(&v.to_string()).unwrap()
}

/// The wedge's vertical force after every step, (t − t_contact, F_y), to T after contact; and
/// the particle and step counts.
fn force_history(case: &Case, t_impact: f64) -> (Vec<(f64, f64)>, usize, u64) {
    let keel = case.bodies[0].position[1] - case.still_water_level();
    let t_contact = keel / V;
    let mut sim = Simulation::<2>::from_case(case).unwrap();
    let mut out = vec![(-t_contact, 0.0)];
    while sim.time < t_contact + t_impact {
        sim.step().unwrap();
        out.push((sim.time - t_contact, sim.bodies[0].force.y));
    }
    (out, sim.particles.len(), sim.step_count)
}

/// F at t by linear interpolation in a history sorted by time.
fn at(h: &[(f64, f64)], t: f64) -> f64 {
    let k = h.partition_point(|s| s.0 < t).clamp(1, h.len() - 1);
    let ((t0, f0), (t1, f1)) = (h[k - 1], h[k]);
    f0 + (f1 - f0) * (t - t0) / (t1 - t0)
}

/// sqrt(∫(F − F_ref)² dt / ∫F_ref² dt) over [0, t_impact] on a 10 µs grid (trapezoidal).
fn relative_l2(reference: &[(f64, f64)], other: &[(f64, f64)], t_impact: f64) -> f64 {
    let n = (t_impact / 1e-5).round() as usize;
    let (mut num, mut den) = (0.0, 0.0);
    for i in 0..=n {
        let t = t_impact * i as f64 / n as f64;
        let w = if i == 0 || i == n { 0.5 } else { 1.0 };
        let (a, b) = (at(reference, t), at(other, t));
        num += w * (b - a) * (b - a);
        den += w * a * a;
    }
    (num / den).sqrt()
}

#[test]
fn damped_half_size_tank_gives_the_large_tanks_force_and_undamped_does_not() {
    let t_impact = splashdown::theory::wagner_wedge_impact_duration(0.25, 30.0, V);
    let large = case(1.3, false);
    let c0 = large.sound_speed().c0;
    // The large tank reaches c₀T/2 and the small one is half of it.
    assert!(
        1.3 >= 0.5 * c0 * t_impact,
        "c0·T/2 = {}",
        0.5 * c0 * t_impact
    );
    assert!(large.acoustic_clearance_warnings().is_empty());
    let damped = Case::from_json(DAMPED).unwrap();
    assert!(damped.acoustic_clearance_warnings().is_empty());
    let undamped = case(0.65, false);
    assert_eq!(undamped.acoustic_clearance_warnings().len(), 1);

    let t0 = std::time::Instant::now();
    let (a, na, sa) = force_history(&large, t_impact);
    let (b, nb, sb) = force_history(&damped, t_impact);
    let (c, nc, sc) = force_history(&undamped, t_impact);
    let secs = t0.elapsed().as_secs_f64();
    let (l2_b, l2_c) = (relative_l2(&a, &b, t_impact), relative_l2(&a, &c, t_impact));
    println!(
        "c0 = {c0:.1} m/s, T = {:.2} ms, c0·T/2 = {:.3} m; (a) {na} particles, {sa} steps; \
         (b) {nb}, {sb}; (c) {nc}, {sc}; {secs:.0} s",
        1e3 * t_impact,
        0.5 * c0 * t_impact
    );
    println!("t (ms)   F_a      F_b      F_c  (N/m, 1 ms means)");
    for ms in 0..(1e3 * t_impact).ceil() as usize {
        let mean = |h: &[(f64, f64)]| {
            let v: Vec<f64> = h
                .iter()
                .filter(|s| s.0 >= ms as f64 * 1e-3 && s.0 < (ms + 1) as f64 * 1e-3)
                .map(|s| s.1)
                .collect();
            v.iter().sum::<f64>() / v.len().max(1) as f64
        };
        println!(
            "{:5.1} {:8.0} {:8.0} {:8.0}",
            ms as f64 + 0.5,
            mean(&a),
            mean(&b),
            mean(&c)
        );
    }
    println!(
        "relative L2 over the impact: damped small tank {:.2} %, undamped small tank {:.2} %",
        100.0 * l2_b,
        100.0 * l2_c
    );
    // 3 %: the tolerance (issue 11, item 3).
    assert!(l2_b <= 0.03, "damped: {:.2} %", 100.0 * l2_b);
    assert!(l2_c > 0.03, "undamped: {:.2} %", 100.0 * l2_c);
}

/// `check`'s tank-size warning (`Case::acoustic_clearance_warnings`) accounts for the layers: a
/// damped wall far enough from the body (2.5 wetted half-widths, the layer's inner edge 1.25)
/// is not warned about, and the warning proposes the smallest tank, undamped (c₀T/2 = 1.250 m)
/// and damped (2.5 × 0.25 m = 0.625 m).
#[test]
fn check_accounts_for_damping_in_its_tank_size_warning() {
    assert!(case(1.3, false).acoustic_clearance_warnings().is_empty());
    assert!(Case::from_json(DAMPED)
        .unwrap()
        .acoustic_clearance_warnings()
        .is_empty());
    let w = case(0.65, false).acoustic_clearance_warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    for part in [
        "the x_max wall, 0.650 m away",
        "the y_min wall, 0.650 m below the surface",
        "c0·T/2 = 1.250 m",
        "undamped, walls c0·T/2 = 1.250 m from the body (x from 0.000 to 1.250 m, water depth 1.250 m)",
        "damped on those walls (tank.damping, a layer 0.050 to 0.312 m wide), 0.625 m",
        "(x from 0.000 to 0.625 m, water depth 0.625 m)",
    ] {
        assert!(w[0].contains(part), "{part:?} not in {}", w[0]);
    }
    // Only the side damped: the bottom still reflects.
    let mut v: serde_json::Value = serde_json::from_str(DAMPED).unwrap();
    v["tank"]["damping"]["walls"] = serde_json::json!(["x_max"]);
    let w = Case::from_json(&v.to_string())
        .unwrap()
        .acoustic_clearance_warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("from the y_min wall, 0.650 m below"),
        "{}",
        w[0]
    );
    assert!(!w[0].contains("x_max wall"), "{}", w[0]);
    // Damped, but the tank is too small for the layer to stay out of the near field.
    let mut v: serde_json::Value = serde_json::from_str(DAMPED).unwrap();
    v["fluid"]["blocks"][0]["max"] = serde_json::json!([0.5, 0.5]);
    v["tank"]["max"] = serde_json::json!([0.5, 1.0]);
    v["bodies"][0]["position"] = serde_json::json!([0.0, 0.51]);
    let w = Case::from_json(&v.to_string())
        .unwrap()
        .acoustic_clearance_warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("the damped x_max wall, 0.500 m away with a layer 0.200 m wide"),
        "{}",
        w[0]
    );
    assert!(
        w[0].contains("the wall at least 0.625 m = 2.5 b away"),
        "{}",
        w[0]
    );
    // Far enough, but too weak to absorb (strength 1 gave 8.5 %).
    let mut v: serde_json::Value = serde_json::from_str(DAMPED).unwrap();
    v["tank"]["damping"]["strength"] = 1.0.into();
    let w = Case::from_json(&v.to_string())
        .unwrap()
        .acoustic_clearance_warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].contains("a strength from 3 to 8"), "{}", w[0]);
}
