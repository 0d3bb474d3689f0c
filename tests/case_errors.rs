//! Malformed case files fail with a message that names the JSON path and what is wrong.

use serde_json::json;
use splashdown::Case;

const GOOD: &str = include_str!("../cases/hydrostatic_tank_2d.json");

fn edit(f: impl FnOnce(&mut serde_json::Value)) -> String {
    let mut v: serde_json::Value = serde_json::from_str(GOOD).unwrap();
    f(&mut v);
    v.to_string()
}

fn error_of(text: &str) -> (String, String) {
    let e = Case::from_json(text).expect_err("case should be rejected");
    (e.path.clone(), e.to_string())
}

#[test]
fn shipped_case_is_accepted() {
    Case::from_json(GOOD).unwrap();
}

#[test]
fn unknown_field_is_named() {
    let (path, msg) = error_of(&edit(|v| v["sph"]["viscosity_alpah"] = 0.1.into()));
    assert_eq!(path, "sph.viscosity_alpah");
    assert!(msg.contains("unknown field `viscosity_alpah`"), "{msg}");
    let (path, msg) = error_of(&edit(|v| v["fluid"]["blocks"][0]["maxx"] = 1.into()));
    assert_eq!(path, "fluid.blocks[0].maxx");
    assert!(msg.contains("unknown field `maxx`"), "{msg}");
}

#[test]
fn wrong_type_is_named() {
    let (path, msg) = error_of(&edit(|v| v["particle_spacing"] = "0.01".into()));
    assert_eq!(path, "particle_spacing");
    assert!(msg.contains("invalid type"), "{msg}");
    let (path, _) = error_of(&edit(|v| v["tank"]["min"][1] = true.into()));
    assert_eq!(path, "tank.min[1]");
}

#[test]
fn negative_spacing_is_named() {
    let (path, msg) = error_of(&edit(|v| v["particle_spacing"] = (-0.01).into()));
    assert_eq!(path, "particle_spacing");
    assert!(msg.contains("positive"), "{msg}");
}

#[test]
fn fluid_outside_the_tank_is_named() {
    let (path, msg) = error_of(&edit(|v| v["fluid"]["blocks"][0]["max"][0] = 1.2.into()));
    assert_eq!(path, "fluid.blocks[0]");
    assert!(msg.contains("fluid outside the tank along x"), "{msg}");
}

#[test]
fn empty_block_is_named() {
    let (path, msg) = error_of(&edit(|v| v["fluid"]["blocks"][0]["max"][1] = 0.01.into()));
    assert_eq!(path, "fluid.blocks[0]");
    assert!(msg.contains("empty block"), "{msg}");
    let (path, msg) = error_of(&edit(|v| v["fluid"]["blocks"] = serde_json::json!([])));
    assert_eq!(path, "fluid.blocks");
    assert!(msg.contains("no fluid"), "{msg}");
}

#[test]
fn wrong_vector_length_and_unknown_enum_are_named() {
    let (path, msg) = error_of(&edit(|v| {
        v["probes"][1]["position"] = serde_json::json!([0.5, 0.2, 0.0])
    }));
    assert_eq!(path, "probes[1].position");
    assert!(msg.contains("expected 2 components"), "{msg}");
    let (path, msg) = error_of(&edit(|v| v["sph"]["kernel"] = "wendlandd".into()));
    assert_eq!(path, "sph.kernel");
    assert!(msg.contains("unknown variant"), "{msg}");
    // A tank less than half a spacing wide cannot be laid out on the lattice (issue 32).
    let (path, msg) = error_of(&edit(|v| v["tank"]["max"][0] = 0.01.into()));
    assert_eq!(path, "tank.max");
    assert!(
        msg.contains("not a whole number of particle spacings"),
        "{msg}"
    );
}

