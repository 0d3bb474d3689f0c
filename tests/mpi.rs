//! One run over several processes (issue 35): `mpiexec -n 2` and `-n 3` (oversubscribed on
//! two cores) give the one-process histories within a round-off bound, and a fault or a
//! Ctrl-C on any rank stops every rank with a readable recording.
//!
//! The MPI binary is built by `tools/mpi/build.sh` (feature `mpi`, its own target directory;
//! it installs Debian's MPICH and libclang when they are missing), so that `cargo test
//! --release` needs no MPI of its own. The one-process reference is the same binary started
//! without `mpiexec` (a world of one, which takes the one-process path).
//!
//! Every run that passes has also passed the run's own census after every redistribution:
//! the ranks hold every particle of the scene once (count, Σ id, Σ id² exact) and the fluid's
//! mass ([`splashdown::sph::simulation::Census`]); a run that lost or doubled a particle stops
//! with an error, which these tests would report.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// Round-off bound: the largest difference of any recorded value from the one-process run's,
/// over the largest magnitude in its file (so a force is compared at the scale of the force).
/// Measured on this machine (2026-12-24): 4.9e-7 (2D dam break to 20 ms, probes, 2 ranks),
/// 4.7e-7 (floating box, 400 steps, wrench, 3 ranks), 1.1e-13 (3D obstacle, 60 steps,
/// energy); the sums over a particle's neighbours add in another order on each rank count and
/// the difference grows with the steps. Bound: twenty times the largest measured.
const BOUND: f64 = 1e-5;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn mpi_binary() -> &'static Path {
    static BIN: OnceLock<PathBuf> = OnceLock::new();
    BIN.get_or_init(|| {
        let o = Command::new(root().join("tools/mpi/build.sh"))
            .output()
            .expect("running tools/mpi/build.sh");
        assert!(
            o.status.success(),
            "tools/mpi/build.sh could not build the MPI binary (it installs libclang-dev, libmpich-dev and mpich with apt-get, which needs root):\n{}",
            String::from_utf8_lossy(&o.stderr)
        );
        PathBuf::from(String::from_utf8_lossy(&o.stdout).trim().lines().last().unwrap())
    })
}

fn scratch(name: &str) -> PathBuf {
    let d = root().join("target/test-mpi").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `splashdown run` on `ranks` processes (None: without mpiexec), one thread each.
fn run(
    ranks: Option<usize>,
    case: &str,
    out: &Path,
    args: &[&str],
    env: &[(&str, &str)],
) -> Output {
    let bin = mpi_binary();
    let mut c = match ranks {
        Some(n) => {
            let mut c = Command::new("mpiexec");
            c.arg("-n").arg(n.to_string()).arg(bin);
            c
        }
        None => Command::new(bin),
    };
    c.arg("run")
        .arg(root().join("cases").join(case))
        .arg("--out")
        .arg(out)
        .args(["--threads", "1"])
        .args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("starting the run")
}

fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Exports a recording's histories to CSV files in `dir`.
fn export(mcap: &Path, dir: &Path) {
    let o = Command::new(env!("CARGO_BIN_EXE_splashdown"))
        .arg("export")
        .arg("--csv")
        .arg(dir)
        .arg(mcap)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "export {}: {}",
        mcap.display(),
        text(&o)
    );
}

fn numbers(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect()
}

/// The largest difference over the largest magnitude, per exported file (times included:
/// the rows must be the same samples).
fn differences(a: &Path, b: &Path) -> Vec<(String, f64)> {
    let mut names: Vec<_> = std::fs::read_dir(a)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert!(!names.is_empty(), "nothing exported from {}", a.display());
    names
        .into_iter()
        .map(|f| {
            let (x, y) = (numbers(&a.join(&f)), numbers(&b.join(&f)));
            assert_eq!(x.len(), y.len(), "{f}: rows");
            let (mut diff, mut scale) = (0.0f64, 0.0f64);
            for (rx, ry) in x.iter().zip(&y) {
                assert_eq!(rx.len(), ry.len(), "{f}: columns");
                for (u, v) in rx.iter().zip(ry).filter(|(u, _)| u.is_finite()) {
                    diff = diff.max((u - v).abs());
                    scale = scale.max(u.abs());
                }
            }
            (f, if scale > 0.0 { diff / scale } else { diff })
        })
        .collect()
}

