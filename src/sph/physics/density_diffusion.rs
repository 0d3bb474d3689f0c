//! Density diffusion terms added to the continuity equation (δ-SPH family).

use crate::sph::lanes::Num;
use crate::sph::math::{Real, Vect, UP};
use serde::{Deserialize, Serialize};

/// Which density diffusion a case uses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum DensityDiffusion {
    /// No diffusion term: the step does not evaluate it.
    None,
    /// Molteni & Colagrossi (2009), ψ_ij = ρ_j − ρ_i.
    MolteniColagrossi {
        /// δ, dimensionless (0.1 is usual).
        delta: Real,
    },
    /// Fourtakas et al. (2019): only the dynamic part of the density difference diffuses,
    /// which keeps a tank at rest at rest.
    Fourtakas {
        /// δ, dimensionless (0.1 is usual).
        delta: Real,
    },
    /// Antuono, Colagrossi, Marrone & Molteni (2010) δ-SPH: the Molteni–Colagrossi difference
    /// less the renormalised density gradients of both particles, so that the term vanishes on
    /// any linear density field (a tank at rest stays at rest) without a hydrostatic reference.
    /// Costs one more neighbour pass a pair-loop evaluation ([`renormalised_gradient`]).
    Antuono {
        /// δ, dimensionless (0.1 is usual).
        delta: Real,
    },
}

impl Default for DensityDiffusion {
    fn default() -> Self {
        DensityDiffusion::Fourtakas { delta: 0.1 }
    }
}

impl DensityDiffusion {
    pub fn delta(&self) -> Option<Real> {
        match *self {
            DensityDiffusion::None => None,
            DensityDiffusion::MolteniColagrossi { delta }
            | DensityDiffusion::Fourtakas { delta }
            | DensityDiffusion::Antuono { delta } => Some(delta),
        }
    }
}

/// Molteni–Colagrossi: D_i = 2δ h c₀ Σ_j ψ_ij (r_ji · ∇_i W_ij)/(|r_ij|² + η²) · m_j/ρ_j
/// [Molteni & Colagrossi 2009, Comput. Phys. Commun. 180:861]. With ∇_i W_ij = F r_ij,
/// r_ji · ∇_i W_ij = −F |r_ij|². `two_delta_h_c0` is 2δhc₀, `psi` the density difference ψ_ij
/// (ρ_j − ρ_i here, or its dynamic part for Fourtakas, see [`fourtakas_psi`]), `inv_r2_eta2`
/// is 1/(|r_ij|² + η²) and `vol_j` is m_j/ρ_j.
#[inline(always)]
pub fn molteni_colagrossi<T: Num>(
    two_delta_h_c0: T,
    psi: T,
    grad_factor: T,
    r2: T,
    inv_r2_eta2: T,
    vol_j: T,
) -> T {
    two_delta_h_c0 * psi * (-grad_factor * r2) * inv_r2_eta2 * vol_j
}

/// Antuono's correction to [`molteni_colagrossi`]: with ψ_ij = 2(ρ_j − ρ_i) r_ji/|r_ij|² −
/// (⟨∇ρ⟩ᴸ_i + ⟨∇ρ⟩ᴸ_j), D_i = δhc₀ Σ_j ψ_ij·∇_i W_ij V_j [Antuono, Colagrossi, Marrone &
/// Molteni 2010, Comput. Phys. Commun. 181:532, eq. 8]; its first part is the
/// Molteni–Colagrossi term, this is the second, −δhc₀ (⟨∇ρ⟩ᴸ_i + ⟨∇ρ⟩ᴸ_j)·∇_i W_ij V_j with
/// ∇_i W_ij = F r_ij. `two_delta_h_c0` is 2δhc₀, `grad_sum_dot_r` is
/// (⟨∇ρ⟩ᴸ_i + ⟨∇ρ⟩ᴸ_j)·r_ij.
#[inline(always)]
pub fn antuono_correction<T: Num>(
    two_delta_h_c0: T,
    grad_factor: T,
    grad_sum_dot_r: T,
    vol_j: T,
) -> T {
    -(T::splat(0.5) * two_delta_h_c0) * grad_factor * grad_sum_dot_r * vol_j
}

/// The renormalised density gradient of Antuono et al. (2010, eq. 9):
/// ⟨∇ρ⟩ᴸ_i = L_i Σ_j (ρ_j − ρ_i) ∇_i W_ij V_j, L_i = [Σ_j r_ji ⊗ ∇_i W_ij V_j]⁻¹,
/// exact on linear fields whatever part of the kernel is empty (free surface, walls). From the
/// sums `m` = Σ_j V_j F r_ij ⊗ r_ij (so Σ_j r_ji ⊗ ∇_i W_ij V_j = −m) and
/// `g` = Σ_j (ρ_j − ρ_i) V_j F r_ij. Where the matrix is singular (a particle with neighbours
/// on a line, or none) the gradient is taken as zero, so the term reduces to
/// Molteni–Colagrossi there.
pub fn renormalised_gradient<const D: usize>(
    m: &nalgebra::SMatrix<Real, D, D>,
    g: &Vect<D>,
) -> Vect<D> {
    // Solve (−m) x = g by Gaussian elimination with partial pivoting (D ≤ 3); a pivot below
    // 1e-6 of the matrix's largest entry counts as singular.
    let mut a = -m;
    let mut x = *g;
    let scale = a.abs().max();
    if scale.is_nan() || scale <= 0.0 {
        return Vect::<D>::zeros();
    }
    for c in 0..D {
        let p = (c..D)
            .max_by(|&r, &q| a[(r, c)].abs().total_cmp(&a[(q, c)].abs()))
            .unwrap_or(c);
        if a[(p, c)].abs() <= 1e-6 * scale {
            return Vect::<D>::zeros();
        }
        a.swap_rows(c, p);
        x.swap_rows(c, p);
        for r in c + 1..D {
            let f = a[(r, c)] / a[(c, c)];
            for k in c..D {
                a[(r, k)] -= f * a[(c, k)];
            }
            x[r] -= f * x[c];
        }
    }
    for c in (0..D).rev() {
        let mut v = x[c];
        for k in c + 1..D {
            v -= a[(c, k)] * x[k];
        }
        x[c] = v / a[(c, c)];
    }
    x
}

