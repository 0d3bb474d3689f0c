//! [`Simulation`]: owns the particle state and advances it one time step at a time.
//! It is built from a case by [`crate::setup`].

use super::clock::{Stage, StageClock};
use super::eos::Tait;
use super::guards::{self, GuardLimits, StepInfo};
use super::integrator::{self, Integrator, SavedState, StepOptions};
use super::kernel::{KernelFn, KernelKind, KernelShape};
use super::lanes::SimdPath;
use super::math::{Real, Vect};
use super::neighbours::CellList;
use super::pairs::{self, ExtraRates, PairData, PairTerms, Pressure};
use super::particles::{gather, Kind, Particles, PermuteScratch};
use super::physics::damping::{self, Damping};
use super::physics::density_diffusion::DensityDiffusion;
use super::physics::shepard;
use super::probes::{self, Probe};
use super::refinement::{LevelBox, Refinement};
use super::rigid::{self, BodyDynamics, BodyPose, BodyState, Drive};
use super::walls::{WallInputs, WallModel};
use crate::error::Error;
use crate::with_kernel;

#[path = "exchange.rs"]
mod exchange;
pub use exchange::{pair_of, six, Census, RankShare};
use rayon::prelude::*;

/// How c₀ was chosen, for `check` and the run summary.
#[derive(Debug, Clone)]
pub struct SoundSpeedChoice {
    pub c0: Real,
    /// The rule, in words.
    pub rule: String,
    /// The reference (largest expected) flow speed (m/s).
    pub v_ref: Real,
}

/// The numbers a run uses, derived from the case (SI units).
#[derive(Debug, Clone)]
pub struct Params<const D: usize> {
    /// Particle spacing dp (m).
    pub dp: Real,
    /// Smoothing length h (m) at the case's spacing (level 0).
    pub h: Real,
    /// Smoothing length of the finest particles (m): h, or h/2^L with refinement to level L.
    /// The time step and the cell list are sized by it.
    pub h_min: Real,
    /// Refinement regions; None for a uniform run, which then costs nothing of it.
    pub refinement: Option<Refinement<D>>,
    pub kernel: KernelKind,
    /// Factor on the kernel gradient: 1/κ_L with `gradient_correction: lattice`
    /// ([`crate::sph::kernel::GradientCorrection`]), else 1.
    pub gradient_scale: Real,
    pub eos: Tait,
    /// How c₀ was chosen.
    pub sound_speed: SoundSpeedChoice,
    pub viscosity_alpha: Real,
    /// Monaghan's quadratic viscosity β (0: off).
    pub viscosity_beta: Real,
    /// δ⁺-SPH's shifting of every fluid particle (R, n, the surface's λ), when it is on
    /// ([`crate::sph::physics::shifting::delta_plus_shift`]).
    pub shifting: Option<(Real, u32, Real)>,
    /// Riemann-solver SPH's limiter η when it is on ([`crate::sph::physics::riemann`]);
    /// [`crate::sph::physics::riemann::NO_LIMITER`] for none (β = 1).
    pub riemann: Option<Real>,
    pub boundary_viscosity: Real,
    pub density_diffusion: DensityDiffusion,
    pub xsph_epsilon: Option<Real>,
    pub shepard_every: Option<u32>,
    pub thermal_energy: bool,
    pub wall_model: WallModel,
    pub integrator: Integrator,
    pub cfl: Real,
    pub fixed_dt: Option<Real>,
    /// Per-level time stepping (`time_step.per_level`): a fluid particle of refinement level
    /// ℓ advances with 2^(L−ℓ) times the finest dt ([`integrator::level_kick_drift`]).
    pub per_level: bool,
    pub gravity: Vect<D>,
    /// Level of the still-water surface that hydrostatic densities refer to (m).
    pub still_water_level: Real,
    /// Domain, density band and time-step floor of the guards.
    pub guards: GuardLimits<D>,
    /// The box the cell grid covers (m); particles beyond it (spray above an open top) are
    /// clamped into its edge cells, which keeps the search exact at some cost in candidates.
    pub grid: (Vect<D>, Vect<D>),
    /// The symmetry planes that cut the scene (half or quarter): body wrenches and energies
    /// are the whole scene's (see `config::SymmetrySpec`).
    pub mirrors: super::mirror::Mirrors,
    /// Absorbing layers along tank walls (none: no damping stage in the step).
    pub damping: Damping,
    /// The pair loop's lanes ([`SimdPath::from_env`] when built from a case).
    pub simd: SimdPath,
}

/// The SPH state and its scratch buffers.
pub struct Simulation<const D: usize> {
    pub params: Params<D>,
    pub particles: Particles<D>,
    pub probes: Vec<Probe<D>>,
    /// Simulated time (s).
    pub time: Real,
    /// Steps taken.
    pub step_count: u64,
    /// The time step the next step will take (s).
    pub dt: Real,
    /// The time step the last step took (s).
    pub last_dt: Real,
    cells: CellList<D>,
    saved: SavedState<D>,
    /// The XSPH sums and du/dt with the rates (empty unless XSPH or thermal energy is on).
    extra: Vec<ExtraRates<D>>,
    /// Whether the rates (in `pair_sums`) are those of the current state (the leapfrog
    /// reuses them).
    rates_current: bool,
    /// The largest fluid rates of the last evaluation, for the time step.
    rate_maxima: pairs::RateMaxima,
    /// Sorts by cell so far.
    pub sorts: u64,
    /// Σ dt·max|v| over the steps since the last sort (m): how far any particle can have
    /// moved since ([`Simulation::update_cells`]).
    travelled: Real,
    press: Vec<Real>,
    pair_data: PairData<D>,
    /// The half-shell pair loop's sums (scratch of the evaluation).
    pair_sums: pairs::PairSums<D>,
    /// The one reusable buffer of a sort's permutation (a float a particle).
    permute_scratch: PermuteScratch,
    wall_state: Vec<(Real, Real)>,
    /// The images of the particles in front of the symmetry planes (empty without them).
    images: super::mirror::Images,
    /// Wall time of each stage of the step so far.
    pub clock: StageClock,
    filtered: Vec<Real>,
    /// Acceleration of each body over the last step (for the extrapolated wall pressure).
    body_acc: Vec<Vect<D>>,
    /// The body particles (sorted order) and the viscous part of their last pair-loop
    /// acceleration ([`Simulation::split_body_wrenches`]); empty until asked for.
    viscous_index: Vec<u32>,
    viscous_acc: Vec<Vect<D>>,
    /// The points of a probe's face ([`Simulation::probe_pressures`]).
    face_scratch: Vec<Vect<D>>,
    /// δ⁺-SPH shifting's sums ([`pairs::shifting_sums`]).
    shift_sums: Vec<super::physics::shifting::ShiftSums<D>>,
    /// Each body's angular velocity at the start of the step (for the work on the fluid).
    body_angvel: Vec<nalgebra::Vector3<Real>>,
    /// The bodies as the fluid sees them, and what moves them.
    pub bodies: Vec<BodyState>,
    dynamics: Option<Box<dyn BodyDynamics>>,
    /// The refinement boxes at the bodies' current poses (scratch).
    level_boxes: Vec<LevelBox<D>>,
    /// Particles created by splitting so far.
    pub split_particles: usize,
    /// (mother, daughter) of the last split (scratch).
    births: Vec<(u32, u32)>,
    /// Shifting displacements at level interfaces (scratch).
    shifts: Vec<Vect<D>>,
    /// Renormalised density gradients (Antuono's diffusion only; scratch).
    grad_scratch: Vec<Vect<D>>,
    /// The pair loop's kernel sums for shifting (variable resolution only; else empty).
    interface: Vec<pairs::InterfaceSum<D>>,
    /// Per-level time stepping: the substep of the cycle of 2^L finest steps the next step
    /// takes, the pass's own sums and extra rates (of which the particles whose steps end
    /// take theirs into `pair_sums` and `extra`), each bin's largest |a| from its last
    /// evaluation (m/s²) and the cycle's largest viscous criterion.
    substep: u32,
    level_sums: pairs::PairSums<D>,
    level_extra: Vec<ExtraRates<D>>,
    bin_acc: Vec<Real>,
    cycle_visc: Real,
    /// The particles (sorted order) whose rates the pass wants, and their cells.
    wanted: Vec<bool>,
    wanted_cells: Vec<u64>,
    /// The decomposition this rank's particles are a part of (`sph::domain`; None in a
    /// run of one process), and which of them are other ranks' (empty then).
    slabs: Option<super::domain::Slabs>,
    ghost: Vec<bool>,
    halo: exchange::Halo,
    /// A decomposed run's initial wrench, for its first step ([`Simulation::prime`]).
    primed: Option<Vec<Real>>,
}

