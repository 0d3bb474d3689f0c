//! Riemann-solver SPH: each pair's pressure and velocity from a linearised (acoustic) Riemann
//! problem between its two particles, with the low-dissipation limiter of Zhang, Hu & Adams
//! (2017, J. Comput. Phys. 335:605–620), as SPHinXsys uses it. Along e_ij = −r_ij/|r_ij|
//! (from i to j) the left state is i's, the right j's: U_L = v_i·e_ij, U_R = v_j·e_ij, and
//! U_L − U_R = −v_ij·r_ij/|r_ij|, positive for a pair closing. With Z = ρc the acoustic
//! impedance:
//!
//! P* = (Z_j P_i + Z_i P_j + Z_i Z_j β (U_L − U_R)) / (Z_i + Z_j),
//! β = min(η max(U_L − U_R, 0)/c̄, 1)   (η = 3 in the paper),
//! U* = (Z_i U_L + Z_j U_R + P_i − P_j) / (Z_i + Z_j),  v* = U* e_ij + (v̄_ij − Ū e_ij),
//!
//! and the equations, instead of the pressure bracket, the artificial viscosity and density
//! diffusion:
//!
//! dρ_i/dt = 2ρ_i Σ_j V_j (v_i − v*)·∇_i W_ij,   dv_i/dt = −2 Σ_j m_j P*/(ρ_i ρ_j) ∇_i W_ij.
//!
//! The limiter leaves the dissipation of P* to pairs closing fast (it grows as (U_L − U_R)²,
//! ½Z·3(U_L − U_R)²/c̄ for slow closing, up to the full acoustic ½Z(U_L − U_R)), where
//! Monaghan's linear viscosity also damps every slow shearing pair. The pressure jump in U* is
//! the scheme's density smoothing; its hydrostatic part ρ₀g·r_ij is taken out here (as
//! Fourtakas et al. 2019 do for δ-SPH's diffusion), so that still water has no density flux
//! down the gradient.

use crate::sph::lanes::Num;
use crate::sph::math::Real;

/// The limiter's η that stands for none (`"limiter": null`): β = min(η·(U_L − U_R)/c̄, 1) is
/// then 1 for any closing pair the f32 lanes can tell from rest, without the infinities an
/// infinite η would give (∞·0).
pub const NO_LIMITER: Real = 1e30;

/// The two parts of the star pressure: the central (Z_j P_i + Z_i P_j)/(Z_i + Z_j) and the
/// dissipative Z_i Z_j β (U_L − U_R)/(Z_i + Z_j), β = min(η max(U_L − U_R, 0)/c̄, 1).
/// `inv_z_sum` = 1/(Z_i + Z_j), `closing` = U_L − U_R, `eta_over_c` = η/c̄.
#[inline(always)]
pub fn star_pressure<T: Num>(
    (p_i, z_i): (T, T),
    (p_j, z_j): (T, T),
    inv_z_sum: T,
    closing: T,
    eta_over_c: T,
) -> (T, T) {
    let central = (z_j * p_i + z_i * p_j) * inv_z_sum;
    let beta = (eta_over_c * closing.max(T::splat(0.0))).min(T::splat(1.0));
    (central, z_i * z_j * beta * closing * inv_z_sum)
}

/// The star velocity's jump against the pair's mean along e_ij, times |r_ij|:
/// (U* − Ū)|r_ij| = ((Z_i − Z_j)(U_L − U_R)|r_ij|/2 + (P_i − P_j)_dyn |r_ij|)/(Z_i + Z_j), with
/// (U_L − U_R)|r_ij| = −v_ij·r_ij and (P_i − P_j)_dyn = P_i − P_j − ρ₀ g_up (y_i − y_j) the
/// pressure jump less its hydrostatic part.
#[inline(always)]
pub fn star_velocity_jump_r<T: Num>(
    (z_i, z_j): (T, T),
    inv_z_sum: T,
    v_dot_r: T,
    dynamic_jump: T,
    r: T,
) -> T {
    ((z_j - z_i) * v_dot_r * T::splat(0.5) + dynamic_jump * r) * inv_z_sum
}

