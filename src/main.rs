//! The `splashdown` command line: run, check, schema, export, compare and plot.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use splashdown::config::{self, size, Case};
use splashdown::io::record::McapRecorder;
use splashdown::io::replay::Recording;
use splashdown::post::compare::{self, Comparison};
use splashdown::run::{self, Progress, RunOptions};
use splashdown::setup::SetupOptions;
use splashdown::Simulation;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `println!` to stdout that returns the write's error instead of panicking, so that
/// `splashdown check case.json | head` ends quietly when `head` closes the pipe (std's macro
/// panics on EPIPE); `main` exits 0 on a broken pipe.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout(), $($arg)*)
    }};
}

/// `print!` as [`outln!`].
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        write!(std::io::stdout(), $($arg)*)
    }};
}

mod sweep_cli;

#[derive(Parser)]
#[command(name = "splashdown", version, about = "SPH water-entry simulator")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a case and record it to MCAP.
    Run {
        /// Case file (JSON).
        case: PathBuf,
        /// Output recording; default `<case name>.mcap` in the current directory.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Stop after this many steps.
        #[arg(long)]
        max_steps: Option<u64>,
        /// Stop at this simulated time (s) instead of the case's end_time.
        #[arg(long)]
        end_time: Option<f64>,
        /// Refuse a case whose initial state needs more memory than this (bytes, or with a
        /// suffix: 512M, 8G); default the machine's available memory.
        #[arg(long, value_parser = size::parse_bytes)]
        max_memory: Option<u64>,
        /// Change the case: a JSON pointer and a JSON value (repeatable).
        #[arg(long = "set", value_name = "POINTER=VALUE")]
        set: Vec<String>,
    },
    /// Validate a case and print what a run of it will cost.
    Check {
        case: PathBuf,
        #[arg(long)]
        threads: Option<usize>,
        /// Refuse a case whose initial state needs more memory than this (bytes, or with a
        /// suffix: 512M, 8G); default the machine's available memory.
        #[arg(long, value_parser = size::parse_bytes)]
        max_memory: Option<u64>,
        /// Change the case: a JSON pointer and a JSON value (repeatable).
        #[arg(long = "set", value_name = "POINTER=VALUE")]
        set: Vec<String>,
        /// Size a run shared among this many MPI ranks (`mpiexec -n N`): each rank's
        /// particles, halo and memory, and the bytes exchanged a step.
        #[arg(long)]
        ranks: Option<usize>,
    },
    /// Print the JSON Schema of the case format (of the sweep file format with --sweep).
    Schema {
        #[arg(long)]
        sweep: bool,
    },
    /// Run a case at every point of a sweep file (or `sweep collect DIR`).
    Sweep(SweepArgs),
    /// Speed against error from a sweep's results: figures and tables.
    Report {
        /// The sweep's output directory.
        dir: PathBuf,
        /// Where to write report.md and the figures (default DIR/report).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Write every history topic of a recording as CSV (also from a run that was killed).
    Export {
        recording: PathBuf,
        /// Directory for the CSV files (one per topic).
        #[arg(long)]
        csv: PathBuf,
    },
    /// Error metrics of a run against a shipped reference curve.
    Compare {
        #[command(flatten)]
        against: Against,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Draw a run's force (and velocity) beside a shipped reference curve, as PNG.
    Plot {
        #[command(flatten)]
        against: Against,
        /// Another recording of the same scene (repeatable; e.g. the 2D section beside the 3D
        /// rig, or a second resolution): its run curves are drawn too, labelled with its case
        /// name; the metrics printed are the first recording's.
        #[arg(long)]
        also: Vec<PathBuf>,
        /// Output PNG.
        #[arg(long)]
        out: PathBuf,
    },
}

/// A recording and the reference to hold it against.
#[derive(clap::Args)]
struct Against {
    /// The recording (not needed with `--reference list`).
    recording: Option<PathBuf>,
    /// Reference name (`--reference list` lists them).
    #[arg(long)]
    reference: String,
    /// Body to compare (default: the first).
    #[arg(long)]
    body: Option<String>,
}

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct SweepArgs {
    #[command(subcommand)]
    action: Option<SweepAction>,
    /// Sweep file (JSON; `splashdown schema --sweep` prints its schema).
    #[arg(required = true)]
    file: Option<PathBuf>,
    /// Output directory (default: the sweep's name, in the current directory).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Points run at the same time.
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Worker threads of each point (default: the cores shared among the jobs).
    #[arg(long)]
    threads_per_job: Option<usize>,
    /// List the points with check's cost estimate; run nothing.
    #[arg(long)]
    dry_run: bool,
    /// `--emit slurm DIR`: write the points and an sbatch job-array script instead of running.
    #[arg(long, num_args = 2, value_names = ["KIND", "DIR"])]
    emit: Option<Vec<String>>,
}

#[derive(Subcommand)]
enum SweepAction {
    /// Build results.csv and results.json from whatever points have finished.
    Collect { dir: PathBuf },
    /// Run one point directory (what a Slurm array task does).
    #[command(hide = true)]
    Point {
        dir: PathBuf,
        #[arg(long)]
        threads: usize,
    },
}

/// An error another process reports (the ranks of an MPI run other than 0): exit 1 quietly.
#[derive(Debug)]
struct QuietExit;

impl std::fmt::Display for QuietExit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("reported by rank 0")
    }
}