impl<const D: usize> Simulation<D> {
    /// A simulation of `particles` (fluid, walls and seeded bodies) with the given parameters
    /// and probes; `bodies` are moved by `dynamics` (None when there are no bodies).
    pub fn new(
        params: Params<D>,
        particles: Particles<D>,
        probes: Vec<Probe<D>>,
        bodies: Vec<BodyState>,
        dynamics: Option<Box<dyn BodyDynamics>>,
        dt0: Real,
    ) -> Self {
        // (`Case::validate` refuses both with the field named.)
        assert!(
            !params.per_level
                || (params.integrator == Integrator::Leapfrog && !params.thermal_energy),
            "per-level time stepping needs the leapfrog and no thermal energy"
        );
        let mut particles = particles;
        particles.shrink_to_fit();
        let n = particles.len();
        let search = params.kernel.kappa() * params.h_min * cell_skin(D);
        let (lo, hi) = params.grid;
        let cells = if params.refinement.is_some() {
            CellList::with_levels(lo, hi, search, CELL_REACH, params.h_min, params.h)
        } else {
            CellList::new(lo, hi, search, CELL_REACH)
        };
        Self {
            particles,
            probes,
            time: 0.0,
            step_count: 0,
            dt: dt0,
            last_dt: 0.0,
            cells,
            saved: SavedState::default(),
            extra: if params.xsph_epsilon.is_some() || params.thermal_energy {
                vec![ExtraRates::default(); n]
            } else {
                Vec::new()
            },
            rates_current: false,
            rate_maxima: pairs::RateMaxima::default(),
            sorts: 0,
            travelled: 0.0,
            // With dynamic boundary particles every pressure is the EOS of the density, found
            // where it is needed ([`Simulation::pressure_of`]) rather than kept (8 B a particle).
            press: if params.wall_model.evolves_density() {
                Vec::new()
            } else {
                vec![0.0; n]
            },
            pair_data: PairData::default(),
            pair_sums: pairs::PairSums::default(),
            permute_scratch: PermuteScratch::default(),
            wall_state: if params.wall_model.evolves_density() {
                Vec::new()
            } else {
                vec![(0.0, 0.0); n]
            },
            images: Default::default(),
            clock: StageClock::default(),
            filtered: if params.shepard_every.is_some() {
                vec![0.0; n]
            } else {
                Vec::new()
            },
            body_acc: vec![Vect::<D>::zeros(); bodies.len()],
            viscous_index: Vec::new(),
            viscous_acc: Vec::new(),
            face_scratch: Vec::new(),
            shift_sums: Vec::new(),
            body_angvel: vec![nalgebra::Vector3::zeros(); bodies.len()],
            bodies,
            dynamics,
            params,
            level_boxes: Vec::new(),
            split_particles: 0,
            births: Vec::new(),
            shifts: Vec::new(),
            interface: Vec::new(),
            substep: 0,
            level_sums: pairs::PairSums::default(),
            level_extra: Vec::new(),
            bin_acc: Vec::new(),
            cycle_visc: 0.0,
            wanted: Vec::new(),
            wanted_cells: Vec::new(),
            grad_scratch: Vec::new(),
            slabs: None,
            ghost: Vec::new(),
            halo: Default::default(),
            primed: None,
        }
    }

    /// Advances the state by one time step and returns the dt taken.
    ///
    /// 0. Refinement, when the case has it: particles that have entered a finer region (one
    ///    around a body moves with it) split into 2^D daughters ([`Refinement::split`]).
    ///
    /// Symplectic integrator:
    /// 1. Sort particles by cell (memory locality) and rebuild the cell list, unless the last
    ///    list still holds for the whole step (cells carry a skin of [`cell_skin`]).
    /// 2. Predictor: pressure from the EOS and the wall model at state n, pair loop, half step.
    /// 3. Corrector: the same at state n+½, then the full step.
    ///
    /// Leapfrog integrator (one pair-loop evaluation):
    /// 1. One pass with the last rates: kick by ½dt, keep the half step, drift by dt, and
    ///    predict v and ρ to n+1 for the velocity-dependent terms. With dynamic walls the
    ///    particles keep the half step and the fill of 3 predicts from it and the rates
    ///    (no copy of v and ρ: 32 B a particle in 3D).
    /// 2. Re-sort by cell if particles have moved too far for the last cell list (the half
    ///    step, or the rates the prediction reads, move along).
    /// 3. Pressure, wall model and pair loop at n+1; kick by ½dt from the half step.
    ///
    /// Leapfrog with per-level time steps (`per_level`; the step is one finest dt, a
    /// substep of a cycle of 2^L; [`integrator::level_kick_drift`]):
    /// 1. Kick the bins whose steps start, keep their half steps, drift every particle by dt,
    ///    predict the others' v and ρ to the substep's end.
    /// 2. Re-sort as above (the half steps and the rates move along).
    /// 3. Pressure, wall model and pair loop for the particles whose steps end (the others
    ///    walk only the rows that hold one), which take their new rates and kick.
    ///
    /// Then, for all:
    /// 4. With refinement, particle shifting at level interfaces
    ///    ([`crate::sph::physics::shifting`]) of the particles whose steps ended.
    /// 5. Absorbing layers along the tank walls, if the case has any: density relaxed towards
    ///    hydrostatic and velocity damped ([`damping::apply_damping`]), over each ended step.
    /// 6. Shepard density filter every N steps, if the case asks for it (per level: at the
    ///    end of a cycle).
    /// 7. Next dt (Monaghan–Kos, from the last rates) unless dt is fixed (per level: at the
    ///    end of a cycle, from each bin's largest |a| at its own h).
    /// 8. Guards: non-finite values, particles out of the domain, density out of its band,
    ///    dt below its floor; the first violation stops the step with an error.
    ///
    /// The step runs on a worker of the thread pool ([`rayon::scope`]): every parallel stage
    /// inside then forks on the worker, where a call from outside the pool would hand its work
    /// over and sleep until it is done (a round of thread wake-ups per stage, which on a
    /// 20,000-particle 2D run cost a tenth of the step).
    ///
    /// Compiled once, in the library, for 2D and 3D ([`super::instances`]).
    pub fn step(&mut self) -> Result<Real, Error> {
        super::instances::step(self)
    }

    /// [`Simulation::step`] itself, instantiated by [`super::instances`] only.
    pub(crate) fn step_generic(&mut self) -> Result<Real, Error> {
        rayon::scope(|_| with_kernel!(self.params.kernel, K => self.step_with::<K>()))
    }

    /// The run's kernel at h, its gradient scaled by `params.gradient_scale`.
    fn kernel<K: KernelShape>(&self) -> KernelFn<K> {
        KernelFn::<K>::new(self.params.h, D).with_gradient_scale(self.params.gradient_scale)
    }

