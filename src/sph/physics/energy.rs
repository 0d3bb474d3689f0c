//! Thermal energy equation (seed eq. 6-25), optional.

use crate::sph::lanes::Num;

/// du_i/dt = ½ Σ_j m_j (P_i/ρ_i² + P_j/ρ_j² + Π_ij) v_ij · ∇_i W_ij [Monaghan 1992, seed 6-25].
/// `bracket` is P_i/ρ_i² + P_j/ρ_j² + Π_ij and `v_dot_grad` is v_ij · ∇_i W_ij.
#[inline(always)]
pub fn thermal_energy<T: Num>(m_j: T, bracket: T, v_dot_grad: T) -> T {
    T::splat(0.5) * m_j * bracket * v_dot_grad
}
