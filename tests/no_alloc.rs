//! No allocation inside `Simulation::step` once warm: a counting global allocator watches 50
//! steps of the hydrostatic tank (each wall model and integrator, all optional terms on).
//! The steps run inside a rayon pool, as `run_case` runs them: a parallel loop started from
//! outside any pool goes through rayon's global queue, which allocates a 1.5 KB block every 63
//! such calls (rayon's, not ours).

use splashdown::sph::integrator::Integrator;
use splashdown::sph::walls::WallModel;
use splashdown::{Case, Simulation};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

struct Counting;
static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCS: AtomicUsize = AtomicUsize::new(0);
static SIZES: [AtomicUsize; 16] = [const { AtomicUsize::new(0) }; 16];

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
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
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn step_does_not_allocate_once_warm() {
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
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = Simulation::<2>::from_case(&case).unwrap();
            let mut probes = Vec::with_capacity(sim.probes.len());
            for _ in 0..30 {
                sim.step().unwrap();
                sim.probe_pressures(&mut probes);
            }
            ALLOCS.store(0, Ordering::Relaxed);
            COUNTING.store(true, Ordering::Relaxed);
            for _ in 0..50 {
                sim.step().unwrap();
                sim.probe_pressures(&mut probes);
            }
            COUNTING.store(false, Ordering::Relaxed);
        });
        let n = ALLOCS.load(Ordering::Relaxed);
        let sizes: Vec<usize> = SIZES.iter().map(|s| s.load(Ordering::Relaxed)).collect();
        assert_eq!(
            n, 0,
            "{wall:?}, {integrator:?}: {n} allocations in 50 warm steps, sizes {sizes:?}"
        );
    }
}