    fn step_with<K: KernelShape>(&mut self) -> Result<Real, Error> {
        let kernel = self.kernel::<K>();
        self.clock.start();
        if let Some(w) = self.primed.take() {
            self.set_wrenches(&w);
        }
        // 0. Refinement.
        self.refine();
        self.clock.lap(Stage::Refine);
        let dt = self.dt;
        let opts = StepOptions {
            xsph_epsilon: self.params.xsph_epsilon.unwrap_or(0.0),
            boundary_density: self.params.wall_model.evolves_density(),
            rho0: self.params.eos.rho0,
        };
        match self.params.integrator {
            Integrator::Symplectic => {
                // Bodies move to n+1 first (first order in the body coupling); both evaluations
                // see them there.
                self.advance_bodies(dt);
                self.clock.lap(Stage::Bodies);
                // 1. Neighbour search (valid until the end of the step).
                let lookahead = dt * self.max_speed();
                self.update_cells(Carry::Nothing, lookahead);
                self.clock.lap(Stage::Cells);
                // 2. Predictor.
                let masked = self.mark_owned();
                self.evaluate_rates(&kernel, None, masked);
                let p = &mut self.particles;
                integrator::predictor(
                    dt,
                    &opts,
                    &p.kind,
                    &self.pair_sums,
                    &self.extra,
                    &mut p.pos,
                    &mut p.vel,
                    &mut p.rho,
                    &mut p.energy,
                    &mut self.saved,
                );
                self.clock.lap(Stage::Integrate);
                // 3. Corrector.
                self.evaluate_rates(&kernel, None, masked);
                let p = &mut self.particles;
                integrator::corrector(
                    dt,
                    &opts,
                    &p.kind,
                    &self.pair_sums,
                    &self.extra,
                    &self.saved,
                    &mut p.pos,
                    &mut p.vel,
                    &mut p.rho,
                    &mut p.energy,
                );
                self.clock.lap(Stage::Integrate);
                self.sum_body_wrenches();
                self.clock.lap(Stage::Bodies);
            }
            Integrator::Leapfrog if self.params.per_level => {
                if !self.rates_current {
                    // Every particle's rates, and a cycle that starts with them.
                    self.sort_by_cell(Carry::Nothing);
                    self.clock.lap(Stage::Cells);
                    self.evaluate_levels(&kernel, None);
                    self.sum_body_wrenches();
                    self.clock.lap(Stage::Bodies);
                    self.substep = 0;
                }
                let k = self.substep;
                if k == 0 {
                    self.cycle_visc = 0.0;
                }
                // 1. Kick the bins whose steps start, drift every particle by dt, predict.
                let (top, p) = (self.top_level(), &mut self.particles);
                let (kind, level) = (&p.kind, &p.level);
                let bin = |i: usize| bin_of(top, kind[i], level, i);
                integrator::level_kick_drift(
                    dt,
                    k,
                    bin,
                    &opts,
                    kind,
                    &self.pair_sums,
                    &self.extra,
                    &mut p.pos,
                    &mut p.vel,
                    &mut p.rho,
                    &mut self.saved,
                );
                self.rates_current = false;
                self.clock.lap(Stage::Integrate);
                self.advance_bodies(dt);
                self.clock.lap(Stage::Bodies);
                // 2. The cell list (the half steps and the rates move along).
                self.update_cells(Carry::Levels, 0.0);
                self.clock.lap(Stage::Cells);
                // 3. Rates of the particles whose steps end, and their closing kick.
                self.evaluate_levels(&kernel, Some(k));
                self.sum_body_wrenches();
                self.clock.lap(Stage::Bodies);
                let p = &mut self.particles;
                let (kind, level) = (&p.kind, &p.level);
                let bin = |i: usize| bin_of(top, kind[i], level, i);
                integrator::level_kick(
                    dt,
                    k,
                    bin,
                    &opts,
                    kind,
                    &self.pair_sums,
                    &self.saved,
                    &mut p.vel,
                    &mut p.rho,
                );
                self.rates_current = true;
                self.clock.lap(Stage::Integrate);
            }
            Integrator::Leapfrog => {
                if !self.rates_current {
                    self.sort_by_cell(Carry::Nothing);
                    self.clock.lap(Stage::Cells);
                    let masked = self.mark_owned();
                    self.evaluate_rates(&kernel, None, masked);
                    self.sum_body_wrenches();
                    self.clock.lap(Stage::Bodies);
                }
                // Dynamic boundary particles: the evaluation reads v and ρ in the fill
                // alone, which predicts them from the half step the particles keep.
                let in_fill = self.params.wall_model.evolves_density();
                // 1. Kick, drift and predict with the last rates, keeping the half step in
                //    `saved` (or in the particles, the rates kept for the fill's prediction).
                let p = &mut self.particles;
                integrator::leapfrog_kick_drift(
                    dt,
                    &opts,
                    &p.kind,
                    &self.pair_sums,
                    &self.extra,
                    &mut p.pos,
                    &mut p.vel,
                    &mut p.rho,
                    &mut p.energy,
                    (!in_fill).then_some(&mut self.saved),
                );
                self.rates_current = false;
                self.clock.lap(Stage::Integrate);
                // Bodies to n+1 with the wrench of the last evaluation (body::coupling).
                self.advance_bodies(dt);
                self.clock.lap(Stage::Bodies);
                // 2. The cell list for the new positions (the half step, or the rates the
                //    prediction reads, move along).
                self.update_cells(
                    if in_fill {
                        Carry::Prediction
                    } else {
                        Carry::Saved
                    },
                    0.0,
                );
                self.clock.lap(Stage::Cells);
                // 3. Rates at n+1 (and the bodies' wrench) and the closing kick; a decomposed
                //    run's own particles' only (the ghosts' come from their owners).
                let masked = self.mark_owned();
                self.evaluate_rates(&kernel, in_fill.then_some((0.5 * dt, opts)), masked);
                self.sum_body_wrenches();
                self.clock.lap(Stage::Bodies);
                let p = &mut self.particles;
                integrator::leapfrog_kick(
                    dt,
                    &opts,
                    &p.kind,
                    &self.pair_sums,
                    &self.extra,
                    (!in_fill).then_some(&self.saved),
                    &mut p.vel,
                    &mut p.rho,
                    &mut p.energy,
                );
                self.rates_current = true;
                self.clock.lap(Stage::Integrate);
            }
        }
        self.time += dt;
        self.last_dt = dt;
        self.step_count += 1;
        // Per-level time stepping: whether this step closed a cycle (every particle's step
        // ended with it).
        let top = self.top_level();
        let per_level = self.params.per_level;
        let substep = self.substep;
        let cycle_end = !per_level || integrator::step_ends(substep, u32::from(top));
        let clock = StepClock {
            per_level,
            top,
            substep,
            dt,
        };
        // 4. Shifting: of every fluid particle with δ⁺-SPH's law, or at level interfaces (of
        //    the particles whose steps ended).
        if self.params.shifting.is_some() {
            self.shift_fluid(&kernel, clock);
        } else {
            self.shift_interfaces(clock);
        }
        // 5. Absorbing layers, over each ended step.
        if self.params.damping.is_active() {
            let p = &mut self.particles;
            let (kind, level) = (&p.kind, &p.level);
            damping::apply_damping(
                &self.params.damping,
                &self.params.eos,
                &self.params.gravity,
                self.params.still_water_level,
                |i| clock.ended(kind[i], level, i),
                kind,
                &p.pos,
                &mut p.vel,
                &mut p.rho,
            );
        }
        if per_level {
            self.substep = if cycle_end { 0 } else { substep + 1 };
        }
        // 6. Shepard filter (at the end of a cycle with per-level time stepping).
        if let Some(n) = self.params.shepard_every {
            if cycle_end && self.step_count.is_multiple_of(n as u64) {
                let p = &self.particles;
                shepard::shepard_filter(&kernel, &self.cells, p.view(), &mut self.filtered);
                std::mem::swap(&mut self.particles.rho, &mut self.filtered);
            }
        }
        // 7. Next time step (kept over a cycle with per-level time stepping).
        if self.params.fixed_dt.is_none() && per_level {
            if cycle_end {
                let c_max = self.pair_data.max_sound_speed().max(self.params.eos.c0);
                self.dt = self.level_dt(c_max);
            }
        } else if self.params.fixed_dt.is_none() {
            if !self.ghost.is_empty() {
                // Decomposed: a ghost near the halo's edge misses neighbours, so its rates are
                // not its owner's (they are replaced after the step); max |a| is the own fluid's.
                self.rate_maxima.acc = self.owned_max_acc();
            }
            let c_max = self.pair_data.max_sound_speed().max(self.params.eos.c0);
            self.dt = integrator::monaghan_kos_dt(
                self.params.cfl,
                self.params.h_min,
                c_max,
                &self.rate_maxima,
            );
        }
        self.clock.lap(Stage::Corrections);
        // 8. Guards.
        let p = &self.particles;
        let at = StepInfo {
            step: self.step_count,
            time: self.time,
            dt: self.dt,
        };
        // Pressures not kept are the EOS of the densities, which the guard checks (finite, and
        // the fluid's within its band): finite for any density below 10⁴⁴ ρ₀ (a boundary
        // particle beyond that makes the fluid around it fail the next check).
        let press = &self.press;
        let stored = !press.is_empty();
        guards::check(
            &self.params.guards,
            at,
            &p.id,
            &p.kind,
            &p.pos,
            &p.vel,
            &p.rho,
            |i| if stored { press[i] } else { 0.0 },
            &self.ghost,
        )?;
        if let Some(dynamics) = self.dynamics.as_deref() {
            guards::inside_thin_body(at, &self.bodies, dynamics, &p.id, &p.kind, &p.pos)?;
        }
        self.clock.lap(Stage::Guards);
        Ok(dt)
    }

