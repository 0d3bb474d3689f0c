//! Continuity equation (seed eq. 6-15).

use crate::math::Real;

/// Continuity: dρ_i/dt = Σ_j m_j v_ij · ∇_i W_ij [Monaghan 1992, seed eq. 6-15].
/// `v_dot_grad` is v_ij · ∇_i W_ij; returns this pair's contribution.
#[inline(always)]
pub fn continuity(m_j: Real, v_dot_grad: Real) -> Real {
    m_j * v_dot_grad
}
