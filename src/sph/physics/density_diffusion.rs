//! Density diffusion terms added to the continuity equation (δ-SPH family).

use crate::sph::lanes::Num;
use crate::sph::math::{Real, Vect, UP};
use serde::{Deserialize, Serialize};

/// Which density diffusion a case uses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum DensityDiffusion {
    /// No diffusion term: the step does not evaluate it.
    None,
    /// Molteni & Colagrossi (2009), ψ_ij = ρ_j − ρ_i.
    MolteniColagrossi {
        /// δ, dimensionless (0.1 is usual).
        delta: Real,
    },
    /// Fourtakas et al. (2019): only the dynamic part of the density difference diffuses,
    /// which keeps a tank at rest at rest.
    Fourtakas {
        /// δ, dimensionless (0.1 is usual).
        delta: Real,
    },
    /// Antuono, Colagrossi, Marrone & Molteni (2010) δ-SPH: the Molteni–Colagrossi difference
    /// less the renormalised density gradients of both particles, so that the term vanishes on
    /// any linear density field (a tank at rest stays at rest) without a hydrostatic reference.
    /// Costs one more neighbour pass a pair-loop evaluation ([`renormalised_gradient`]).
    Antuono {
        /// δ, dimensionless (0.1 is usual).
        delta: Real,
    },
}

impl Default for DensityDiffusion {
    fn default() -> Self {
        DensityDiffusion::Fourtakas { delta: 0.1 }
    }
}

impl DensityDiffusion {
    pub fn delta(&self) -> Option<Real> {
        match *self {
            DensityDiffusion::None => None,
            DensityDiffusion::MolteniColagrossi { delta }
            | DensityDiffusion::Fourtakas { delta }
            | DensityDiffusion::Antuono { delta } => Some(delta),
        }
    }
}

/// Molteni–Colagrossi: D_i = 2δ h c₀ Σ_j ψ_ij (r_ji · ∇_i W_ij)/(|r_ij|² + η²) · m_j/ρ_j
/// [Molteni & Colagrossi 2009, Comput. Phys. Commun. 180:861]. With ∇_i W_ij = F r_ij,
/// r_ji · ∇_i W_ij = −F |r_ij|². `two_delta_h_c0` is 2δhc₀, `psi` the density difference ψ_ij
/// (ρ_j − ρ_i here, or its dynamic part for Fourtakas, see [`fourtakas_psi`]), `inv_r2_eta2`
/// is 1/(|r_ij|² + η²) and `vol_j` is m_j/ρ_j.
#[inline(always)]
pub fn molteni_colagrossi<T: Num>(
    two_delta_h_c0: T,
    psi: T,
    grad_factor: T,
    r2: T,
    inv_r2_eta2: T,
    vol_j: T,
) -> T {
    two_delta_h_c0 * psi * (-grad_factor * r2) * inv_r2_eta2 * vol_j
}

/// Antuono's correction to [`molteni_colagrossi`]: with ψ_ij = 2(ρ_j − ρ_i) r_ji/|r_ij|² −
/// (⟨∇ρ⟩ᴸ_i + ⟨∇ρ⟩ᴸ_j), D_i = δhc₀ Σ_j ψ_ij·∇_i W_ij V_j [Antuono, Colagrossi, Marrone &
/// Molteni 2010, Comput. Phys. Commun. 181:532, eq. 8]; its first part is the
/// Molteni–Colagrossi term, this is the second, −δhc₀ (⟨∇ρ⟩ᴸ_i + ⟨∇ρ⟩ᴸ_j)·∇_i W_ij V_j with
/// ∇_i W_ij = F r_ij. `two_delta_h_c0` is 2δhc₀, `grad_sum_dot_r` is
/// (⟨∇ρ⟩ᴸ_i + ⟨∇ρ⟩ᴸ_j)·r_ij.
#[inline(always)]
pub fn antuono_correction<T: Num>(
    two_delta_h_c0: T,
    grad_factor: T,
    grad_sum_dot_r: T,
    vol_j: T,
) -> T {
    -(T::splat(0.5) * two_delta_h_c0) * grad_factor * grad_sum_dot_r * vol_j
}