    /// Rates at the current state:
    /// 1. fluid pressure from the EOS;
    /// 2. boundary density and pressure from the wall model (with dynamic boundary particles,
    ///    1 and 2 are the EOS for every particle, done in the fill of 3);
    /// 3. the pair loop over the packed neighbour data (filled with the hydrostatic reference
    ///    density of the Fourtakas term, when it is on), which also reduces the time step's
    ///    maxima.
    ///
    /// `predict` = (½dt, options): the particles hold the leapfrog's half step and
    /// `pair_sums` the last rates, from which the fill predicts v and ρ to n+1
    /// ([`integrator::leapfrog_kick_drift`]; dynamic boundary particles only, whose
    /// evaluation reads v and ρ in the fill alone).
    fn evaluate_rates<K: KernelShape>(
        &mut self,
        kernel: &KernelFn<K>,
        predict: Option<(Real, StepOptions)>,
        masked: bool,
    ) {
        let eos = self.params.eos;
        let p = &mut self.particles;
        // 1. Equation of state, and 2. the wall model's boundary state. Dynamic boundary
        //    particles take the EOS too and need nothing else, so for them both are folded
        //    into the fill of the pair data below.
        let fold_eos = self.params.wall_model.evolves_density();
        if !fold_eos {
            (&mut self.press[..], &p.rho[..], &p.kind[..])
                .into_par_iter()
                .with_min_len(1024)
                .for_each(|(pr, &rho, k)| {
                    if k.is_fluid() {
                        *pr = eos.pressure(rho);
                    }
                });
            self.params.wall_model.boundary_state(
                kernel,
                &self.cells,
                &WallInputs {
                    eos: &eos,
                    gravity: &self.params.gravity,
                    body_acc: &self.body_acc,
                    images: self.params.mirrors.images.then_some(&self.params.mirrors),
                },
                &mut p.rho,
                &mut self.press,
                &p.kind,
                &p.pos,
                &p.mass,
                &p.h,
                &mut self.wall_state,
            );
        }
        self.clock.lap(Stage::Boundary);
        // 2b. Walls beyond a symmetry plane: the images of the particles in front of it.
        if self.params.mirrors.images {
            self.images.refresh(
                &self.params.mirrors,
                !fold_eos,
                &mut p.pos,
                &mut p.vel,
                &mut p.rho,
                &mut self.press,
            );
        }
        self.clock.lap(Stage::Mirror);
        // 3. Pair loop.
        let terms = PairTerms::new(&self.params);
        debug_assert!(predict.is_none() || fold_eos);
        let (vel, rho, kind, rates) = (&p.vel, &p.rho, &p.kind, &self.pair_sums);
        let (lo, hi) = &self.params.guards.domain;
        self.pair_data.fill(
            &eos,
            &((lo + hi) * 0.5),
            &p.pos,
            |i| match &predict {
                None => (vel[i], rho[i]),
                Some((half, opts)) => {
                    integrator::predicted(*half, opts, &kind[i], &rates.rates(i), vel[i], rho[i])
                }
            },
            &p.mass,
            self.params.refinement.is_some().then_some(&p.h),
            if self.params.refinement.is_some() {
                &p.level
            } else {
                &[]
            },
            &p.kind,
            if fold_eos {
                Pressure::FromEos
            } else {
                Pressure::Given(&self.press)
            },
            (terms.fourtakas && terms.hydrostatic.is_none())
                .then_some((&self.params.gravity, self.params.still_water_level)),
        );
        if terms.antuono {
            pairs::density_gradients(
                kernel,
                &self.cells,
                &terms,
                &p.kind,
                &mut self.pair_data,
                &mut self.grad_scratch,
            );
        }
        if terms.variable_h {
            self.interface
                .resize(p.len(), pairs::InterfaceSum::default());
        }
        // Per-level time stepping evaluates into the pass's own sums, from which only the
        // particles whose steps end take theirs (Simulation::evaluate_levels).
        let (sums, extra) = if self.params.per_level {
            if terms.xsph || terms.energy {
                self.level_extra.resize(p.len(), ExtraRates::default());
            }
            (&mut self.level_sums, &mut self.level_extra)
        } else {
            (&mut self.pair_sums, &mut self.extra)
        };
        self.rate_maxima = pairs::compute_rates(
            self.params.simd,
            kernel,
            &self.cells,
            &terms,
            &p.kind,
            &self.pair_data,
            sums,
            extra,
            &mut self.interface,
            masked.then_some(pairs::Activity {
                wanted: &self.wanted,
                cells: &self.wanted_cells,
            }),
        );
        self.clock.lap(Stage::Pairs);
    }

    /// The finest refinement level (0 without refinement): per-level time stepping runs
    /// cycles of 2^this finest steps.
    fn top_level(&self) -> u8 {
        self.params.refinement.as_ref().map_or(0, |r| r.max_level)
    }

    /// Per-level time stepping's evaluation ([`Simulation::evaluate_rates`] into the pass's
    /// own sums): the particles whose steps end with substep `ending` (every particle for
    /// None) take their new rates, extra rates and their bin's largest |a|; the others keep
    /// the rates their steps run on.
    fn evaluate_levels<K: KernelShape>(&mut self, kernel: &KernelFn<K>, ending: Option<u32>) {
        let top = self.top_level();
        let ends = |kind: &[Kind], level: &[u8], i: usize| {
            ending.is_none_or(|k| integrator::step_ends(k, bin_of(top, kind[i], level, i)))
        };
        // The rates wanted: of the particles whose steps end, fluid or body, and of dynamic
        // boundary particles (their density); tank walls under the other wall models have
        // their state from the wall model, not from the pair loop.
        let masked = ending.is_some() && top > 0;
        if masked {
            let p = &self.particles;
            let dbc = self.params.wall_model.evolves_density();
            self.wanted.resize(p.len(), false);
            self.wanted
                .par_iter_mut()
                .enumerate()
                .with_min_len(4096)
                .for_each(|(i, w)| {
                    *w = match p.kind[i] {
                        Kind::Fluid => ends(&p.kind, &p.level, i),
                        Kind::Body(_) => true,
                        Kind::Wall => dbc,
                    }
                });
            let wanted = &self.wanted;
            self.cells.mark_cells(&mut self.wanted_cells, |i| wanted[i]);
        }
        self.evaluate_rates(kernel, None, masked);
        let p = &self.particles;
        let (kind, level) = (&p.kind, &p.level);
        let ends = |i: usize| ends(kind, level, i);
        self.cycle_visc = self.cycle_visc.max(self.rate_maxima.visc_dt);
        self.bin_acc.resize(top as usize + 1, 0.0);
        let largest = if ending.is_none() {
            std::mem::swap(&mut self.pair_sums, &mut self.level_sums);
            std::mem::swap(&mut self.extra, &mut self.level_extra);
            // Every particle's: the bins' maxima from the rates themselves.
            let mut m: [Real; pairs::BINS] = [0.0; pairs::BINS];
            for (i, k) in kind.iter().enumerate() {
                if k.is_fluid() {
                    let b = bin_of(top, *k, level, i) as usize;
                    m[b] = m[b].max(self.pair_sums.acc(i).norm_squared());
                }
            }
            m
        } else {
            if !self.extra.is_empty() {
                (&mut self.extra[..], &self.level_extra[..])
                    .into_par_iter()
                    .enumerate()
                    .with_min_len(4096)
                    .for_each(|(i, (e, &f))| {
                        if ends(i) {
                            *e = f;
                        }
                    });
            }
            self.pair_sums.take_rates_from(&self.level_sums, kind, |i| {
                ends(i).then(|| bin_of(top, kind[i], level, i) as usize)
            })
        };
        // Each ending bin's largest |a| over its fluid particles (the pass's own maximum also
        // holds the sums of particles whose steps go on, which are not rates).
        for (b, acc) in self.bin_acc.iter_mut().enumerate() {
            if ending.is_none_or(|k| integrator::step_ends(k, b as u32)) {
                *acc = largest[b].sqrt();
            }
        }
    }

    /// Per-level time stepping's next finest dt, at the end of a cycle: the largest that
    /// keeps every bin b within its Monaghan–Kos limit at h_min·2^b over its 2^b substeps.
    fn level_dt(&self, c_max: Real) -> Real {
        self.bin_acc
            .iter()
            .enumerate()
            .map(|(b, &acc)| {
                let scale = integrator::bin_step(1.0, b as u32);
                let maxima = pairs::RateMaxima {
                    acc,
                    visc_dt: self.cycle_visc,
                };
                integrator::monaghan_kos_dt(
                    self.params.cfl,
                    self.params.h_min * scale,
                    c_max,
                    &maxima,
                ) / scale
            })
            .fold(Real::INFINITY, Real::min)
    }

    /// Pressure at every probe (Pa), `None` where the probe is dry: at a point, or the mean
    /// over a transducer's face ([`probes::face_points`], every half of the finest particle
    /// spacing; a dry point of the face counts 0 Pa, the face is dry if all of it is).
    pub fn probe_pressures(&mut self, out: &mut Vec<Option<Real>>) {
        self.place_probes();
        out.clear();
        let p = &self.particles;
        let spacing = 0.5 * self.params.dp * self.params.h_min / self.params.h;
        let mut points = std::mem::take(&mut self.face_scratch);
        with_kernel!(self.params.kernel, K => {
            let kernel = self.kernel::<K>();
            let read = |x: &Vect<D>| probes::interpolate_pressure(
                &kernel, &self.cells, &self.params.eos, x, p.view(),
            );
            for probe in &self.probes {
                let Some(face) = &probe.face else {
                    out.push(read(&probe.position));
                    continue;
                };
                let local = face.normal.expect("placed");
                let normal = match probe.attached {
                    Some((k, _)) => {
                        let n = self.bodies[k].pose.rotation
                            * nalgebra::Vector3::from_fn(|i, _| if i < D { local[i] } else { 0.0 });
                        Vect::<D>::from_fn(|i, _| n[i])
                    }
                    None => local,
                };
                probes::face_points(&probe.position, &normal, face.diameter, spacing, &mut points);
                let (mut sum, mut wet) = (0.0, false);
                for x in points.iter() {
                    if let Some(v) = read(x) {
                        sum += v;
                        wet = true;
                    }
                }
                out.push(wet.then(|| sum / points.len() as Real));
            }
        });
        self.face_scratch = points;
    }

