//! Tait equation of state (seed eq. 6-23) and the hydrostatic initial state.

use crate::sph::math::Real;

/// Tait: P = B((ρ/ρ₀)^γ − 1), B = ρ₀c₀²/γ [Monaghan 1994; Batchelor 1967].
#[derive(Debug, Clone, Copy)]
pub struct Tait {
    /// Reference density ρ₀ (kg/m³).
    pub rho0: Real,
    /// Reference speed of sound c₀ (m/s).
    pub c0: Real,
    /// Polytropic index γ (7 for water).
    pub gamma: Real,
    /// Stiffness B = ρ₀c₀²/γ (Pa).
    pub b: Real,
}

impl Tait {
    pub fn new(rho0: Real, c0: Real, gamma: Real) -> Self {
        Self {
            rho0,
            c0,
            gamma,
            b: rho0 * c0 * c0 / gamma,
        }
    }

    /// Elastic (compression) energy per unit mass stored from ρ₀ to ρ (J/kg):
    /// e(ρ) = ∫_{ρ₀}^{ρ} P/ρ'² dρ' = (B/ρ₀)[(x^(γ−1) − 1)/(γ−1) + 1/x − 1], x = ρ/ρ₀
    /// (the Tait work of compression, [Monaghan 1994]). Zero at ρ₀ and positive on either side:
    /// de/dρ = P/ρ² has the sign of ρ − ρ₀.
    pub fn elastic_energy(&self, rho: Real) -> Real {
        let x = rho / self.rho0;
        let g1 = self.gamma - 1.0;
        let xg1 = if self.gamma == 7.0 {
            let x3 = x * x * x;
            x3 * x3
        } else {
            x.powf(g1)
        };
        self.b / self.rho0 * ((xg1 - 1.0) / g1 + 1.0 / x - 1.0)
    }

    /// P(ρ) = B((ρ/ρ₀)^γ − 1). γ = 7 is evaluated by multiplication, not `powf`.
    #[inline(always)]
    pub fn pressure(&self, rho: Real) -> Real {
        self.pressure_at(rho / self.rho0)
    }

    /// [`Tait::pressure`] at the density ratio x = ρ/ρ₀ (for a caller that has x already).
    #[inline(always)]
    pub fn pressure_at(&self, x: Real) -> Real {
        let xg = if self.gamma == 7.0 {
            let x2 = x * x;
            let x3 = x2 * x;
            x3 * x3 * x
        } else {
            x.powf(self.gamma)
        };
        self.b * (xg - 1.0)
    }

    /// Inverse: ρ(P) = ρ₀ (1 + P/B)^(1/γ), with 1 + P/B floored at a small positive value.
    #[inline]
    pub fn density(&self, p: Real) -> Real {
        self.rho0 * (1.0 + p / self.b).max(1e-6).powf(1.0 / self.gamma)
    }

    /// Local sound speed c = sqrt(dP/dρ) = c₀ (ρ/ρ₀)^((γ−1)/2).
    #[inline(always)]
    pub fn sound_speed(&self, rho: Real) -> Real {
        self.sound_speed_at(rho / self.rho0)
    }

    /// [`Tait::sound_speed`] at the density ratio x = ρ/ρ₀.
    #[inline(always)]
    pub fn sound_speed_at(&self, x: Real) -> Real {
        if self.gamma == 7.0 {
            self.c0 * x * x * x
        } else {
            self.c0 * x.powf(0.5 * (self.gamma - 1.0))
        }
    }

    /// Hydrostatic start: P = ρ₀ g d at depth d below the free surface, ρ from the inverse EOS
    /// (NUMERICS.md, "Hydrostatic start"). Above the surface (d < 0) the state is (ρ₀, 0).
    pub fn hydrostatic(&self, g: Real, depth: Real) -> (Real, Real) {
        let p = self.rho0 * g * depth.max(0.0);
        (self.density(p), p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elastic_energy_is_the_integral_of_p_over_rho_squared() {
        for (eos, rho) in [7.0, 5.0].into_iter().flat_map(|gamma| {
            [950.0, 990.0, 1000.0, 1003.0, 1050.0].map(|rho| (Tait::new(1000.0, 50.0, gamma), rho))
        }) {
            // Midpoint rule with 20,000 intervals from ρ₀ to ρ.
            let n = 20_000;
            let d = (rho - 1000.0) / n as Real;
            let numeric: Real = (0..n)
                .map(|k| {
                    let r = 1000.0 + (k as Real + 0.5) * d;
                    eos.pressure(r) / (r * r) * d
                })
                .sum();
            let e = eos.elastic_energy(rho);
            assert!(e >= 0.0, "e({rho}) = {e}");
            assert!(
                (e - numeric).abs() <= 1e-6 * numeric.abs() + 1e-12,
                "{e} vs {numeric}"
            );
        }
    }

    #[test]
    fn tait_inverse_round_trips_and_matches_stiffness() {
        let e = Tait::new(1000.0, 60.0, 7.0);
        assert!((e.b - 1000.0 * 3600.0 / 7.0).abs() < 1e-9);
        for p in [-1e3, 0.0, 9810.0, 1e6] {
            let rho = e.density(p);
            assert!((e.pressure(rho) - p).abs() < 1e-6 * (1.0 + p.abs()), "{p}");
        }
        // dP/dρ = c² at ρ₀.
        let d = 1e-4;
        let c2 = (e.pressure(1000.0 + d) - e.pressure(1000.0 - d)) / (2.0 * d);
        assert!((c2 / 3600.0 - 1.0).abs() < 1e-8);
        assert!((e.sound_speed(1000.0) - 60.0).abs() < 1e-12);
        let g = Tait::new(1000.0, 60.0, 3.0);
        assert!((g.pressure(1010.0) - g.b * (1.01f64.powi(3) - 1.0)).abs() < 1e-6);
    }
}