/// The renormalised density gradient of Antuono et al. (2010, eq. 9):
/// ⟨∇ρ⟩ᴸ_i = L_i Σ_j (ρ_j − ρ_i) ∇_i W_ij V_j, L_i = [Σ_j r_ji ⊗ ∇_i W_ij V_j]⁻¹,
/// exact on linear fields whatever part of the kernel is empty (free surface, walls). From the
/// sums `m` = Σ_j V_j F r_ij ⊗ r_ij (so Σ_j r_ji ⊗ ∇_i W_ij V_j = −m) and
/// `g` = Σ_j (ρ_j − ρ_i) V_j F r_ij. Where the matrix is singular (a particle with neighbours
/// on a line, or none) the gradient is taken as zero, so the term reduces to
/// Molteni–Colagrossi there.
pub fn renormalised_gradient<const D: usize>(
    m: &nalgebra::SMatrix<Real, D, D>,
    g: &Vect<D>,
) -> Vect<D> {
    // Solve (−m) x = g by Gaussian elimination with partial pivoting (D ≤ 3); a pivot below
    // 1e-6 of the matrix's largest entry counts as singular.
    let mut a = -m;
    let mut x = *g;
    let scale = a.abs().max();
    if scale.is_nan() || scale <= 0.0 {
        return Vect::<D>::zeros();
    }
    for c in 0..D {
        let p = (c..D)
            .max_by(|&r, &q| a[(r, c)].abs().total_cmp(&a[(q, c)].abs()))
            .unwrap_or(c);
        if a[(p, c)].abs() <= 1e-6 * scale {
            return Vect::<D>::zeros();
        }
        a.swap_rows(c, p);
        x.swap_rows(c, p);
        for r in c + 1..D {
            let f = a[(r, c)] / a[(c, c)];
            for k in c..D {
                a[(r, k)] -= f * a[(c, k)];
            }
            x[r] -= f * x[c];
        }
    }
    for c in (0..D).rev() {
        let mut v = x[c];
        for k in c + 1..D {
            v -= a[(c, k)] * x[k];
        }
        x[c] = v / a[(c, c)];
    }
    x
}

/// Fourtakas: ψ_ij = (ρ_j − ρ_i) − (ρ^H_j − ρ^H_i), ρ^H the hydrostatic density at each
/// particle's depth [Fourtakas, Dominguez, Vacondio & Rogers 2019, Comput. Fluids 190:346];
/// `rho_h_difference` is ρ^H_j − ρ^H_i (from [`hydrostatic_difference`], or the two
/// particles' ρ^H in a tank too deep for the series).
#[inline(always)]
pub fn fourtakas_psi<T: Num>(rho_i: T, rho_j: T, rho_h_difference: T) -> T {
    (rho_j - rho_i) - rho_h_difference
}

/// Hydrostatic density at a point: ρ^H = ρ₀(1 + x)^(1/γ), x = ρ₀ g·(r − r_s)/B, r_s on the
/// still-water surface (the reference of the Fourtakas term; above the surface it falls below
/// ρ₀ smoothly). For |x| ≤ 0.05 (about 35 m of depth at c₀ = 100 m/s) the binomial series to
/// x³ is used, whose error (≈ 0.03 x⁴ relative, under 2e-7) is far below any density
/// difference the term acts on; beyond, `powf`.
#[inline]
pub fn hydrostatic_density<const D: usize>(
    eos: &crate::sph::eos::Tait,
    g: &Vect<D>,
    surface: Real,
    x: &Vect<D>,
) -> Real {
    let mut xs = *x;
    xs[UP] -= surface;
    let p = eos.rho0 * g.dot(&xs);
    let x = p / eos.b;
    if x.abs() <= 0.05 {
        let a = 1.0 / eos.gamma;
        eos.rho0
            * (1.0 + x * (a + x * (0.5 * a * (a - 1.0) + x * (a * (a - 1.0) * (a - 2.0) / 6.0))))
    } else {
        deep_hydrostatic_density(eos, p)
    }
}

/// The binomial series of [`hydrostatic_density`], ρ^H = ρ₀ p(x), p(x) = 1 + a₁x + a₂x² + a₃x³,
/// x = ρ₀ g·(r − r_s)/B, set up so that the pair loop finds the Fourtakas difference
/// ρ^H_j − ρ^H_i from the pair's separation alone ([`hydrostatic_difference`]) instead of
/// loading each particle's ρ^H from an array (8 B a particle).
#[derive(Debug, Clone, Copy)]
pub struct HydrostaticSeries<const D: usize> {
    /// ρ₀ g/B (1/m): x = k·(r − r_s).
    k: Vect<D>,
    /// The still-water level (m, along [`UP`]).
    surface: Real,
    rho0: Real,
    /// a₁ = 1/γ, a₂ = a₁(a₁ − 1)/2, a₃ = a₁(a₁ − 1)(a₁ − 2)/6.
    a: [Real; 3],
}