/// Continuity of the pair, both sides, from F (∇_i W = F r_ij), v_ij·r_ij and the jump
/// (U* − Ū)|r_ij| ([`star_velocity_jump_r`]): 2ρ_i V_j F (v_ij·r_ij/2 + (U* − Ū)|r|) to i and
/// 2ρ_j V_i F (v_ij·r_ij/2 − (U* − Ū)|r|) to j ((v_i − v*)·∇_i W and (v_j − v*)·∇_j W).
#[inline(always)]
pub fn continuity<T: Num>(
    (rho_i, vol_i): (T, T),
    (rho_j, vol_j): (T, T),
    fac: T,
    v_dot_r: T,
    jump_r: T,
) -> (T, T) {
    let half = T::splat(0.5) * v_dot_r;
    let two_f = T::splat(2.0) * fac;
    (
        two_f * rho_i * vol_j * (half + jump_r),
        two_f * rho_j * vol_i * (half - jump_r),
    )
}

/// The momentum bracket 2P*/(ρ_i ρ_j), which the pair loop multiplies by −m_j F r_ij for i and
/// +m_i F r_ij for j, as the classic P_i/ρ_i² + P_j/ρ_j² + Π_ij.
#[inline(always)]
pub fn bracket<T: Num>(p_star: T, inv_rho_ij: T) -> T {
    T::splat(2.0) * p_star * inv_rho_ij
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Equal states give the common pressure and no velocity jump; a pair at rest has no
    /// dissipation; the limiter makes the dissipative pressure quadratic in a slow closing
    /// speed and the full acoustic ½Z(U_L − U_R) in a fast one; receding pairs get none.
    #[test]
    fn star_state_limits() {
        let (z, c) = (1000.0 * 50.0, 50.0);
        let inv = 1.0 / (2.0 * z);
        let (pc, pd) = star_pressure((2e4, z), (2e4, z), inv, 0.0, 3.0 / c);
        assert!((pc - 2e4).abs() < 1e-9 && pd == 0.0);
        // Slow closing, 0.1 m/s: β = 3·0.1/50 = 0.006, P_d = ½ Z β ΔU.
        let (_, pd) = star_pressure((0.0, z), (0.0, z), inv, 0.1, 3.0 / c);
        assert!((pd - 0.5 * z * 0.006 * 0.1).abs() < 1e-9, "{pd}");
        // Fast, 20 m/s: β = 1.
        let (_, pd) = star_pressure((0.0, z), (0.0, z), inv, 20.0, 3.0 / c);
        assert!((pd - 0.5 * z * 20.0).abs() < 1e-9);
        let (_, pd) = star_pressure((0.0, z), (0.0, z), inv, -1.0, 3.0 / c);
        assert_eq!(pd, 0.0);
        // Unequal pressures, equal impedances: the mean, and the jump (P_i − P_j)/(2Z) · r.
        let (pc, _) = star_pressure((3e4, z), (1e4, z), inv, 0.0, 3.0 / c);
        assert!((pc - 2e4).abs() < 1e-9);
        let j = star_velocity_jump_r((z, z), inv, 0.0, 2e4, 0.01);
        assert!((j - 2e4 * 0.01 / (2.0 * z)).abs() < 1e-15);
    }

    /// The two continuity sides sum to 2FV(ρ v·r/2)·2 = the classic m_j F v·r + m_i F v·r for
    /// equal particles (ρV = m), whatever the jump, which moves density from one to the other.
    #[test]
    fn continuity_moves_density_between_the_pair() {
        let (rho, vol, f, vr) = (1000.0, 1e-4, -3.0, -0.2);
        let m = rho * vol;
        let (a, b) = continuity((rho, vol), (rho, vol), f, vr, 0.0);
        assert!((a - m * f * vr).abs() < 1e-12 && (b - m * f * vr).abs() < 1e-12);
        let (a2, b2) = continuity((rho, vol), (rho, vol), f, vr, 1e-3);
        assert!(((a2 + b2) - (a + b)).abs() < 1e-12);
        assert!(a2 < a, "i at the higher pressure loses density");
    }
}
