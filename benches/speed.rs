//! Speed figures, one `figure` line per benchmark: particles, steps, wall time, particle-steps/s,
//! pair interactions/s, bytes per particle, SIMD path and threads. `cargo bench --bench speed`
//! runs them all; `tools/bench_speed.sh` runs them beside the build of an older commit.
//!
//! Benchmarks (name them after `--` to run only some):
//! - `dam_break_2d`: `cases/dam_break_2d.json` to 0.1 s (20,000 fluid particles, the peer's
//!   CaseDambreakVal2D);
//! - `dam_break_3d_obstacle`: `cases/dam_break_3d_obstacle.json` to 0.05 s (DualSPHysics'
//!   CaseDambreak geometry, 263,659 particles);
//! - `wedge30_half`: `cases/wedge30_constant_speed_2d.json`, the 30° wedge half scene, to its end;
//! - `threads`: the 2D dam break on 1 and on 2 threads;
//! - `options`: the 30° damped half scene with each density diffusion (Fourtakas, the default
//!   of the slamming cases; Antuono; Molteni–Colagrossi; none), with Monaghan's quadratic
//!   viscosity β = 2 and with Riemann-solver SPH instead of α and diffusion, and the cost of
//!   each against Fourtakas alone;
//! - `scaling`: the 2D dam break geometry at N ≈ 10⁴, 10⁵ and 10⁶ fluid particles, 20 timed
//!   steps each after 5 untimed, as the cost per particle-step (linear cost: a flat line).
//!
//! Also `--case FILE [--end-time T] [--threads N]` for one case. Wall time covers `step` only
//! (no setup, no recording). A pair interaction is one ordered pair (i, j ≠ i) within the
//! kernel support, counted every 50 steps outside the timed region and integrated over steps;
//! "evaluated" counts every pass of the pair loop (two a step for the symplectic integrator).
//! Bytes per particle are the simulation's buffers (`Simulation::heap_bytes`) over particles;
//! with `SPLASHDOWN_BYTES=1` each benchmark also prints them by buffer.

use splashdown::sph::integrator::Integrator;
use splashdown::{Case, Simulation};
use std::path::Path;
use std::time::Instant;

/// What one benchmark measured.
struct Figure {
    name: String,
    particles: usize,
    steps: u64,
    wall: f64,
    pair_steps: u64,
    passes: f64,
    bytes: usize,
    simd: &'static str,
    threads: usize,
    /// Sorts by cell in the timed steps.
    sorts: u64,
}

impl Figure {
    fn print(&self) {
        let ps = self.particles as f64 * self.steps as f64 / self.wall;
        println!(
            "figure {:<24} particles {:>8}  steps {:>5}  wall {:>8.3} s  {:>7.3} M particle-steps/s  \
             {:>6.1} M pair interactions/s ({:.1} M evaluated)  {:>4} bytes/particle  simd {}  threads {}  sorts {}",
            self.name,
            self.particles,
            self.steps,
            self.wall,
            ps / 1e6,
            self.pair_steps as f64 / self.wall / 1e6,
            self.passes * self.pair_steps as f64 / self.wall / 1e6,
            self.bytes / self.particles.max(1),
            self.simd,
            self.threads,
            self.sorts
        );
    }
}