    /// Moves the probes attached to a body with it, r = x + R·r_local, and gives a face on a
    /// body without a normal of its own the normal of the body's nearest surface sample.
    fn place_probes(&mut self) {
        for probe in &mut self.probes {
            if let Some((k, local)) = probe.attached {
                let body = &self.bodies[k];
                let pose = &body.pose;
                let l3 = nalgebra::Vector3::from_fn(|i, _| if i < D { local[i] } else { 0.0 });
                let r = pose.origin + pose.rotation * l3;
                probe.position = Vect::<D>::from_fn(|i, _| r[i]);
                if let Some(face) = probe.face.as_mut().filter(|f| f.normal.is_none()) {
                    let samples = &body.samples;
                    let nearest = (0..samples.local.len()).min_by(|&a, &b| {
                        (samples.local[a] - l3)
                            .norm_squared()
                            .total_cmp(&(samples.local[b] - l3).norm_squared())
                    });
                    // A body without readout samples (none seeded): the face lies across
                    // the direction from the body's origin.
                    let n = nearest.map_or(l3, |s| samples.normal[s]);
                    let n = Vect::<D>::from_fn(|i, _| n[i]);
                    face.normal = Some(if n.norm() > 0.0 {
                        n.normalize()
                    } else {
                        Vect::<D>::from_fn(|i, _| if i == crate::sph::math::UP { 1.0 } else { 0.0 })
                    });
                }
            }
        }
    }

    /// Splits each body's wrench of the last evaluation into its viscous part
    /// ([`pairs::body_viscous_accelerations`]: the artificial viscosity's share of the pair
    /// terms on the body's particles, summed as [`rigid::sum_wrenches`] sums the whole) and
    /// the rest, the pressure part: sets [`BodyState::force_viscous`] and
    /// [`BodyState::torque_viscous`]. Outside the step (for recordings), and only when asked.
    pub fn split_body_wrenches(&mut self) {
        if self.bodies.is_empty() {
            return;
        }
        let p = &self.particles;
        let terms = PairTerms::new(&self.params);
        with_kernel!(self.params.kernel, K => {
            let kernel = self.kernel::<K>();
            pairs::body_viscous_accelerations(
                &kernel,
                &self.cells,
                &terms,
                &p.kind,
                &self.pair_data,
                &mut self.viscous_index,
                &mut self.viscous_acc,
            );
        });
        let (index, acc) = (&self.viscous_index, &self.viscous_acc);
        let ghost = &self.ghost;
        let mut out = Vec::new();
        rigid::wrenches(
            &self.bodies,
            &p.kind,
            &p.pos,
            &p.mass,
            |i| match ghost.get(i) {
                Some(true) => Vect::<D>::zeros(),
                _ => viscous_of(index, acc, i),
            },
            self.params.mirrors,
            &mut out,
        );
        for (b, (f, t)) in self.bodies.iter_mut().zip(out) {
            b.force_viscous = Some(f);
            b.torque_viscous = Some(t);
        }
    }

    /// The viscous part of the wrench on each of body `k`'s sections, as
    /// [`Simulation::section_wrenches`] gives the whole, from the last
    /// [`Simulation::split_body_wrenches`].
    pub fn section_viscous_wrenches(
        &self,
        k: usize,
        out: &mut Vec<(nalgebra::Vector3<Real>, nalgebra::Vector3<Real>)>,
    ) {
        let (index, acc) = (&self.viscous_index, &self.viscous_acc);
        self.sections_of(k, |i| viscous_of(index, acc, i), out);
    }

    /// The force and torque on each of body `k`'s sections from the last pair loop, of the
    /// whole scene ([`rigid::section_wrenches`]), into `out` in the sections' order.
    pub fn section_wrenches(
        &self,
        k: usize,
        out: &mut Vec<(nalgebra::Vector3<Real>, nalgebra::Vector3<Real>)>,
    ) {
        self.sections_of(k, |i| self.recorded_acc(i), out);
    }

    /// [`rigid::section_wrenches`] of body `k` for the body-particle acceleration `acc`.
    fn sections_of(
        &self,
        k: usize,
        acc: impl Fn(usize) -> Vect<D>,
        out: &mut Vec<(nalgebra::Vector3<Real>, nalgebra::Vector3<Real>)>,
    ) {
        let p = &self.particles;
        let ghost = &self.ghost;
        rigid::section_wrenches(
            &self.bodies[k],
            k as u16,
            &p.kind,
            &p.pos,
            |i| p.local_of(i),
            &p.mass,
            |i| match ghost.get(i) {
                Some(true) => Vect::<D>::zeros(),
                _ => acc(i),
            },
            self.params.mirrors,
            out,
        );
    }

    /// The pressure along the surface of body `k` ([`probes::surface_pressure`] at each of
    /// its [`rigid::SurfaceSamples`]), in the order of the samples' `s`; dry points
    /// ([`probes::WET_FRACTION`]) read 0. With it the load, the normal traction the body
    /// receives there from the last pair loop ([`probes::surface_loads`]).
    pub fn surface_pressures(&self, k: usize, out: &mut Vec<probes::SurfacePoint>) {
        out.clear();
        let b = &self.bodies[k];
        let samples = &b.samples;
        let g_minus_a = self.params.gravity - self.body_acc[k];
        let p = &self.particles;
        let cut = |v: &nalgebra::Vector3<Real>| Vect::<D>::from_fn(|i, _| v[i]);
        let (mut pressing, mut loads) = (Vec::new(), Vec::new());
        let inverse = b.pose.rotation.inverse();
        // A body of a cut scene is seeded whole: its particles beyond a plane load the part's
        // samples as their mirror images (unrotated bodies: body and world axes agree).
        let mirrors = self.params.mirrors;
        probes::surface_loads(
            &samples.spread,
            &samples.normal,
            k,
            &p.kind,
            |i| mirrors.fold(&p.local_of(i)).0,
            &p.mass,
            |i| {
                let mask = mirrors.fold(&p.local_of(i)).1;
                super::mirror::Mirrors::reflect_vector(&self.recorded_acc(i), mask)
            },
            |f| inverse * f,
            &mut pressing,
            &mut loads,
        );
        with_kernel!(self.params.kernel, K => {
            let kernel = self.kernel::<K>();
            for i in 0..samples.len() {
                let x = b.pose.origin + b.pose.rotation * samples.local[i];
                let n = b.pose.rotation * samples.normal[i];
                let x_s = cut(&x);
                let x_r = cut(&(x + n * (probes::READOUT_OFFSET * samples.spacing)));
                // Decomposed: the rank that owns the sample reads it; the run adds the ranks'.
                let (pressure, fraction) = if self.reads_at(&x_s) {
                    probes::surface_pressure(
                        &kernel, &self.cells, &self.params.eos, p.view(), &x_s, &x_r, &g_minus_a,
                    )
                } else {
                    (0.0, 0.0)
                };
                let wet = fraction >= probes::WET_FRACTION;
                out.push(probes::SurfacePoint {
                    s: samples.s[i],
                    position: x,
                    normal: n,
                    pressure: if wet { pressure } else { 0.0 },
                    load: loads.get(i).copied().unwrap_or(0.0),
                    wet,
                });
            }
        });
    }

    /// Splits the particles that have entered a finer region (step stage 0) and extends the
    /// per-particle arrays for the daughters: each takes her mother's rates (the leapfrog
    /// reuses them) and the cell list is rebuilt before the next pair loop.
    fn refine(&mut self) {
        let Some(refinement) = self.params.refinement.as_ref() else {
            return;
        };
        refinement.boxes(&self.bodies, &mut self.level_boxes);
        let gravity = self.params.gravity;
        let eos = self.params.eos;
        let rates = &self.pair_sums;
        let have_rates = rates.len() == self.particles.len();
        let press = &self.press;
        let births = &mut self.births;
        births.clear();
        // Per-level time stepping splits a fluid particle only between its steps (its state
        // is then whole); at most 2^(L−ℓ) finest steps later than it would have been.
        let (per_level, top, substep) = (self.params.per_level, refinement.max_level, self.substep);
        let added = refinement.split(
            &self.level_boxes,
            &mut self.particles,
            |p, m| {
                !per_level
                    || integrator::into_step(substep, bin_of(top, p.kind[m], &p.level, m)) == 0
            },
            |p, m, offset| {
                // ∇P = ρ(g − a) at the mother, from the momentum equation.
                if !p.kind[m].is_fluid() || !have_rates {
                    return p.rho[m];
                }
                // The mother's pressure: kept by the wall model's runs, else from the EOS.
                let pm = if press.is_empty() {
                    eos.pressure(p.rho[m])
                } else if m < press.len() {
                    press[m]
                } else {
                    return p.rho[m];
                };
                let grad_p = (gravity - rates.acc(m)) * p.rho[m];
                eos.density(pm + grad_p.dot(offset))
            },
            |m, d| births.push((m as u32, d as u32)),
        );
        if added == 0 {
            return;
        }
        // Daughters were appended in order, each after her mother.
        for k in 0..self.births.len() {
            let (m, d) = self.births[k];
            debug_assert!(!have_rates || d as usize == self.pair_sums.len());
            self.append_side_state(m as usize, have_rates, false);
        }
        self.split_particles += added;
        self.fit_scratch();
    }

