//! Time integration and time-step control.
//!
//! Two integrators, both symplectic for the conservative part of the equations:
//! [`Integrator::Symplectic`] evaluates the pair loop twice a step, [`Integrator::Leapfrog`]
//! once. Dynamic boundary particles integrate ρ like the fluid, floored at ρ₀ (they never pull
//! on the fluid); their positions are not integrated.
//!
//! ## Symplectic (predictor–corrector)
//!
//! The predictor–corrector symplectic scheme of DualSPHysics (Leimkuhler et al. 1996;
//! Domínguez et al. 2022, Comput. Part. Mech. 9:867), second order in time:
//!
//! predictor, with the rates at state n:
//!   ρ^{n+½} = ρ^n + ½dt Dρ^n,  v^{n+½} = v^n + ½dt a^n,  r^{n+½} = r^n + ½dt ṽ^n;
//! corrector, with the rates at state n+½:
//!   ε = −(Dρ^{n+½}/ρ^{n+½}) dt,  ρ^{n+1} = ρ^n (2 − ε)/(2 + ε),
//!   v^{n+1} = v^n + dt a^{n+½},  r^{n+1} = r^{n+½} + ½dt ṽ^{n+1},
//! with ṽ = v + ε_X·(XSPH sum) when XSPH is on.
//!
//! ## Leapfrog (kick–drift–kick, velocity Verlet)
//!
//! With the rates of the previous step (Verlet 1967; Monaghan 2005, Rep. Prog. Phys. 68:1703):
//!   kick:  v^{n+½} = v^n + ½dt a^n,  ρ^{n+½} = ρ^n + ½dt Dρ^n;
//!   drift: r^{n+1} = r^n + dt ṽ^{n+½};
//!   rates at r^{n+1}, with the velocity and density predicted to n+1 by the same half kick
//!   (v* = v^{n+½} + ½dt a^n, ρ* = ρ^{n+½} + ½dt Dρ^n) for the velocity-dependent terms;
//!   kick:  v^{n+1} = v^{n+½} + ½dt a^{n+1},  ρ^{n+1} = ρ^{n+½} + ½dt Dρ^{n+1}.
//! One pair-loop evaluation a step; the dissipative terms (viscosity, diffusion) see predicted
//! values, as in DualSPHysics' Verlet scheme and velocity-Verlet SPH codes.
//!
//! ## Per-level time stepping
//!
//! With refinement the same kick–drift–kick in hierarchical time bins
//! ([`level_kick_drift`], [`level_kick`]): a level-ℓ particle of a scene refined to L takes
//! steps of 2^(L−ℓ) finest steps, the levels' steps aligned in cycles of 2^L.

use crate::sph::pairs::{ExtraRates, PairSums, RateMaxima, Rates};
use serde::{Deserialize, Serialize};

/// The time integrator a case selects.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// DualSPHysics' symplectic predictor–corrector: two pair-loop evaluations a step.
    Symplectic,
    /// Kick–drift–kick leapfrog: one pair-loop evaluation a step. The default: on the
    /// hydrostatic tank and the dam break it matches the predictor–corrector to three digits
    /// (tests/validate_*.rs run both) at half the cost.
    #[default]
    Leapfrog,
}
use crate::sph::math::{Real, Vect};
use crate::sph::particles::{gather, gather_vectors, Kind, PermuteScratch};
use rayon::prelude::*;

/// State at the start of the step, kept for the corrector.
#[derive(Debug, Default, Clone)]
pub struct SavedState<const D: usize> {
    pub pos: Vec<Vect<D>>,
    pub vel: Vec<Vect<D>>,
    pub rho: Vec<Real>,
    pub energy: Vec<Real>,
}

impl<const D: usize> SavedState<D> {
    /// Reorders the saved velocities, densities and energies with the particles (new slot k
    /// holds old particle perm[k]); positions are saved only by the predictor–corrector, which
    /// never sorts within a step.
    pub fn permute(&mut self, perm: &[u32], scratch: &mut PermuteScratch) {
        debug_assert!(self.pos.is_empty());
        gather_vectors(&mut self.vel, perm, scratch);
        gather(&mut self.rho, perm, scratch);
        if !self.energy.is_empty() {
            gather(&mut self.energy, perm, scratch);
        }
    }