impl<const D: usize> HydrostaticSeries<D> {
    /// The series of a run whose fluid stays within the box `[lo, hi]`, when it is the one
    /// [`hydrostatic_density`] takes there (|x| ≤ 0.05 everywhere in the box: x is linear in
    /// position, so at every corner) and gravity is vertical (x then varies along [`UP`]
    /// only, a multiplication a pair); otherwise `None`, and the loop takes ρ^H per particle.
    pub fn new(
        eos: &crate::sph::eos::Tait,
        g: &Vect<D>,
        surface: Real,
        (lo, hi): (&Vect<D>, &Vect<D>),
    ) -> Option<Self> {
        let a1 = 1.0 / eos.gamma;
        let series = Self {
            k: g * (eos.rho0 / eos.b),
            surface,
            rho0: eos.rho0,
            a: [
                a1,
                0.5 * a1 * (a1 - 1.0),
                a1 * (a1 - 1.0) * (a1 - 2.0) / 6.0,
            ],
        };
        let inside = (0..1usize << D).all(|corner| {
            let r = Vect::<D>::from_fn(|k, _| if corner >> k & 1 == 1 { hi[k] } else { lo[k] });
            series.x_at(&r).abs() <= 0.05
        });
        let vertical = (0..D).all(|k| k == UP || g[k] == 0.0);
        (inside && vertical).then_some(series)
    }

    /// x = ρ₀ g·(r − r_s)/B at `r`.
    pub fn x_at(&self, r: &Vect<D>) -> Real {
        let mut rs = *r;
        rs[UP] -= self.surface;
        self.k.dot(&rs)
    }

    /// ρ₀ g/B per axis, to turn a separation into δ = x_j − x_i = −k·r_ij.
    pub fn k(&self) -> &Vect<D> {
        &self.k
    }

    /// The vertical component of [`HydrostaticSeries::k`], the only one (gravity is vertical):
    /// δ = −k_up (r_ij)_up.
    pub fn k_up(&self) -> Real {
        self.k[UP]
    }

    /// The coefficients of [`hydrostatic_difference`] at particle i, where x = `x_i`:
    /// ρ₀ (a₁ + 2a₂x + 3a₃x²), ρ₀ (a₂ + 3a₃x), ρ₀ a₃.
    pub fn coefficients(&self, x_i: Real) -> [Real; 3] {
        let [a1, a2, a3] = self.a;
        [
            self.rho0 * (a1 + x_i * (2.0 * a2 + 3.0 * a3 * x_i)),
            self.rho0 * (a2 + 3.0 * a3 * x_i),
            self.rho0 * a3,
        ]
    }
}

/// ρ^H_j − ρ^H_i = ρ₀ [p(x_i + δ) − p(x_i)] = δ (c₀ + δ (c₁ + δ c₂)), δ = x_j − x_i, with the
/// coefficients c of [`HydrostaticSeries::coefficients`] at x_i: the difference of the cubic
/// of [`hydrostatic_density`] expanded about particle i, exact for it (and free of the
/// cancellation of subtracting two nearly equal densities) [Fourtakas et al. 2019].
#[inline(always)]
pub fn hydrostatic_difference<T: Num>([c0, c1, c2]: [T; 3], delta: T) -> T {
    delta * c2.mul_add(delta, c1).mul_add(delta, c0)
}

