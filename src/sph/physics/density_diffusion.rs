//! Density diffusion terms added to the continuity equation (δ-SPH family).

use crate::sph::lanes::Num;
use crate::sph::math::Real;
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
