//! Monaghan artificial viscosity (seed eq. 6-21).

use crate::sph::lanes::Num;

/// Π_ij = −α c̄_ij μ_ij / ρ̄_ij for v_ij·r_ij < 0, else 0; μ_ij = h v_ij·r_ij / (|r_ij|² + η²),
/// c̄_ij = (c_i + c_j)/2, ρ̄_ij = (ρ_i + ρ_j)/2, η² = 0.01h² [Monaghan 1992, seed eq. 6-21].
/// Takes the sum c_i + c_j (c̄/ρ̄ = Σc/Σρ) and `inv_denominator` = 1/((|r_ij|² + η²)(ρ_i + ρ_j)),
/// so that the pair's one division serves this term and 1/(|r_ij|² + η²) both
/// ([`inv_r2_eta2`]); the switch on v_ij·r_ij < 0 is min(v_ij·r_ij, 0), branch-free.
#[inline(always)]
pub fn artificial_viscosity<T: Num>(alpha: T, h: T, v_dot_r: T, inv_denominator: T, c_sum: T) -> T {
    -(alpha * c_sum * h * v_dot_r.min(T::splat(0.0)) * inv_denominator)
}

/// Monaghan's quadratic term of Π_ij: β μ_ij² / ρ̄_ij for v_ij·r_ij < 0, else 0, with μ_ij as in
/// [`artificial_viscosity`]; Π_ij = (−α c̄_ij μ_ij + β μ_ij²)/ρ̄_ij [Monaghan 1992, Annu. Rev.
/// Astron. Astrophys. 30:543]. |μ_ij| is about the pair's closing speed, so the term
/// grows with its square: it stops particles that collide (an under-resolved jet root) and
/// is small beside the linear term where pairs close slower than αc̄/β.
/// From the same `inv_denominator`: μ_ij = h v⁻ (ρ_i + ρ_j) inv, μ_ij²/ρ̄_ij = 2 μ_ij h v⁻ inv.
#[inline(always)]
pub fn quadratic_viscosity<T: Num>(beta: T, h: T, v_dot_r: T, inv_denominator: T, rho_sum: T) -> T {
    let v_closing = v_dot_r.min(T::splat(0.0));
    let mu = h * v_closing * inv_denominator * rho_sum;
    T::splat(2.0) * beta * mu * h * v_closing * inv_denominator
}

/// The pair's one division: 1/((|r_ij|² + η²)(ρ_i + ρ_j)), for [`artificial_viscosity`].
#[inline(always)]
pub fn inv_denominator<T: Num>(r2_eta2: T, rho_sum: T) -> T {
    T::splat(1.0) / (r2_eta2 * rho_sum)
}

/// 1/(|r_ij|² + η²) from [`inv_denominator`]: (ρ_i + ρ_j)/((|r_ij|² + η²)(ρ_i + ρ_j)).
#[inline(always)]
pub fn inv_r2_eta2<T: Num>(inv_denominator: T, rho_sum: T) -> T {
    inv_denominator * rho_sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viscosity_acts_only_on_approaching_pairs() {
        let (alpha, h, r2e, c, rho) = (0.1, 0.02, 1e-4, 60.0, 2000.0);
        let inv = inv_denominator(r2e, rho);
        assert!((inv_r2_eta2(inv, rho) - 1.0 / r2e).abs() < 1e-12 / r2e);
        // Approaching (v·r < 0): Π = −α c̄ μ / ρ̄ > 0, a repulsive bracket.
        let pi = artificial_viscosity(alpha, h, -0.5, inv, c);
        let mu = h * -0.5 / r2e;
        let expected = -alpha * (c / 2.0) * mu / (rho / 2.0);
        assert!((pi - expected).abs() < 1e-12 * expected.abs());
        assert!(pi > 0.0);
        // Receding: no viscosity.
        assert_eq!(artificial_viscosity(alpha, h, 0.5, inv, c), 0.0);
    }

    #[test]
    fn quadratic_viscosity_is_beta_mu_squared_over_mean_density() {
        let (beta, h, r2e, rho) = (2.0, 0.02, 1e-4, 2000.0);
        let inv = inv_denominator(r2e, rho);
        for vr in [-0.5, -2e-3, -1e-6] {
            let mu: f64 = h * vr / r2e;
            let expected = beta * mu * mu / (rho / 2.0);
            let q = quadratic_viscosity(beta, h, vr, inv, rho);
            assert!((q - expected).abs() < 1e-12 * expected, "{q} {expected}");
            assert!(q > 0.0, "repulsive");
        }
        // Receding pairs get none; β = 0 adds nothing.
        assert_eq!(quadratic_viscosity(beta, h, 0.5, inv, rho), 0.0);
        assert_eq!(quadratic_viscosity(0.0, h, -0.5, inv, rho), 0.0);
        // Square in the closing speed: twice as fast, four times the term.
        let (a, b) = (
            quadratic_viscosity(beta, h, -0.1, inv, rho),
            quadratic_viscosity(beta, h, -0.2, inv, rho),
        );
        assert!((b / a - 4.0).abs() < 1e-12);
    }
}