    /// Heap bytes held (capacities).
    pub fn heap_bytes(&self) -> usize {
        use crate::sph::particles::capacity_bytes as b;
        b(&self.pos) + b(&self.vel) + b(&self.rho) + b(&self.energy)
    }
}

/// Integration options shared by predictor and corrector.
#[derive(Debug, Clone, Copy)]
pub struct StepOptions {
    /// XSPH ε (0 when off).
    pub xsph_epsilon: Real,
    /// Dynamic boundary particles evolve ρ.
    pub boundary_density: bool,
    /// ρ₀, the floor of boundary densities.
    pub rho0: Real,
}

impl<const D: usize> SavedState<D> {
    /// Keeps copies of velocity, density and (when present) energy; no allocation once warm.
    fn save(&mut self, vel: &[Vect<D>], rho: &[Real], energy: &[Real]) {
        self.vel.clear();
        self.vel.extend_from_slice(vel);
        self.rho.clear();
        self.rho.extend_from_slice(rho);
        self.energy.clear();
        self.energy.extend_from_slice(energy);
    }
}

/// Half kick of one particle: fluid v += ½dt a, ρ += ½dt Dρ; dynamic boundary particles
/// ρ = max(ρ + ½dt Dρ, ρ₀).
#[inline(always)]
fn half_kick<const D: usize>(
    half: Real,
    opt: &StepOptions,
    k: &Kind,
    rt: &Rates<D>,
    v: &mut Vect<D>,
    d: &mut Real,
) {
    if k.is_fluid() {
        *v += rt.acc * half;
        *d += half * rt.drho;
    } else if opt.boundary_density {
        *d = (*d + half * rt.drho).max(opt.rho0);
    }
}

/// u += ½dt du/dt for every particle (when thermal energy is on).
fn half_kick_energy<const D: usize>(half: Real, extra: &[ExtraRates<D>], energy: &mut [Real]) {
    if !energy.is_empty() {
        (energy, extra)
            .into_par_iter()
            .for_each(|(u, ex)| *u += half * ex.du);
    }
}

/// The drift velocity ṽ = v + ε_X·(XSPH sum) of particle i; v when XSPH is off (`extra` may
/// then be empty).
#[inline(always)]
fn drift_velocity<const D: usize>(
    v: &Vect<D>,
    opt: &StepOptions,
    extra: &[ExtraRates<D>],
    i: usize,
) -> Vect<D> {
    if opt.xsph_epsilon != 0.0 {
        v + extra[i].xsph * opt.xsph_epsilon
    } else {
        *v
    }
}

/// Predictor half step (see the module doc). Saves state n into `saved`.
#[allow(clippy::too_many_arguments)]
pub fn predictor<const D: usize>(
    dt: Real,
    opt: &StepOptions,
    kind: &[Kind],
    rates: &PairSums<D>,
    extra: &[ExtraRates<D>],
    pos: &mut [Vect<D>],
    vel: &mut [Vect<D>],
    rho: &mut [Real],
    energy: &mut [Real],
    saved: &mut SavedState<D>,
) {
    let half = 0.5 * dt;
    saved.pos.clear();
    saved.pos.extend_from_slice(pos);
    saved.save(vel, rho, energy);
    (pos, vel, rho, kind)
        .into_par_iter()
        .with_min_len(512)
        .enumerate()
        .for_each(|(i, (r, v, d, k))| {
            // The drift uses v^n, so it comes before the kick.
            if k.is_fluid() {
                *r += drift_velocity(v, opt, extra, i) * half;
            }
            half_kick(half, opt, k, &rates.rates(i), v, d);
        });
    half_kick_energy(half, extra, energy);
}

/// Corrector full step (see the module doc), from `saved` state n and the rates at n+½.
#[allow(clippy::too_many_arguments)]
pub fn corrector<const D: usize>(
    dt: Real,
    opt: &StepOptions,
    kind: &[Kind],
    rates: &PairSums<D>,
    extra: &[ExtraRates<D>],
    saved: &SavedState<D>,
    pos: &mut [Vect<D>],
    vel: &mut [Vect<D>],
    rho: &mut [Real],
    energy: &mut [Real],
) {
    let half = 0.5 * dt;
    (pos, vel, rho, kind, &saved.vel[..], &saved.rho[..])
        .into_par_iter()
        .with_min_len(512)
        .enumerate()
        .for_each(|(i, (r, v, d, k, v0, d0))| {
            let rt = rates.rates(i);
            if k.is_fluid() {
                *d = symplectic_density(*d0, *d, rt.drho, dt);
                *v = v0 + rt.acc * dt;
                *r += drift_velocity(v, opt, extra, i) * half;
            } else if opt.boundary_density {
                *d = symplectic_density(*d0, *d, rt.drho, dt).max(opt.rho0);
            }
        });
    if !energy.is_empty() {
        (energy, extra, &saved.energy[..])
            .into_par_iter()
            .for_each(|(u, ex, u0)| *u = u0 + dt * ex.du);
    }
}

