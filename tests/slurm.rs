//! A sweep as a Slurm job array on a real single-node Slurm (tools/slurm/start.sh installs and
//! starts it: Debian's slurm-wlm and munge, loopback only): emit, sbatch, collect, and the
//! rows equal a local run's (all but the timings).

mod sweep_common;

use std::path::Path;
use std::process::Command;
use sweep_common::*;

/// Stops slurmd and slurmctld when the test ends, passed or not.
struct Slurm {
    conf: String,
}

impl Drop for Slurm {
    fn drop(&mut self) {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let _ = Command::new(root.join("tools/slurm/stop.sh")).status();
    }
}

fn start_slurm() -> Slurm {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let o = Command::new(root.join("tools/slurm/start.sh"))
        .output()
        .expect("running tools/slurm/start.sh");
    let t = text(&o);
    assert!(
        o.status.success(),
        "tools/slurm/start.sh could not bring up a local Slurm (it installs slurm-wlm and munge with apt-get, which needs root):\n{t}"
    );
    let conf = String::from_utf8_lossy(&o.stdout)
        .lines()
        .find_map(|l| l.strip_prefix("export SLURM_CONF="))
        .unwrap_or_else(|| panic!("start.sh printed no SLURM_CONF:\n{t}"))
        .to_string();
    Slurm { conf }
}

#[test]
fn a_slurm_job_array_gives_the_rows_of_a_local_run() {
    let slurm = start_slurm();
    let dir = scratch("slurm_sweep");
    let sweep = small_sweep(&dir);
    let s = sweep.to_str().unwrap();
    let local = dir.join("local");
    let o = splashdown(&[
        "sweep",
        s,
        "--out",
        local.to_str().unwrap(),
        "--jobs",
        "2",
        "--threads-per-job",
        "1",
    ]);
    assert!(o.status.success(), "{}", text(&o));

    let array = dir.join("array");
    let o = splashdown(&[
        "sweep",
        s,
        "--emit",
        "slurm",
        array.to_str().unwrap(),
        "--threads-per-job",
        "1",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let script = array.join("sweep.sbatch");
    let body = std::fs::read_to_string(&script).unwrap();
    assert!(body.contains("#SBATCH --array=0-2"), "{body}");
    assert!(body.contains("#SBATCH --cpus-per-task=1"), "{body}");
    // Nothing has run yet: collect gives pending rows.
    let o = splashdown(&["sweep", "collect", array.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(rows(&array).values().all(|r| r["status"] == "pending"));

    let o = Command::new("timeout")
        .args(["600", "sbatch", "--wait"])
        .arg(&script)
        .env("SLURM_CONF", &slurm.conf)
        .output()
        .expect("running sbatch");
    let logs: String = std::fs::read_dir(array.join("runs"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with("slurm-"))
        .map(|e| std::fs::read_to_string(e.path()).unwrap_or_default())
        .collect();
    assert!(o.status.success(), "sbatch --wait: {}\n{logs}", text(&o));
    let o = splashdown(&["sweep", "collect", array.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let (a, l) = (rows(&array), rows(&local));
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        l.keys().collect::<Vec<_>>(),
        "the same points"
    );
    for (id, row) in &l {
        assert_eq!(timeless(&a[id]), timeless(row), "point {id}\n{logs}");
    }
    assert_eq!(a.values().filter(|r| r["status"] == "ok").count(), 2);
    assert_eq!(a.values().filter(|r| r["status"] == "failed").count(), 1);
}
