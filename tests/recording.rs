//! A run's MCAP read back with the mcap crate: probe messages with their JSON fields, the case
//! attachment and the run summary; and a run stopped by a guard still leaves a complete file.

use splashdown::io::record::McapRecorder;
use splashdown::run::{run_case, RunOptions};
use splashdown::{Case, Error};
use std::collections::BTreeMap;
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("splashdown-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

struct Read {
    messages: BTreeMap<String, Vec<serde_json::Value>>,
    log_times: BTreeMap<String, Vec<u64>>,
    summary: BTreeMap<String, String>,
    attachments: Vec<(String, Vec<u8>)>,
}

fn read(path: &PathBuf) -> Read {
    let buf = std::fs::read(path).unwrap();
    let mut messages: BTreeMap<String, Vec<serde_json::Value>> = BTreeMap::new();
    let mut log_times: BTreeMap<String, Vec<u64>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&buf).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().expect("every topic has a schema");
        if m.channel.message_encoding == "protobuf" {
            // Scene topics: Foxglove schema types with their descriptor sets.
            assert_eq!(schema.encoding, "protobuf");
            assert!(schema.name.starts_with("foxglove."), "{}", schema.name);
            assert!(!schema.data.is_empty());
            continue;
        }
        assert_eq!(m.channel.message_encoding, "json");
        assert_eq!(schema.encoding, "jsonschema");
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        messages.entry(m.channel.topic.clone()).or_default().push(v);
        log_times
            .entry(m.channel.topic.clone())
            .or_default()
            .push(m.log_time);
    }
    let summary = mcap::Summary::read(&buf)
        .unwrap()
        .expect("file has a summary section");
    let mut meta = BTreeMap::new();
    for idx in &summary.metadata_indexes {
        let md = mcap::read::metadata(&buf, idx).unwrap();
        if md.name == "splashdown.summary" {
            meta = md.metadata;
        }
    }
    let attachments = summary
        .attachment_indexes
        .iter()
        .map(|idx| {
            let a = mcap::read::attachment(&buf, idx).unwrap();
            (a.name.clone(), a.data.to_vec())
        })
        .collect();
    Read {
        messages,
        log_times,
        summary: meta,
        attachments,
    }
}

#[test]
fn recording_holds_probes_case_and_summary() {
    let text = include_str!("../cases/hydrostatic_tank_2d.json");
    let mut case = Case::from_json(text).unwrap();
    case.output.probe_interval = Some(0.002);
    let out = tmp("hydro.mcap");
    let mut rec = McapRecorder::create(&out).unwrap();
    let opts = RunOptions {
        end_time: Some(0.02),
        ..Default::default()
    };
    let summary = run_case(&case, text, &mut rec, &opts, &mut |_| {}).unwrap();
    assert_eq!(summary.exit_reason, "end_time");
    let r = read(&out);
    assert_eq!(
        r.messages.len(),
        5,
        "one topic per probe, and /energy: {:?}",
        r.messages.keys()
    );
    // Without bodies the energy is sampled with the probes.
    assert_eq!(r.messages["/energy"].len(), 11);
    let y010 = &r.messages["/probes/y010"];
    // Samples at t = 0, 0.002, ..., 0.02: 11 of them (the last step lands on end_time).
    assert_eq!(y010.len(), 11);
    for (m, &lt) in y010.iter().zip(&r.log_times["/probes/y010"]) {
        let t = m["time"].as_f64().unwrap();
        assert_eq!(
            lt,
            (t * 1e9).round() as u64,
            "log_time is simulated time in ns"
        );
        let ns = m["timestamp"]["sec"].as_u64().unwrap() * 1_000_000_000
            + m["timestamp"]["nsec"].as_u64().unwrap();
        assert_eq!(ns, lt);
        assert_eq!(m["position"]["y"].as_f64().unwrap(), 0.1);
        assert_eq!(m["position"]["z"].as_f64().unwrap(), 0.0);
        let p = m["pressure"].as_f64().unwrap();
        assert!((p - 8829.0).abs() < 0.03 * 8829.0, "p = {p}");
    }
    assert_eq!(r.summary["exit_reason"], "end_time");
    assert_eq!(r.summary["fluid_particles"], "1600");
    assert_eq!(r.summary["version"], env!("CARGO_PKG_VERSION"));
    assert!(r.summary["steps"].parse::<u64>().unwrap() > 100);
    let (name, data) = &r.attachments[0];
    assert_eq!(name, "case.json");
    assert_eq!(std::str::from_utf8(data).unwrap(), text);
}

#[test]
fn run_stopped_by_a_guard_still_leaves_a_readable_recording() {
    // A dam break with a sound speed below the flow speed (Mach > 1): the surge compresses the
    // fluid beyond the density band when it hits the far wall.
    let text = include_str!("../cases/hydrostatic_tank_2d.json");
    let mut v: serde_json::Value = serde_json::from_str(text).unwrap();
    v["sph"]["sound_speed"] = serde_json::json!({"rule": "explicit", "value": 5.0});
    v["fluid"]["blocks"][0]["max"] = serde_json::json!([0.4, 1.0]);
    v["output"]["probe_interval"] = 0.001.into();
    let bad = v.to_string();
    let case = Case::from_json(&bad).unwrap();
    let out = tmp("guard.mcap");
    let mut rec = McapRecorder::create(&out).unwrap();
    let err = run_case(&case, &bad, &mut rec, &RunOptions::default(), &mut |_| {}).unwrap_err();
    let msg = err.to_string();
    match &err {
        Error::Guard { step, time, .. } => assert!(*step > 0 && *time > 0.0),
        other => panic!("expected a guard error, got {other}"),
    }
    assert!(
        msg.contains("step") && msg.contains("particle") && msg.contains("density"),
        "{msg}"
    );
    let r = read(&out);
    assert!(
        r.summary["exit_reason"].starts_with("error: run stopped at step"),
        "{:?}",
        r.summary
    );
    assert!(
        r.messages["/probes/y010"].len() > 2,
        "probe samples before the failure are kept"
    );
}
