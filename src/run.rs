//! Running a case to its end: stepping, sampling probes, recording, and closing the recording
//! properly whatever ends the run.

use crate::config::Case;
use crate::error::Error;
use crate::io::record::{self, Recorder};
use crate::io::scene::SceneRecorder;
use crate::parallel::{self, Comm};
use crate::sph::math::{to3, Real};
use crate::sph::probes::BoxAverage;
use crate::sph::simulation::{pair_of, six, Census, Simulation};
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Limits and controls of one run.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Stop after this many steps.
    pub max_steps: Option<u64>,
    /// Stop at this simulated time instead of the case's `end_time` (s).
    pub end_time: Option<Real>,
    /// Set from outside (Ctrl-C) to stop after the current step.
    pub stop: Option<Arc<AtomicBool>>,
    /// Worker threads (default: one per core).
    pub threads: Option<usize>,
    /// How the simulation is built (the memory limit).
    pub setup: crate::setup::SetupOptions,
    /// The processes the run is shared among (`mpiexec -n N`; None or one: this process
    /// alone). Every rank runs the same calls; rank 0's recorder writes, the others' should
    /// be a [`record::NullRecorder`].
    pub comm: Option<Arc<dyn Comm + Send + Sync>>,
}

/// The communicator of a run shared among several processes; None for one process.
fn ranks(opts: &RunOptions) -> Option<&dyn Comm> {
    opts.comm
        .as_deref()
        .filter(|c| c.size() > 1)
        .map(|c| c as &dyn Comm)
}

/// What the progress callback sees.
#[derive(Debug, Clone)]
pub struct Progress {
    pub time: Real,
    pub end_time: Real,
    pub step: u64,
    pub dt: Real,
    pub wall: Duration,
    /// The pair loop's SIMD path (`portable`, `avx2`, `avx512`).
    pub simd: &'static str,
    /// Worker threads.
    pub threads: usize,
}

/// What a run did; stored in the recording as metadata `splashdown.summary`.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    pub version: String,
    pub case: String,
    pub dimension: usize,
    pub fluid_particles: usize,
    pub boundary_particles: usize,
    pub particle_spacing: Real,
    pub smoothing_length: Real,
    pub sound_speed: Real,
    pub sound_speed_rule: String,
    /// The pair loop's SIMD path, chosen at start ([`crate::sph::lanes::SimdPath`]).
    pub simd: String,
    /// Worker threads of the run (of each rank).
    pub threads: usize,
    /// Processes the run was shared among (`mpiexec -n`).
    pub ranks: usize,
    /// The slowest rank's step time over the mean (1 for one process).
    pub load_imbalance: Real,
    /// Bytes of particle records all ranks sent each other, per step (0 for one process).
    pub halo_bytes_per_step: Real,
    /// Steps after which the particles were redistributed among the ranks (the others
    /// refreshed the halo in place).
    pub redistributions: u64,
    /// Times the slabs were cut again for the measured load.
    pub rebalances: u64,
    /// Directory the case's relative file names (meshes) are resolved against.
    pub case_dir: String,
    pub steps: u64,
    pub simulated_time: Real,
    pub wall_time_s: Real,
    /// `end_time`, `max_steps`, `interrupted`, or `error: ...`.
    pub exit_reason: String,
    /// The fluid's total thermal energy Σ m u at the end (J; J/m in 2D), when the case
    /// integrates it (`sph.thermal_energy`); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thermal_energy_j: Option<Real>,
    /// Where the wall time went (s): building the simulation (`set_up`, when `run_case`
    /// built it), each stage of the step ([`crate::sph::clock::Stage`]), and `outside_step`,
    /// the loop's recording, probes and progress between the steps.
    pub time_split_s: BTreeMap<String, f64>,
}