impl std::error::Error for QuietExit {}

fn main() {
    if let Err(e) = real_main() {
        if e.downcast_ref::<QuietExit>().is_some() {
            std::process::exit(1);
        }
        let closed = e.chain().any(|c| {
            c.downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
        });
        if closed {
            // Whoever read our output has stopped reading (a pager, `head`): not an error.
            std::process::exit(0);
        }
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn real_main() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            case,
            out,
            threads,
            max_steps,
            end_time,
            max_memory,
            set,
        } => {
            // Ctrl-C (or SIGTERM) asks the run to stop after the current step; it then writes
            // the summary and closes the recording. A second Ctrl-C exits at once.
            let stop = sweep_cli::interrupt_flag(
                "interrupt: finishing the step and closing the recording",
            )?;
            // Under mpiexec (built with the `mpi` feature) every process runs a share of
            // the scene; MPI is finalised when `comm` drops, after the run.
            let comm = communicator();
            let shared = comm.as_ref().is_some_and(|c| c.size() > 1);
            if let Some(c) = comm.clone().filter(|_| shared) {
                // A panic on one rank would leave the others waiting in a collective: report
                // it, then stop every process of the run.
                let report = std::panic::take_hook();
                std::panic::set_hook(Box::new(move |info| {
                    report(info);
                    c.abort(101);
                }));
            }
            let root = comm.as_ref().is_none_or(|c| c.rank() == 0);
            let interrupted = run(
                &case,
                &set,
                out,
                RunOptions {
                    max_steps,
                    end_time,
                    stop: Some(stop),
                    threads,
                    setup: SetupOptions { max_memory },
                    comm: comm.clone(),
                },
            );
            if !shared {
                drop(comm);
                if interrupted? {
                    // The recording is complete and closed; the exit code still says the
                    // run was cut short.
                    std::process::exit(130);
                }
                return Ok(());
            }
            // Shared among ranks: rank 0 reports before MPI is finalised (mpiexec stops
            // every process once one exits with a non-zero code), and the panic hook's
            // handle goes first, so that dropping `comm` finalises MPI.
            let code = match &interrupted {
                Ok(false) => 0,
                Ok(true) => 130,
                Err(e) => {
                    if root && e.downcast_ref::<QuietExit>().is_none() {
                        eprintln!("error: {e:#}");
                    }
                    1
                }
            };
            drop(std::panic::take_hook());
            drop(comm);
            std::process::exit(code)
        }
        Command::Export { recording, csv } => export(&recording, &csv),
        Command::Compare { against, json } => {
            let c = comparison(&against)?;
            if json {
                outln!("{}", serde_json::to_string_pretty(&c)?)?;
            } else {
                out!("{c}")?;
            }
            Ok(())
        }
        Command::Plot { against, also, out } => {
            let mut c = comparison(&against)?;
            for path in also {
                let other = comparison(&Against {
                    recording: Some(path),
                    reference: against.reference.clone(),
                    body: against.body.clone(),
                })?;
                c.overlay(&other);
            }
            splashdown::post::plot::plot(&c, &out)?;
            out!("{c}")?;
            eprintln!("figure written to {}", out.display());
            Ok(())
        }
        Command::Check {
            case,
            threads,
            max_memory,
            set,
            ranks,
        } => {
            set_threads(threads)?;
            check(&case, &set, &SetupOptions { max_memory }, ranks)
        }
        Command::Schema { sweep } => {
            let s = if sweep {
                splashdown::sweep::schema()
            } else {
                config::schema()
            };
            outln!("{}", serde_json::to_string_pretty(&s)?)?;
            Ok(())
        }
        Command::Sweep(args) => sweep_cli::sweep(args),
        Command::Report { dir, out } => {
            let out = out.unwrap_or_else(|| dir.join("report"));
            let r = splashdown::sweep::report::report(&dir, &out)?;
            out!("{}", r.markdown)?;
            eprintln!("report written to {}", out.join("report.md").display());
            Ok(())
        }
    }
}

