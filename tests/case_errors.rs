//! Malformed case files fail with a message that names the JSON path and what is wrong.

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
    let (path, _) = error_of(&edit(|v| v["tank"]["max"][0] = 1.013.into()));
    assert_eq!(path, "tank.max");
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
