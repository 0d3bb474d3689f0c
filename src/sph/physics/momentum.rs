//! Pressure term of the momentum equation (seed eqs. 6-18 .. 6-20).

use crate::sph::lanes::Num;
use crate::sph::math::Real;

/// Symmetric pressure term: dv_i/dt ∋ −Σ_j m_j (P_i/ρ_i² + P_j/ρ_j²) ∇_i W_ij [Monaghan 1992,
/// seed eq. 6-19]. Takes the precomputed P/ρ² of both particles and returns the bracket; the
/// pair loop multiplies it by −m_j ∇_i W_ij. Symmetric in i and j, so momentum is conserved.
#[inline(always)]
pub fn pressure_bracket<T: Num>(p_over_rho2_i: T, p_over_rho2_j: T) -> T {
    p_over_rho2_i + p_over_rho2_j
}

/// P/ρ², precomputed once per particle per evaluation, from 1/ρ (the fill's one division a
/// particle, which also gives the volume m/ρ).
#[inline(always)]
pub fn p_over_rho2(p: Real, inv_rho: Real) -> Real {
    p * (inv_rho * inv_rho)
}
