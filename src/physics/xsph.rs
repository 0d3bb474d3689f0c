//! XSPH velocity correction (seed eq. 6-22).

use crate::math::{Real, Vect};

/// XSPH: dr_i/dt = v_i + ε Σ_j (m_j/ρ̄_ij) v_ji W_ij [Monaghan 1989, seed eq. 6-22].
/// Returns the pair's contribution to Σ_j (without ε); v_ji = −v_ij.
#[inline(always)]
pub fn xsph<const D: usize>(m_j: Real, rho_mean: Real, v_ij: &Vect<D>, w: Real) -> Vect<D> {
    v_ij * (-m_j / rho_mean * w)
}
