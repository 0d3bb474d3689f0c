//! XSPH velocity correction (seed eq. 6-22).

use crate::sph::lanes::Num;

/// XSPH: dr_i/dt = v_i + ε Σ_j (m_j/ρ̄_ij) v_ji W_ij [Monaghan 1989, seed eq. 6-22].
/// Returns the pair's weight −(m_j/ρ̄_ij) W_ij, by which the pair loop multiplies v_ij
/// (v_ji = −v_ij) to get its contribution to Σ_j (without ε).
#[inline(always)]
pub fn xsph_weight<T: Num>(m_j: T, rho_mean: T, w: T) -> T {
    -(m_j / rho_mean * w)
}
