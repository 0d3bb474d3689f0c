//! Speed figures on the benchmark case `cases/dam_break_2d.json` (20,000 fluid particles,
//! dp = 0.01 m, run to t = 0.1 s). Prints particles, steps, wall time, particle-steps/s and
//! pair interactions/s; `cargo bench` runs it, `tools/bench.sh` too.
//!
//! Options (after `--`): `--case FILE`, `--end-time T`, `--threads N`.
//! A pair interaction is one ordered pair (i, j ≠ i) within the kernel support: "per step"
//! counts each once a step (the peers' figure), "evaluated" counts every pass of the pair
//! loop (two a step for the symplectic integrator, one for the leapfrog).

use splashdown::{Case, Simulation};
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let mut case_path = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/dam_break_2d.json").to_string();
    let mut end_time = None;
    let mut threads = None;
    while let Some(a) = args.next() {
        match a.as_str() {
            "--case" => case_path = args.next().expect("--case FILE"),
            "--end-time" => {
                end_time = Some(
                    args.next()
                        .expect("--end-time T")
                        .parse::<f64>()
                        .expect("number"),
                )
            }
            "--threads" => {
                threads = Some(
                    args.next()
                        .expect("--threads N")
                        .parse::<usize>()
                        .expect("integer"),
                )
            }
            _ => {} // cargo bench passes --bench
        }
    }
    if let Some(n) = threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .unwrap();
    }
    let case = Case::load(std::path::Path::new(&case_path)).unwrap_or_else(|e| panic!("{e}"));
    let end = end_time.unwrap_or(case.end_time);
    match case.dim() {
        2 => bench::<2>(&case, end),
        _ => bench::<3>(&case, end),
    }
}

fn bench<const D: usize>(case: &Case, end: f64) {
    let mut sim = Simulation::<D>::from_case(case).unwrap();
    let n = sim.particles.len();
    let fluid = sim.particles.fluid_count();
    // Pairs are counted outside the timed region, every 50 steps, and integrated over steps.
    let mut pair_steps = 0u64;
    let mut timed = 0.0f64;
    let mut pairs = {
        sim.refresh_cells();
        sim.count_pairs()
    };
    while sim.time < end {
        let t0 = Instant::now();
        for _ in 0..50 {
            if sim.time >= end {
                break;
            }
            sim.step().unwrap();
            pair_steps += pairs;
        }
        timed += t0.elapsed().as_secs_f64();
        pairs = sim.count_pairs();
    }
    let steps = sim.step_count;
    println!("case                 {}", case.name);
    println!("threads              {}", rayon::current_num_threads());
    println!(
        "particles            {n} ({fluid} fluid, {} boundary)",
        n - fluid
    );
    println!(
        "steps                {steps} to t = {:.4} s ({} cell sorts)",
        sim.time, sim.sorts
    );
    println!("wall time            {timed:.3} s");
    println!(
        "particle-steps/s     {:.3} M",
        n as f64 * steps as f64 / timed / 1e6
    );
    println!(
        "fluid particle-steps/s {:.3} M",
        fluid as f64 * steps as f64 / timed / 1e6
    );
    println!(
        "pairs per particle   {:.2}",
        pair_steps as f64 / steps as f64 / n as f64
    );
    let passes = match sim.params.integrator {
        splashdown::sph::integrator::Integrator::Symplectic => 2.0,
        splashdown::sph::integrator::Integrator::Leapfrog => 1.0,
    };
    println!(
        "integrator           {:?} ({passes} pair-loop passes per step)",
        sim.params.integrator
    );
    println!(
        "pair interactions/s  {:.1} M counted once a step, {:.1} M evaluated",
        pair_steps as f64 / timed / 1e6,
        passes * pair_steps as f64 / timed / 1e6
    );
}