/// The exact inverse EOS, out of line: otherwise the vectoriser if-converts the branch above and
/// calls `powf` for every particle.
#[cold]
#[inline(never)]
fn deep_hydrostatic_density(eos: &crate::sph::eos::Tait, p: Real) -> Real {
    eos.density(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::eos::Tait;

    #[test]
    fn hydrostatic_difference_matches_the_difference_of_densities() {
        let eos = Tait::new(1000.0, 20.0 * (9.81f64 * 0.3).sqrt(), 7.0);
        let g = Vect::<3>::new(0.0, -9.81, 0.0);
        let (lo, hi) = (
            Vect::<3>::new(-0.1, -0.1, -0.1),
            Vect::<3>::new(1.7, 0.8, 1.0),
        );
        let series = HydrostaticSeries::new(&eos, &g, 0.3, (&lo, &hi)).expect("shallow tank");
        let mut largest: Real = 0.0;
        for k in 0..200 {
            let t = k as Real;
            let ri = Vect::<3>::new(
                (t * 0.37).sin().abs(),
                0.7 * (t * 0.07).sin().abs(),
                (t * 0.11).cos().abs() * 0.6,
            );
            let rij = Vect::<3>::new(
                0.01 * (t * 1.3).sin(),
                0.012 * (t * 2.1).sin(),
                0.01 * (t * 0.7).cos(),
            );
            let rj = ri - rij;
            let exact =
                hydrostatic_density(&eos, &g, 0.3, &rj) - hydrostatic_density(&eos, &g, 0.3, &ri);
            let delta = -series.k().dot(&rij);
            let c = series.coefficients(series.x_at(&ri));
            let got = hydrostatic_difference(c, delta);
            // Both sides are the same cubic; the subtraction of two densities near 1000 leaves
            // rounding of a few 1e-13 kg/m³.
            assert!((got - exact).abs() < 1e-12 * 1000.0, "{got} vs {exact}");
            largest = largest.max(exact.abs());
        }
        assert!(
            largest > 0.05,
            "the pairs span depth differences: {largest}"
        );
        // Gravity off the vertical: no series (the loop's δ takes the vertical alone).
        let tilted = Vect::<3>::new(0.5, -9.8, 0.0);
        assert!(HydrostaticSeries::new(&eos, &tilted, 0.3, (&lo, &hi)).is_none());
        // A tank deep enough for the exact inverse EOS: no series.
        let deep = (
            Vect::<3>::new(0.0, -100.0, 0.0),
            Vect::<3>::new(1.0, 0.3, 1.0),
        );
        assert!(HydrostaticSeries::new(&eos, &g, 0.3, (&deep.0, &deep.1)).is_none());
    }

    #[test]
    fn hydrostatic_density_series_matches_the_inverse_eos() {
        let eos = Tait::new(1000.0, 40.0, 7.0);
        let g = Vect::<2>::new(0.0, -9.81);
        for depth in [-0.5, 0.0, 0.3, 1.0, 5.0, 20.0] {
            let x = Vect::<2>::new(0.1, 2.0 - depth);
            let exact = eos.density(1000.0 * 9.81 * depth);
            let approx = hydrostatic_density(&eos, &g, 2.0, &x);
            assert!(
                (approx - exact).abs() < 1e-9 * exact + 2e-4,
                "depth {depth}: {approx} vs {exact}"
            );
        }
    }
}

#[cfg(test)]
mod gradient_tests {
    use super::*;

    /// The renormalised gradient is exact on a linear field whatever the weights and however
    /// the neighbourhood is cut (here a lattice truncated as at a free surface), in 2D and 3D.
    fn linear_field_gradient<const D: usize>() {
        let c = Vect::<D>::from_fn(|k, _| [3.0, -7.5, 1.25][k]);
        let (mut m, mut g) = (nalgebra::SMatrix::<Real, D, D>::zeros(), Vect::<D>::zeros());
        let n = 3i32;
        let mut count = 0;
        let offsets: Vec<Vect<D>> = (0..7i32.pow(D as u32))
            .map(|k| Vect::<D>::from_fn(|a, _| ((k / 7i32.pow(a as u32)) % 7 - n) as Real * 0.01))
            .collect();
        for r_ij in offsets {
            // Only neighbours below the particle (y_j ≤ y_i: r_ij.y ≥ 0), a free surface above.
            if r_ij.norm() == 0.0 || r_ij[1] < 0.0 || r_ij.norm() > 0.03 {
                continue;
            }
            count += 1;
            let f = -1.0 / (1.0 + 100.0 * r_ij.norm()); // any negative gradient factor
            let vol = 1e-4 * (1.0 + 0.1 * count as Real);
            let drho = -c.dot(&r_ij); // ρ_j − ρ_i on ρ = c·r
            m += r_ij * r_ij.transpose() * (vol * f);
            g += r_ij * (drho * vol * f);
        }
        let grad = renormalised_gradient(&m, &g);
        assert!((grad - c).norm() < 1e-9 * c.norm(), "{grad} vs {c}");
    }

    #[test]
    fn renormalised_gradient_is_exact_on_linear_fields() {
        linear_field_gradient::<2>();
        linear_field_gradient::<3>();
    }

    #[test]
    fn renormalised_gradient_is_zero_without_neighbours() {
        let g = renormalised_gradient(
            &nalgebra::SMatrix::<Real, 2, 2>::zeros(),
            &Vect::<2>::zeros(),
        );
        assert_eq!(g, Vect::<2>::zeros());
    }
}