impl RunSummary {
    /// The time split as one line: each part's share of the whole, largest first, parts
    /// under 0.5 % left out (`pairs 61 %, mirror 22 %, ...`).
    pub fn time_split_line(&self) -> String {
        let total: f64 = self.time_split_s.values().sum();
        if total <= 0.0 {
            return String::new();
        }
        let mut parts: Vec<(&String, &f64)> = self.time_split_s.iter().collect();
        parts.sort_by(|a, b| b.1.total_cmp(a.1));
        parts
            .into_iter()
            .filter(|(_, &s)| s / total >= 0.005)
            .map(|(k, s)| format!("{k} {:.0} %", 100.0 * s / total))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// `splashdown.bodies`: body name → JSON `{"bounds_min": [x, y, z], "bounds_max": [...],
/// "mass": kg, "volume": m³}` (body frame; per metre of span in 2D).
fn body_metadata(bodies: &[crate::sph::rigid::BodyState]) -> BTreeMap<String, String> {
    bodies
        .iter()
        .map(|b| {
            let (lo, hi) = &b.surface.bounds;
            let v = serde_json::json!({
                "bounds_min": [lo.x, lo.y, lo.z],
                "bounds_max": [hi.x, hi.y, hi.z],
                "mass": b.mass,
                "volume": b.volume,
            });
            (b.name.clone(), v.to_string())
        })
        .collect()
}

impl RunSummary {
    fn metadata(&self) -> BTreeMap<String, String> {
        let v = serde_json::to_value(self).expect("summary serialises");
        let mut m: BTreeMap<String, String> = v
            .as_object()
            .expect("object")
            .iter()
            .map(|(k, v)| {
                (
                    k.clone(),
                    v.as_str()
                        .map(str::to_string)
                        .unwrap_or_else(|| v.to_string()),
                )
            })
            .collect();
        m.insert("json".into(), v.to_string());
        m
    }
}

/// Runs a validated case, recording into `recorder`; returns the summary, or the error that
/// stopped the run after recording the summary and closing the recorder.
///
/// The run executes inside its own rayon pool of `opts.threads` workers, so the parallel loops
/// of every step start from a worker thread (a loop started from outside a pool goes through
/// rayon's global queue, which allocates a block every 63 such calls).
pub fn run_case(
    case: &Case,
    case_json: &str,
    recorder: &mut dyn Recorder,
    opts: &RunOptions,
    progress: &mut (dyn FnMut(&Progress) + Send),
) -> Result<RunSummary, Error> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = opts.threads {
        builder = builder.num_threads(n);
    }
    let pool = builder.build().map_err(|e| Error::Record {
        context: "thread pool".into(),
        message: e.to_string(),
    })?;
    pool.install(|| match case.dim() {
        2 => run_dim::<2>(case, case_json, recorder, opts, progress),
        _ => run_dim::<3>(case, case_json, recorder, opts, progress),
    })
}

fn run_dim<const D: usize>(
    case: &Case,
    case_json: &str,
    recorder: &mut dyn Recorder,
    opts: &RunOptions,
    progress: &mut (dyn FnMut(&Progress) + Send),
) -> Result<RunSummary, Error> {
    let built = Instant::now();
    let mut sim = Simulation::<D>::from_case_with(case, &opts.setup)?;
    let set_up = built.elapsed().as_secs_f64();
    let mut summary = run_simulation(
        &mut sim,
        case,
        case_json,
        recorder,
        opts,
        progress,
        &mut |_| {},
    )?;
    summary.time_split_s.insert("set_up".to_string(), set_up);
    Ok(summary)
}

/// Runs an already built simulation of `case` to its end, recording as [`run_case`] does, and
/// calls `after_step` after every step (for analyses that need more than the recording, such
/// as the largest pressure on a body at every step). With `opts.comm` of several ranks, every
/// rank calls it with the whole scene, which it decomposes first.
pub fn run_simulation<const D: usize>(
    sim: &mut Simulation<D>,
    case: &Case,
    case_json: &str,
    recorder: &mut dyn Recorder,
    opts: &RunOptions,
    progress: &mut (dyn FnMut(&Progress) + Send),
    after_step: &mut dyn FnMut(&Simulation<D>),
) -> Result<RunSummary, Error> {
    let start = Instant::now();
    // Shared among several processes: every rank has built the whole scene and keeps its
    // slab and its halo; the census of the whole is what every redistribution is checked
    // against.
    let mut census = None;
    let mut traffic = Traffic::default();
    if let Some(comm) = ranks(opts) {
        let whole = sim.census();
        let slabs = sim.balanced_slabs(comm.size(), comm.rank());
        sim.decompose(slabs)?;
        sim.prime()?;
        settle(sim, comm, Some(&whole), None, false, &mut traffic)?;
        sim.stash_wrenches();
        census = Some(whole);
    }
    let end_time = opts.end_time.unwrap_or(case.end_time);
    let comm = ranks(opts);
    let mut counts = [sim.owned_fluid_count() as Real, sim.owned_count() as Real];
    if let Some(c) = comm {
        parallel::sum(c, &mut counts);
    }
    let (fluid, all) = (counts[0] as usize, counts[1] as usize);
    let mut summary = RunSummary {
        version: env!("CARGO_PKG_VERSION").to_string(),
        case: case.name.clone(),
        dimension: D,
        fluid_particles: fluid,
        boundary_particles: all - fluid,
        particle_spacing: sim.params.dp,
        smoothing_length: sim.params.h,
        sound_speed: sim.params.eos.c0,
        sound_speed_rule: sim.params.sound_speed.rule.clone(),
        simd: sim.params.simd.name().to_string(),
        threads: rayon::current_num_threads(),
        ranks: comm.map_or(1, |c| c.size()),
        load_imbalance: 1.0,
        halo_bytes_per_step: 0.0,
        redistributions: 0,
        rebalances: 0,
        case_dir: std::fs::canonicalize(&case.base_dir)
            .unwrap_or_else(|_| case.base_dir.clone())
            .display()
            .to_string(),
        steps: 0,
        simulated_time: 0.0,
        wall_time_s: 0.0,
        exit_reason: String::new(),
        thermal_energy_j: None,
        time_split_s: BTreeMap::new(),
    };
    recorder.attach("case.json", "application/json", case_json.as_bytes())?;
    // Written at the start, so a killed run's file still says where its meshes are.
    recorder.metadata(
        "splashdown.case",
        BTreeMap::from([("case_dir".to_string(), summary.case_dir.clone())]),
    )?;
    // Each body's extent in its own frame, for the analysis of the recording (`compare` times
    // keel contact from the body's lowest point) without rebuilding its shape.
    recorder.metadata("splashdown.bodies", body_metadata(&sim.bodies))?;
    let result = step_loop(
        sim,
        case,
        end_time,
        recorder,
        opts,
        progress,
        after_step,
        start,
        comm.zip(census.as_ref()),
        &mut traffic,
    );
    summary.steps = sim.step_count;
    summary.simulated_time = sim.time;
    summary.wall_time_s = start.elapsed().as_secs_f64();
    for stage in crate::sph::clock::Stage::ALL {
        summary
            .time_split_s
            .insert(stage.name().to_string(), sim.clock.seconds(stage));
    }
    summary.time_split_s.insert(
        "outside_step".to_string(),
        (summary.wall_time_s - sim.clock.total()).max(0.0),
    );
    summary.thermal_energy_j = sim.thermal_energy();
    if let Some(c) = comm {
        let mut step = [sim.clock.total()];
        let all = c.all_gather(&parallel::to_bytes(&step));
        let times: Vec<Real> = all.iter().flat_map(|b| parallel::from_bytes(b)).collect();
        let mean = times.iter().sum::<Real>() / times.len() as Real;
        summary.load_imbalance = if mean > 0.0 {
            times.iter().copied().fold(0.0, Real::max) / mean
        } else {
            1.0
        };
        let mut t = [traffic.bytes as Real];
        parallel::sum(c, &mut t);
        summary.halo_bytes_per_step = t[0] / sim.step_count.max(1) as Real;
        summary.redistributions = traffic.redistributions;
        summary.rebalances = traffic.rebalances;
        if let Some(e) = summary.thermal_energy_j.as_mut() {
            step[0] = *e;
            parallel::sum(c, &mut step);
            *e = step[0];
        }
    }
    summary.exit_reason = match &result {
        Ok(reason) => reason.to_string(),
        Err(e) => format!("error: {e}"),
    };
    let closed = recorder
        .metadata("splashdown.summary", summary.metadata())
        .and_then(|_| recorder.finish());
    result?;
    closed?;
    Ok(summary)
}

/// One `/energy` message of the simulation's present state (`sph::energy`).
fn record_energy<const D: usize>(
    recorder: &mut dyn Recorder,
    channel: u16,
    sim: &Simulation<D>,
    comm: Option<&dyn Comm>,
    scratch: &mut Vec<crate::sph::energy::FluidEnergy>,
) -> Result<(), Error> {
    let mut e = sim.energy(scratch);
    if let Some(c) = comm {
        let f = &mut e.fluid;
        let mut v = [f.kinetic, f.potential, f.elastic];
        parallel::sum(c, &mut v);
        [f.kinetic, f.potential, f.elastic] = v;
    }
    recorder.message(channel, sim.time, &record::energy_message(sim.time, &e))
}

/// What a rank has sent the others (particle records, both kinds of exchange), and the
/// load balance's bookkeeping.
#[derive(Debug, Default)]
struct Traffic {
    bytes: u64,
    redistributions: u64,
    rebalances: u64,
    /// Each rank's step time at the last balance (s) and the steps since.
    balanced_at: Vec<Real>,
    steps_since: u64,
}

/// The slabs are cut again when the slowest rank's step time since the last cut is more than
/// this fraction above the mean, checked every [`BALANCE_EVERY`] steps.
const IMBALANCE: Real = 0.1;
const BALANCE_EVERY: u64 = 50;

/// Where `SPLASHDOWN_FAULT` plants its NaN.
#[derive(Debug, Clone, Copy)]
enum Planted {
    Id(u32),
    Rank(usize),
}

/// After a step of a decomposed run, in one gather of every rank's status (a fault, a stop
/// asked for, whether its particles must be redistributed, its dt and its part of the
/// bodies' wrench): a fault on any rank stops every rank with the first rank's diagnosis;
/// otherwise the wrench is summed over the ranks (rank order), dt is the smallest, and the
/// ghosts are refreshed from their owners in place, or, once a particle may have moved too
/// far for that on any rank, every particle moves to the ranks that hold it. Returns whether
/// any rank was asked to stop (every rank then stops after this step).
///
/// After a redistribution the ranks' particles are counted against `census`, the scene's
/// at the start: none lost, none held twice, the fluid's mass the same.
fn settle<const D: usize>(
    sim: &mut Simulation<D>,
    comm: &dyn Comm,
    census: Option<&Census>,
    fault: Option<&Error>,
    stop: bool,
    traffic: &mut Traffic,
) -> Result<bool, Error> {
    // A fault's key: the guards' particle id (the smallest over the ranks is reported, as
    // one process reports the smallest of its own), other faults before any particle's.
    let key = match fault {
        None => Real::INFINITY,
        Some(Error::Guard { particle, .. }) => Real::from(*particle),
        Some(_) => -1.0,
    };
    let mut status = vec![
        key,
        Real::from(u8::from(stop)),
        Real::from(u8::from(sim.needs_rebuild())),
        sim.dt,
        sim.clock.total(),
    ];
    const PARTS: usize = 5;
    status.extend(sim.wrench_parts());
    let all: Vec<Vec<Real>> = comm
        .all_gather_same(&parallel::to_bytes(&status))
        .iter()
        .map(|b| parallel::from_bytes(b))
        .collect();
    let faulty = (0..all.len())
        .filter(|&r| all[r][0] < Real::INFINITY)
        .min_by(|&a, &b| all[a][0].total_cmp(&all[b][0]));
    if let Some(rank) = faulty {
        let mine = fault
            .map(ToString::to_string)
            .filter(|_| rank == comm.rank());
        let (_, message) = parallel::first_message(comm, mine.as_deref())
            .expect("the faulty rank sends its message");
        return Err(Error::OnRank { rank, message });
    }
    let stop = all.iter().any(|v| v[1] > 0.5);
    let mut rebuild = all.iter().any(|v| v[2] > 0.5);
    sim.dt = all.iter().map(|v| v[3]).fold(Real::INFINITY, Real::min);
    let mut w = vec![0.0; status.len() - PARTS];
    for v in &all {
        for (x, y) in w.iter_mut().zip(&v[PARTS..]) {
            *x += y;
        }
    }
    sim.set_wrenches(&w);
    // 4. The load: every rank sees the same step times, so every rank decides alike.
    let times: Vec<Real> = all.iter().map(|v| v[4]).collect();
    if traffic.balanced_at.len() != times.len() {
        traffic.balanced_at = times.clone();
    }
    traffic.steps_since += 1;
    if traffic.steps_since >= BALANCE_EVERY {
        let spent: Vec<Real> = times
            .iter()
            .zip(&traffic.balanced_at)
            .map(|(t, t0)| t - t0)
            .collect();
        let mean = spent.iter().sum::<Real>() / spent.len() as Real;
        let slowest = spent.iter().copied().fold(0.0, Real::max);
        if mean > 0.0 && slowest > (1.0 + IMBALANCE) * mean {
            rebalance(sim, comm, spent[comm.rank()]);
            traffic.rebalances += 1;
            rebuild = true;
        }
        traffic.balanced_at = times;
        traffic.steps_since = 0;
    }
    let sent = |out: &[Vec<u8>]| {
        out.iter()
            .enumerate()
            .filter(|&(q, _)| q != comm.rank())
            .map(|(_, b)| b.len() as u64)
            .sum::<u64>()
    };
    if rebuild {
        traffic.redistributions += 1;
        let out = sim.emigrants();
        traffic.bytes += sent(&out);
        let incoming = comm.all_to_all(&out);
        sim.settle(&incoming);
        let ids = sim.halo_ids();
        let incoming = comm.all_to_all(&ids);
        sim.bind_halo(&incoming);
        if let Some(whole) = census {
            let found = Census::total(&comm.all_gather_same(&sim.census().to_bytes()));
            if !found.matches(whole) {
                return Err(Error::Decomposition {
                    step: sim.step_count,
                    found: format!("{found:?}"),
                    expected: format!("{whole:?}"),
                });
            }
        }
    } else {
        let out = sim.halo_records();
        traffic.bytes += sent(&out);
        let incoming = comm.all_to_all_known(&out, &sim.halo_expected());
        sim.refresh_halo(&incoming);
    }
    Ok(stop)
}

/// Cuts the slabs again for equal measured cost: a histogram of each rank's own particles
/// along the axis, scaled to its step time since the last cut, summed over the ranks (rank
/// order), and cut in equal shares ([`crate::sph::domain::Slabs::rebalanced`]).
fn rebalance<const D: usize>(sim: &mut Simulation<D>, comm: &dyn Comm, spent: Real) {
    const BINS: usize = 1024;
    let (lo, hi) = sim.own_extent();
    let mut range = [lo, -hi];
    parallel::min(comm, &mut range);
    let (lo, hi) = (range[0], -range[1]);
    let top = hi + 1e-9 * (hi - lo).abs().max(1e-9);
    let mut hist = sim.cost_histogram(lo, top, BINS, spent);
    parallel::sum(comm, &mut hist);
    let slabs = sim.slabs().expect("decomposed").rebalanced(&hist, lo, top);
    sim.set_slabs(slabs);
}

/// A decomposed run's probe readings: each probe's from the rank that owns its point.
fn reduce_probes<const D: usize>(
    sim: &Simulation<D>,
    comm: &dyn Comm,
    pressures: &mut [Option<Real>],
) {
    let mut v: Vec<Real> = sim
        .probes
        .iter()
        .zip(pressures.iter())
        .flat_map(|(probe, p)| match (sim.reads_at(&probe.position), p) {
            (true, Some(p)) => [1.0, *p],
            _ => [0.0, 0.0],
        })
        .collect();
    parallel::sum(comm, &mut v);
    for (p, w) in pressures.iter_mut().zip(v.chunks_exact(2)) {
        *p = (w[0] > 0.5).then_some(w[1]);
    }
}

/// A decomposed run's surface samples: each point's pressure from the rank that owns it,
/// its load summed over the ranks' body particles.
fn reduce_surface(comm: &dyn Comm, surface: &mut [crate::sph::probes::SurfacePoint]) {
    let mut v: Vec<Real> = surface
        .iter()
        .flat_map(|p| [p.pressure, p.load, Real::from(u8::from(p.wet))])
        .collect();
    parallel::sum(comm, &mut v);
    for (p, w) in surface.iter_mut().zip(v.chunks_exact(3)) {
        (p.pressure, p.load, p.wet) = (w[0], w[1], w[2] > 0.5);
    }
}

/// Section wrenches (force, torque pairs) summed over the ranks.
fn reduce_pairs(comm: &dyn Comm, pairs: &mut [(nalgebra::Vector3<Real>, nalgebra::Vector3<Real>)]) {
    let mut v: Vec<Real> = pairs.iter().flat_map(|(f, t)| six(f, t)).collect();
    parallel::sum(comm, &mut v);
    for (p, w) in pairs.iter_mut().zip(v.chunks_exact(6)) {
        *p = pair_of(w);
    }
}

/// Gathers every rank's point records in the order of their ids ([`crate::io::scene::Merge`]).
fn merge_points(comm: &dyn Comm, data: &mut Vec<u8>, ids: &mut Vec<u32>, stride: usize) {
    let id_bytes: Vec<u8> = ids.iter().flat_map(|i| i.to_le_bytes()).collect();
    let all_ids = comm.all_gather(&id_bytes);
    let all_data = comm.all_gather(data);
    let mut points: Vec<(u32, &[u8])> = Vec::new();
    for (ib, db) in all_ids.iter().zip(&all_data) {
        for (k, c) in ib.chunks_exact(4).enumerate() {
            let id = u32::from_le_bytes(c.try_into().expect("4 bytes"));
            points.push((id, &db[k * stride..(k + 1) * stride]));
        }
    }
    points.sort_by_key(|p| p.0);
    ids.clear();
    ids.extend(points.iter().map(|p| p.0));
    *data = points.iter().flat_map(|p| p.1.iter().copied()).collect();
}

fn step_loop<const D: usize>(
    sim: &mut Simulation<D>,
    case: &Case,
    end_time: Real,
    recorder: &mut dyn Recorder,
    opts: &RunOptions,
    progress: &mut (dyn FnMut(&Progress) + Send),
    after_step: &mut dyn FnMut(&Simulation<D>),
    start: Instant,
    ranks: Option<(&dyn Comm, &Census)>,
    traffic: &mut Traffic,
) -> Result<&'static str, Error> {
    let comm = ranks.map(|r| r.0);
    let schema = record::probe_schema();
    let channels: Vec<u16> = sim
        .probes
        .iter()
        .map(|p| {
            recorder.json_channel(
                &format!("/probes/{}", p.name),
                "splashdown.ProbeSample",
                &schema,
            )
        })
        .collect::<Result<_, _>>()?;
    let (wrench_schema, state_schema) = (record::wrench_schema(), record::state_schema());
    let body_channels: Vec<(u16, u16)> = sim
        .bodies
        .iter()
        .map(|b| {
            Ok((
                recorder.json_channel(
                    &format!("/bodies/{}/wrench", b.name),
                    "splashdown.BodyWrench",
                    &wrench_schema,
                )?,
                recorder.json_channel(
                    &format!("/bodies/{}/state", b.name),
                    "splashdown.BodyState",
                    &state_schema,
                )?,
            ))
        })
        .collect::<Result<_, Error>>()?;
    // Each body's sections, one wrench channel each.
    let section_channels: Vec<Vec<u16>> = sim
        .bodies
        .iter()
        .map(|b| {
            b.sections
                .iter()
                .map(|s| {
                    recorder.json_channel(
                        &format!("/bodies/{}/sections/{}/wrench", b.name, s.name),
                        "splashdown.BodyWrench",
                        &wrench_schema,
                    )
                })
                .collect::<Result<Vec<_>, Error>>()
        })
        .collect::<Result<_, Error>>()?;
    let mut section_scratch = Vec::new();
    let mut section_viscous = Vec::new();
    let pressure_schema = record::surface_pressure_schema();
    let pressure_channels: Vec<(u16, Option<u16>)> = sim
        .bodies
        .iter()
        .map(|b| {
            Ok((
                recorder.json_channel(
                    &format!("/bodies/{}/pressure", b.name),
                    "splashdown.SurfacePressure",
                    &pressure_schema,
                )?,
                match D {
                    3 => Some(record::foxglove_channel::<foxglove::schemas::PointCloud>(
                        recorder,
                        &format!("/bodies/{}/pressure_cloud", b.name),
                    )?),
                    _ => None,
                },
            ))
        })
        .collect::<Result<_, Error>>()?;
    let energy_channel =
        recorder.json_channel("/energy", "splashdown.Energy", &record::energy_schema())?;
    let mut energy_scratch = Vec::new();
    let mut scene = match case.output.snapshots {
        true => Some(SceneRecorder::new::<D>(
            recorder,
            &sim.bodies,
            case.output.snapshot_decimation.unwrap_or(1),
        )?),
        false => None,
    };
    let snapshot_interval = case.output.snapshot_interval.unwrap_or(end_time / 200.0);
    let mut next_snapshot = 0.0;
    let body_interval = case.output.body_interval.unwrap_or(0.0);
    let mut next_body_sample = 0.0;
    let interval = case.output.probe_interval.unwrap_or(end_time / 500.0);
    let mut next_sample = 0.0;
    let pressure_interval = case.output.pressure_interval.unwrap_or(match D {
        2 => interval,
        _ => snapshot_interval,
    });
    let mut next_pressure = 0.0;
    let (mut surface, mut message, mut cloud_data) = (Vec::new(), Vec::new(), Vec::new());
    let mut pressures = Vec::with_capacity(sim.probes.len());
    let mut averages: Vec<Option<BoxAverage>> = sim
        .probes
        .iter()
        .map(|p| {
            p.sample_period
                .map(|period| BoxAverage::new(period, sim.time))
        })
        .collect();
    let averaged = averages.iter().any(Option::is_some);
    let mut ended = Vec::new();
    let mut last_progress = Instant::now();
    let mut stop_agreed = false;
    // Fault injection for the tests of the stop path: `SPLASHDOWN_FAULT=<step>:<id>` makes
    // particle <id>'s density NaN after step <step> on the rank that owns it;
    // `<step>:rank<r>` that of rank r's own fluid particle with the smallest id (the guards
    // then name it: they name the smallest failing id), which it reports on stderr.
    let fault: Option<(u64, Planted)> = std::env::var("SPLASHDOWN_FAULT").ok().and_then(|v| {
        let (a, b) = v.split_once(':')?;
        let at = match b.trim().strip_prefix("rank") {
            Some(r) => Planted::Rank(r.parse().ok()?),
            None => Planted::Id(b.trim().parse().ok()?),
        };
        Some((a.trim().parse().ok()?, at))
    });
    sim.refresh_cells();
    let mut merge = |data: &mut Vec<u8>, ids: &mut Vec<u32>, stride: usize| {
        if let Some(c) = comm {
            merge_points(c, data, ids, stride);
        }
    };
    if let Some(scene) = scene.as_mut() {
        scene.write_static(recorder, sim, comm.map(|_| &mut merge as _))?;
    }
    loop {
        if let Some(scene) = scene.as_mut() {
            if sim.time >= next_snapshot - 1e-12 * snapshot_interval.max(1.0) {
                scene.snapshot(recorder, sim, comm.map(|_| &mut merge as _))?;
                while next_snapshot <= sim.time + 1e-12 {
                    next_snapshot += snapshot_interval;
                }
            }
        }
        let point_due = sim.time >= next_sample - 1e-12 * interval.max(1.0);
        // Probes with a sampling rate are read every step and record the mean of each period
        // when it ends (sph::probes::BoxAverage); the others at the probe interval.
        if point_due || averaged {
            sim.probe_pressures(&mut pressures);
            if let Some(c) = comm {
                reduce_probes(sim, c, &mut pressures);
            }
            for (k, ((probe, &ch), p)) in
                sim.probes.iter().zip(&channels).zip(&pressures).enumerate()
            {
                let at = to3(&probe.position);
                match &mut averages[k] {
                    None if point_due => {
                        recorder.message(ch, sim.time, &record::probe_message(sim.time, *p, at))?
                    }
                    None => {}
                    Some(avg) => {
                        ended.clear();
                        avg.add(sim.time, *p, |t, mean| ended.push((t, mean)));
                        for &(t, mean) in &ended {
                            recorder.message(ch, t, &record::probe_message(t, mean, at))?;
                        }
                    }
                }
            }
        }
        if point_due {
            // Without bodies the energy goes with the probes' samples.
            if sim.bodies.is_empty() {
                record_energy(recorder, energy_channel, sim, comm, &mut energy_scratch)?;
            }
            while next_sample <= sim.time + 1e-12 {
                next_sample += interval;
            }
        }
        if !sim.bodies.is_empty() && sim.time >= next_pressure - 1e-12 * pressure_interval.max(1.0)
        {
            for (k, &(json, cloud)) in pressure_channels.iter().enumerate() {
                sim.surface_pressures(k, &mut surface);
                if let Some(c) = comm {
                    reduce_surface(c, &mut surface);
                }
                record::surface_pressure_message(sim.time, &surface, &mut message);
                recorder.message(json, sim.time, &message)?;
                if let Some(cloud) = cloud {
                    crate::io::scene::pressure_cloud(
                        sim.time,
                        &surface,
                        &mut cloud_data,
                        &mut message,
                    );
                    recorder.message(cloud, sim.time, &message)?;
                }
            }
            while next_pressure <= sim.time + 1e-12 {
                next_pressure += pressure_interval;
            }
        }
        if !sim.bodies.is_empty() && sim.time >= next_body_sample - 1e-12 {
            sim.split_body_wrenches();
            if let Some(c) = comm {
                let mut v = sim.viscous_parts();
                parallel::sum(c, &mut v);
                sim.set_viscous(&v);
            }
            for (k, (b, &(wc, sc))) in sim.bodies.iter().zip(&body_channels).enumerate() {
                recorder.message(wc, sim.time, &record::wrench_message(sim.time, b))?;
                recorder.message(sc, sim.time, &record::state_message(sim.time, b))?;
                if !section_channels[k].is_empty() {
                    sim.section_wrenches(k, &mut section_scratch);
                    sim.section_viscous_wrenches(k, &mut section_viscous);
                    if let Some(c) = comm {
                        reduce_pairs(c, &mut section_scratch);
                        reduce_pairs(c, &mut section_viscous);
                    }
                    for ((&c, (f, t)), (v, _)) in section_channels[k]
                        .iter()
                        .zip(&section_scratch)
                        .zip(&section_viscous)
                    {
                        recorder.message(
                            c,
                            sim.time,
                            &record::force_torque_message(sim.time, f, t, Some(v)),
                        )?;
                    }
                }
            }
            record_energy(recorder, energy_channel, sim, comm, &mut energy_scratch)?;
            if let Some(scene) = scene.as_mut() {
                scene.frames(recorder, sim)?;
            }
            next_body_sample = sim.time + body_interval;
        }
        recorder.maybe_flush()?;
        if last_progress.elapsed() >= Duration::from_millis(200) {
            progress(&Progress {
                time: sim.time,
                end_time,
                step: sim.step_count,
                dt: sim.dt,
                wall: start.elapsed(),
                simd: sim.params.simd.name(),
                threads: rayon::current_num_threads(),
            });
            last_progress = Instant::now();
        }
        if sim.time >= end_time - 1e-12 {
            return Ok("end_time");
        }
        if opts.max_steps.is_some_and(|m| sim.step_count >= m) {
            return Ok("max_steps");
        }
        let stop = opts
            .stop
            .as_ref()
            .is_some_and(|s| s.load(Ordering::Relaxed));
        // Shared among ranks, every rank stops after the step at which any was told to
        // (the status of `settle`).
        if stop_agreed || (comm.is_none() && stop) {
            return Ok("interrupted");
        }
        // Land exactly on the end time.
        if sim.time + sim.dt > end_time {
            sim.dt = (end_time - sim.time).max(1e-15);
        }
        let mut stepped = sim.step();
        if let Some((c, census)) = ranks {
            let stop = opts
                .stop
                .as_ref()
                .is_some_and(|s| s.load(Ordering::Relaxed));
            match settle(sim, c, Some(census), stepped.as_ref().err(), stop, traffic) {
                Ok(agreed) => stop_agreed = agreed,
                // This rank's own fault keeps its own error (and its type).
                Err(Error::OnRank { rank, .. }) if rank == c.rank() => {}
                Err(e) => stepped = Err(e),
            }
        }
        stepped?;
        if let Some((_, at)) = fault.filter(|f| f.0 == sim.step_count) {
            let rank = comm.map_or(0, |c| c.rank());
            let id = match at {
                Planted::Id(id) => Some(id),
                Planted::Rank(r) if r == rank => sim.smallest_fluid_id(),
                Planted::Rank(_) => None,
            };
            if let Some(id) = id.filter(|&id| sim.plant_nan(id)) {
                eprintln!("fault injected: density of particle {id} on rank {rank} set to NaN");
            }
        }
        after_step(sim);
    }
}