/// Runs `case` to `end` (or `max_steps` after `warmup` untimed steps) on the current pool.
fn measure<const D: usize>(
    name: &str,
    case: &Case,
    end: f64,
    warmup: u64,
    max_steps: Option<u64>,
) -> Figure {
    let mut sim = Simulation::<D>::from_case(case).unwrap_or_else(|e| panic!("{name}: {e}"));
    for _ in 0..warmup {
        sim.step().unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    let first = sim.step_count;
    let (mut pair_steps, mut wall) = (0u64, 0.0f64);
    sim.refresh_cells();
    let sorts = sim.sorts;
    let mut pairs = sim.count_pairs();
    let done = |sim: &Simulation<D>| {
        sim.time >= end || max_steps.is_some_and(|m| sim.step_count - first >= m)
    };
    while !done(&sim) {
        let t0 = Instant::now();
        for _ in 0..50 {
            if done(&sim) {
                break;
            }
            sim.step().unwrap_or_else(|e| panic!("{name}: {e}"));
            pair_steps += pairs;
        }
        wall += t0.elapsed().as_secs_f64();
        pairs = sim.count_pairs();
    }
    if std::env::var_os("SPLASHDOWN_BYTES").is_some() {
        let n = sim.particles.len().max(1);
        for (what, bytes) in sim.heap_breakdown() {
            println!(
                "bytes {name}: {what:<22} {:>6.1} per particle",
                bytes as f64 / n as f64
            );
        }
    }
    Figure {
        name: name.to_string(),
        particles: sim.particles.len(),
        steps: sim.step_count - first,
        wall,
        pair_steps,
        passes: match sim.params.integrator {
            Integrator::Symplectic => 2.0,
            Integrator::Leapfrog => 1.0,
        },
        bytes: sim.heap_bytes(),
        simd: sim.params.simd.name(),
        threads: rayon::current_num_threads(),
        sorts: sim.sorts - sorts,
    }
}

fn run_case(name: &str, case: &Case, end: f64, warmup: u64, max_steps: Option<u64>) -> Figure {
    match case.dim() {
        2 => measure::<2>(name, case, end, warmup, max_steps),
        _ => measure::<3>(name, case, end, warmup, max_steps),
    }
}

fn shipped(file: &str) -> Case {
    let path = format!("{}/cases/{file}", env!("CARGO_MANIFEST_DIR"));
    Case::load(Path::new(&path)).unwrap_or_else(|e| panic!("{e}"))
}

/// Runs `f` on a pool of `n` threads (all cores when None).
fn on_threads<T: Send>(n: Option<usize>, f: impl FnOnce() -> T + Send) -> T {
    match n {
        None => f(),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .expect("thread pool")
            .install(f),
    }
}

/// The 2D dam break geometry (1 m × 2 m column in a 4 m × 3 m tank) at dp = 1/k m.
fn dam_break_at(k: u32) -> Case {
    let mut case = shipped("dam_break_2d.json");
    case.particle_spacing = 1.0 / k as f64;
    case.name = format!("dam_break_2d_dp1/{k}");
    case
}

fn main() {
    let mut args = std::env::args().skip(1);
    let (mut names, mut case_path, mut end_time, mut threads) = (Vec::new(), None, None, None);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--case" => case_path = Some(args.next().expect("--case FILE")),
            "--end-time" => {
                end_time = Some(
                    args.next()
                        .expect("--end-time T")
                        .parse::<f64>()
                        .expect("T"),
                )
            }
            "--threads" => {
                threads = Some(
                    args.next()
                        .expect("--threads N")
                        .parse::<usize>()
                        .expect("N"),
                )
            }
            "--bench" => {} // cargo bench passes it
            s if !s.starts_with('-') => names.push(s.to_string()),
            _ => {}
        }
    }
    if let Some(path) = case_path {
        let case = Case::load(Path::new(&path)).unwrap_or_else(|e| panic!("{e}"));
        let end = end_time.unwrap_or(case.end_time);
        on_threads(threads, || run_case(&case.name, &case, end, 0, None)).print();
        return;
    }
    let all = [
        "dam_break_2d",
        "dam_break_3d_obstacle",
        "wedge30_half",
        "threads",
        "scaling",
        "options",
    ];
    if names.is_empty() {
        names = all.iter().map(|s| s.to_string()).collect();
    }
    for name in &names {
        match name.as_str() {
            "dam_break_2d" | "dam_break_3d_obstacle" | "wedge30_half" => {
                let file = match name.as_str() {
                    "wedge30_half" => "wedge30_constant_speed_2d.json".to_string(),
                    _ => format!("{name}.json"),
                };
                let case = shipped(&file);
                let end = end_time.unwrap_or(case.end_time);
                on_threads(threads, || run_case(name, &case, end, 0, None)).print();
            }
            "threads" => {
                let case = shipped("dam_break_2d.json");
                let end = end_time.unwrap_or(case.end_time);
                let one = on_threads(Some(1), || {
                    run_case("dam_break_2d_1thread", &case, end, 0, None)
                });
                let two = on_threads(Some(2), || {
                    run_case("dam_break_2d_2threads", &case, end, 0, None)
                });
                one.print();
                two.print();
                println!(
                    "speed-up on 2 threads: {:.2}x (parallel efficiency {:.0} %)",
                    one.wall / two.wall,
                    50.0 * one.wall / two.wall
                );
            }
            "scaling" => {
                // 71² · 2 ≈ 10⁴, 224² · 2 ≈ 10⁵, 707² · 2 ≈ 10⁶ fluid particles.
                let mut base = None;
                for k in [71, 224, 707] {
                    let case = dam_break_at(k);
                    let f = on_threads(threads, || {
                        run_case(&case.name, &case, f64::INFINITY, 5, Some(20))
                    });
                    f.print();
                    let ns = f.wall / (f.particles as f64 * f.steps as f64) * 1e9;
                    let b = *base.get_or_insert(ns);
                    println!(
                        "per particle-step at N = {:>7}: {ns:.1} ns ({:.2} of N ≈ 10⁴)",
                        f.particles,
                        ns / b
                    );
                }
            }
            "options" => {
                // The cost of each density diffusion, and of Monaghan's quadratic viscosity
                // β = 2 (with Fourtakas), against the slamming cases' default (Fourtakas
                // δ = 0.1, β = 0) on the 30° damped half scene, to its end.
                use splashdown::sph::physics::density_diffusion::DensityDiffusion;
                let base = shipped("wedge30_constant_speed_damped_2d.json");
                let end = end_time.unwrap_or(base.end_time);
                let mut reference = None;
                let fourtakas = DensityDiffusion::Fourtakas { delta: 0.1 };
                for (label, model, beta, riemann) in [
                    ("fourtakas", fourtakas, 0.0, false),
                    (
                        "antuono",
                        DensityDiffusion::Antuono { delta: 0.1 },
                        0.0,
                        false,
                    ),
                    (
                        "molteni_colagrossi",
                        DensityDiffusion::MolteniColagrossi { delta: 0.1 },
                        0.0,
                        false,
                    ),
                    ("no_diffusion", DensityDiffusion::None, 0.0, false),
                    ("viscosity_beta_2", fourtakas, 2.0, false),
                    // Riemann-solver SPH in place of α, β and diffusion (issue 36).
                    ("riemann", DensityDiffusion::None, 0.0, true),
                ] {
                    let mut case = base.clone();
                    case.sph.density_diffusion = model;
                    case.sph.viscosity_beta = beta;
                    if riemann {
                        case.sph.viscosity_alpha = 0.0;
                        case.sph.riemann =
                            Some(splashdown::config::RiemannSpec { limiter: Some(3.0) });
                    }
                    let name = format!("wedge30_damped_{label}");
                    let f = on_threads(threads, || run_case(&name, &case, end, 0, None));
                    f.print();
                    let rate = f.particles as f64 * f.steps as f64 / f.wall;
                    let r = *reference.get_or_insert(rate);
                    println!(
                        "option {label:<20} {:.2} of Fourtakas' particle-steps/s",
                        rate / r
                    );
                }
            }
            other => panic!("unknown benchmark {other}; one of {all:?}"),
        }
    }
}