/// The state the leapfrog's evaluation sees, predicted from the half step: particle i's
/// (v*, ρ*) = (v^{n+½}, ρ^{n+½}) advanced by the same half kick with the last rates. With
/// dynamic walls it is computed where it is read ([`crate::sph::pairs::PairData::fill`])
/// rather than stored by [`leapfrog_kick_drift`] (the same arithmetic, so the same values to
/// the bit).
#[inline(always)]
pub fn predicted<const D: usize>(
    half_dt: Real,
    opt: &StepOptions,
    k: &Kind,
    rt: &Rates<D>,
    mut v: Vect<D>,
    mut d: Real,
) -> (Vect<D>, Real) {
    half_kick(half_dt, opt, k, rt, &mut v, &mut d);
    (v, d)
}

/// Leapfrog, first half, in one pass: kick v, ρ and u by ½dt with the rates of the last step
/// and drift by dt. With `keep`, (v^{n+½}, ρ^{n+½}, u^{n+½}) go into it and v, ρ, u are
/// predicted to n+1 with the same half kick for the velocity-dependent terms of the
/// evaluation; the rates are then not needed after it, so a re-sort that follows carries
/// `keep` instead of them. Without, the particles keep the half step and the evaluation
/// predicts from it and the rates ([`predicted`]), which must then survive until it (a
/// re-sort carries them): no copy of v and ρ (32 B a particle in 3D). Thermal energy feeds no
/// evaluation, so u is kept at the half step either way. [`leapfrog_kick`] closes the step.
#[allow(clippy::too_many_arguments)]
pub fn leapfrog_kick_drift<const D: usize>(
    dt: Real,
    opt: &StepOptions,
    kind: &[Kind],
    rates: &PairSums<D>,
    extra: &[ExtraRates<D>],
    pos: &mut [Vect<D>],
    vel: &mut [Vect<D>],
    rho: &mut [Real],
    energy: &mut [Real],
    keep: Option<&mut SavedState<D>>,
) {
    let half = 0.5 * dt;
    // One particle; `half_step` takes its state at n+½ and asks for the prediction.
    let particle = |i: usize,
                    (r, v, d, k): (&mut Vect<D>, &mut Vect<D>, &mut Real, &Kind),
                    half_step: Option<(&mut Vect<D>, &mut Real)>| {
        let rt = &rates.rates(i);
        half_kick(half, opt, k, rt, v, d);
        if k.is_fluid() {
            *r += drift_velocity(v, opt, extra, i) * dt;
        }
        if let Some((v_half, d_half)) = half_step {
            *v_half = *v;
            *d_half = *d;
            half_kick(half, opt, k, rt, v, d);
        }
    };
    let state = (pos, vel, rho, kind);
    match keep {
        Some(saved) => {
            let n = state.1.len();
            saved.pos.clear();
            saved.vel.resize(n, Vect::<D>::zeros());
            saved.rho.resize(n, 0.0);
            (state, &mut saved.vel[..], &mut saved.rho[..])
                .into_par_iter()
                .with_min_len(512)
                .enumerate()
                .for_each(|(i, (p, vh, dh))| particle(i, p, Some((vh, dh))));
            saved.energy.resize(energy.len(), 0.0);
            if !energy.is_empty() {
                (energy, extra, &mut saved.energy[..])
                    .into_par_iter()
                    .for_each(|(u, ex, u_half)| {
                        *u += half * ex.du;
                        *u_half = *u;
                        *u += half * ex.du;
                    });
            }
        }
        None => {
            state
                .into_par_iter()
                .with_min_len(512)
                .enumerate()
                .for_each(|(i, p)| particle(i, p, None));
            half_kick_energy(half, extra, energy);
        }
    }
}