fn read_recording(path: &Path) -> Result<Recording> {
    let rec = Recording::read(path)?;
    if let Some(d) = &rec.damage {
        eprintln!(
            "warning: {} is incomplete ({d}); using every complete chunk",
            path.display()
        );
    }
    Ok(rec)
}

fn export(path: &Path, dir: &Path) -> Result<()> {
    let rec = read_recording(path)?;
    let written = splashdown::io::export::export_csv(&rec, dir)?;
    if written.is_empty() {
        anyhow::bail!("{} holds no history topics", path.display());
    }
    for (file, rows) in written {
        outln!("{} ({rows} rows)", file.display())?;
    }
    Ok(())
}

fn comparison(a: &Against) -> Result<Comparison> {
    let (path, reference, body) = (&a.recording, a.reference.as_str(), a.body.as_deref());
    if reference == "list" {
        for (name, what) in compare::REFERENCES {
            outln!("{name:<24} {what}")?;
        }
        std::process::exit(0);
    }
    let Some(path) = path else {
        anyhow::bail!(
            "give the recording to compare with {reference} (only `--reference list` needs none)"
        );
    };
    let rec = read_recording(path)?;
    compare::compare(&rec, reference, body)
        .with_context(|| format!("comparing {} with {reference}", path.display()))
}

fn set_threads(threads: Option<usize>) -> Result<()> {
    if let Some(n) = threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .context("setting --threads")?;
    }
    Ok(())
}

fn load(path: &Path, sets: &[String]) -> Result<(Case, String)> {
    let mut text = std::fs::read_to_string(path)
        .with_context(|| format!("reading case file {}", path.display()))?;
    if !sets.is_empty() {
        use splashdown::sweep::set;
        let mut doc: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| anyhow::anyhow!("case file {}: {e}", path.display()))?;
        for s in sets {
            let (p, v) = set::parse(s)?;
            set::apply(&mut doc, &p, v)?;
        }
        text = serde_json::to_string_pretty(&doc)?;
    }
    let dir = path.parent().unwrap_or(Path::new(""));
    let case = Case::from_json_in(&text, dir).map_err(|e| {
        let with = if sets.is_empty() {
            String::new()
        } else {
            format!(" with --set {}", sets.join(" --set "))
        };
        anyhow::anyhow!("case file {}{with}: {e}", path.display())
    })?;
    Ok((case, text))
}

/// The processes this run is shared among: MPI's world when built with the `mpi` feature
/// (a world of one without `mpiexec`), else None (this process alone).
fn communicator() -> Option<std::sync::Arc<dyn splashdown::parallel::Comm + Send + Sync>> {
    #[cfg(feature = "mpi")]
    {
        splashdown::parallel::mpi::MpiComm::init()
            .map(|c| std::sync::Arc::new(c) as std::sync::Arc<_>)
    }
    #[cfg(not(feature = "mpi"))]
    {
        None
    }
}

