//! Particle shifting at level interfaces (variable resolution).

use crate::sph::math::{Real, Vect};
use crate::sph::pairs::InterfaceSum;
use crate::sph::particles::Column;
use crate::sph::particles::Kind;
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
/// Applied to the fluid particles at a level interface (a neighbour of another level or h
/// within the support, [`InterfaceSum::mixed`]) that have a full support
/// (C_i ≥ [`FULL_SUPPORT`]). C_i and ∇C_i come from the pair loop's last evaluation
/// ([`crate::sph::pairs::compute_rates`]), at the positions the step ends on with the leapfrog
/// integrator (half a step earlier with the predictor–corrector), so shifting needs no
/// neighbour search of its own. Writes the displacement of every particle into `out` (zero
/// for the others).
pub fn fickian_shift<const D: usize>(
    kind: &[Kind],
    h: &Column,
    sums: &[InterfaceSum<D>],
    spacing: impl Fn(usize) -> Real + Sync,
    out: &mut [Vect<D>],
) {
    out.par_iter_mut()
        .enumerate()
        .with_min_len(1024)
        .for_each(|(i, o)| {
            let s = &sums[i];
            *o = Vect::<D>::zeros();
            if !kind[i].is_fluid() || !s.mixed || s.kernel_sum < FULL_SUPPORT {
                return;
            }
            let d = s.grad_c * (-SHIFT_COEFFICIENT * h[i] * h[i]);
            let limit = 0.1 * spacing(i);
            let n = d.norm();
            *o = if n > limit { d * (limit / n) } else { d };
        });
}