/// Per-level time stepping: the step of a particle of bin `bin`, 2^bin finest steps `dt` (s).
#[inline(always)]
pub fn bin_step(dt: Real, bin: u32) -> Real {
    ((1u32 << bin) as Real) * dt
}

/// Per-level time stepping: how many finest steps into its own step a particle of bin `bin`
/// is at `substep` of the cycle (0: its step starts with the substep).
#[inline(always)]
pub fn into_step(substep: u32, bin: u32) -> u32 {
    substep & ((1u32 << bin) - 1)
}

/// Per-level time stepping: whether a particle of bin `bin` ends its step with `substep`.
#[inline(always)]
pub fn step_ends(substep: u32, bin: u32) -> bool {
    into_step(substep + 1, bin) == 0
}

/// Back to the half step kept in `saved` before a closing kick: a fluid particle's v and ρ,
/// a dynamic boundary particle's ρ (a body particle's velocity is its body's, set since).
#[inline(always)]
fn restore_half_step<const D: usize>(
    opt: &StepOptions,
    k: &Kind,
    saved: &SavedState<D>,
    i: usize,
    v: &mut Vect<D>,
    d: &mut Real,
) {
    if k.is_fluid() {
        *v = saved.vel[i];
        *d = saved.rho[i];
    } else if opt.boundary_density {
        *d = saved.rho[i];
    }
}

/// Per-level time stepping, first half: hierarchical time bins as GADGET-2's block steps
/// (Springel 2005, MNRAS 364:1105, §5), here for variable-resolution SPH, whose sound-speed
/// limit dt ∝ h lets a level-ℓ particle of a scene refined to level L take 2^(L−ℓ) of the
/// finest steps at once. Particle i of bin b_i (`bin(i)`) advances in steps Δ_i = 2^b_i·dt,
/// dt the finest step, aligned so that every bin's steps start together at the start of a
/// cycle of 2^B substeps. At `substep` k of the cycle particle i is s_i = k mod 2^b_i into its
/// step; with the rates a⁰, Dρ⁰ of the step's start:
///   s_i = 0: kick v^{½} = v + ½Δ_i a⁰, ρ^{½} = ρ + ½Δ_i Dρ⁰, kept in `saved`;
///   every substep: drift r += dt ṽ^{½};
///   predicted to the substep's end: v* = v^{½} + ((s_i + 1)dt − ½Δ_i) a⁰, ρ* likewise, into
///   `vel` and `rho` (what the evaluation and the records read), which at the step's end is
///   the leapfrog's v* = v^{½} + ½Δ_i a⁰.
/// [`level_kick`] closes the steps that end with the substep. With every b_i = 0 this is
/// [`leapfrog_kick_drift`] with `keep`, to the bit (the same products of the same numbers).
#[allow(clippy::too_many_arguments)]
pub fn level_kick_drift<const D: usize>(
    dt: Real,
    substep: u32,
    bin: impl Fn(usize) -> u32 + Sync,
    opt: &StepOptions,
    kind: &[Kind],
    rates: &PairSums<D>,
    extra: &[ExtraRates<D>],
    pos: &mut [Vect<D>],
    vel: &mut [Vect<D>],
    rho: &mut [Real],
    saved: &mut SavedState<D>,
) {
    let n = vel.len();
    saved.pos.clear();
    saved.vel.resize(n, Vect::<D>::zeros());
    saved.rho.resize(n, 0.0);
    (pos, vel, rho, kind, &mut saved.vel[..], &mut saved.rho[..])
        .into_par_iter()
        .with_min_len(512)
        .enumerate()
        .for_each(|(i, (r, v, d, k, vh, dh))| {
            let b = bin(i);
            let s = into_step(substep, b);
            let half = 0.5 * bin_step(dt, b);
            let rt = &rates.rates(i);
            if s == 0 {
                half_kick(half, opt, k, rt, v, d);
                *vh = *v;
                *dh = *d;
            }
            if k.is_fluid() {
                *r += drift_velocity(vh, opt, extra, i) * dt;
            }
            let (mut pv, mut pd) = (*vh, *dh);
            half_kick((s + 1) as Real * dt - half, opt, k, rt, &mut pv, &mut pd);
            if k.is_fluid() {
                *v = pv;
            }
            *d = pd;
        });
}