/// Runs a case; returns whether it was interrupted. In a run of several processes rank 0
/// records and reports, the others only compute.
fn run(path: &Path, sets: &[String], out: Option<PathBuf>, opts: RunOptions) -> Result<bool> {
    let root = opts.comm.as_ref().is_none_or(|c| c.rank() == 0);
    let (case, text) = load(path, sets)?;
    for m in case.lattice_moves.iter().filter(|_| root) {
        eprintln!("note: {m}");
    }
    // Refused before the recording is created, as `check` would.
    case.check_size(opts.setup.memory_limit())
        .map_err(|e| anyhow::anyhow!("case file {}: {e}", path.display()))?;
    let out = out.unwrap_or_else(|| PathBuf::from(format!("{}.mcap", case.name)));
    let mut recorder: Box<dyn splashdown::io::record::Recorder> = if root {
        Box::new(McapRecorder::create(&out)?)
    } else {
        Box::new(splashdown::io::record::NullRecorder::default())
    };
    let end = opts.end_time.unwrap_or(case.end_time);
    let terminal = root && std::io::stderr().is_terminal();
    let bar = terminal.then(|| {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {msg} ETA {eta}").expect("template"),
        );
        b
    });
    let mut last_line = Instant::now();
    let mut last_step = 0u64;
    let mut last_wall = 0.0f64;
    let mut report = |p: &Progress| {
        let wall = p.wall.as_secs_f64();
        let rate = if wall > last_wall {
            (p.step - last_step) as f64 / (wall - last_wall)
        } else {
            0.0
        };
        let msg = format!(
            "t = {:.5} / {:.5} s, step {}, dt {:.2e} s, {:.0} steps/s ({}, {} threads)",
            p.time, p.end_time, p.step, p.dt, rate, p.simd, p.threads
        );
        match &bar {
            Some(b) => {
                b.set_position((1000.0 * p.time / p.end_time) as u64);
                b.set_message(msg);
            }
            None => {
                if root && last_line.elapsed().as_secs_f64() >= 5.0 {
                    let eta = if p.time > 0.0 {
                        wall * (p.end_time - p.time) / p.time
                    } else {
                        f64::NAN
                    };
                    eprintln!("{msg}, ETA {eta:.0} s");
                    last_line = Instant::now();
                }
            }
        }
        last_step = p.step;
        last_wall = wall;
    };
    if root {
        eprintln!("running {} to t = {end} s -> {}", case.name, out.display());
    }
    let result = run::run_case(&case, &text, recorder.as_mut(), &opts, &mut report);
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    if !root {
        // Rank 0 reports the run's end, a fault found on any rank included.
        let summary = result.map_err(|_| anyhow::Error::new(QuietExit))?;
        return Ok(summary.exit_reason == "interrupted");
    }
    let summary = result.with_context(|| format!("recording kept in {}", out.display()))?;
    if summary.ranks > 1 {
        eprintln!(
            "{} ranks x {} threads, load imbalance {:.3}, {:.0} halo bytes a step, {} redistributions, {} rebalances",
            summary.ranks,
            summary.threads,
            summary.load_imbalance,
            summary.halo_bytes_per_step,
            summary.redistributions,
            summary.rebalances
        );
    }
    eprintln!(
        "{}: {} steps to t = {:.5} s in {:.1} s ({:.3} M particle-steps/s, {}, {} threads), exit: {}",
        summary.case,
        summary.steps,
        summary.simulated_time,
        summary.wall_time_s,
        (summary.fluid_particles + summary.boundary_particles) as f64 * summary.steps as f64
            / summary.wall_time_s
            / 1e6,
        summary.simd,
        summary.threads,
        summary.exit_reason
    );
    eprintln!("time: {}", summary.time_split_line());
    Ok(summary.exit_reason == "interrupted")
}

fn check(path: &Path, sets: &[String], setup: &SetupOptions, ranks: Option<usize>) -> Result<()> {
    let (case, _) = load(path, sets)?;
    // Sized from the geometry before anything is built: a case too large for the machine is
    // refused here, naming the field that makes it large.
    let limit = setup.memory_limit();
    let estimate = case
        .check_size(limit)
        .map_err(|e| anyhow::anyhow!("case file {}: {e}", path.display()))?;
    match case.dim() {
        2 => check_dim::<2>(&case, setup, &estimate, limit, ranks),
        _ => check_dim::<3>(&case, setup, &estimate, limit, ranks),
    }
}