    /// For a particle just appended as a copy of particle `m`: the state kept beside
    /// [`Particles`] follows, copied from m: its rates when `rates` (they are the last
    /// evaluation's), its XSPH and energy rates, and with `saved` the leapfrog's half step.
    fn append_side_state(&mut self, m: usize, rates: bool, saved: bool) {
        if rates {
            self.pair_sums.push_copy(m);
        }
        if !self.extra.is_empty() {
            let e = self.extra[m];
            self.extra.push(e);
        }
        if saved {
            let sv = &mut self.saved;
            sv.vel.push(sv.vel[m]);
            sv.rho.push(sv.rho[m]);
            if !sv.energy.is_empty() {
                sv.energy.push(sv.energy[m]);
            }
        }
    }

    /// The per-particle scratch of an evaluation (pressure, wall state, Shepard sums) sized
    /// for the particles after some were appended.
    fn fit_scratch(&mut self) {
        let n = self.particles.len();
        if !self.press.is_empty() {
            self.press.resize(n, 0.0);
        }
        if !self.wall_state.is_empty() {
            self.wall_state.resize(n, (0.0, 0.0));
        }
        if !self.filtered.is_empty() {
            self.filtered.resize(n, 0.0);
        }
    }

    /// Step stage 4: shifts the fluid particles at level interfaces (none without refinement).
    /// Which particles those are is found in the same neighbour pass, every step: marks kept
    /// from the last cell sort moved the refined 30° wedge's C from +0.24 % to +2.48 %.
    fn shift_interfaces(&mut self, clock: StepClock) {
        let Some(r) = &self.params.refinement else {
            return;
        };
        let p = &self.particles;
        self.shifts.resize(p.len(), Vect::<D>::zeros());
        super::physics::shifting::fickian_shift(
            &p.kind,
            &p.h,
            &self.interface,
            |i| r.spacing(p.level[i]),
            &mut self.shifts,
        );
        for (i, (x, d)) in self.particles.pos.iter_mut().zip(&self.shifts).enumerate() {
            if clock.ended(self.particles.kind[i], &self.particles.level, i) > 0.0 {
                *x += d;
            }
        }
    }

    /// δ⁺-SPH's shifting of every fluid particle whose step ended
    /// ([`super::physics::shifting::delta_plus_shift`]), from the last evaluation's packed
    /// positions, with Ma = max|v|/c₀ and the run's CFL number.
    fn shift_fluid<K: KernelShape>(&mut self, kernel: &KernelFn<K>, clock: StepClock) {
        let Some((r, n, surface)) = self.params.shifting else {
            return;
        };
        let terms = PairTerms::new(&self.params);
        let p = &self.particles;
        pairs::shifting_sums(
            kernel,
            &self.cells,
            &terms,
            &p.kind,
            &self.pair_data,
            (r, n as i32, self.params.dp / self.params.h),
            &mut self.shift_sums,
        );
        let mach = self.max_fluid_speed() / self.params.eos.c0;
        let spacing = |i: usize| self.params.dp * p.h[i] / self.params.h;
        self.shifts.resize(p.len(), Vect::<D>::zeros());
        super::physics::shifting::delta_plus_shift(
            &p.kind,
            &p.h,
            &self.shift_sums,
            self.params.cfl * mach,
            surface,
            spacing,
            &mut self.shifts,
        );
        for (i, (x, d)) in self.particles.pos.iter_mut().zip(&self.shifts).enumerate() {
            if clock.ended(self.particles.kind[i], &self.particles.level, i) > 0.0 {
                *x += d;
            }
        }
    }

    /// Moves the bodies by dt and places their particles; keeps each body's acceleration over
    /// the step, (v_new − v_old)/dt, for the wall model.
    fn advance_bodies(&mut self, dt: Real) {
        if let Some(dynamics) = self.dynamics.as_mut() {
            for ((a, w), b) in self
                .body_acc
                .iter_mut()
                .zip(self.body_angvel.iter_mut())
                .zip(&self.bodies)
            {
                *a = Vect::<D>::from_fn(|k, _| b.pose.linvel[k]);
                *w = b.pose.angvel;
            }
            dynamics.advance(self.time, dt, &mut self.bodies);
            for ((a, w), b) in self
                .body_acc
                .iter_mut()
                .zip(&self.body_angvel)
                .zip(self.bodies.iter_mut())
            {
                let v0 = nalgebra::Vector3::from_fn(|k, _| if k < D { a[k] } else { 0.0 });
                if matches!(b.drive, rigid::Drive::Prescribed | rigid::Drive::External) {
                    b.add_work_on_fluid(&v0, w, dt);
                }
                *a = (Vect::<D>::from_fn(|k, _| b.pose.linvel[k]) - *a) / dt;
            }
            let p = &mut self.particles;
            rigid::place(
                &self.bodies,
                &p.kind,
                &p.id,
                &p.local,
                &mut p.pos,
                &mut p.vel,
            );
        }
    }

    /// The fluid's force and torque on each body from the last evaluation.
    fn sum_body_wrenches(&mut self) {
        if !self.bodies.is_empty() {
            let p = &self.particles;
            let rates = &self.pair_sums;
            let ghost = &self.ghost;
            rigid::sum_wrenches(
                &mut self.bodies,
                &p.kind,
                &p.pos,
                &p.mass,
                |i| match ghost.get(i) {
                    Some(true) => Vect::<D>::zeros(),
                    _ => rates.acc(i),
                },
                self.params.mirrors,
            );
        }
    }

    /// Refreshes the cell list for the current positions (after changing particles from outside
    /// a step, before [`Simulation::probe_pressures`]).
    pub fn refresh_cells(&mut self) {
        let mid_cycle = self.params.per_level && self.saved.vel.len() == self.particles.len();
        self.sort_by_cell(if self.rates_current && mid_cycle {
            Carry::Levels
        } else if self.rates_current {
            Carry::Rates
        } else {
            Carry::Nothing
        });
    }

    /// Keeps the cell list valid for the current positions and `lookahead` (m) of further
    /// motion: the list built at the last sort still finds every neighbour while no particle is
    /// farther than half the cells' skin from the cell it was sorted into, d + lookahead ≤
    /// (cell_skin − 1)κh/2 ([`CellList::outside_own_cell`]). Otherwise sorts again (also when
    /// particles have been added since the sort), and also once the fastest particle could
    /// have moved that far since the sort (`travelled`, the sum of dt·max|v| over the steps
    /// since), at least as often as the test on each particle's displacement since the sort
    /// that this one replaced (which needed a copy of every position): a list that is still
    /// valid but lists particles in cells they have long left makes more of the pair loop's
    /// candidate batches hold a neighbour. (2D dam break to 0.1 s: 192 sorts in 3,181 steps;
    /// sorting only when the list would fail, 115 or fewer; when 1 particle in 512 had left
    /// its cell, 1,087. Neither measured faster, within this machine's noise.)
    fn update_cells(&mut self, carry: Carry, lookahead: Real) {
        let allowed = 0.5 * (cell_skin(D) - 1.0) * self.params.kernel.kappa() * self.params.h_min;
        let cells = &self.cells;
        let n = self.particles.len();
        let moved = if cells.sorted_len() == n {
            self.particles
                .pos
                .par_iter()
                .enumerate()
                .with_min_len(4096)
                .map(|(i, x)| cells.outside_own_cell(i, x))
                .reduce(|| 0.0, Real::max)
        } else {
            Real::INFINITY
        };
        // The symplectic step's lookahead is this step's dt·max|v| already.
        self.travelled += if lookahead > 0.0 {
            lookahead
        } else {
            self.dt * self.max_speed()
        };
        // Written so that a NaN distance also rebuilds the list.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let stale = !(moved + lookahead <= allowed) || self.travelled + lookahead > allowed;
        if stale {
            self.sort_by_cell(carry);
        }
    }

    /// Largest particle speed (m/s).
    fn max_speed(&self) -> Real {
        self.particles
            .vel
            .par_iter()
            .with_min_len(4096)
            .map(|v| v.norm_squared())
            .reduce(|| 0.0, Real::max)
            .sqrt()
    }