/// Runs `case` on one process and on 2 ranks with `args`, and on one process and 3 ranks
/// with `three` (oversubscribed, 3 ranks are slow here: a shorter run), and checks every
/// history against the one process's.
fn same_histories(name: &str, case: &str, args: &[&str], three: &[&str]) {
    let dir = scratch(name);
    for (n, args) in [(2, args), (3, three)] {
        let one = dir.join(format!("one{n}.mcap"));
        let o = run(None, case, &one, args, &[]);
        assert!(o.status.success(), "one process: {}", text(&o));
        export(&one, &dir.join(format!("one{n}")));
        let mcap = dir.join(format!("ranks{n}.mcap"));
        let o = run(Some(n), case, &mcap, args, &[]);
        let t = text(&o);
        assert!(o.status.success(), "{n} ranks: {t}");
        assert!(t.contains(&format!("{n} ranks x 1 threads")), "{t}");
        let csv = dir.join(format!("ranks{n}"));
        export(&mcap, &csv);
        for (f, d) in differences(&dir.join(format!("one{n}")), &csv) {
            eprintln!("{name}, {n} ranks, {f}: {d:.2e}");
            assert!(d <= BOUND, "{name}, {n} ranks, {f}: {d:.3e} > {BOUND:e}");
        }
    }
}

#[test]
fn dam_break_2d_on_two_and_three_ranks_gives_the_one_process_histories() {
    same_histories(
        "dam_break_2d",
        "dam_break_2d.json",
        &["--end-time", "0.02"],
        &["--end-time", "0.006"],
    );
}

#[test]
fn a_free_body_on_two_and_three_ranks_gives_the_one_process_histories() {
    same_histories(
        "floating_box_2d",
        "floating_box_2d.json",
        &["--max-steps", "400"],
        &["--max-steps", "150"],
    );
}

#[test]
fn obstacle_3d_on_two_and_three_ranks_gives_the_one_process_histories() {
    same_histories(
        "obstacle_3d",
        "dam_break_3d_obstacle.json",
        &["--max-steps", "60"],
        &["--max-steps", "20"],
    );
}

/// A NaN planted in one particle of rank 1 (of 2) or rank 2 (of 3) stops every rank at the
/// next step with the guards' diagnosis naming that particle's global id and the rank, and
/// rank 0's recording is readable up to it.
#[test]
fn a_nan_on_one_rank_stops_every_rank_with_its_particle_named() {
    let dir = scratch("fault");
    for (n, rank) in [(2, 1), (3, 2)] {
        let mcap = dir.join(format!("ranks{n}.mcap"));
        let plant = format!("5:rank{rank}");
        let o = run(
            Some(n),
            "dam_break_2d.json",
            &mcap,
            &["--max-steps", "50"],
            &[("SPLASHDOWN_FAULT", &plant)],
        );
        let t = text(&o);
        assert!(!o.status.success(), "{t}");
        let id: u32 = t
            .lines()
            .find_map(|l| l.strip_prefix("fault injected: density of particle "))
            .and_then(|l| l.split_whitespace().next())
            .and_then(|x| x.parse().ok())
            .unwrap_or_else(|| panic!("no injection reported:\n{t}"));
        let named = format!("run stopped at step 6, t = 0.000190 s, particle {id} (fluid)");
        assert!(t.contains(&named), "expected «{named}»:\n{t}");
        assert!(t.contains(&format!("(on rank {rank})")), "{t}");
        let csv = dir.join(format!("ranks{n}"));
        export(&mcap, &csv);
        let energy = numbers(&csv.join("energy.csv"));
        assert!(
            !energy.is_empty(),
            "the recording holds the samples before the fault"
        );
    }
}

