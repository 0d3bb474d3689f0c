//! Monaghan artificial viscosity (seed eq. 6-21).

use crate::math::Real;

/// Π_ij = −α c̄_ij μ_ij / ρ̄_ij for v_ij·r_ij < 0, else 0; μ_ij = h v_ij·r_ij / (|r_ij|² + η²),
/// c̄_ij = (c_i + c_j)/2, ρ̄_ij = (ρ_i + ρ_j)/2, η² = 0.01h² [Monaghan 1992, seed eq. 6-21].
#[inline(always)]
pub fn artificial_viscosity(
    alpha: Real,
    h: Real,
    v_dot_r: Real,
    r2_eta2: Real,
    c_mean: Real,
    rho_mean: Real,
) -> Real {
    if v_dot_r < 0.0 {
        let mu = h * v_dot_r / r2_eta2;
        -alpha * c_mean * mu / rho_mean
    } else {
        0.0
    }
}
