//! Particle shifting at level interfaces (variable resolution).

use crate::sph::kernel::{pair_h, KernelFn, KernelShape};
use crate::sph::math::{Real, Vect};
use crate::sph::neighbours::CellList;
use crate::sph::particles::View;
use rayon::prelude::*;

/// Diffusion coefficient of the shift in units of h_i² per step.
pub const SHIFT_COEFFICIENT: Real = 0.2;

/// Smallest kernel sum C_i = Σ_j V_j W_ij (j = i included) of a particle that is shifted: about
/// ½ at a free surface and 1 in the bulk, so that the surface is not shifted outwards.
pub const FULL_SUPPORT: Real = 0.9;

/// Fickian particle shifting [Lind, Xu, Stansby & Rogers 2012, J. Comput. Phys. 231:1499;
/// Skillen et al. 2013, CMAME 265:163]: δr_i = −D ∇C_i, ∇C_i = Σ_j V_j ∇_i W_ij at the pair's
/// h_ij, D = A h_i² with A = [`SHIFT_COEFFICIENT`], limited to a tenth of the particle's
/// spacing per step. Where particles of two sizes meet, the conservative pressure term pushes
/// each particle by about (2P/ρ)∇C_i (its kernel sums do not cancel on the junction of two
/// lattices); shifting takes ∇C_i to zero kinematically instead, so still water stays still.
///
/// Applied to the fluid particles at a level interface (a neighbour of another `level` or h
/// within the support; the cell list's [`CellList::same_key_around`] rules out most of the
/// others without a search) that have a full support (C_i ≥ [`FULL_SUPPORT`]); writes the
/// displacement of every particle into `out` (zero for the others).
pub fn fickian_shift<const D: usize, K: KernelShape>(
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    p: View<'_, D>,
    level: &[u8],
    spacing: impl Fn(usize) -> Real + Sync,
    out: &mut [Vect<D>],
) {
    let kappa2 = K::KAPPA * K::KAPPA;
    out.par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .for_each(|(i, o)| {
            *o = Vect::<D>::zeros();
            if !p.kind[i].is_fluid() || cells.same_key_around(i) {
                return;
            }
            let mut mixed = false;
            let (xi, hi) = (p.pos[i], p.h[i]);
            let mut c = p.mass[i] / p.rho[i] * kernel.w_at(0.0, 1.0 / hi);
            let mut grad = Vect::<D>::zeros();
            for j in cells.ranges(i).candidates() {
                if j == i {
                    continue;
                }
                let dx = xi - p.pos[j];
                let r2 = dx.norm_squared();
                let h = pair_h(hi, p.h[j]);
                if r2 >= kappa2 * h * h {
                    continue;
                }
                mixed |= level[j] != level[i] || p.h[j] != hi;
                let (r, inv_h, vol) = (r2.sqrt(), 1.0 / h, p.mass[j] / p.rho[j]);
                c += vol * kernel.w_at(r, inv_h);
                grad += dx * (vol * kernel.grad_factor_at(r, inv_h));
            }
            if !mixed || c < FULL_SUPPORT {
                return;
            }
            let d = grad * (-SHIFT_COEFFICIENT * hi * hi);
            let limit = 0.1 * spacing(i);
            let n = d.norm();
            *o = if n > limit { d * (limit / n) } else { d };
        });
}