/// `check --ranks N`: how N ranks would share the scene, and a refusal when a rank cannot
/// hold its share in `limit` bytes.
fn check_ranks<const D: usize>(sim: &Simulation<D>, n: usize, limit: u64) -> Result<()> {
    let (slabs, shares) = sim.rank_shares(n);
    let per = Simulation::<D>::bytes_per_particle();
    let axis = ["x", "y", "z"][slabs.axis];
    let cuts: Vec<String> = slabs.cuts[1..n].iter().map(|c| format!("{c:.4}")).collect();
    outln!(
        "ranks           {n}: slabs along {axis} cut at {} m, halo {:.4} m",
        cuts.join(", "),
        slabs.halo
    )?;
    let mut sent = 0;
    for (q, s) in shares.iter().enumerate() {
        sent += s.sent_bytes;
        outln!(
            "  rank {q:<3}      {} own, {} halo, ~{:.1} MiB, sends {:.1} kB a step",
            s.owned,
            s.held - s.owned,
            (s.held * per) as f64 / (1 << 20) as f64,
            s.sent_bytes as f64 / 1e3
        )?;
    }
    let whole = sim.particles.len() * per;
    outln!(
        "  exchanged     {:.1} kB a step (halo refresh; more at a redistribution); every rank first builds the whole scene (~{:.1} MiB), then keeps its share",
        sent as f64 / 1e3,
        whole as f64 / (1 << 20) as f64
    )?;
    if let Some((q, s)) = shares
        .iter()
        .enumerate()
        .find(|(_, s)| (s.held * per) as u64 > limit)
    {
        anyhow::bail!(
            "ranks: rank {q} would hold {} particles (~{}), more than the limit {}; take more ranks or a coarser particle_spacing",
            s.held,
            size::human_bytes((s.held * per) as f64),
            size::human_bytes(limit as f64)
        );
    }
    Ok(())
}

/// The pair scheme and the optional terms a case switches on, in one line for `check`.
fn pair_terms(sph: &splashdown::config::SphSpec) -> String {
    use splashdown::sph::physics::density_diffusion::DensityDiffusion as Dd;
    let mut t = Vec::new();
    match &sph.riemann {
        Some(r) => t.push(match r.limiter {
            Some(eta) => format!("Riemann solver (limiter η = {eta})"),
            None => "Riemann solver (no limiter)".into(),
        }),
        None => {
            t.push(format!("Monaghan viscosity α = {}", sph.viscosity_alpha));
            if sph.viscosity_beta != 0.0 {
                t.push(format!("β = {}", sph.viscosity_beta));
            }
        }
    }
    match sph.density_diffusion {
        Dd::None => {}
        Dd::MolteniColagrossi { delta } => t.push(format!("Molteni–Colagrossi δ = {delta}")),
        Dd::Fourtakas { delta } => t.push(format!("Fourtakas δ = {delta}")),
        Dd::Antuono { delta } => t.push(format!("Antuono δ-SPH δ = {delta}")),
    }
    if sph.shifting.is_some() {
        t.push("δ⁺ shifting of all fluid".into());
    }
    if let Some(eps) = sph.xsph_epsilon {
        t.push(format!("XSPH ε = {eps}"));
    }
    if let Some(n) = sph.shepard_every {
        t.push(format!("Shepard every {n} steps"));
    }
    if sph.thermal_energy {
        t.push("thermal energy".into());
    }
    t.push(format!("{:?} walls", sph.wall_model).to_lowercase());
    t.join(", ")
}

