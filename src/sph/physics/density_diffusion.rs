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
            | DensityDiffusion::Fourtakas { delta } => Some(delta),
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