/// Fourtakas: ψ_ij = (ρ_j − ρ_i) − (ρ^H_j − ρ^H_i), ρ^H the hydrostatic density at each
/// particle's depth [Fourtakas, Dominguez, Vacondio & Rogers 2019, Comput. Fluids 190:346].
#[inline(always)]
pub fn fourtakas_psi<T: Num>(rho_i: T, rho_j: T, rho_h_i: T, rho_h_j: T) -> T {
    (rho_j - rho_i) - (rho_h_j - rho_h_i)
}

/// Hydrostatic density at a point: ρ^H = ρ₀(1 + x)^(1/γ), x = ρ₀ g·(r − r_s)/B, r_s on the
/// still-water surface (the reference of the Fourtakas term; above the surface it falls below
/// ρ₀ smoothly). For |x| ≤ 0.05 (about 35 m of depth at c₀ = 100 m/s) the binomial series to
/// x³ is used, whose error (≈ 0.03 x⁴ relative, under 2e-7) is far below any density
/// difference the term acts on; beyond, `powf`.
#[inline]
pub fn hydrostatic_density<const D: usize>(
    eos: &crate::sph::eos::Tait,
    g: &Vect<D>,
    surface: Real,
    x: &Vect<D>,
) -> Real {
    let mut xs = *x;
    xs[UP] -= surface;
    let p = eos.rho0 * g.dot(&xs);
    let x = p / eos.b;
    if x.abs() <= 0.05 {
        let a = 1.0 / eos.gamma;
        eos.rho0
            * (1.0 + x * (a + x * (0.5 * a * (a - 1.0) + x * (a * (a - 1.0) * (a - 2.0) / 6.0))))
    } else {
        deep_hydrostatic_density(eos, p)
    }
}

/// The exact inverse EOS, out of line: otherwise the vectoriser if-converts the branch above and
/// calls `powf` for every particle.
#[cold]
#[inline(never)]
fn deep_hydrostatic_density(eos: &crate::sph::eos::Tait, p: Real) -> Real {
    eos.density(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::eos::Tait;

    #[test]
    fn hydrostatic_density_series_matches_the_inverse_eos() {
        let eos = Tait::new(1000.0, 40.0, 7.0);
        let g = Vect::<2>::new(0.0, -9.81);
        for depth in [-0.5, 0.0, 0.3, 1.0, 5.0, 20.0] {
            let x = Vect::<2>::new(0.1, 2.0 - depth);
            let exact = eos.density(1000.0 * 9.81 * depth);
            let approx = hydrostatic_density(&eos, &g, 2.0, &x);
            assert!(
                (approx - exact).abs() < 1e-9 * exact + 2e-4,
                "depth {depth}: {approx} vs {exact}"
            );
        }
    }
}

#[cfg(test)]
mod gradient_tests {
    use super::*;

    /// The renormalised gradient is exact on a linear field whatever the weights and however
    /// the neighbourhood is cut (here a lattice truncated as at a free surface), in 2D and 3D.
    fn linear_field_gradient<const D: usize>() {
        let c = Vect::<D>::from_fn(|k, _| [3.0, -7.5, 1.25][k]);
        let (mut m, mut g) = (nalgebra::SMatrix::<Real, D, D>::zeros(), Vect::<D>::zeros());
        let n = 3i32;
        let mut count = 0;
        let offsets: Vec<Vect<D>> = (0..7i32.pow(D as u32))
            .map(|k| Vect::<D>::from_fn(|a, _| ((k / 7i32.pow(a as u32)) % 7 - n) as Real * 0.01))
            .collect();
        for r_ij in offsets {
            // Only neighbours below the particle (y_j ≤ y_i: r_ij.y ≥ 0), a free surface above.
            if r_ij.norm() == 0.0 || r_ij[1] < 0.0 || r_ij.norm() > 0.03 {
                continue;
            }
            count += 1;
            let f = -1.0 / (1.0 + 100.0 * r_ij.norm()); // any negative gradient factor
            let vol = 1e-4 * (1.0 + 0.1 * count as Real);
            let drho = -c.dot(&r_ij); // ρ_j − ρ_i on ρ = c·r
            m += r_ij * r_ij.transpose() * (vol * f);
            g += r_ij * (drho * vol * f);
        }
        let grad = renormalised_gradient(&m, &g);
        assert!((grad - c).norm() < 1e-9 * c.norm(), "{grad} vs {c}");
    }

    #[test]
    fn renormalised_gradient_is_exact_on_linear_fields() {
        linear_field_gradient::<2>();
        linear_field_gradient::<3>();
    }

    #[test]
    fn renormalised_gradient_is_zero_without_neighbours() {
        let g = renormalised_gradient(
            &nalgebra::SMatrix::<Real, 2, 2>::zeros(),
            &Vect::<2>::zeros(),
        );
        assert_eq!(g, Vect::<2>::zeros());
    }
}
