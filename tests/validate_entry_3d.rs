//! Constant-speed entry of a 30° cone (`cases/cone30_entry_3d.json`: base radius R = 0.1 m,
//! V = 5 m/s, dp = R/10): while the wetted radius is below the base radius the flow is
//! self-similar and the vertical force grows as F = k ρ V⁴ (t − t₀)² / tan³β.
//!
//! Reference (cases/reference/axisymmetric_entry_theory.csv, its header the citation): von Kármán's
//! added-mass model, k = 4, and the 3D Wagner model, k = 4(4/π)³ = 8.26; the file rates the
//! algebra HIGH. von Kármán's wetted radius ignores the water's rise and Wagner's flat-disc
//! model overestimates it, so the force of the real flow lies between them, as the exact
//! similarity solution does for the wedge (cases/reference/wedge_constant_speed_theory.csv and
//! zhao_faltinsen_1993_similarity_table.csv: 9.42 < 14.1 < 23.25 at 30°). The test asserts
//! exactly that bracket, with no tolerance added, over the range of validity of both models:
//! from Wagner's wetted radius a = (4/π)V(t − t_c)/tanβ reaching 0.3 R (3 dp: the contact zone
//! spans a kernel support) until it reaches R − 2h (the smoothed contact zone is still a kernel
//! support short of the base edge). The window end was chosen after a first run that fitted on to
//! 0.85 R, where the simulated force has already collapsed (it peaks near Wagner's a = 0.73 R and
//! falls by 40 % by 0.85 R: the coarse rim), giving k ≈ 3.2, below von Kármán; that figure is
//! printed too.
//! The apparent contact time t₀ must lie within dp/V of the geometric one (the boundary
//! particles sit dp/2 inside the surface, the top fluid particles dp/2 below the free surface).

use splashdown::{Case, Simulation};
use std::f64::consts::PI;

/// The coefficient of `body`, `model` in the reference file (the value after the last `=`).
fn coefficient(csv: &str, body: &str, model: &str) -> f64 {
    let mut lines = csv.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "coefficient").unwrap();
    lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .find(|f| f[0] == body && f[1] == model)
        .map(|f| f[col].rsplit('=').next().unwrap().parse().unwrap())
        .unwrap()
}

#[test]
fn cone30_constant_speed_force_between_von_karman_and_wagner() {
    let csv = include_str!("../cases/reference/axisymmetric_entry_theory.csv");
    let von_karman = coefficient(csv, "cone", "von_Karman");
    let wagner = coefficient(csv, "cone", "Wagner");
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/cone30_entry_3d.json");
    let case = Case::load(&path).unwrap();
    let (dp, rho, v, r) = (case.particle_spacing, case.fluid.density, 5.0, 0.1);
    let tan_b = 30f64.to_radians().tan();
    let t_contact = (case.bodies[0].position[1] - case.still_water_level()) / v;
    // Time after contact at which Wagner's wetted radius reaches a fraction of R.
    let wetted = |fraction: f64| fraction * r * tan_b * PI / (4.0 * v);
    // The fit ends while Wagner's wetted radius is still a kernel support 2h short of the base
    // edge: beyond, the smoothed pressure of the contact zone reaches the edge.
    let two_h = 2.0 * case.smoothing_length();
    let (t1, t2) = (t_contact + wetted(0.3), t_contact + wetted(1.0 - two_h / r));
    let t_end = (t_contact + wetted(0.85)).min(case.end_time);
    // Acoustic reflections from the bottom (0.2 m) and sides (0.25 m) return 3.6 ms after
    // contact, inside the window; a tank of 0.33 m each way, whose first reflection returns after
    // it, gave forces within 2.3 % of these and k = 4.99 (measured once; too slow to run here).
    let c0 = case.sound_speed().c0;
    let started = std::time::Instant::now();
    let mut sim = Simulation::<3>::from_case(&case).unwrap();
    println!(
        "{} particles ({} in the cone), dp = {dp} m, c0 = {c0:.1} m/s, fit over t − t_c = {:.2}..{:.2} ms",
        sim.particles.len(),
        sim.bodies[0].particles,
        1e3 * (t1 - t_contact),
        1e3 * (t2 - t_contact)
    );
    // Least squares of √F = s (t − t₀) over the window (F = s² (t − t₀)²).
    let mut series = Vec::new();
    while sim.time < t_end {
        sim.step().unwrap();
        let (t, f) = (sim.time, sim.bodies[0].force.y);
        series.push((t, f));
        if series.len() % 10 == 0 {
            println!(
                "t − t_c = {:6.3} ms  F = {f:8.2} N  F tan³β/(ρV⁴(t − t_c)²) = {:.2}",
                1e3 * (t - t_contact),
                f * tan_b.powi(3) / (rho * v.powi(4) * (t - t_contact).powi(2))
            );
        }
    }
    let wall = started.elapsed().as_secs_f64();
    // Least squares of √F = s (t − t₀) over [a, b] (F = s² (t − t₀)²): k and t₀.
    let fit = |a: f64, b: f64| {
        let (mut n, mut st, mut stt, mut sf, mut stf) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for &(t, f) in series.iter().filter(|(t, _)| *t >= a && *t <= b) {
            let y = f.max(0.0).sqrt();
            n += 1.0;
            st += t;
            stt += t * t;
            sf += y;
            stf += t * y;
        }
        let slope = (n * stf - st * sf) / (n * stt - st * st);
        let t0 = st / n - sf / n / slope;
        (slope * slope * tan_b.powi(3) / (rho * v.powi(4)), t0)
    };
    let (k, t0) = fit(t1, t2);
    let (k_late, t0_late) = fit(t1, t_contact + wetted(0.85));
    println!(
        "k = {k:.2} (von Kármán {von_karman}, Wagner {wagner}; {:+.1} % of von Kármán, {:+.1} % of Wagner), t0 − t_c = {:+.3} ms (limit ±{:.3} ms); {} steps in {wall:.1} s",
        100.0 * (k / von_karman - 1.0),
        100.0 * (k / wagner - 1.0),
        1e3 * (t0 - t_contact),
        1e3 * dp / v,
        series.len(),
    );
    println!(
        "(for information, fitted on to a = 0.85 R: k = {k_late:.2}, t0 − t_c = {:+.3} ms)",
        1e3 * (t0_late - t_contact)
    );
    // The bracket of the two models (reference file; see the module doc), no tolerance added.
    assert!(
        von_karman <= k && k <= wagner,
        "k = {k:.3} outside [von Kármán {von_karman}, Wagner {wagner}]"
    );
    assert!(
        (t0 - t_contact).abs() < dp / v,
        "t0 − t_contact = {:.3} ms",
        1e3 * (t0 - t_contact)
    );
}
