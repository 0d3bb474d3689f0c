//! The `splashdown` binary: schema, check, and a run that fails on a bad case.

use std::process::Command;

fn splashdown() -> Command {
    Command::new(env!("CARGO_BIN_EXE_splashdown"))
}

fn case_path(name: &str) -> String {
    format!("{}/cases/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn schema_is_json_schema_of_the_case() {
    let out = splashdown().arg("schema").output().unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["title"], "Case");
    assert_eq!(
        v["additionalProperties"], false,
        "unknown fields are rejected"
    );
    for field in [
        "dimension",
        "particle_spacing",
        "fluid",
        "tank",
        "sph",
        "probes",
    ] {
        assert!(v["properties"].get(field).is_some(), "schema lacks {field}");
    }
}

#[test]
fn check_reports_sound_speed_rule_and_mach_number() {
    let out = splashdown()
        .args(["check", &case_path("dam_break_2d.json")])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("20000 fluid"), "{text}");
    // c0 = 20·sqrt(9.81·2) = 88.59 m/s (the benchmark figure).
    assert!(
        text.contains("c0 = 88.589 m/s") && text.contains("still water"),
        "{text}"
    );
    assert!(text.contains("Mach number"), "{text}");
    assert!(text.contains("wall time"), "{text}");
}

#[test]
fn run_of_a_bad_case_fails_naming_file_and_field() {
    let dir = std::env::temp_dir().join(format!("splashdown-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("typo.json");
    let text = std::fs::read_to_string(case_path("hydrostatic_tank_2d.json")).unwrap();
    std::fs::write(
        &bad,
        text.replace("\"viscosity_alpha\"", "\"viscosity_alfa\""),
    )
    .unwrap();
    let out = splashdown()
        .args([
            "run",
            bad.to_str().unwrap(),
            "--out",
            dir.join("x.mcap").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("typo.json") && err.contains("sph.viscosity_alfa"),
        "{err}"
    );
}

#[test]
fn run_writes_a_recording_and_stops_at_max_steps() {
    let dir = std::env::temp_dir().join(format!("splashdown-cli-run-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out_file = dir.join("hydro.mcap");
    let out = splashdown()
        .args([
            "run",
            &case_path("hydrostatic_tank_2d.json"),
            "--out",
            out_file.to_str().unwrap(),
            "--max-steps",
            "20",
            "--threads",
            "1",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("20 steps") && err.contains("exit: max_steps"),
        "{err}"
    );
    let buf = std::fs::read(&out_file).unwrap();
    assert!(mcap::Summary::read(&buf).unwrap().is_some());
}

/// Report commands on bad input: the message names the file and what is wrong with it.
#[test]
fn report_commands_name_the_bad_file() {
    let dir = std::env::temp_dir().join(format!("splashdown-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let not_mcap = dir.join("not.mcap");
    std::fs::write(&not_mcap, "hello").unwrap();
    let run = |args: &[&std::ffi::OsStr]| {
        let o = splashdown().args(args).output().unwrap();
        assert!(!o.status.success());
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let e = run(&[
        "export".as_ref(),
        not_mcap.as_os_str(),
        "--csv".as_ref(),
        dir.as_os_str(),
    ]);
    assert!(
        e.contains("not.mcap") && e.contains("not an MCAP file"),
        "{e}"
    );
    let missing = dir.join("missing.mcap");
    let e = run(&[
        "compare".as_ref(),
        missing.as_os_str(),
        "--reference".as_ref(),
        "wedge_constant_speed".as_ref(),
    ]);
    assert!(
        e.contains("missing.mcap") && e.contains("No such file"),
        "{e}"
    );
    assert_eq!(e.matches("No such file").count(), 1, "said once: {e}");
}

/// What broke: `splashdown check CASE | head -3` printed a panic and a backtrace ("failed
/// printing to stdout: Broken pipe") once `head` had closed the pipe. The reader here closes
/// its end before the binary writes anything; the binary must stop quietly with status 0.
#[test]
fn check_into_a_closed_pipe_ends_quietly() {
    let mut child = splashdown()
        .args(["check", &case_path("hydrostatic_tank_2d.json")])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "stderr: {stderr}");
    assert!(
        out.status.success(),
        "status {:?}, stderr: {stderr}",
        out.status
    );
}
