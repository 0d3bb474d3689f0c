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
            *o = limited(d, spacing(i));
        });
}

/// A shift `d` limited to a tenth of the particle's `spacing`.
fn limited<const D: usize>(d: Vect<D>, spacing: Real) -> Vect<D> {
    let (limit, n) = (0.1 * spacing, d.norm());
    if n > limit {
        d * (limit / n)
    } else {
        d
    }
}

/// δ⁺-SPH's particle shifting of every fluid particle [Sun, Colagrossi, Marrone & Zhang 2017,
/// CMAME 315:25, eq. 22 and §3.2]: δr_i = −CFL·Ma·(2h)² Σ_j [1 + R (W_ij/W(Δx))^n] ∇_i W_ij V_j
/// over all neighbours (fluid and boundary), Ma = U_max/c₀, with the anti-clustering term
/// R = 0.2, n = 4 (`sum` is that sum, [`crate::sph::pairs::shifting_sums`]). Near the free
/// surface the shift is tangential only, δr_i − (δr_i·n_i) n_i with n_i = −∇C_i/|∇C_i| the
/// outward normal, for particles whose renormalisation matrix's smallest eigenvalue λ_i is
/// below `surface_lambda` (λ ≈ 1 in the bulk, about ½ on the surface; Marrone et al. 2010), so
/// that the surface is not pulled outwards. Limited to a tenth of the particle's spacing per
/// step, as the interface shifting ([`fickian_shift`]).
#[allow(clippy::too_many_arguments)]
pub fn delta_plus_shift<const D: usize>(
    kind: &[Kind],
    h: &Column,
    sums: &[ShiftSums<D>],
    cfl_mach: Real,
    surface_lambda: Real,
    spacing: impl Fn(usize) -> Real + Sync,
    out: &mut [Vect<D>],
) {
    out.par_iter_mut()
        .enumerate()
        .with_min_len(1024)
        .for_each(|(i, o)| {
            *o = Vect::<D>::zeros();
            if !kind[i].is_fluid() {
                return;
            }
            let s = &sums[i];
            let mut d = s.sum * (-cfl_mach * 4.0 * h[i] * h[i]);
            if s.lambda < surface_lambda {
                let g = s.grad_c.norm();
                if g > 0.0 {
                    let n = s.grad_c / -g;
                    d -= n * d.dot(&n);
                }
            }
            *o = limited(d, spacing(i));
        });
}

/// What [`delta_plus_shift`] needs of each particle, from one pass over its neighbours.
#[derive(Debug, Clone, Copy)]
pub struct ShiftSums<const D: usize> {
    /// Σ_j [1 + R (W_ij/W(Δx))^n] ∇_i W_ij V_j (1/m).
    pub sum: Vect<D>,
    /// ∇C_i = Σ_j ∇_i W_ij V_j (1/m).
    pub grad_c: Vect<D>,
    /// Smallest eigenvalue of −Σ_j r_ij ⊗ ∇_i W_ij V_j.
    pub lambda: Real,
}

impl<const D: usize> Default for ShiftSums<D> {
    fn default() -> Self {
        Self {
            sum: Vect::<D>::zeros(),
            grad_c: Vect::<D>::zeros(),
            lambda: 1.0,
        }
    }
}

/// The smallest eigenvalue of a symmetric D × D matrix (its symmetric part).
pub fn smallest_eigenvalue<const D: usize>(m: &nalgebra::SMatrix<Real, D, D>) -> Real {
    let s = (m + m.transpose()) * 0.5;
    match D {
        1 => s[(0, 0)],
        2 => {
            // λ = (a + d)/2 − sqrt(((a − d)/2)² + b²).
            let (a, b, d) = (s[(0, 0)], s[(0, 1)], s[(1, 1)]);
            0.5 * (a + d) - (0.25 * (a - d) * (a - d) + b * b).sqrt()
        }
        _ => nalgebra::Matrix3::from_fn(|r, c| s[(r, c)])
            .symmetric_eigenvalues()
            .min(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// In the bulk the shift is −CFL·Ma·(2h)² times the sum, limited to 0.1 dp; near the
    /// surface (λ below the threshold) only its part along the surface is kept; boundary
    /// particles are not shifted.
    #[test]
    fn delta_plus_shift_is_tangential_near_the_surface() {
        let kind = vec![Kind::Fluid, Kind::Fluid, Kind::Wall];
        let h: Column = vec![0.01; 3].into();
        let sum = Vect::<2>::new(3.0, -4.0);
        let sums = vec![
            ShiftSums {
                sum,
                grad_c: Vect::<2>::new(0.0, -50.0),
                lambda: 0.95,
            },
            // Outward normal +y (C falls upwards: ∇C along −y).
            ShiftSums {
                sum,
                grad_c: Vect::<2>::new(0.0, -50.0),
                lambda: 0.5,
            },
            ShiftSums {
                sum,
                grad_c: Vect::<2>::zeros(),
                lambda: 1.0,
            },
        ];
        let mut out = vec![Vect::<2>::zeros(); 3];
        let k = 0.01;
        delta_plus_shift(&kind, &h, &sums, k, 0.75, |_| 1.0, &mut out);
        let full = sum * (-k * 4.0 * 1e-4);
        assert!((out[0] - full).norm() < 1e-18, "{:?}", out[0]);
        assert!(
            (out[1] - Vect::<2>::new(full.x, 0.0)).norm() < 1e-18,
            "{:?}",
            out[1]
        );
        assert_eq!(out[2], Vect::<2>::zeros());
        // The limit: a tenth of the spacing.
        delta_plus_shift(&kind, &h, &sums, 1e6, 0.75, |_| 0.005, &mut out);
        assert!((out[0].norm() - 0.0005).abs() < 1e-15);
    }

    /// The smallest eigenvalue in 2D (closed form) and 3D, of symmetric matrices with known
    /// spectra (and of a non-symmetric one, through its symmetric part).
    #[test]
    fn smallest_eigenvalues() {
        let m2 = nalgebra::SMatrix::<Real, 2, 2>::new(2.0, 1.0, 1.0, 2.0);
        assert!((smallest_eigenvalue(&m2) - 1.0).abs() < 1e-14);
        let skew = nalgebra::SMatrix::<Real, 2, 2>::new(1.0, 0.3, -0.3, 0.5);
        assert!((smallest_eigenvalue(&skew) - 0.5).abs() < 1e-14);
        let m3 =
            nalgebra::SMatrix::<Real, 3, 3>::from_diagonal(&nalgebra::Vector3::new(0.9, 0.4, 1.1));
        assert!((smallest_eigenvalue(&m3) - 0.4).abs() < 1e-12);
    }
}
