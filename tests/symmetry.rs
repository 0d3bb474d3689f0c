//! Half a symmetric scene gives the whole scene's answer: the 30° wedge at 5 m/s run whole and
//! as its half x ≥ 0 with a symmetry plane, at a coarse dp = 10 mm, to 10 ms after contact.
//!
//! Tolerance 5 % on the force averaged over 2–10 ms after contact: the plane is a wall of
//! boundary particles, exact for the inviscid continuum (no flux, free slip), so the two runs
//! differ only by the discretisation next to the keel (a layer of about one kernel support);
//! set before the first run, not fitted.

use splashdown::{Case, Simulation};

fn case(half: bool) -> Case {
    let (x0, sym) = if half {
        ("0.0", r#", "symmetry": {"plane_x": 0.0}"#)
    } else {
        ("-1.3", "")
    };
    Case::from_json(&format!(
        r#"{{ "name": "wedge30_symmetry", "dimension": 2, "particle_spacing": 0.01, "end_time": 0.012,
             "fluid": {{ "blocks": [ {{ "min": [{x0}, 0.0], "max": [1.3, 1.3] }} ] }},
             "tank": {{ "min": [{x0}, 0.0], "max": [1.3, 1.8] }},
             "sph": {{ "density_diffusion": {{ "model": "fourtakas", "delta": 0.1 }} }},
             "bodies": [ {{ "name": "wedge", "position": [0.0, 1.31],
                 "shape": {{ "type": "wedge", "deadrise_deg": 30.0, "half_breadth": 0.25, "side_height": 0.15 }},
                 "motion": {{ "type": "prescribed", "velocity": [0.0, -5.0] }} }} ]{sym} }}"#
    ))
    .unwrap()
}

/// Mean vertical force over 2–10 ms after keel contact (contact at 2 ms), and particle count.
fn mean_force(half: bool) -> (f64, f64, usize) {
    let case = case(half);
    let mut sim = Simulation::<2>::from_case(&case).unwrap();
    let (mut sum, mut n, mut fx) = (0.0, 0, 0.0f64);
    while sim.time < 0.012 {
        sim.step().unwrap();
        if sim.time >= 0.004 {
            sum += sim.bodies[0].force.y;
            fx = fx.max(sim.bodies[0].force.x.abs());
            n += 1;
        }
    }
    (sum / n as f64, fx, sim.particles.len())
}

#[test]
fn half_wedge_with_a_symmetry_plane_matches_the_whole() {
    let (whole, whole_fx, n_whole) = mean_force(false);
    let (half, half_fx, n_half) = mean_force(true);
    println!(
        "mean F_y over 2–10 ms: whole {whole:.1} N/m ({n_whole} particles), half {half:.1} N/m ({n_half} particles), {:+.2} %; |F_x| ≤ {whole_fx:.2} / {half_fx:.2} N/m",
        100.0 * (half / whole - 1.0)
    );
    assert!((half / whole - 1.0).abs() < 0.05);
    assert_eq!(half_fx, 0.0, "the half scene's force has no x component");
    assert!((n_half as f64) < 0.6 * n_whole as f64);
}

#[test]
fn a_half_scene_must_be_symmetric() {
    let good = serde_json::to_value(case(true)).unwrap();
    let err = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut v = good.clone();
        edit(&mut v);
        Case::from_json(&v.to_string()).unwrap_err().to_string()
    };
    let e = err(&|v| v["symmetry"]["plane_x"] = 0.1.into());
    assert!(e.starts_with("symmetry.plane_x"), "{e}");
    let e = err(&|v| v["bodies"][0]["position"][0] = 0.2.into());
    assert!(e.starts_with("bodies[0].position"), "{e}");
    let e = err(&|v| v["bodies"][0]["motion"]["velocity"][0] = 1.0.into());
    assert!(e.starts_with("bodies[0].motion"), "{e}");
    let e = err(&|v| v["bodies"][0]["rotation_deg"] = serde_json::json!([5.0]));
    assert!(e.starts_with("bodies[0].rotation_deg"), "{e}");
    let e = err(&|v| v["bodies"][0]["motion"] = serde_json::json!({"type": "free"}));
    assert!(e.starts_with("bodies[0].motion"), "{e}");
}