    /// Sorts the particles by cell and rebuilds the cell list; `carry` says which per-particle
    /// state outside [`Particles`] moves along (rates not carried are marked stale).
    fn sort_by_cell(&mut self, carry: Carry) {
        // h follows the particles through the refinement ramps (sph::refinement); it changes
        // only here, so the reach each particle gets below holds until the next sort.
        if let Some(r) = &self.params.refinement {
            r.boxes(&self.bodies, &mut self.level_boxes);
            let p = &mut self.particles;
            r.update_smoothing_lengths(
                &self.level_boxes,
                &p.kind,
                &p.level,
                &p.pos,
                p.h.as_mut_slice(),
            );
        }
        if self.params.mirrors.images {
            self.place_images(carry);
        }
        let kind = &self.particles.kind;
        self.cells
            .sort(&self.particles.pos, &self.particles.h, |i| {
                kind[i].is_fluid()
            });
        let mut scratch = std::mem::take(&mut self.permute_scratch);
        self.particles.permute(&self.cells.perm, &mut scratch);
        self.images.remap(&self.cells.perm);
        if !self.ghost.is_empty() {
            gather(&mut self.ghost, &self.cells.perm, &mut scratch);
            let perm = std::mem::take(&mut self.cells.perm);
            self.remap_halo(&perm);
            self.cells.perm = perm;
        }
        self.sorts += 1;
        self.travelled = 0.0;
        match carry {
            Carry::Nothing => self.rates_current = false,
            Carry::Saved => self.saved.permute(&self.cells.perm, &mut scratch),
            Carry::Prediction => {
                for v in self.pair_sums.rate_arrays_mut() {
                    gather(v, &self.cells.perm, &mut scratch);
                }
            }
            Carry::Levels => {
                self.saved.permute(&self.cells.perm, &mut scratch);
                for v in self.pair_sums.rate_arrays_mut() {
                    gather(v, &self.cells.perm, &mut scratch);
                }
                if !self.extra.is_empty() {
                    permute_in_place(&mut self.extra, &mut self.cells.perm);
                }
            }
            Carry::Rates => {
                for v in self.pair_sums.rate_arrays_mut() {
                    permute_in_place(v, &mut self.cells.perm);
                }
                if !self.extra.is_empty() {
                    permute_in_place(&mut self.extra, &mut self.cells.perm);
                }
            }
        }
        self.permute_scratch = scratch;
    }

    /// At a sort, before the cell list is built: each particle in reach of a symmetry plane
    /// gets its image ([`super::mirror::Images`]), on the tank-wall particles beyond the planes
    /// and on as many more as they are too few (appended with the state that `carry` moves
    /// along).
    fn place_images(&mut self, carry: Carry) {
        let mirrors = self.params.mirrors;
        let cells = &self.cells;
        let sorted = cells.sorted_len();
        let widest = cells.reach_length(cells.widest_reach());
        let (lo, hi) = self.params.guards.domain;
        let p = &self.particles;
        let missing = self.images.plan(
            &mirrors,
            &p.kind,
            &p.pos,
            // Particles added since the last sort (split daughters) have no reach yet.
            |j| {
                if j < sorted {
                    cells.reach_length_of(j)
                } else {
                    widest
                }
            },
            |q| (0..D).all(|k| q[k] >= lo[k] && q[k] <= hi[k]),
        );
        let first = self.particles.len();
        if missing > 0 {
            let have_rates = self.pair_sums.len() == first;
            let slots = self.images.slots();
            for k in 0..missing {
                let j = self.images.source(slots + k);
                let d = self.particles.duplicate(j);
                self.particles.kind[d] = Kind::Wall;
                self.append_side_state(
                    j,
                    have_rates,
                    matches!(carry, Carry::Saved | Carry::Levels),
                );
            }
            self.fit_scratch();
        }
        let idle_level = self.params.refinement.as_ref().map_or(0, |r| r.max_level);
        let p = &mut self.particles;
        self.images.assign(
            &mirrors,
            first..p.len(),
            self.params.eos.rho0,
            (idle_level, self.params.h_min),
            &mut p.pos,
            &mut p.vel,
            &mut p.rho,
            &mut self.press,
            &mut p.mass,
            &mut p.h,
            &mut p.level,
        );
    }

    /// Pairs within the kernel support in the current state (each ordered pair counted once),
    /// for interaction-rate figures.
    pub fn count_pairs(&self) -> u64 {
        let p = &self.particles;
        let kappa2 = self.params.kernel.kappa().powi(2);
        (0..p.len())
            .into_par_iter()
            .map(|i| {
                self.cells
                    .ranges(i)
                    .candidates()
                    .filter(|&j| {
                        let h = super::kernel::pair_h(p.h[i], p.h[j]);
                        j != i && (p.pos[i] - p.pos[j]).norm_squared() < kappa2 * h * h
                    })
                    .count() as u64
            })
            .sum()
    }

    /// Sets where an `external` body will be at the end of the next step: the pose (origin and
    /// rotation of the body frame, centre of mass) and velocity its owner computed, for example
    /// by stepping its own rapier body by [`Simulation::dt`] with the wrench in
    /// `bodies[body]` (see `examples/drop_box.rs`). The body particles follow it, with the
    /// acceleration (v_new − v_old)/dt in the wall model.
    pub fn set_body_motion(&mut self, body: usize, pose: BodyPose) -> Result<(), Error> {
        let n = self.bodies.len();
        let state = self.bodies.get_mut(body).ok_or_else(|| Error::Body {
            body: body.to_string(),
            message: format!("there are {n} bodies"),
        })?;
        if state.drive != Drive::External {
            return Err(Error::Body {
                body: state.name.clone(),
                message: "only a body with motion `external` can be moved by the caller".into(),
            });
        }
        state.commanded = Some(pose);
        Ok(())
    }

    /// Evaluates the rates and the bodies' wrenches of the state as the particles hold it,
    /// without advancing it, with the parameters as they are now (`params` may be changed
    /// between calls): to read the load of one state under different terms, as
    /// `tests/viscous_split.rs` does to check [`Simulation::split_body_wrenches`] against the
    /// pair loop itself. Between leapfrog steps dynamic boundary particles hold their half
    /// step, which is then what is evaluated. Refused under per-level time steps, whose
    /// rates between cycles are of different instants.
    pub fn evaluate(&mut self) -> Result<(), Error> {
        if self.params.per_level {
            return Err(Error::CaseValue(crate::error::CaseError::new(
                "time_step.per_level",
                "Simulation::evaluate needs one time step for every particle",
            )));
        }
        if self.cells.sorted_len() != self.particles.len() {
            self.sort_by_cell(Carry::Nothing);
        }
        rayon::scope(|_| {
            with_kernel!(self.params.kernel, K => {
                let kernel = self.kernel::<K>();
                self.evaluate_rates(&kernel, None, false);
            })
        });
        self.sum_body_wrenches();
        Ok(())
    }