/// Per-level time stepping, second half: the particles whose steps end with `substep`
/// ((k + 1) mod 2^b_i = 0) kick by ½Δ_i with the new rates from the half step kept by
/// [`level_kick_drift`]; the others keep the state it predicted.
#[allow(clippy::too_many_arguments)]
pub fn level_kick<const D: usize>(
    dt: Real,
    substep: u32,
    bin: impl Fn(usize) -> u32 + Sync,
    opt: &StepOptions,
    kind: &[Kind],
    rates: &PairSums<D>,
    saved: &SavedState<D>,
    vel: &mut [Vect<D>],
    rho: &mut [Real],
) {
    (vel, rho, kind)
        .into_par_iter()
        .with_min_len(512)
        .enumerate()
        .for_each(|(i, (v, d, k))| {
            let b = bin(i);
            if !step_ends(substep, b) {
                return;
            }
            restore_half_step(opt, k, saved, i, v, d);
            half_kick(0.5 * bin_step(dt, b), opt, k, &rates.rates(i), v, d);
        });
}

/// Leapfrog, second half: kick by ½dt with the new rates from the half step, the one kept in
/// `saved` by [`leapfrog_kick_drift`] or, without, the particles' own.
#[allow(clippy::too_many_arguments)]
pub fn leapfrog_kick<const D: usize>(
    dt: Real,
    opt: &StepOptions,
    kind: &[Kind],
    rates: &PairSums<D>,
    extra: &[ExtraRates<D>],
    saved: Option<&SavedState<D>>,
    vel: &mut [Vect<D>],
    rho: &mut [Real],
    energy: &mut [Real],
) {
    let half = 0.5 * dt;
    (vel, rho, kind)
        .into_par_iter()
        .with_min_len(512)
        .enumerate()
        .for_each(|(i, (v, d, k))| {
            if let Some(s) = saved {
                restore_half_step(opt, k, s, i, v, d);
            }
            half_kick(half, opt, k, &rates.rates(i), v, d);
        });
    match saved {
        Some(s) if !energy.is_empty() => (energy, extra, &s.energy[..])
            .into_par_iter()
            .for_each(|(u, ex, u_half)| *u = u_half + half * ex.du),
        _ => half_kick_energy(half, extra, energy),
    }
}

/// ρ^{n+1} = ρ^n (2 − ε)/(2 + ε), ε = −(Dρ^{n+½}/ρ^{n+½}) dt [DualSPHysics symplectic].
#[inline(always)]
pub fn symplectic_density(rho_n: Real, rho_half: Real, drho_half: Real, dt: Real) -> Real {
    let eps = -drho_half / rho_half * dt;
    rho_n * (2.0 - eps) / (2.0 + eps)
}