/// What changed with issue 32: a tank extent that is not a whole number of spacings (1.013 m
/// at dp = 25 mm: 40.52) is laid out on the nearest one (41: 1.025 m) and the move is kept for
/// `check` to print, instead of the case being refused.
#[test]
fn a_tank_off_the_lattice_is_laid_out_on_it() {
    let case = Case::from_json(&edit(|v| v["tank"]["max"][0] = 1.013.into())).unwrap();
    assert!(
        (case.tank.max[0] - 1.025).abs() < 1e-12,
        "{:?}",
        case.tank.max
    );
    assert_eq!(case.lattice_moves.len(), 1, "{:?}", case.lattice_moves);
    let m = &case.lattice_moves[0];
    assert_eq!((m.field.as_str(), m.from), ("tank.max[0]", 1.013));
    assert!(m.to_string().contains("moved +12.000 mm"), "{m}");
}

#[test]
fn file_errors_name_the_file() {
    let dir = std::env::temp_dir().join(format!("splashdown-case-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("bad.json");
    std::fs::write(&f, edit(|v| v["end_time"] = 0.into())).unwrap();
    let msg = Case::load(&f).unwrap_err().to_string();
    assert!(
        msg.contains("bad.json") && msg.contains("end_time"),
        "{msg}"
    );
}

/// `tank.damping` (issue 11, item 3): each mistake is named by its JSON path.
#[test]
fn damping_errors_are_named() {
    let damped = |d: serde_json::Value| edit(|v| v["tank"]["damping"] = d);

    // Accepted: the side walls and the bottom of the open tank.
    Case::from_json(&damped(
        json!({"width": 0.3, "walls": ["x_max", "y_min", "x_min"]}),
    ))
    .unwrap();
    let (path, msg) = error_of(&damped(json!({"widht": 0.3, "walls": ["x_max"]})));
    assert_eq!(path, "tank.damping.widht");
    assert!(msg.contains("unknown field"), "{msg}");
    let (path, msg) = error_of(&damped(json!({"width": 0.3, "walls": ["x_mid"]})));
    assert_eq!(path, "tank.damping.walls[0]");
    assert!(msg.contains("unknown variant"), "{msg}");
    let (path, msg) = error_of(&damped(json!({"width": 0.3, "walls": ["x_max", "z_min"]})));
    assert_eq!(path, "tank.damping.walls[1]");
    assert!(msg.contains("a 2D tank has no z_min wall"), "{msg}");
    let (path, msg) = error_of(&damped(json!({"width": 0.3, "walls": ["y_min", "y_min"]})));
    assert_eq!(path, "tank.damping.walls[1]");
    assert!(msg.contains("damped twice"), "{msg}");
    let (path, msg) = error_of(&damped(json!({"width": 0.3, "walls": ["x_min", "y_max"]})));
    assert_eq!(path, "tank.damping.walls[1]");
    assert!(msg.contains("open top"), "{msg}");
    let (path, msg) = error_of(&damped(json!({"width": 0.0, "walls": ["x_max"]})));
    assert_eq!(path, "tank.damping.width");
    assert!(msg.contains("positive"), "{msg}");
    let (path, msg) = error_of(&damped(json!({"width": 0.01, "walls": ["x_max"]})));
    assert_eq!(path, "tank.damping.width");
    assert!(msg.contains("less than one particle spacing"), "{msg}");
    // The tank is 1.0 m wide and 1.5 m high: 0.6 m fits the bottom, not a side.
    Case::from_json(&damped(json!({"width": 0.6, "walls": ["y_min"]}))).unwrap();
    let (path, msg) = error_of(&damped(json!({"width": 0.6, "walls": ["y_min", "x_max"]})));
    assert_eq!(path, "tank.damping.width");
    assert!(
        msg.contains("more than half the tank's extent along x"),
        "{msg}"
    );
    let (path, _) = error_of(&damped(
        json!({"width": 0.3, "walls": ["x_max"], "strength": -1.0}),
    ));
    assert_eq!(path, "tank.damping.strength");
    let (path, _) = error_of(&damped(
        json!({"width": 0.3, "walls": ["x_max"], "velocity_rate": -1.0}),
    ));
    assert_eq!(path, "tank.damping.velocity_rate");
    Case::from_json(&damped(
        json!({"width": 0.3, "walls": ["x_max"], "velocity_rate": 0.0}),
    ))
    .unwrap();
    // Density relaxation needs still water filling the tank to one level: not a dam break,
    // unless it damps the velocity only.
    let mut v: serde_json::Value =
        serde_json::from_str(include_str!("../cases/dam_break_2d.json")).unwrap();
    v["tank"]["damping"] = json!({"width": 0.5, "walls": ["x_max"]});
    let e = Case::from_json(&v.to_string()).unwrap_err();
    assert_eq!(e.path, "tank.damping.strength");
    assert!(e.message.contains("fill the tank"), "{e}");
    v["tank"]["damping"]["strength"] = 0.0.into();
    Case::from_json(&v.to_string()).unwrap();
    let (path, msg) = error_of(&damped(json!({"width": 0.3, "walls": []})));
    assert_eq!(path, "tank.damping.walls");
    assert!(msg.contains("no walls"), "{msg}");
    // A closed top can be damped.
    let text = edit(|v| {
        v["tank"]["open_top"] = false.into();
        v["tank"]["damping"] = json!({"width": 0.3, "walls": ["y_max"]});
    });
    Case::from_json(&text).unwrap();
    // The symmetry plane of a half scene cannot.
    let mut v: serde_json::Value =
        serde_json::from_str(include_str!("../cases/wedge10_constant_speed_2d.json")).unwrap();
    v["tank"]["damping"] = json!({"width": 0.2, "walls": ["x_max"]});
    Case::from_json(&v.to_string()).unwrap();
    v["tank"]["damping"]["walls"] = json!(["x_max", "x_min"]);
    let e = Case::from_json(&v.to_string()).unwrap_err();
    assert_eq!(e.path, "tank.damping.walls[1]");
    assert!(e.message.contains("symmetry plane"), "{e}");
}

#[test]
fn refinement_errors_name_the_field() {
    let refined = |r: serde_json::Value| edit(|v| v["refinement"] = r);
    // Up to three levels, at least one.
    let (path, msg) = error_of(&refined(
        json!([{"region": {"min": [0.2, 0.2], "max": [0.6, 0.6]}, "levels": 4}]),
    ));
    assert_eq!(path, "refinement[0].levels");
    assert!(msg.contains("1 to 3"), "{msg}");
    let (path, _) = error_of(&refined(
        json!([{"region": {"min": [0.2, 0.2], "max": [0.6, 0.6]}, "levels": 0}]),
    ));
    assert_eq!(path, "refinement[0].levels");
    // A box outside the tank (0..1 × 0..1.5).
    let (path, msg) = error_of(&refined(
        json!([{"region": {"min": [0.2, 0.2], "max": [1.2, 0.6]}, "levels": 1}]),
    ));
    assert_eq!(path, "refinement[0].region");
    assert!(msg.contains("outside the tank along x"), "{msg}");
    // Overlapping regions that disagree.
    let (path, msg) = error_of(&refined(json!([
        {"region": {"min": [0.2, 0.2], "max": [0.6, 0.6]}, "levels": 1},
        {"region": {"min": [0.5, 0.5], "max": [0.8, 0.8]}, "levels": 2}
    ])));
    assert_eq!(path, "refinement[1]");
    assert!(msg.contains("overlaps refinement[0]"), "{msg}");
    // Overlapping regions that agree are fine, and so are apart ones that differ.
    Case::from_json(&refined(json!([
        {"region": {"min": [0.2, 0.2], "max": [0.6, 0.6]}, "levels": 1},
        {"region": {"min": [0.5, 0.5], "max": [0.8, 0.8]}, "levels": 1},
        {"region": {"min": [0.05, 0.05], "max": [0.1, 0.1]}, "levels": 2}
    ])))
    .unwrap();
    // A body that does not exist, both places or neither, a typo.
    let (path, msg) = error_of(&refined(
        json!([{"around_body": "wedge", "margin": 0.1, "levels": 1}]),
    ));
    assert_eq!(path, "refinement[0].around_body");
    assert!(msg.contains("no body is named \"wedge\""), "{msg}");
    let (path, _) = error_of(&refined(json!([{"levels": 1}])));
    assert_eq!(path, "refinement[0]");
    let (path, _) = error_of(&refined(
        json!([{"region": {"min": [0.2, 0.2], "max": [0.6, 0.6]}, "level": 1}]),
    ));
    assert!(path.starts_with("refinement[0]"), "{path}");
    let (path, _) = error_of(&refined(
        json!([{"region": {"min": [0.2, 0.2], "max": [0.6, 0.6]}, "margin": 0.1, "levels": 1}]),
    ));
    assert_eq!(path, "refinement[0].margin");
}

/// Issue 14: a clockwise or self-intersecting polygon is a case error naming the body and its
/// points; a polygon in a 3D case is refused; the shipped catamaran section is accepted.
#[test]
fn polygon_errors_name_the_body() {
    let cat = include_str!("../cases/hard/catamaran_drop_2d.json");
    Case::from_json(cat).unwrap();
    let with = |points: serde_json::Value| {
        let mut v: serde_json::Value = serde_json::from_str(cat).unwrap();
        v["bodies"][0]["shape"]["points"] = points;
        v.to_string()
    };
    let (path, msg) = error_of(&with(json!([
        [0.0, 0.0],
        [0.0, 0.1],
        [0.1, 0.1],
        [0.1, 0.0]
    ])));
    assert_eq!(path, "bodies[0].shape.points");
    assert!(
        msg.contains("body \"catamaran\"") && msg.contains("clockwise"),
        "{msg}"
    );
    let (path, msg) = error_of(&with(json!([
        [0.0, 0.0],
        [0.1, 0.1],
        [0.1, 0.0],
        [0.0, 0.1]
    ])));
    assert_eq!(path, "bodies[0].shape.points");
    assert!(
        msg.contains("body \"catamaran\"")
            && msg.contains("crosses itself")
            && msg.contains("points[0]–points[1]")
            && msg.contains("points[2]–points[3]"),
        "{msg}"
    );
    let (path, msg) = error_of(&with(json!([[0.0, 0.0], [0.1, 0.0, 0.2], [0.1, 0.1]])));
    assert_eq!(path, "bodies[0].shape.points[1]");
    assert!(msg.contains("expected 2 finite components"), "{msg}");
    let mut v: serde_json::Value =
        serde_json::from_str(include_str!("../cases/cone30_entry_3d.json")).unwrap();
    v["bodies"][0]["shape"] = json!({"type": "polygon", "points": [[0, 0], [1, 0], [0, 1]]});
    let (path, msg) = error_of(&v.to_string());
    assert_eq!(path, "bodies[0].shape");
    assert!(msg.contains("2D section"), "{msg}");
}

#[test]
fn per_level_time_stepping_needs_the_leapfrog_and_no_thermal_energy() {
    let (path, msg) = error_of(&edit(|v| {
        v["time_step"] = json!({ "per_level": true, "integrator": "symplectic" })
    }));
    assert_eq!(path, "time_step.per_level");
    assert!(msg.contains("leapfrog"), "{msg}");
    let (path, msg) = error_of(&edit(|v| {
        v["time_step"] = json!({ "per_level": true });
        v["sph"]["thermal_energy"] = true.into();
    }));
    assert_eq!(path, "time_step.per_level");
    assert!(msg.contains("thermal_energy"), "{msg}");
}

/// A transducer-like probe's size, orientation and rate (issue 36) are checked field by field.
#[test]
fn probe_face_and_rate_errors_name_the_field() {
    let (path, msg) = error_of(&edit(|v| v["probes"][0]["diameter"] = json!(-0.01)));
    assert_eq!(path, "probes[0].diameter");
    assert!(msg.contains("positive"), "{msg}");
    let (path, msg) = error_of(&edit(|v| v["probes"][2]["sample_rate"] = json!(0.0)));
    assert_eq!(path, "probes[2].sample_rate");
    assert!(msg.contains("positive"), "{msg}");
    let (path, msg) = error_of(&edit(|v| v["probes"][1]["normal"] = json!([1.0, 0.0])));
    assert_eq!(path, "probes[1].normal");
    assert!(msg.contains("diameter"), "{msg}");
    let (path, msg) = error_of(&edit(|v| {
        v["probes"][1]["diameter"] = json!(0.02);
        v["probes"][1]["normal"] = json!([0.0, 0.0]);
    }));
    assert_eq!(path, "probes[1].normal");
    assert!(msg.contains("zero"), "{msg}");
    let (path, msg) = error_of(&edit(|v| {
        v["probes"][1]["diameter"] = json!(0.02);
        v["probes"][1]["normal"] = json!([0.0, 1.0, 0.0]);
    }));
    assert_eq!(path, "probes[1].normal");
    assert!(msg.contains("expected 2 components"), "{msg}");
    let (path, msg) = error_of(&edit(|v| v["probes"][0]["diameterr"] = json!(0.01)));
    assert_eq!(path, "probes[0].diameterr");
    assert!(msg.contains("unknown field"), "{msg}");
}

/// Riemann-solver SPH replaces the artificial viscosity and density diffusion, which a case
/// must then switch off, each refusal naming its field (issue 36).
#[test]
fn riemann_solver_needs_its_rivals_off() {
    let riemann = |v: &mut serde_json::Value| {
        v["sph"]["riemann"] = json!({});
        v["sph"]["viscosity_alpha"] = json!(0.0);
        v["sph"]["density_diffusion"] = json!({"model": "none"});
    };
    let (path, msg) = error_of(&edit(|v| {
        riemann(v);
        v["sph"]["viscosity_alpha"] = json!(0.1);
    }));
    assert_eq!(path, "sph.viscosity_alpha");
    assert!(msg.contains("sph.riemann"), "{msg}");
    let (path, _) = error_of(&edit(|v| {
        riemann(v);
        v["sph"]["viscosity_beta"] = json!(1.0);
    }));
    assert_eq!(path, "sph.viscosity_beta");
    let (path, _) = error_of(&edit(|v| {
        riemann(v);
        v["sph"]["density_diffusion"] = json!({"model": "fourtakas", "delta": 0.1});
    }));
    assert_eq!(path, "sph.density_diffusion");
    let (path, _) = error_of(&edit(|v| {
        riemann(v);
        v["sph"]["riemann"] = json!({"limiter": -1.0});
    }));
    assert_eq!(path, "sph.riemann.limiter");
    let (path, _) = error_of(&edit(|v| {
        riemann(v);
        v["sph"]["riemann"] = json!({"limitr": 3.0});
    }));
    assert_eq!(path, "sph.riemann.limitr");
    Case::from_json(&edit(riemann)).expect("the option with its rivals off is accepted");
}

/// δ⁺-SPH's shifting (`sph.shifting`, issue 36): its fields are checked by name.
#[test]
fn shifting_errors_name_the_field() {
    let (path, _) = error_of(&edit(|v| {
        v["sph"]["shifting"] = json!({"anti_clustering": -0.2})
    }));
    assert_eq!(path, "sph.shifting.anti_clustering");
    let (path, _) = error_of(&edit(|v| v["sph"]["shifting"] = json!({"exponent": 0})));
    assert_eq!(path, "sph.shifting.exponent");
    let (path, _) = error_of(&edit(|v| {
        v["sph"]["shifting"] = json!({"surface_lambda": 1.5})
    }));
    assert_eq!(path, "sph.shifting.surface_lambda");
    let (path, _) = error_of(&edit(|v| v["sph"]["shifting"] = json!({"lambda": 0.5})));
    assert_eq!(path, "sph.shifting.lambda");
    Case::from_json(&edit(|v| v["sph"]["shifting"] = json!({}))).expect("the defaults");
}