    /// Pressure of every particle (Pa), in the current order: with dynamic boundary particles
    /// the EOS of each density, fluid and boundary alike (computed here, so that a run keeps no
    /// array of them); otherwise the last evaluation's, the wall model's for boundary
    /// particles.
    pub fn pressure(&self) -> std::borrow::Cow<'_, [Real]> {
        if self.press.is_empty() {
            let eos = &self.params.eos;
            std::borrow::Cow::Owned(
                self.particles
                    .rho
                    .iter()
                    .map(|&r| eos.pressure(r))
                    .collect(),
            )
        } else {
            std::borrow::Cow::Borrowed(&self.press)
        }
    }

    /// Pressure of particle `i` (Pa), as [`Simulation::pressure`] gives it.
    pub fn pressure_of(&self, i: usize) -> Real {
        if self.press.is_empty() {
            self.params.eos.pressure(self.particles.rho[i])
        } else {
            self.press[i]
        }
    }

    /// The fluid's force on body particle `i` from the last evaluation (N; N/m in 2D): m_i a_i,
    /// a_i the negated fluid-side pair terms. Summed over a body's particles it is the body's
    /// hydrodynamic force (in a half scene, that of the seeded half); per particle it shows
    /// where on the body the load acts. None for fluid and tank-wall particles.
    pub fn body_particle_force(&self, i: usize) -> Option<Vect<D>> {
        matches!(self.particles.kind[i], Kind::Body(_))
            .then(|| self.pair_sums.acc_or_zero(i) * self.particles.mass[i])
    }

    /// The energy budget now (`sph::energy`; J, per metre in 2D, of the whole scene);
    /// `partial` is scratch for the fluid sums.
    pub fn energy(
        &self,
        partial: &mut Vec<super::energy::FluidEnergy>,
    ) -> super::energy::EnergyBudget {
        let p = &self.particles;
        let g = self.params.gravity;
        let fluid = super::energy::fluid_energy(
            &self.params.eos,
            &g,
            self.params.mirrors.copies(),
            &p.kind,
            &p.mass,
            &p.pos,
            &p.vel,
            &p.rho,
            &self.ghost,
            partial,
        );
        let g3 = nalgebra::Vector3::from_fn(|k, _| if k < D { g[k] } else { 0.0 });
        super::energy::EnergyBudget {
            fluid,
            bodies: super::energy::body_energy(&self.bodies, &g3),
        }
    }

    /// Total linear momentum of the fluid (kg·m/s, per metre in 2D).
    pub fn fluid_momentum(&self) -> Vect<D> {
        let p = &self.particles;
        (0..p.len())
            .filter(|&i| p.kind[i].is_fluid())
            .fold(Vect::<D>::zeros(), |acc, i| acc + p.vel[i] * p.mass[i])
    }

    /// Largest fluid speed (m/s).
    pub fn max_fluid_speed(&self) -> Real {
        let p = &self.particles;
        (0..p.len())
            .filter(|&i| p.kind[i].is_fluid())
            .map(|i| p.vel[i].norm())
            .fold(0.0, Real::max)
    }

    /// Heap memory the simulation holds in its per-particle and per-cell buffers (bytes), from
    /// the buffers' capacities: the state, the saved state, rates, the pair loop's packed data,
    /// the cell list and every scratch array (the benchmarks divide it by the particles).
    pub fn heap_bytes(&self) -> usize {
        self.heap_breakdown().iter().map(|(_, b)| b).sum()
    }

    /// [`Simulation::heap_bytes`] by buffer, named, in a fixed order (`SPLASHDOWN_BYTES=1`
    /// makes the benchmarks print it).
    pub fn heap_breakdown(&self) -> Vec<(&'static str, usize)> {
        use super::particles::capacity_bytes as b;
        vec![
            ("particles", self.particles.heap_bytes()),
            ("saved state", self.saved.heap_bytes()),
            ("pair data", self.pair_data.heap_bytes()),
            ("pair sums", self.pair_sums.heap_bytes()),
            ("permutation scratch", self.permute_scratch.heap_bytes()),
            ("XSPH and energy rates", b(&self.extra)),
            ("pressure", b(&self.press)),
            ("wall state", b(&self.wall_state)),
            ("mirror images", self.images.heap_bytes()),
            ("Shepard scratch", b(&self.filtered)),
            ("births", b(&self.births)),
            ("shifts", b(&self.shifts)),
            ("interface sums", b(&self.interface)),
            ("gradient scratch", b(&self.grad_scratch)),
            ("cell list", self.cells.heap_bytes()),
        ]
    }

    /// [`Simulation::bytes_per_particle`] for a body particle, which also holds its
    /// body-frame coordinates.
    pub fn bytes_per_body_particle() -> usize {
        Self::bytes_per_particle() + std::mem::size_of::<Vect<D>>()
    }

    /// Approximate memory held per particle (bytes), for `check`: the buffers of
    /// [`Simulation::heap_breakdown`] of a uniform run with the default options (Fourtakas
    /// diffusion in a tank shallow enough for its series, extrapolated walls, no XSPH, thermal
    /// energy or Shepard filter), per particle; the grid adds 8 B per cell, and a body particle
    /// its body-frame coordinates ([`Simulation::bytes_per_body_particle`])
    /// (`tests/no_alloc.rs` holds it to the measured figure).
    pub fn bytes_per_particle() -> usize {
        let v = std::mem::size_of::<Vect<D>>();
        let r = std::mem::size_of::<Real>();
        // pos, vel; rho; level, kind, id (mass and h are one value each without refinement).
        let particles = 2 * v + r + 1 + std::mem::size_of::<Kind>() + 4;
        // The leapfrog's half step, kept apart from the particles unless the walls are
        // dynamic (then the fill predicts from it, `integrator::leapfrog_kick_drift`).
        let saved = v + r;
        // pos and its low part, vel; ρ − ρ₀, vol, P/ρ², ±c, in f32 (the masses are one value
        // in a uniform run; the hydrostatic density of the Fourtakas term is kept only in a
        // tank too deep for its series).
        let f = std::mem::size_of::<f32>();
        let pair_data = (3 * D + 4) * f;
        // The half-shell sums, which are the rates after the pass: acceleration, dρ/dt (f32).
        let pair_sums = (D + 1) * f;
        // The permutation scratch of a sort (a float).
        let scratch = r;
        let pressure = r;
        let wall_state = 2 * r;
        // cell of each particle (in the order before the sort while it sorts, then after), the
        // permutation.
        let cells = 2 * 4;
        particles + saved + pair_data + pair_sums + scratch + pressure + wall_state + cells
    }
}

/// Particle i's time bin under per-level time stepping: a fluid particle of level ℓ of a
/// scene refined to `top` steps 2^(top − ℓ) finest steps at once; boundary particles (walls,
/// bodies) every finest step.
#[inline(always)]
fn bin_of(top: u8, kind: Kind, level: &[u8], i: usize) -> u32 {
    if top > 0 && kind.is_fluid() {
        u32::from(top - level[i].min(top))
    } else {
        0
    }
}

/// Which particles' steps the step just taken ended, and over how long.
#[derive(Debug, Clone, Copy)]
struct StepClock {
    per_level: bool,
    top: u8,
    substep: u32,
    /// The finest dt (s).
    dt: Real,
}

impl StepClock {
    /// The step particle i's ended with this one (s), 0 when it goes on: dt without per-level
    /// time stepping, 2^b·dt when the particle's bin b closed its step.
    #[inline(always)]
    fn ended(&self, kind: Kind, level: &[u8], i: usize) -> Real {
        if !self.per_level {
            return self.dt;
        }
        let b = bin_of(self.top, kind, level, i);
        if integrator::step_ends(self.substep, b) {
            integrator::bin_step(self.dt, b)
        } else {
            0.0
        }
    }
}

/// What a re-sort of the particles carries along besides [`Particles`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Carry {
    /// Nothing: the rates are marked stale.
    Nothing,
    /// The leapfrog's half step (`saved`), between its first pass and the evaluation.
    Saved,
    /// The last rates' acceleration and dρ/dt, from which the evaluation predicts the state
    /// (the leapfrog with its half step in the particles; the extra rates are spent).
    Prediction,
    /// The last rates (a re-sort between steps, which the leapfrog's next kick reads).
    Rates,
    /// Per-level time stepping: the half steps and the rates with the extra rates (the
    /// particles whose steps go on predict from them and kick with them later).
    Levels,
}

/// Reorders `v` in place so that new slot k holds old entry perm[k], following the
/// permutation's cycles (no scratch array; it runs only for a re-sort between steps, which is
/// rare). The top bit of `perm` marks visited slots while it runs and is cleared after.
fn permute_in_place<T: Copy>(v: &mut [T], perm: &mut [u32]) {
    const SEEN: u32 = 1 << 31;
    assert!(v.len() == perm.len() && v.len() < SEEN as usize);
    for start in 0..v.len() {
        if perm[start] & SEEN != 0 {
            continue;
        }
        let first = v[start];
        let mut k = start;
        loop {
            let src = perm[k] as usize;
            perm[k] |= SEEN;
            if src == start {
                v[k] = first;
                break;
            }
            v[k] = v[src];
            k = src;
        }
    }
    for p in perm.iter_mut() {
        *p &= !SEEN;
    }
}

/// Particle i's entry of [`pairs::body_viscous_accelerations`]' output (zero for a particle
/// not listed).
fn viscous_of<const D: usize>(index: &[u32], acc: &[Vect<D>], i: usize) -> Vect<D> {
    index
        .binary_search(&(i as u32))
        .map_or_else(|_| Vect::<D>::zeros(), |s| acc[s])
}

/// Cells are this factor wider than the kernel support in `d` dimensions, so that a cell list
/// stays valid while particles move (see `Simulation::update_cells`): it is sorted again once a
/// particle could be half the skin out of its cell. A wider skin sorts less often and tests
/// more candidates, (skin)^d of them, so 3D takes a thinner one: 1.02 against 1.05 made the 3D
/// obstacle case 5-10 % faster in five runs of six back to back (95 sorts in 0.05 s against 41),
/// while the 2D dam break, whose sort costs more against its pair loop, showed no gain from
/// 1.03 or from 1.12 within this machine's noise.
pub fn cell_skin(d: usize) -> Real {
    if d >= 3 {
        1.02
    } else {
        1.05
    }
}

/// Cells searched on each side of a particle's own (cells of edge search / reach).
pub const CELL_REACH: usize = 2;

#[cfg(test)]
mod tests {
    use super::permute_in_place;

    /// The in-place permutation gives what a gather gives (new[k] = old[perm[k]]), over
    /// permutations with long cycles, fixed points and two-cycles, and leaves `perm` as it was.
    #[test]
    fn permute_in_place_matches_gather() {
        for n in [0usize, 1, 2, 7, 1000] {
            // A deterministic shuffle: k -> 3k + 1 modulo n (3 is a unit for these n), then swaps.
            let mut perm: Vec<u32> = (0..n).map(|k| ((k * 3 + 1) % n.max(1)) as u32).collect();
            if n == 1000 {
                perm.swap(10, 11);
                perm.swap(500, 900);
            }
            let old: Vec<u64> = (0..n as u64).map(|k| k * k + 1).collect();
            let want: Vec<u64> = perm.iter().map(|&p| old[p as usize]).collect();
            let (mut v, before) = (old.clone(), perm.clone());
            permute_in_place(&mut v, &mut perm);
            assert_eq!(v, want, "n = {n}");
            assert_eq!(perm, before);
        }
    }
}
