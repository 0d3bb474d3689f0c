//! The pair loop: every particle gathers the terms of [`crate::physics`] from its neighbours.
//!
//! Each particle i sums over its own neighbours and writes only its own [`Rates`], so the loop
//! is parallel without locks and its result does not depend on the number of threads. A pair
//! is evaluated from both sides with the same floating-point operations on r_ij = −r_ji, so the
//! sums are antisymmetric to round-off (action equals reaction).

use crate::kernel::{KernelFn, KernelShape};
use crate::math::{Real, Vect};
use crate::neighbours::CellList;
use crate::particles::Kind;
use crate::physics::{continuity, density_diffusion, energy, momentum, viscosity, xsph};
use rayon::prelude::*;

/// Time derivatives of one particle from one evaluation of the pair loop.
#[derive(Debug, Clone, Copy)]
pub struct Rates<const D: usize> {
    /// dv/dt (m/s²), gravity included for fluid particles. For a body's boundary particle,
    /// the fluid's force on it divided by its mass (no gravity).
    pub acc: Vect<D>,
    /// dρ/dt (kg/m³/s), continuity plus density diffusion.
    pub drho: Real,
    /// du/dt (J/kg/s), when thermal energy is on.
    pub du: Real,
    /// XSPH sum Σ_j (m_j/ρ̄_ij) v_ji W_ij (m/s), without ε; zero when XSPH is off.
    pub xsph: Vect<D>,
    /// max_j h |v_ij·r_ij| / (|r_ij|² + η²) (1/s), for the viscous time-step criterion.
    pub visc_dt: Real,
}

impl<const D: usize> Default for Rates<D> {
    fn default() -> Self {
        Self { acc: Vect::<D>::zeros(), drho: 0.0, du: 0.0, xsph: Vect::<D>::zeros(), visc_dt: 0.0 }
    }
}

/// Which terms the pair loop evaluates; a term that is off is skipped by a loop-invariant branch.
#[derive(Debug, Clone, Copy)]
pub struct PairTerms<const D: usize> {
    /// Smoothing length h (m).
    pub h: Real,
    /// η² = 0.01 h² (m²).
    pub eta2: Real,
    /// Artificial viscosity α.
    pub alpha: Real,
    /// 2δhc₀ for density diffusion, 0 when it is off.
    pub two_delta_h_c0: Real,
    /// Use the Fourtakas dynamic density difference (needs `rho_h`).
    pub fourtakas: bool,
    pub xsph: bool,
    pub energy: bool,
    /// Dynamic boundary particles: walls evolve ρ by continuity.
    pub boundary_continuity: bool,
    /// Gravity (m/s²), added to fluid accelerations.
    pub gravity: Vect<D>,
}

/// Inputs of the pair loop, each a slice over all particles in sorted order.
pub struct PairInputs<'a, const D: usize> {
    pub pos: &'a [Vect<D>],
    pub vel: &'a [Vect<D>],
    pub rho: &'a [Real],
    pub mass: &'a [Real],
    pub kind: &'a [Kind],
    /// P/ρ² of every particle (fluid from the EOS, boundary from the wall model).
    pub p_over_rho2: &'a [Real],
    /// Local sound speed of every particle.
    pub cs: &'a [Real],
    /// Hydrostatic density at each particle's depth; read only when Fourtakas diffusion is on.
    pub rho_h: &'a [Real],
}

/// Evaluates continuity, density diffusion, pressure, artificial viscosity, XSPH and thermal
/// energy for every particle (seed eqs. 6-15, 6-19, 6-21, 6-22, 6-25), writing `rates`.
///
/// Fluid particles interact with all neighbours (diffusion and XSPH with fluid ones only).
/// Boundary particles gather from fluid neighbours only: continuity when `boundary_continuity`
/// (dynamic boundary particles), and the momentum bracket when they belong to a body, which
/// gives the exact reaction to the fluid-side force (the body force is Σ_b m_b acc_b).
pub fn compute_rates<const D: usize, K: KernelShape>(
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    terms: &PairTerms<D>,
    inp: &PairInputs<'_, D>,
    rates: &mut [Rates<D>],
) {
    rates.par_iter_mut().with_min_len(128).enumerate().for_each(|(i, out)| {
        *out = match inp.kind[i] {
            Kind::Fluid => fluid_rates(i, kernel, cells, terms, inp),
            Kind::Wall => {
                if terms.boundary_continuity {
                    boundary_rates(i, false, kernel, cells, terms, inp)
                } else {
                    Rates::default()
                }
            }
            Kind::Body(_) => boundary_rates(i, true, kernel, cells, terms, inp),
        }
    });
}