fn check_dim<const D: usize>(
    case: &Case,
    setup: &SetupOptions,
    estimate: &size::SizeEstimate,
    limit: u64,
    ranks: Option<usize>,
) -> Result<()> {
    let mut sim = Simulation::<D>::from_case_with(case, setup)?;
    if ranks.is_some_and(|n| n > 1) {
        sim.check_decomposable()?;
    }
    let params = sim.params.clone();
    let p = &params;
    let fluid = sim.particles.fluid_count();
    let total = sim.particles.len();
    outln!("case            {} ({}D)", case.name, D)?;
    outln!(
        "particles       {fluid} fluid, {} boundary, {total} total",
        total - fluid
    )?;
    if let Some(r) = &p.refinement {
        let per_level: Vec<String> = (0..=r.max_level)
            .map(|l| {
                let n = sim.particles.level.iter().filter(|&&x| x == l).count();
                format!("{n} at dp {:.3} mm", 1e3 * r.spacing(l))
            })
            .collect();
        outln!("per level       {}", per_level.join(", "))?;
        if r.regions.iter().any(|g| {
            matches!(
                g.place,
                splashdown::sph::refinement::Place::AroundBody { .. }
            )
        }) {
            outln!(
                "                (at the start; a region around a moving body splits the fluid it reaches, so the count grows)"
            )?;
        }
    }
    outln!(
        "spacing         dp = {} m, h = {:.5} m (h/dp = {:.3}), kernel {:?}",
        p.dp,
        p.h,
        p.h / p.dp,
        p.kernel
    )?;
    if p.gradient_scale != 1.0 {
        outln!(
            "gradient        ∇W × {:.5} (lattice correction: the kernel's second moment on the lattice is {:.5})",
            p.gradient_scale,
            1.0 / p.gradient_scale
        )?;
    }
    outln!("pair terms      {}", pair_terms(&case.sph))?;
    let ss = &p.sound_speed;
    outln!("sound speed     c0 = {:.3} m/s  [{}]", ss.c0, ss.rule)?;
    outln!(
        "Mach number     {:.4} (reference speed {:.3} m/s / c0)",
        ss.v_ref / ss.c0,
        ss.v_ref
    )?;
    // Estimated dt: the fixed one, or the smaller of the acoustic criterion (with the
    // reference speed as the flow speed) and the gravity criterion.
    // The finest particles set it.
    let h = p.h_min;
    let dt_est = p.fixed_dt.unwrap_or_else(|| {
        (p.cfl * h / (ss.c0 + ss.v_ref)).min(p.cfl * (h / p.gravity.norm().max(1e-9)).sqrt())
    });
    let steps = (case.end_time / dt_est).ceil();
    outln!(
        "time step       ~{dt_est:.3e} s (CFL {}), ~{steps:.0} steps to t = {} s",
        p.cfl,
        case.end_time
    )?;
    let mem = total * Simulation::<D>::bytes_per_particle();
    outln!(
        "memory          ~{:.1} MiB (estimated from the geometry {}, limit {})",
        mem as f64 / (1 << 20) as f64,
        size::human_bytes(estimate.bytes),
        size::human_bytes(limit as f64)
    )?;
    if let Some(n) = ranks.filter(|&n| n > 1) {
        check_ranks(&sim, n, limit)?;
    }
    // Wall time from a short timed run of this very case.
    let n = 10u64;
    let t0 = Instant::now();
    for _ in 0..n {
        sim.step()?;
    }
    let per_step = t0.elapsed().as_secs_f64() / n as f64;
    outln!(
        "wall time       ~{:.0} s ({:.2} ms/step measured over {n} steps, {} threads)",
        per_step * steps,
        per_step * 1e3,
        rayon::current_num_threads()
    )?;
    let simd = sim.params.simd;
    outln!(
        "simd            {simd} ({} f32 lanes in the pair loop; {}{})",
        simd.lanes(),
        match std::env::var(splashdown::sph::lanes::SIMD_ENV) {
            Ok(v) if !v.trim().is_empty() =>
                format!("forced by {}", splashdown::sph::lanes::SIMD_ENV),
            _ => "the widest this CPU has".to_string(),
        },
        if simd == splashdown::sph::lanes::SimdPath::Avx2 {
            ", bit-identical to portable"
        } else if simd == splashdown::sph::lanes::SimdPath::Avx512 {
            ", within round-off of portable"
        } else {
            ""
        }
    )?;
    if let Some(proposal) = case.refinement_proposal() {
        outln!("refinement      proposed: {proposal}")?;
    }
    for m in &case.lattice_moves {
        outln!("lattice         {m}")?;
    }
    let mut warnings = Vec::new();
    if ss.v_ref / ss.c0 > 0.1 {
        warnings.push(format!(
            "Mach {:.3} > 0.1: density errors will exceed 1 % (seed eq. 6-24)",
            ss.v_ref / ss.c0
        ));
    }
    warnings.extend(case.acoustic_clearance_warnings());
    warnings.extend(case.model_limit_warnings());
    if case.probes.is_empty() && case.bodies.is_empty() {
        warnings.push("no probes: the recording will hold no pressure history".to_string());
    }
    for w in &warnings {
        outln!("warning: {w}")?;
    }
    Ok(())
}
