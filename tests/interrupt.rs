//! Nothing lost on interruption: Ctrl-C (SIGINT) finishes the step, writes the summary and
//! closes the file; a killed process (SIGKILL) leaves a file from which `export` recovers every
//! complete chunk.

use splashdown::io::replay::Recording;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn start_run(out: &Path) -> Child {
    let _ = std::fs::remove_file(out);
    Command::new(env!("CARGO_BIN_EXE_splashdown"))
        .args(["run", "cases/dam_break_2d.json", "--threads", "1", "--out"])
        .arg(out)
        .current_dir(ROOT)
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

fn signal(child: &Child, sig: &str) {
    let ok = Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill {sig} failed");
}

/// Waits until the recording has been flushed past its header (the recorder closes a chunk at
/// least every 2 s of wall time), plus `extra`.
fn wait_for_data(out: &Path, extra: Duration) {
    let t0 = Instant::now();
    while std::fs::metadata(out).map_or(0, |m| m.len()) < 4096 {
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "no data in {}",
            out.display()
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    std::thread::sleep(extra);
}

fn tmp(name: &str) -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join(name)
}

#[test]
fn ctrl_c_finishes_the_step_and_closes_the_recording() {
    let out = tmp("interrupt_sigint.mcap");
    let mut child = start_run(&out);
    wait_for_data(&out, Duration::from_millis(500));
    signal(&child, "-INT");
    let status = child.wait().unwrap();
    assert_eq!(
        status.code(),
        Some(130),
        "an interrupted run exits with 130"
    );
    let rec = Recording::read(&out).unwrap();
    assert_eq!(rec.damage, None, "the file is complete");
    let summary = &rec.metadata["splashdown.summary"];
    assert_eq!(summary["exit_reason"], "interrupted");
    let steps: u64 = summary["steps"].parse().unwrap();
    assert!(steps > 0);
    let probe = rec.history("/probes/right_wall_y010").expect("probe topic");
    assert!(!probe.messages.is_empty());
    // The summary's simulated time is the last step's: no probe sample lies beyond it.
    let t_end: f64 = summary["simulated_time"].parse().unwrap();
    assert!(probe.messages.last().unwrap().0 <= t_end + 1e-9);
    // The summary section (statistics, indexes) is there for indexed readers too.
    let bytes = std::fs::read(&out).unwrap();
    let stats = mcap::Summary::read(&bytes).unwrap().unwrap().stats.unwrap();
    assert_eq!(
        stats.message_count as usize,
        rec.counts.values().sum::<usize>()
    );
}

/// Messages in the complete chunks of a (possibly torn) file, counted chunk by chunk with the
/// mcap crate's record reader: an independent count of what `export` must recover.
fn messages_in_complete_chunks(bytes: &[u8]) -> usize {
    let options = mcap::read::Options::IgnoreEndMagic.into();
    let mut n = 0;
    for record in mcap::read::LinearReader::new_with_options(bytes, options).unwrap() {
        match record {
            Ok(mcap::records::Record::Chunk { header, data }) => {
                let inner = mcap::read::ChunkReader::new(header, &data).unwrap();
                n += inner
                    .filter(|r| matches!(r, Ok(mcap::records::Record::Message { .. })))
                    .count();
            }
            Ok(_) => {}
            Err(_) => break,
        }
    }
    n
}

#[test]
fn a_killed_run_leaves_every_complete_chunk_for_export() {
    let out = tmp("interrupt_sigkill.mcap");
    let mut child = start_run(&out);
    wait_for_data(&out, Duration::from_millis(4500));
    signal(&child, "-KILL");
    child.wait().unwrap();
    let bytes = std::fs::read(&out).unwrap();
    let expected = messages_in_complete_chunks(&bytes);
    assert!(
        expected > 0,
        "at least one chunk was flushed before the kill"
    );

    let rec = Recording::read(&out).unwrap();
    assert!(rec.damage.is_some(), "a killed run's file is incomplete");
    assert_eq!(rec.counts.values().sum::<usize>(), expected);

    let dir = tmp("interrupt_sigkill_csv");
    let _ = std::fs::remove_dir_all(&dir);
    let o = Command::new(env!("CARGO_BIN_EXE_splashdown"))
        .arg("export")
        .arg(&out)
        .arg("--csv")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("incomplete"));
    // Every recovered history message is one CSV row, rows in time order.
    let mut rows = 0;
    for h in &rec.histories {
        let text =
            std::fs::read_to_string(dir.join(splashdown::io::export::file_name(&h.topic))).unwrap();
        let times: Vec<f64> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').next().unwrap().parse().unwrap())
            .collect();
        assert_eq!(times.len(), h.messages.len(), "{}", h.topic);
        assert!(times.windows(2).all(|w| w[1] > w[0]), "{}", h.topic);
        rows += times.len();
    }
    let scene: usize = rec
        .counts
        .iter()
        .filter(|(t, _)| t.starts_with("/scene/"))
        .map(|(_, n)| n)
        .sum();
    assert_eq!(rows + scene, expected);
}