/// Ctrl-C to mpiexec reaches every rank; they stop after the same step and rank 0 closes a
/// complete recording (its summary says interrupted).
#[test]
fn ctrl_c_under_mpiexec_leaves_a_complete_recording() {
    let dir = scratch("interrupt");
    let mcap = dir.join("ranks2.mcap");
    let child = Command::new("mpiexec")
        .args(["-n", "2"])
        .arg(mpi_binary())
        .arg("run")
        .arg(root().join("cases/dam_break_2d.json"))
        .arg("--out")
        .arg(&mcap)
        .args(["--threads", "1"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Until the run has recorded for a while (the file grows past its header).
    let started = std::time::Instant::now();
    while std::fs::metadata(&mcap).map_or(0, |m| m.len()) < 200_000 {
        assert!(started.elapsed().as_secs() < 120, "the run did not start");
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    let pid = child.id().to_string();
    assert!(Command::new("kill")
        .args(["-INT", &pid])
        .status()
        .unwrap()
        .success());
    let o = child.wait_with_output().unwrap();
    let t = text(&o);
    assert!(t.contains("exit: interrupted"), "{t}");
    let csv = dir.join("csv");
    export(&mcap, &csv);
    let raw = std::fs::read(&mcap).unwrap();
    let summary = String::from_utf8_lossy(&raw);
    assert!(
        summary.contains("\"exit_reason\":\"interrupted\""),
        "summary not written"
    );
    assert!(summary.contains("\"ranks\":2"), "summary names the ranks");
}

/// Stops slurmd and slurmctld when the test ends, passed or not.
struct Slurm {
    conf: String,
}

impl Drop for Slurm {
    fn drop(&mut self) {
        let _ = Command::new(root().join("tools/slurm/stop.sh")).status();
    }
}

/// One case as an MPI job of 2 tasks on the project's single-node Slurm
/// (`tools/slurm/start.sh` installs and starts it; `tools/slurm/mpi_job.sh` is the batch
/// script): its recording equals the one-process run's within the same bound.
#[test]
fn an_mpi_job_of_two_tasks_under_slurm_gives_the_one_process_histories() {
    let o = Command::new(root().join("tools/slurm/start.sh"))
        .output()
        .expect("running tools/slurm/start.sh");
    assert!(
        o.status.success(),
        "tools/slurm/start.sh could not bring up a local Slurm:\n{}",
        text(&o)
    );
    let conf = String::from_utf8_lossy(&o.stdout)
        .lines()
        .find_map(|l| l.strip_prefix("export SLURM_CONF="))
        .expect("start.sh prints SLURM_CONF")
        .to_string();
    let slurm = Slurm { conf };
    let dir = scratch("slurm");
    let one = dir.join("one.mcap");
    let args = ["--max-steps", "400"];
    let o = run(None, "floating_box_2d.json", &one, &args, &[]);
    assert!(o.status.success(), "one process: {}", text(&o));
    export(&one, &dir.join("one"));
    let job = dir.join("job.mcap");
    let log = dir.join("slurm-%j.out");
    let o = Command::new("timeout")
        .args([
            "600",
            "sbatch",
            "--wait",
            "--ntasks",
            "2",
            "--cpus-per-task",
            "1",
        ])
        .arg(format!("--output={}", log.display()))
        .arg(root().join("tools/slurm/mpi_job.sh"))
        .arg(root().join("cases/floating_box_2d.json"))
        .arg(&job)
        .args(args)
        .env("SLURM_CONF", &slurm.conf)
        .env("SPLASHDOWN_MPI_BIN", mpi_binary())
        .output()
        .expect("running sbatch");
    let logs: String = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with("slurm-"))
        .map(|e| std::fs::read_to_string(e.path()).unwrap_or_default())
        .collect();
    assert!(o.status.success(), "sbatch --wait: {}\n{logs}", text(&o));
    assert!(logs.contains("2 ranks x 1 threads"), "{logs}");
    export(&job, &dir.join("job"));
    for (f, d) in differences(&dir.join("one"), &dir.join("job")) {
        eprintln!("slurm job, {f}: {d:.2e}");
        assert!(d <= BOUND, "slurm job, {f}: {d:.3e} > {BOUND:e}");
    }
}
