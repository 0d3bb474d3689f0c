//! A quarter of a 3D scene symmetric about two planes gives the whole scene's answer: the 30°
//! cone of `cases/cone30_entry_3d.json` (R = 0.1 m, 5 m/s, dp = 10 mm) run whole, as its half
//! x ≥ 0 and as its quarter x ≥ 0, z ≥ 0, to 7.8 ms after contact (issue 33: "quarter equals
//! whole ... the same body force within 1 % over its impact").
//!
//! The measure is the body's vertical force averaged over the impact, 1–7.8 ms after contact
//! (the first millisecond, with the apex among a few particles, is left out). The planes are
//! the mirror image of the part's water (`sph::mirror`, a ghost for each particle near a
//! plane) and the cone is seeded whole, so the runs differ in the order of the sums and in
//! the ghosts being walls to the fluid (no density diffusion across a plane); 1 % is the
//! issue's bound. Measured (2026-12-24): half +0.21 %, quarter +0.39 % (with the walls on a
//! fixed lattice interpolating the image before the ghosts, −0.12 % and +0.75 %).
//! Before the images (plain walls at rest on the planes, the cone seeded in the part only)
//! the same runs read −5.4 % and −11.7 %: shown to fail.

use splashdown::{Case, Simulation};

/// The cone case with the tank cut at x = 0 (`half`) and at z = 0 as well (`quarter`).
fn case(planes: usize) -> Case {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/cone30_entry_3d.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    if planes >= 1 {
        v["tank"]["min"][0] = 0.0.into();
        v["fluid"]["blocks"][0]["min"][0] = 0.0.into();
        v["symmetry"] = serde_json::json!({"plane_x": 0.0});
    }
    if planes == 2 {
        v["tank"]["min"][2] = 0.0.into();
        v["fluid"]["blocks"][0]["min"][2] = 0.0.into();
        v["symmetry"]["plane_z"] = 0.0.into();
    }
    v["end_time"] = 0.0098.into();
    Case::from_json(&v.to_string()).unwrap()
}

/// Mean vertical force, side forces and torque (|F_x| + |F_z|, |τ|) over 1–7.8 ms after contact
/// (contact at 2 ms), and the particle count.
fn impact(planes: usize) -> (f64, f64, f64, usize) {
    let case = case(planes);
    let mut sim = Simulation::<3>::from_case(&case).unwrap();
    let (mut fy, mut side, mut torque, mut n) = (0.0, 0.0, 0.0, 0);
    while sim.time < 0.0098 {
        sim.step().unwrap();
        if sim.time >= 0.003 {
            let b = &sim.bodies[0];
            fy += b.force.y;
            side += b.force.x.abs() + b.force.z.abs();
            torque += b.torque.norm();
            n += 1;
        }
    }
    let n = n as f64;
    (fy / n, side / n, torque / n, sim.particles.len())
}

#[test]
fn quarter_and_half_cone_entry_match_the_whole() {
    let whole = impact(0);
    let half = impact(1);
    let quarter = impact(2);
    for (name, r) in [("whole", whole), ("half", half), ("quarter", quarter)] {
        println!(
            "{name}: mean F_y {:.2} N ({:+.3} % of whole), mean |F_x|+|F_z| {:.3} N, mean |τ| {:.4} N m, {} particles",
            r.0,
            100.0 * (r.0 / whole.0 - 1.0),
            r.1,
            r.2,
            r.3
        );
    }
    assert!((half.0 / whole.0 - 1.0).abs() < 0.01);
    assert!((quarter.0 / whole.0 - 1.0).abs() < 0.01);
    // By construction the cut scenes' side forces and torques are zero (sph::mirror::Mirrors).
    assert_eq!((quarter.1, quarter.2), (0.0, 0.0));
    // A quarter of the water and the tank, with the walls of the two planes and the cone's
    // band beyond them (measured 0.33 of the whole's particles).
    assert!((quarter.3 as f64) < 0.35 * whole.3 as f64);
}

/// A quarter scene's second plane is checked as the first: on the tank's low-z wall, in 3D
/// only, with the bodies on it and moving along it.
#[test]
fn a_quarter_scene_must_be_symmetric_about_both_planes() {
    let good = serde_json::to_value(case(2)).unwrap();
    let err = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut v = good.clone();
        edit(&mut v);
        Case::from_json(&v.to_string()).unwrap_err().to_string()
    };
    let e = err(&|v| v["symmetry"]["plane_z"] = 0.1.into());
    assert!(e.starts_with("symmetry.plane_z"), "{e}");
    let e = err(&|v| v["bodies"][0]["position"][2] = 0.05.into());
    assert!(e.starts_with("bodies[0].position"), "{e}");
    assert!(e.contains("quarter scene"), "{e}");
    let e = err(&|v| v["bodies"][0]["motion"]["velocity"][2] = 1.0.into());
    assert!(e.starts_with("bodies[0].motion"), "{e}");
    assert!(e.contains("no x or z velocity"), "{e}");
    let e = err(&|v| {
        v["tank"]["damping"] = serde_json::json!({"width": 0.05, "walls": ["z_min"]});
    });
    assert!(e.contains("z_min is a symmetry plane"), "{e}");
    // In 2D there is no z plane.
    let two_d = r#"{"name": "plane_z_2d", "dimension": 2, "particle_spacing": 0.01, "end_time": 0.01,
        "fluid": {"blocks": [{"min": [0, 0], "max": [0.5, 0.3]}]},
        "tank": {"min": [0, 0], "max": [0.5, 0.5]},
        "symmetry": {"plane_x": 0, "plane_z": 0}}"#;
    let e = Case::from_json(two_d).unwrap_err().to_string();
    assert!(e.starts_with("symmetry.plane_z"), "{e}");
}
