//! Bodies move as their motion says: a kinematic body at exactly its prescribed velocity, a
//! free body out of the water falls at g, and boundary particles ride with their body.

use splashdown::particles::Kind;
use splashdown::{Case, Simulation};

/// A tank with a little water in one corner, far from the body.
fn case_with_body(body: &str) -> Case {
    case_with_body_and_probes(body, "[]")
}

fn case_with_body_and_probes(body: &str, probes: &str) -> Case {
    Case::from_json(&format!(
        r#"{{ "name": "bodies", "dimension": 2, "particle_spacing": 0.02, "end_time": 1.0,
             "fluid": {{ "blocks": [ {{ "min": [0.0, 0.0], "max": [0.2, 0.2] }} ] }},
             "tank": {{ "min": [0.0, 0.0], "max": [2.0, 2.0] }},
             "sph": {{ "sound_speed": {{ "rule": "explicit", "value": 20.0 }} }},
             "bodies": [ {body} ], "probes": {probes} }}"#
    ))
    .unwrap()
}

#[test]
fn probe_attached_to_a_body_moves_with_it() {
    let case = case_with_body_and_probes(
        r#"{ "name": "box", "shape": {"type": "box", "half_extents": [0.1, 0.05]}, "position": [1.0, 1.5],
             "rotation_deg": [90.0], "motion": {"type": "prescribed", "velocity": [0.5, -2.0]} }"#,
        r#"[ { "name": "under", "position": [0.0, -0.06], "body": "box" } ]"#,
    );
    let mut sim = Simulation::<2>::from_case(&case).unwrap();
    let mut p = Vec::new();
    for _ in 0..100 {
        sim.step().unwrap();
    }
    sim.probe_pressures(&mut p);
    let t = sim.time;
    // Body frame turned by 90°: the local point (0, −0.06) lies at (+0.06, 0) from the origin.
    let pos = sim.probes[0].position;
    assert!(
        (pos[0] - (1.0 + 0.5 * t + 0.06)).abs() < 1e-12 && (pos[1] - (1.5 - 2.0 * t)).abs() < 1e-12,
        "{pos:?}"
    );
    assert_eq!(p[0], None, "the probe is in the air");
    let bad = Case::from_json(
        &serde_json::to_string(&{
            let mut v = serde_json::to_value(&case).unwrap();
            v["probes"][0]["body"] = "boat".into();
            v
        })
        .unwrap(),
    )
    .unwrap_err();
    assert_eq!(bad.path, "probes[0].body");
}

#[test]
fn kinematic_body_moves_at_its_prescribed_velocity() {
    let case = case_with_body(
        r#"{ "name": "box", "shape": {"type": "box", "half_extents": [0.1, 0.05]}, "position": [1.0, 1.5],
             "motion": {"type": "prescribed", "velocity": [0.5, -2.0]} }"#,
    );
    let mut sim = Simulation::<2>::from_case(&case).unwrap();
    for _ in 0..300 {
        sim.step().unwrap();
    }
    let b = &sim.bodies[0];
    let t = sim.time;
    // Exact to round-off: x = x0 + V t (300 steps of rapier's position update).
    assert!(
        (b.pose.origin.x - (1.0 + 0.5 * t)).abs() < 1e-12,
        "{:?} at t = {t}",
        b.pose.origin
    );
    assert!(
        (b.pose.origin.y - (1.5 - 2.0 * t)).abs() < 1e-12,
        "{:?} at t = {t}",
        b.pose.origin
    );
    assert_eq!((b.pose.linvel.x, b.pose.linvel.y), (0.5, -2.0));
    let p = &sim.particles;
    let n = (0..p.len()).filter(|&i| p.kind[i] == Kind::Body(0)).count();
    assert_eq!(n, b.particles);
    for i in 0..p.len() {
        if p.kind[i] == Kind::Body(0) {
            assert_eq!((p.vel[i][0], p.vel[i][1]), (0.5, -2.0));
            let expect = [1.0 + 0.5 * t + p.local[i][0], 1.5 - 2.0 * t + p.local[i][1]];
            assert!(
                (p.pos[i][0] - expect[0]).abs() < 1e-12 && (p.pos[i][1] - expect[1]).abs() < 1e-12
            );
        }
    }
}

#[test]
fn velocity_history_is_followed() {
    let case = case_with_body(
        r#"{ "name": "wedge", "shape": {"type": "wedge", "deadrise_deg": 30, "half_breadth": 0.1, "side_height": 0.05},
             "position": [1.0, 1.5],
             "motion": {"type": "prescribed", "history": [[0.0, 0.0, -2.0], [0.1, 0.0, -1.0]]} }"#,
    );
    let mut sim = Simulation::<2>::from_case(&case).unwrap();
    while sim.time < 0.05 {
        sim.step().unwrap();
    }
    let b = &sim.bodies[0];
    // The velocity over the last step is the history's value at its midpoint.
    let t_mid = sim.time - 0.5 * (sim.time - prev_time(&sim));
    let expected = -2.0 + 10.0 * t_mid;
    assert!(
        (b.pose.linvel.y - expected).abs() < 1e-9,
        "{} vs {expected}",
        b.pose.linvel.y
    );
}

fn prev_time(sim: &Simulation<2>) -> f64 {
    sim.time - sim.last_dt
}

#[test]
fn free_body_out_of_the_water_falls_at_g() {
    let case = case_with_body(
        r#"{ "name": "wedge", "shape": {"type": "wedge", "deadrise_deg": 30, "half_breadth": 0.25, "side_height": 0.15},
             "position": [1.2, 1.5], "mass": 241.0, "motion": {"type": "free"} }"#,
    );
    let mut sim = Simulation::<2>::from_case(&case).unwrap();
    assert!(
        (sim.bodies[0].mass - 241.0).abs() < 1e-9,
        "mass {}",
        sim.bodies[0].mass
    );
    let y0 = sim.bodies[0].pose.origin.y;
    for _ in 0..400 {
        sim.step().unwrap();
    }
    let b = &sim.bodies[0];
    let t = sim.time;
    // No fluid nearby: no hydrodynamic force, v = −g t exactly (constant acceleration).
    assert_eq!(b.force.norm(), 0.0);
    assert!(
        (b.pose.linvel.y + 9.81 * t).abs() < 1e-9 * 9.81 * t,
        "v = {} at t = {t}",
        b.pose.linvel.y
    );
    assert!(b.pose.linvel.x.abs() < 1e-12 && b.pose.angvel.norm() < 1e-12);
    // Rapier's symplectic Euler: the drop exceeds ½gt² by g·Σ(dt_k·t_k) − ½gt², at most g·t·dt_max.
    let drop = y0 - b.pose.origin.y;
    assert!(
        (drop - 0.5 * 9.81 * t * t).abs() < 9.81 * t * sim.dt * 1.5,
        "drop {drop} at t = {t}"
    );
}
