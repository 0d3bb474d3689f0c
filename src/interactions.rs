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
        Self {
            acc: Vect::<D>::zeros(),
            drho: 0.0,
            du: 0.0,
            xsph: Vect::<D>::zeros(),
            visc_dt: 0.0,
        }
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

/// What the pair loop reads of a neighbour, packed so that one neighbour is one or two cache
/// lines instead of a load from each of eight arrays. Filled once per evaluation by [`pack`].
#[derive(Debug, Clone, Copy)]
pub struct Neighbour<const D: usize> {
    pub pos: Vect<D>,
    pub vel: Vect<D>,
    pub rho: Real,
    pub mass: Real,
    /// Volume m/ρ.
    pub vol: Real,
    /// P/ρ² (fluid from the EOS, boundary from the wall model).
    pub p_over_rho2: Real,
    /// Local sound speed.
    pub cs: Real,
    /// Hydrostatic density at the particle's depth (Fourtakas term only).
    pub rho_h: Real,
    pub fluid: bool,
}

impl<const D: usize> Default for Neighbour<D> {
    fn default() -> Self {
        Self {
            pos: Vect::<D>::zeros(),
            vel: Vect::<D>::zeros(),
            rho: 0.0,
            mass: 0.0,
            vol: 0.0,
            p_over_rho2: 0.0,
            cs: 0.0,
            rho_h: 0.0,
            fluid: false,
        }
    }
}

/// Fills the packed neighbour data from the particle arrays and the pressures of this
/// evaluation; the sound speed is the Tait one, c = c₀(ρ/ρ₀)^((γ−1)/2).
#[allow(clippy::too_many_arguments)]
pub fn pack<const D: usize>(
    eos: &crate::eos::Tait,
    pos: &[Vect<D>],
    vel: &[Vect<D>],
    rho: &[Real],
    mass: &[Real],
    kind: &[Kind],
    press: &[Real],
    rho_h: &[Real],
    out: &mut [Neighbour<D>],
) {
    let fourtakas = !rho_h.is_empty();
    out.par_iter_mut()
        .with_min_len(1024)
        .enumerate()
        .for_each(|(i, o)| {
            let r = rho[i];
            *o = Neighbour {
                pos: pos[i],
                vel: vel[i],
                rho: r,
                mass: mass[i],
                vol: mass[i] / r,
                p_over_rho2: momentum::p_over_rho2(press[i], r),
                cs: eos.sound_speed(r),
                rho_h: if fourtakas { rho_h[i] } else { 0.0 },
                fluid: kind[i].is_fluid(),
            };
        });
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
    kind: &[Kind],
    nb: &[Neighbour<D>],
    rates: &mut [Rates<D>],
) {
    rates
        .par_iter_mut()
        .with_min_len(128)
        .enumerate()
        .for_each(|(i, out)| {
            *out = match kind[i] {
                Kind::Fluid => fluid_rates(i, kernel, cells, terms, nb),
                Kind::Wall => {
                    if terms.boundary_continuity {
                        boundary_rates(i, false, kernel, cells, terms, nb)
                    } else {
                        Rates::default()
                    }
                }
                Kind::Body(_) => boundary_rates(i, true, kernel, cells, terms, nb),
            }
        });
}

#[inline(always)]
fn fluid_rates<const D: usize, K: KernelShape>(
    i: usize,
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    t: &PairTerms<D>,
    nb: &[Neighbour<D>],
) -> Rates<D> {
    let me = nb[i];
    let mut acc = Vect::<D>::zeros();
    let mut xs = Vect::<D>::zeros();
    let (mut drho, mut du, mut vmax) = (0.0, 0.0, 0.0f64);
    cells.for_each_range(cells.cell_of(i), |s, e| {
        for o in &nb[s..e] {
            let rij = me.pos - o.pos;
            let r2 = rij.norm_squared();
            // r2 = 0 is the particle itself (coincident particles would have no direction).
            if r2 >= kernel.support2 || r2 == 0.0 {
                continue;
            }
            let r = r2.sqrt();
            let fac = kernel.grad_factor(r);
            let vij = me.vel - o.vel;
            let vdotr = vij.dot(&rij);
            let vdg = fac * vdotr;
            let inv_r2e = 1.0 / (r2 + t.eta2);
            drho += continuity::continuity(o.mass, vdg);
            let pi_ij = viscosity::artificial_viscosity(
                t.alpha,
                t.h,
                vdotr,
                inv_r2e,
                me.cs + o.cs,
                me.rho + o.rho,
            );
            let bracket = momentum::pressure_bracket(me.p_over_rho2, o.p_over_rho2) + pi_ij;
            acc -= rij * (o.mass * bracket * fac);
            if t.energy {
                du += energy::thermal_energy(o.mass, bracket, vdg);
            }
            vmax = vmax.max((t.h * vdotr * inv_r2e).abs());
            if o.fluid {
                if t.two_delta_h_c0 != 0.0 {
                    let psi = if t.fourtakas {
                        density_diffusion::fourtakas_psi(me.rho, o.rho, me.rho_h, o.rho_h)
                    } else {
                        o.rho - me.rho
                    };
                    drho += density_diffusion::molteni_colagrossi(
                        t.two_delta_h_c0,
                        psi,
                        fac,
                        r2,
                        inv_r2e,
                        o.vol,
                    );
                }
                if t.xsph {
                    xs += xsph::xsph(o.mass, 0.5 * (me.rho + o.rho), &vij, kernel.w(r));
                }
            }
        }
    });
    Rates {
        acc: acc + t.gravity,
        drho,
        du,
        xsph: xs,
        visc_dt: vmax,
    }
}

#[inline(always)]
fn boundary_rates<const D: usize, K: KernelShape>(
    i: usize,
    body: bool,
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    t: &PairTerms<D>,
    nb: &[Neighbour<D>],
) -> Rates<D> {
    let me = nb[i];
    let mut acc = Vect::<D>::zeros();
    let mut drho = 0.0;
    cells.for_each_fluid_range(cells.cell_of(i), |s, e| {
        for o in &nb[s..e] {
            if !o.fluid {
                continue;
            }
            let rij = me.pos - o.pos;
            let r2 = rij.norm_squared();
            if r2 >= kernel.support2 || r2 == 0.0 {
                continue;
            }
            let fac = kernel.grad_factor(r2.sqrt());
            let vij = me.vel - o.vel;
            let vdotr = vij.dot(&rij);
            if t.boundary_continuity {
                drho += continuity::continuity(o.mass, fac * vdotr);
            }
            if body {
                let inv_r2e = 1.0 / (r2 + t.eta2);
                let pi_ij = viscosity::artificial_viscosity(
                    t.alpha,
                    t.h,
                    vdotr,
                    inv_r2e,
                    me.cs + o.cs,
                    me.rho + o.rho,
                );
                let bracket = momentum::pressure_bracket(me.p_over_rho2, o.p_over_rho2) + pi_ij;
                acc -= rij * (o.mass * bracket * fac);
            }
        }
    });
    Rates {
        acc,
        drho,
        ..Rates::default()
    }
}