#[inline(always)]
fn fluid_rates<const D: usize, K: KernelShape>(
    i: usize,
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    t: &PairTerms<D>,
    inp: &PairInputs<'_, D>,
) -> Rates<D> {
    let (pi, vi, rhoi) = (inp.pos[i], inp.vel[i], inp.rho[i]);
    let (prhoi, ci) = (inp.p_over_rho2[i], inp.cs[i]);
    let rhohi = if t.fourtakas { inp.rho_h[i] } else { 0.0 };
    let mut acc = Vect::<D>::zeros();
    let mut xs = Vect::<D>::zeros();
    let (mut drho, mut du, mut vmax) = (0.0, 0.0, 0.0f64);
    cells.for_each_range(cells.cell_of(i), |s, e| {
        for j in s..e {
            let rij = pi - inp.pos[j];
            let r2 = rij.norm_squared();
            if r2 >= kernel.support2 || j == i {
                continue;
            }
            let r = r2.sqrt();
            let fac = kernel.grad_factor(r);
            let vij = vi - inp.vel[j];
            let vdotr = vij.dot(&rij);
            let vdg = fac * vdotr;
            let (mj, rhoj) = (inp.mass[j], inp.rho[j]);
            drho += continuity::continuity(mj, vdg);
            let r2e = r2 + t.eta2;
            let rho_mean = 0.5 * (rhoi + rhoj);
            let pi_ij = viscosity::artificial_viscosity(
                t.alpha,
                t.h,
                vdotr,
                r2e,
                0.5 * (ci + inp.cs[j]),
                rho_mean,
            );
            let bracket = momentum::pressure_bracket(prhoi, inp.p_over_rho2[j]) + pi_ij;
            acc -= rij * (mj * bracket * fac);
            if t.energy {
                du += energy::thermal_energy(mj, bracket, vdg);
            }
            vmax = vmax.max((t.h * vdotr / r2e).abs());
            if inp.kind[j].is_fluid() {
                if t.two_delta_h_c0 != 0.0 {
                    let psi = if t.fourtakas {
                        density_diffusion::fourtakas_psi(rhoi, rhoj, rhohi, inp.rho_h[j])
                    } else {
                        rhoj - rhoi
                    };
                    drho += density_diffusion::molteni_colagrossi(
                        t.two_delta_h_c0,
                        psi,
                        fac,
                        r2,
                        r2e,
                        mj,
                        rhoj,
                    );
                }
                if t.xsph {
                    xs += xsph::xsph(mj, rho_mean, &vij, kernel.w(r));
                }
            }
        }
    });
    Rates { acc: acc + t.gravity, drho, du, xsph: xs, visc_dt: vmax }
}

#[inline(always)]
fn boundary_rates<const D: usize, K: KernelShape>(
    i: usize,
    body: bool,
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    t: &PairTerms<D>,
    inp: &PairInputs<'_, D>,
) -> Rates<D> {
    let (pi, vi, rhoi) = (inp.pos[i], inp.vel[i], inp.rho[i]);
    let (prhoi, ci) = (inp.p_over_rho2[i], inp.cs[i]);
    let mut acc = Vect::<D>::zeros();
    let mut drho = 0.0;
    cells.for_each_range(cells.cell_of(i), |s, e| {
        for j in s..e {
            if !inp.kind[j].is_fluid() {
                continue;
            }
            let rij = pi - inp.pos[j];
            let r2 = rij.norm_squared();
            if r2 >= kernel.support2 {
                continue;
            }
            let fac = kernel.grad_factor(r2.sqrt());
            let vij = vi - inp.vel[j];
            let vdotr = vij.dot(&rij);
            let mj = inp.mass[j];
            if t.boundary_continuity {
                drho += continuity::continuity(mj, fac * vdotr);
            }
            if body {
                let rhoj = inp.rho[j];
                let pi_ij = viscosity::artificial_viscosity(
                    t.alpha,
                    t.h,
                    vdotr,
                    r2 + t.eta2,
                    0.5 * (ci + inp.cs[j]),
                    0.5 * (rhoi + rhoj),
                );
                let bracket = momentum::pressure_bracket(prhoi, inp.p_over_rho2[j]) + pi_ij;
                acc -= rij * (mj * bracket * fac);
            }
        }
    });
    Rates { acc, drho, ..Rates::default() }
}
