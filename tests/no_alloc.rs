//! No allocation inside `Simulation::step` once warm: a counting global allocator watches 50
//! steps of the hydrostatic tank (each wall model and integrator, all optional terms on), and
//! 50 steps of a tank with three bodies: a free box, a wedge at a prescribed constant velocity
//! and one following a prescribed velocity history. With bodies, rapier 0.36 allocates twice
//! a step inside its own calls, which we cannot avoid from outside (traced with backtraces from
//! this allocator): `RigidBodySet::index_mut`, which `set_wrench` and `set_velocity` go
//! through, pushes the body onto the set's modified list (`data/modified_objects.rs:68`),
//! which the pipeline takes away each step, so the first push of the next step allocates
//! (32 bytes); and the island solver builds a `Vec<PaddedCursor>` each step
//! (`dynamics/solver/staged_island_solver/sync.rs:62`, 64 bytes). So the test with bodies
//! counts the allocations of the bare rapier world holding the same bodies, driven the same way,
//! and requires `Simulation::step` to allocate exactly as many: nothing in our code path.
//! The steps run inside a rayon pool, as `run_case` runs them: a parallel loop started from
//! outside any pool goes through rayon's global queue, which allocates a 1.5 KB block every 63
//! such calls (rayon's, not ours). Only the pool's threads are counted (`watched_pool`), not
//! the test harness's, and each count is the fewest of three windows of 50 steps: rayon also
//! allocates now and then inside the pool, at no fixed step (`WINDOWS`).

use splashdown::config::{DampingSpec, TankWall};
use splashdown::sph::integrator::Integrator;
use splashdown::sph::walls::WallModel;
use splashdown::{Case, Simulation};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

struct Counting;
static COUNTING: AtomicBool = AtomicBool::new(false);

thread_local! {
    /// Set on the threads of the pools the steps run in (`watched_pool`): only their
    /// allocations count. The test harness's own thread allocates at any moment, for example
    /// to print "has been running for over 60 seconds" about a test on a loaded machine (which
    /// once counted 103 allocations against rapier's 100).
    static WATCHED: Cell<bool> = const { Cell::new(false) };
}

fn watched() -> bool {
    WATCHED.try_with(|w| w.get()).unwrap_or(false)
}