/// Monaghan & Kos (1999) variable time step, as DualSPHysics:
/// dt = CFL · min( min_i sqrt(h/|a_i|), h / (c_max + h max_ij |v_ij·r_ij|/(|r_ij|² + η²)) ),
/// over fluid particles, from the maxima the pair loop reduced ([`RateMaxima`]); `c_max` is
/// the largest sound speed present (at least c₀).
pub fn monaghan_kos_dt(cfl: Real, h: Real, c_max: Real, maxima: &RateMaxima) -> Real {
    let dt_f = if maxima.acc > 0.0 {
        (h / maxima.acc).sqrt()
    } else {
        Real::INFINITY
    };
    let dt_cv = h / (c_max + h * maxima.visc_dt);
    cfl * dt_f.min(dt_cv)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts() -> StepOptions {
        StepOptions {
            xsph_epsilon: 0.0,
            boundary_density: false,
            rho0: 1000.0,
        }
    }

    /// With every particle in bin 0 the per-level kick–drift and kick are the leapfrog's, to
    /// the bit.
    #[test]
    fn one_bin_is_the_leapfrog() {
        let n = 5;
        let kind = vec![Kind::Fluid; n];
        let acc: Vec<Vect<2>> = (0..n)
            .map(|i| Vect::<2>::new(0.3 * i as Real, -9.81))
            .collect();
        let drho: Vec<Real> = (0..n).map(|i| 17.0 - i as Real).collect();
        let rates = PairSums::with_rates(&acc, &drho);
        let pos0: Vec<Vect<2>> = (0..n)
            .map(|i| Vect::<2>::new(0.1 * i as Real, 0.7))
            .collect();
        let vel0: Vec<Vect<2>> = (0..n)
            .map(|i| Vect::<2>::new(1.0, -0.2 * i as Real))
            .collect();
        let rho0: Vec<Real> = (0..n).map(|i| 1000.0 + i as Real).collect();
        let dt = 3.7e-5;
        let (mut pa, mut va, mut ra, mut sa) = (
            pos0.clone(),
            vel0.clone(),
            rho0.clone(),
            SavedState::default(),
        );
        leapfrog_kick_drift(
            dt,
            &opts(),
            &kind,
            &rates,
            &[],
            &mut pa,
            &mut va,
            &mut ra,
            &mut [],
            Some(&mut sa),
        );
        let (mut pb, mut vb, mut rb, mut sb) = (pos0, vel0, rho0, SavedState::default());
        level_kick_drift(
            dt,
            0,
            |_| 0,
            &opts(),
            &kind,
            &rates,
            &[],
            &mut pb,
            &mut vb,
            &mut rb,
            &mut sb,
        );
        assert_eq!(
            (&pa, &va, &ra, &sa.vel, &sa.rho),
            (&pb, &vb, &rb, &sb.vel, &sb.rho)
        );
        let new = PairSums::with_rates(&acc.iter().map(|a| a * 0.5).collect::<Vec<_>>(), &drho);
        leapfrog_kick(
            dt,
            &opts(),
            &kind,
            &new,
            &[],
            Some(&sa),
            &mut va,
            &mut ra,
            &mut [],
        );
        level_kick(dt, 0, |_| 0, &opts(), &kind, &new, &sb, &mut vb, &mut rb);
        assert_eq!((&va, &ra), (&vb, &rb));
    }

    /// Under a constant acceleration a particle of bin 2 (steps of 4 dt) lands where the
    /// leapfrog puts it, x₀ + v₀t + ½at² (exact for constant a), after its step of four
    /// substeps; in between, the velocity it shows (its prediction) is v₀ + at and its
    /// position x₀ + t·(v₀ + 2a dt), the drift at the step's middle velocity.
    #[test]
    fn a_coarse_bin_steps_as_the_leapfrog_with_its_own_dt() {
        let kind = vec![Kind::Fluid];
        // (Rates exact in f32, as the sums hold them.)
        let a = Vect::<2>::new(2.0, -9.8125);
        let rates = PairSums::with_rates(&[a], &[5.0]);
        let (x0, v0, dt) = (Vect::<2>::new(0.2, 0.5), Vect::<2>::new(-1.0, 0.3), 1e-3);
        let (mut x, mut v, mut r, mut s) =
            (vec![x0], vec![v0], vec![1000.0], SavedState::default());
        for k in 0..4u32 {
            level_kick_drift(
                dt,
                k,
                |_| 2,
                &opts(),
                &kind,
                &rates,
                &[],
                &mut x,
                &mut v,
                &mut r,
                &mut s,
            );
            let t = (k + 1) as Real * dt;
            assert!(
                (v[0] - (v0 + a * t)).norm() < 1e-12,
                "substep {k}: v {}",
                v[0]
            );
            assert!((x[0] - (x0 + (v0 + a * (2.0 * dt)) * t)).norm() < 1e-12);
            assert!((r[0] - (1000.0 + 5.0 * t)).abs() < 1e-9);
            level_kick(dt, k, |_| 2, &opts(), &kind, &rates, &s, &mut v, &mut r);
        }
        let t = 4.0 * dt;
        assert!((x[0] - (x0 + v0 * t + a * (0.5 * t * t))).norm() < 1e-12);
        assert!((v[0] - (v0 + a * t)).norm() < 1e-12);
    }

    #[test]
    fn symplectic_density_is_second_order_for_uniform_compression() {
        // dρ/dt = kρ has ρ(t) = ρ₀ e^{kt}; the scheme with the midpoint rate matches to O(dt³).
        let (k, dt, rho0): (f64, f64, f64) = (3.0, 1e-3, 1000.0);
        let rho_half = rho0 * (0.5 * k * dt).exp();
        let rho1 = symplectic_density(rho0, rho_half, k * rho_half, dt);
        let exact = rho0 * (k * dt).exp();
        assert!((rho1 - exact).abs() / exact < 1e-8, "{rho1} vs {exact}");
    }
}
