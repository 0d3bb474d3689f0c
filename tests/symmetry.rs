//! Half a symmetric scene gives the whole scene's answer: the 30° wedge at 5 m/s run whole and
//! as its half x ≥ 0 with a symmetry plane, at a coarse dp = 10 mm, to 10 ms after contact.
//!
//! Tolerance 5 % on the force averaged over 2–10 ms after contact: the plane is a wall of
//! boundary particles, exact for the inviscid continuum (no flux, free slip), so the two runs
//! differ only by the discretisation next to the keel (a layer of about one kernel support);
//! set before the first run, not fitted.

use splashdown::{Case, Simulation};

/// The scene whole, or as its half with the plane model `model` (None: the default).
fn case(half: bool, model: Option<&str>) -> Case {
    let model = model.map_or(String::new(), |m| format!(r#", "model": "{m}""#));
    let (x0, sym) = if half {
        ("0.0", format!(r#", "symmetry": {{"plane_x": 0.0{model}}}"#))
    } else {
        ("-1.3", String::new())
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

/// The body's force and torque after every step from 2 ms after keel contact (contact at
/// 2 ms) to 10 ms after it: (t, F_x, F_y, τ_z); and the particle count.
fn wrench_history(half: bool, model: Option<&str>) -> (Vec<[f64; 4]>, usize) {
    let case = case(half, model);
    let mut sim = Simulation::<2>::from_case(&case).unwrap();
    let mut history = Vec::new();
    while sim.time < 0.012 {
        sim.step().unwrap();
        if sim.time >= 0.004 {
            let b = &sim.bodies[0];
            history.push([sim.time, b.force.x, b.force.y, b.torque.z]);
        }
    }
    (history, sim.particles.len())
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0), |(s, n), x| (s + x, n + 1));
    s / n as f64
}

/// The half scene against the whole one, and the whole one against its own symmetry:
/// - the half scene's mean F_y over 2–10 ms after contact within 5 % of the whole's (see the
///   module doc);
/// - the whole scene's net side force and torque (about the centre of mass) are those of a
///   symmetric scene: the means of F_x and τ_z over the same window below 1 % of the mean F_y
///   and of F_y × the half-breadth (0.25 m). Its particles and wedge start as mirror images,
///   and the pair loop treats both sides alike, so only round-off can make them differ; the
///   difference it seeds grows in the acoustic noise of this coarse scene (per step |F_x| is
///   0.7 % of F_y) but does not pull to one side: measured mean F_x +0.20 % of F_y, mean τ_z
///   +0.009 % of F_y × 0.25 m. (The half scene's F_x and τ_z are zero by construction in
///   `sph::rigid::sum_wrenches`, so they are not checked.)
///
/// F_y as a history is not compared: at dp = 10 mm its 0.5 ms means swing by ±30 % with the
/// scene's acoustic modes, differently in the two runs (relative L2 of 35 % between them while
/// the means agree to 3 %).
///
/// Shown to fail on planted errors, planted together in `sph::rigid::sum_wrenches`: the half
/// scene's mirrored F_y taken as 1.8 F_y instead of 2 (mean F_y −12.5 %: the first check
/// failed) and the x force summed as |f_x| (the whole scene's mean F_x then +49 % of F_y and
/// τ_z +27 %, far beyond their bounds; the test had stopped at the first check).
#[test]
fn half_wedge_with_a_symmetry_plane_matches_the_whole() {
    let (whole, n_whole) = wrench_history(false, None);
    let (half, n_half) = wrench_history(true, None);
    let (fy_whole, fy_half) = (
        mean(whole.iter().map(|s| s[2])),
        mean(half.iter().map(|s| s[2])),
    );
    let fx_whole = mean(whole.iter().map(|s| s[1]));
    let tz_whole = mean(whole.iter().map(|s| s[3]));
    println!(
        "mean F_y over 2–10 ms: whole {fy_whole:.1} N/m ({n_whole} particles), half \
         {fy_half:.1} N/m ({n_half} particles), {:+.2} %; whole scene: mean F_x {:+.3} % of \
         F_y, mean τ_z {:+.3} % of F_y × 0.25 m",
        100.0 * (fy_half / fy_whole - 1.0),
        100.0 * fx_whole / fy_whole,
        100.0 * tz_whole / (0.25 * fy_whole)
    );
    assert!((fy_half / fy_whole - 1.0).abs() < 0.05);
    assert!(
        fx_whole.abs() < 0.01 * fy_whole,
        "whole scene mean F_x {fx_whole} N/m"
    );
    assert!(
        tz_whole.abs() < 0.01 * 0.25 * fy_whole,
        "whole scene mean τ_z {tz_whole} N"
    );
    assert!((n_half as f64) < 0.6 * n_whole as f64);
}

#[test]
fn a_half_scene_must_be_symmetric() {
    let good = serde_json::to_value(case(true, None)).unwrap();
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
    // A free body (with its mass, so that only its freedom is wrong) may not move across.
    let e = err(&|v| {
        v["bodies"][0]["motion"] = serde_json::json!({"type": "free"});
        v["bodies"][0]["mass"] = 10.0.into();
    });
    assert!(e.starts_with("bodies[0].motion"), "{e}");
}

/// The `mirror` plane model (`sph::mirror`; the 3D default, opt-in in 2D) on the same scenes:
/// the half's mean F_y over 2–10 ms after contact within 1 % of the whole's (issue 33's bound
/// for a cut scene against the whole; the plane's walls are then the ghosts of the water and
/// the wedge meets its own image, so the half differs from the whole scene in the ghosts
/// being walls to the fluid, no density diffusion across the plane). Measured (2026-12-24):
/// −0.63 % (−0.22 % with the interpolated fixed lattice the ghosts replaced), against −2.8 %
/// with the default `wall`.
#[test]
fn half_wedge_with_a_mirror_plane_matches_the_whole_to_one_percent() {
    let (whole, _) = wrench_history(false, None);
    let (half, _) = wrench_history(true, Some("mirror"));
    let (fy_whole, fy_half) = (
        mean(whole.iter().map(|s| s[2])),
        mean(half.iter().map(|s| s[2])),
    );
    println!(
        "mean F_y over 2–10 ms: whole {fy_whole:.1} N/m, half with mirror images {fy_half:.1} N/m, {:+.2} %",
        100.0 * (fy_half / fy_whole - 1.0)
    );
    assert!((fy_half / fy_whole - 1.0).abs() < 0.01);
}
