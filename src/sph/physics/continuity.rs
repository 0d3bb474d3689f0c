//! Continuity equation (seed eq. 6-15).

use crate::sph::lanes::Num;

/// Continuity: dρ_i/dt = Σ_j m_j v_ij · ∇_i W_ij [Monaghan 1992, seed eq. 6-15].
/// `v_dot_grad` is v_ij · ∇_i W_ij; returns this pair's contribution.
#[inline(always)]
pub fn continuity<T: Num>(m_j: T, v_dot_grad: T) -> T {
    m_j * v_dot_grad
}