/// A pool of two threads whose allocations are counted while `COUNTING` is on.
fn watched_pool() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .start_handler(|_| WATCHED.with(|w| w.set(true)))
        .build()
        .unwrap()
}
static ALLOCS: AtomicUsize = AtomicUsize::new(0);
static SIZES: [AtomicUsize; 16] = [const { AtomicUsize::new(0) }; 16];

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) && watched() {
            let k = ALLOCS.fetch_add(1, Ordering::Relaxed);
            if k < 16 {
                SIZES[k].store(l.size(), Ordering::Relaxed);
            }
        }
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) && watched() {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The counter is global, so the tests of this file take turns (whole tests: the other one's
/// set-up would be counted).
fn take_turn() -> MutexGuard<'static, ()> {
    static TURN: Mutex<()> = Mutex::new(());
    TURN.lock().unwrap_or_else(|e| e.into_inner())
}

#[test]
fn step_does_not_allocate_once_warm() {
    let _turn = take_turn();
    for (wall, integrator) in [
        (WallModel::Extrapolated, Integrator::Leapfrog),
        (WallModel::Dynamic, Integrator::Leapfrog),
        (WallModel::Extrapolated, Integrator::Symplectic),
        (WallModel::Dynamic, Integrator::Symplectic),
    ] {
        let mut case = Case::from_json(include_str!("../cases/hydrostatic_tank_2d.json")).unwrap();
        case.sph.wall_model = wall;
        case.time_step.integrator = integrator;
        case.sph.xsph_epsilon = Some(0.5);
        case.sph.shepard_every = Some(7);
        case.sph.thermal_energy = true;
        case.tank.damping = Some(DampingSpec {
            width: 0.3,
            walls: vec![TankWall::XMax, TankWall::YMin],
            strength: 4.0,
            velocity_rate: None,
        });
        let (n, sizes) = allocations_in_warm_steps(&case);
        assert_eq!(
            n, 0,
            "{wall:?}, {integrator:?}: {n} allocations in 50 warm steps, sizes {sizes:?}"
        );
    }
}

/// Windows of 50 steps counted after the warm-up; the fewest count. Rayon itself allocates now
/// and then on a pool thread (a work-stealing deque that grows when a steal reorders the jobs:
/// once 101 against rapier's usual 100 in 50 steps of the bare world), at no fixed step, while
/// an allocation in our step happens every step and so in every window.
const WINDOWS: usize = 3;

/// The fewest allocations over [`WINDOWS`] windows of `window()`, with the first sizes of that
/// window.
fn fewest_allocations(mut window: impl FnMut()) -> (usize, Vec<usize>) {
    let mut best: Option<(usize, Vec<usize>)> = None;
    for _ in 0..WINDOWS {
        ALLOCS.store(0, Ordering::Relaxed);
        COUNTING.store(true, Ordering::Relaxed);
        window();
        COUNTING.store(false, Ordering::Relaxed);
        let n = ALLOCS.load(Ordering::Relaxed);
        let sizes = SIZES
            .iter()
            .take(n.min(16))
            .map(|s| s.load(Ordering::Relaxed))
            .collect();
        if best.as_ref().is_none_or(|(b, _)| n < *b) {
            best = Some((n, sizes));
        }
    }
    best.expect("at least one window")
}

/// Counts the allocations of 50 warm steps of `case` (after 30 to warm up), inside a rayon pool
/// (the fewest of [`WINDOWS`] windows).
fn allocations_in_warm_steps(case: &Case) -> (usize, Vec<usize>) {
    let pool = watched_pool();
    pool.install(|| {
        let mut sim = Simulation::<2>::from_case(case).unwrap();
        let mut probes = Vec::with_capacity(sim.probes.len());
        for _ in 0..30 {
            sim.step().unwrap();
            sim.probe_pressures(&mut probes);
        }
        fewest_allocations(|| {
            for _ in 0..50 {
                sim.step().unwrap();
                sim.probe_pressures(&mut probes);
            }
        })
    })
}

/// With bodies: the floating-box tank with its box free at the left, a wedge
/// entering at a prescribed 1 m/s in the middle and one following a prescribed velocity
/// history at the right; each integrator and wall model. The bodies move by rapier's step
/// (`bodies::coupling`) and the fluid's force on them is summed every step. Allocations:
/// exactly those of rapier's own calls (see the module doc). Shown to fail with a
/// `Vec::with_capacity(8)` planted in `RapierBodies::advance` (50 more than rapier's).
/// With a refined box (variable h: per-pair h_ij, the block grid of the cell list, interface
/// shifting): still water, so after the warm-up no particle splits and nothing may allocate.
/// Still water hardly moves, so every step is followed by a full cell sort (`refresh_cells`),
/// which `step` runs whenever particles have moved far enough. Shown to fail with the block
/// dilation's former per-sort buffer (one allocation per sort).
#[test]
fn refined_step_does_not_allocate_once_warm() {
    let _turn = take_turn();
    // With one time step, and with per-level time stepping (whose sorts between steps carry
    // the half steps of the particles whose steps go on).
    for per_level in [false, true] {
        let mut case =
            Case::from_json(include_str!("../cases/hydrostatic_tank_refined_2d.json")).unwrap();
        case.time_step.per_level = per_level;
        refined_steps_do_not_allocate(&case);
    }
}

fn refined_steps_do_not_allocate(case: &Case) {
    let pool = watched_pool();
    let (n, sizes) = pool.install(|| {
        let mut sim = Simulation::<2>::from_case(case).unwrap();
        for _ in 0..30 {
            sim.step().unwrap();
            sim.refresh_cells();
        }
        fewest_allocations(|| {
            for _ in 0..50 {
                sim.step().unwrap();
                sim.refresh_cells();
            }
        })
    });
    assert_eq!(
        n, 0,
        "refined (per level {}): {n} allocations in 50 warm steps and sorts, sizes {sizes:?}",
        case.time_step.per_level
    );
}

#[test]
fn step_with_bodies_does_not_allocate_once_warm() {
    let _turn = take_turn();
    let mut json: serde_json::Value =
        serde_json::from_str(include_str!("../cases/floating_box_2d.json")).unwrap();
    // dp = 0.02 m (1,250 fluid particles): the allocations do not depend on the count.
    json["particle_spacing"] = serde_json::json!(0.02);
    json["bodies"][0]["position"] = serde_json::json!([-0.3, 0.51]);
    let wedge = |name: &str, x: f64, motion: serde_json::Value| {
        serde_json::json!({
            "name": name,
            "shape": { "type": "wedge", "deadrise_deg": 30.0, "half_breadth": 0.08,
                       "side_height": 0.05 },
            "position": [x, 0.5],
            "motion": motion,
        })
    };
    let bodies = json["bodies"].as_array_mut().unwrap();
    bodies.push(wedge(
        "constant",
        0.0,
        serde_json::json!({ "type": "prescribed", "velocity": [0.0, -1.0] }),
    ));
    bodies.push(wedge(
        "history",
        0.3,
        serde_json::json!({ "type": "prescribed",
                            "history": [[0.0, 0.0, -0.5], [0.01, 0.2, -1.0], [1.0, 0.0, -0.2]] }),
    ));
    for (wall, integrator) in [
        (WallModel::Extrapolated, Integrator::Leapfrog),
        (WallModel::Dynamic, Integrator::Leapfrog),
        (WallModel::Extrapolated, Integrator::Symplectic),
        (WallModel::Dynamic, Integrator::Symplectic),
    ] {
        let mut case = Case::from_json(&json.to_string()).unwrap();
        case.sph.wall_model = wall;
        case.time_step.integrator = integrator;
        let (n, sizes) = allocations_in_warm_steps(&case);
        let (n_rapier, rapier_sizes) = rapier_allocations(&case);
        println!(
            "{wall:?}, {integrator:?}: {n} allocations in 50 warm steps, rapier's own world \
             {n_rapier} (sizes {rapier_sizes:?})"
        );
        assert!(
            n_rapier <= 2 * 50,
            "rapier allocates {n_rapier} times in 50 steps"
        );
        assert_eq!(
            n, n_rapier,
            "{wall:?}, {integrator:?}, with bodies: {n} allocations in 50 warm steps against \
             rapier's own {n_rapier}; sizes {sizes:?}"
        );
    }
}

/// Allocations in 50 warm steps (after 30; the fewest of [`WINDOWS`] windows) of the bare rapier
/// world holding the case's bodies,
/// driven as `bodies::coupling` drives it: the prescribed bodies' velocity, every body's
/// wrench, the step; inside the same kind of rayon pool.
fn rapier_allocations(case: &Case) -> (usize, Vec<usize>) {
    use nalgebra::Vector3;
    use splashdown::bodies::rapier_edge::{BodyShape, World};
    use splashdown::config::body::MotionSpec;
    let mut world = World::new(Vector3::new(0.0, -9.81, 0.0));
    for spec in &case.bodies {
        let shape = BodyShape::new(&spec.shape, 2, &case.base_dir).unwrap();
        let origin = Vector3::new(spec.position[0], spec.position[1], 0.0);
        world.add(spec, 2, &shape, origin, Vector3::zeros());
    }
    let drive = |world: &mut World| {
        for (k, spec) in case.bodies.iter().enumerate() {
            if matches!(spec.motion, MotionSpec::Prescribed { .. }) {
                world.set_velocity(k, Vector3::new(0.0, -1.0, 0.0));
            }
            world.set_wrench(k, Vector3::new(0.0, 50.0, 0.0), Vector3::zeros());
        }
        world.step(1e-4);
    };
    let pool = watched_pool();
    pool.install(|| {
        for _ in 0..30 {
            drive(&mut world);
        }
        fewest_allocations(|| {
            for _ in 0..50 {
                drive(&mut world);
            }
        })
    })
}

/// `check`'s memory estimate (`Simulation::bytes_per_particle`) is what a run holds: on the
/// hydrostatic tank (the default options it models: Fourtakas diffusion, extrapolated walls),
/// without and with a body, after 20 steps, the buffers other than the grid's per-cell arrays
/// within 2 % of the estimate (the pair data's 16 padding entries per array are 0.4 % of its
/// 2,098 particles).
#[test]
fn check_memory_estimate_matches_the_buffers() {
    let _turn = take_turn();
    let mut json: serde_json::Value =
        serde_json::from_str(include_str!("../cases/hydrostatic_tank_2d.json")).unwrap();
    memory_estimate_matches(&json, false);
    json["bodies"] = serde_json::json!([{
        "name": "box",
        "shape": { "type": "box", "half_extents": [0.15, 0.1] },
        "position": [0.5, 0.45],
        "motion": { "type": "fixed" }
    }]);
    memory_estimate_matches(&json, true);
}

fn memory_estimate_matches(json: &serde_json::Value, bodies: bool) {
    let case = Case::from_json(&json.to_string()).unwrap();
    let mut sim = Simulation::<2>::from_case(&case).unwrap();
    for _ in 0..20 {
        sim.step().unwrap();
    }
    let n = sim.particles.len();
    let parts = sim.heap_breakdown();
    let held: usize = parts
        .iter()
        .filter(|(what, _)| *what != "cell list")
        .map(|(_, b)| b)
        .sum::<usize>()
        // The cell list's per-particle arrays (two u32: the cells and the permutation); the
        // rest of it is per cell.
        + 8 * n;
    let estimate = Simulation::<2>::bytes_per_particle() * n;
    let ratio = held as f64 / estimate as f64;
    println!(
        "bodies {bodies}: held {:.1} B/particle (beside the grid), estimate {} B/particle: \
         {parts:?}",
        held as f64 / n as f64,
        Simulation::<2>::bytes_per_particle()
    );
    assert!((ratio - 1.0).abs() < 0.02, "held / estimate = {ratio}");
}
