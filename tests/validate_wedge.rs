//! Constant-speed entry of a 30° wedge (`cases/wedge30_constant_speed_2d.json`, V = 5 m/s,
//! dp = 5 mm): in the self-similar phase, before the jet reaches the knuckles, the vertical
//! force grows linearly, F = C ρ V³ (t − t₀).
//!
//! References (cases/reference): the similarity solution of Dobrovol'skaya (1969) as tabulated by
//! Zhao & Faltinsen (1993), C(30°) = 14.139 (`zhao_faltinsen_1993_similarity_table.csv`,
//! quoted with ±10 % provenance uncertainty), and Wagner's bound 23.25
//! (`wedge_constant_speed_theory.csv`). Tolerances as the issue sets them: C within 10 % of the
//! similarity value and below Wagner's; the apparent contact time t₀ within 0.5·dp/V of the
//! geometric one (a wall model that leaves a gap of about h in front of the body fails this).

use splashdown::{Case, Simulation};

fn table_value(csv: &str, column: &str, beta: f64) -> f64 {
    let mut lines = csv.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == column).unwrap();
    lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .find(|f| f[0].parse::<f64>().unwrap() == beta)
        .map(|f| f[col].parse().unwrap())
        .unwrap()
}

#[test]
fn wedge30_constant_speed_force_coefficient() {
    let similarity = table_value(
        include_str!("../cases/reference/zhao_faltinsen_1993_similarity_table.csv"),
        "F_over_rhoV3t",
        30.0,
    );
    let wagner = table_value(
        include_str!("../cases/reference/wedge_constant_speed_theory.csv"),
        "Wagner_F_over_rhoV3t",
        30.0,
    );
    let case = Case::from_json(include_str!("../cases/wedge30_constant_speed_2d.json")).unwrap();
    let (dp, rho, v) = (case.particle_spacing, case.fluid.density, 5.0);
    let surface = case.still_water_level();
    let t_contact = (case.bodies[0].position[1] - surface) / v;
    // The jet reaches the knuckles (half-breadth 0.25 m) at t = 0.25 tan β / ((π/2) V) after
    // contact (Wagner): the fit stops well before, and starts once the wetted width spans a few
    // particles.
    let t_knuckle = 0.25 * 30f64.to_radians().tan() / (std::f64::consts::FRAC_PI_2 * v);
    let (t1, t2) = (t_contact + 0.1 * t_knuckle, t_contact + 0.85 * t_knuckle);
    let mut sim = Simulation::<2>::from_case(&case).unwrap();
    let (mut s, mut st, mut stt, mut sf, mut stf) = (0.0, 0.0, 0.0, 0.0, 0.0);
    while sim.time < t2 {
        sim.step().unwrap();
        let (t, f) = (sim.time, sim.bodies[0].force.y);
        if t >= t1 {
            s += 1.0;
            st += t;
            stt += t * t;
            sf += f;
            stf += t * f;
        }
    }
    let slope = (s * stf - st * sf) / (s * stt - st * st);
    let intercept = (sf - slope * st) / s;
    let c = slope / (rho * v.powi(3));
    let t0 = -intercept / slope;
    println!(
        "C = {c:.2} (similarity {similarity}, Wagner {wagner}; {:+.1} %), t0 − t_contact = {:+.3} ms (limit ±{:.3} ms)",
        100.0 * (c / similarity - 1.0),
        1e3 * (t0 - t_contact),
        1e3 * 0.5 * dp / v
    );
    assert!(
        (c / similarity - 1.0).abs() < 0.10,
        "C = {c} vs {similarity}"
    );
    assert!(c < wagner);
    assert!(
        (t0 - t_contact).abs() < 0.5 * dp / v,
        "t0 − t_contact = {} s",
        t0 - t_contact
    );
}
