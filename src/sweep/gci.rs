//! Observed order, Richardson extrapolation and the grid convergence index from three
//! resolutions, after Celik et al. (2008), "Procedure for estimation and reporting of
//! uncertainty due to discretization in CFD applications", J. Fluids Eng. 130:078001.
//!
//! With spacings h₁ < h₂ < h₃ (fine to coarse) and values φ₁, φ₂, φ₃: r₂₁ = h₂/h₁,
//! r₃₂ = h₃/h₂, ε₃₂ = φ₃ − φ₂, ε₂₁ = φ₂ − φ₁, s = sign(ε₃₂/ε₂₁), and the order p solves
//! p = |ln|ε₃₂/ε₂₁| + q(p)| / ln r₂₁ with q(p) = ln((r₂₁ᵖ − s)/(r₃₂ᵖ − s)) (their eqs. 3–4).
//! φ_ext = (r₂₁ᵖφ₁ − φ₂)/(r₂₁ᵖ − 1), e_a = |(φ₁ − φ₂)/φ₁|, GCI_fine = 1.25 e_a/(r₂₁ᵖ − 1).
//! The sequence is classified by R = ε₂₁/ε₃₂ first: only 0 < R < 1 (monotone convergence)
//! gives numbers; an oscillatory (R < 0) or divergent (R ≥ 1) one is reported as such.

use serde::Serialize;

/// Smallest refinement ratio Celik et al. accept.
pub const MIN_RATIO: f64 = 1.3;

/// What three resolutions say.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Convergence {
    /// Monotone convergence: observed order, extrapolated value, relative GCI of the finest.
    Monotone {
        p: f64,
        extrapolated: f64,
        /// GCI_fine₂₁ as a fraction of φ₁.
        gci_fine: f64,
        /// Approximate relative error |(φ₁ − φ₂)/φ₁|.
        approximate_error: f64,
    },
    /// ε₂₁ and ε₃₂ differ in sign (R = ε₂₁/ε₃₂ < 0).
    Oscillatory { ratio: f64 },
    /// The fine pair differs as much as or more than the coarse pair (R ≥ 1).
    Divergent { ratio: f64 },
    /// The three values are equal: nothing to extrapolate.
    Unchanged,
    /// A refinement ratio below [`MIN_RATIO`].
    RatioTooSmall { r21: f64, r32: f64 },
    /// The order equation did not settle.
    NoOrder,
}

impl std::fmt::Display for Convergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Convergence::Monotone { p, .. } => write!(f, "monotone, p = {p:.2}"),
            Convergence::Oscillatory { ratio } => write!(f, "oscillatory (R = {ratio:.2})"),
            Convergence::Divergent { ratio } => write!(f, "divergent (R = {ratio:.2})"),
            Convergence::Unchanged => write!(f, "unchanged"),
            Convergence::RatioTooSmall { r21, r32 } => write!(
                f,
                "refinement ratio too small (r21 = {r21:.3}, r32 = {r32:.3} < {MIN_RATIO})"
            ),
            Convergence::NoOrder => write!(f, "order equation did not converge"),
        }
    }
}

/// Three-grid analysis; `h` and `phi` are (fine, medium, coarse).
pub fn three_grid(h: [f64; 3], phi: [f64; 3]) -> Convergence {
    let (r21, r32) = (h[1] / h[0], h[2] / h[1]);
    if !(r21 >= MIN_RATIO && r32 >= MIN_RATIO) {
        return Convergence::RatioTooSmall { r21, r32 };
    }
    let e21 = phi[1] - phi[0];
    let e32 = phi[2] - phi[1];
    if e21 == 0.0 && e32 == 0.0 {
        return Convergence::Unchanged;
    }
    if e32 == 0.0 {
        return Convergence::Divergent {
            ratio: f64::INFINITY,
        };
    }
    let ratio = e21 / e32;
    if ratio < 0.0 {
        return Convergence::Oscillatory { ratio };
    }
    if ratio >= 1.0 {
        return Convergence::Divergent { ratio };
    }
    if ratio == 0.0 {
        // φ₁ = φ₂: the fine pair agrees exactly; the order is unbounded.
        return Convergence::NoOrder;
    }
    // Monotone: s = +1.
    let l = (e32 / e21).abs().ln();
    let mut p = l / r21.ln();
    let mut settled = false;
    for _ in 0..200 {
        let q = ((r21.powf(p) - 1.0) / (r32.powf(p) - 1.0)).ln();
        let next = (l + q).abs() / r21.ln();
        if !next.is_finite() {
            break;
        }
        if (next - p).abs() <= 1e-12 * next.max(1.0) {
            p = next;
            settled = true;
            break;
        }
        p = next;
    }
    if !settled || p <= 0.0 {
        return Convergence::NoOrder;
    }
    let rp = r21.powf(p);
    let extrapolated = (rp * phi[0] - phi[1]) / (rp - 1.0);
    let approximate_error = ((phi[0] - phi[1]) / phi[0]).abs();
    Convergence::Monotone {
        p,
        extrapolated,
        gci_fine: 1.25 * approximate_error / (rp - 1.0),
        approximate_error,
    }
}

/// Least-squares slope and intercept of ln y against ln x over the points with x, y > 0
/// (None with fewer than two such points or all x equal).
pub fn log_log_slope(points: &[(f64, f64)]) -> Option<(f64, f64)> {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0 && x.is_finite() && y.is_finite())
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    if sxx == 0.0 {
        return None;
    }
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    Some((slope, my - slope * mx))
}

/// Indices of the Pareto front of (cost, error) points: each is cheaper than every point with
/// a smaller error. Ordered by cost.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].0.is_finite() && points[i].1.is_finite())
        .collect();
    idx.sort_by(|&a, &b| {
        points[a]
            .0
            .total_cmp(&points[b].0)
            .then(points[a].1.total_cmp(&points[b].1))
    });
    let mut best = f64::INFINITY;
    let mut front = Vec::new();
    for i in idx {
        if points[i].1 < best {
            best = points[i].1;
            front.push(i);
        }
    }
    front
}

#[cfg(test)]
mod tests {
    use super::*;

    /// φ(h) = φ₀ + C hᵖ on unevenly refined spacings.
    fn sequence(p: f64, c: f64) -> ([f64; 3], [f64; 3]) {
        let h = [0.0025, 0.0035355, 0.005];
        let phi = h.map(|h: f64| 14.14 + c * (h / 0.005).powf(p));
        (h, phi)
    }

    fn monotone(c: Convergence) -> (f64, f64, f64) {
        match c {
            Convergence::Monotone {
                p,
                extrapolated,
                gci_fine,
                ..
            } => (p, extrapolated, gci_fine),
            other => panic!("expected monotone convergence, got {other}"),
        }
    }

    #[test]
    fn first_order_sequence() {
        let (h, phi) = sequence(1.0, 2.0);
        let (p, ext, gci) = monotone(three_grid(h, phi));
        assert!((p - 1.0).abs() < 1e-9, "p = {p}");
        assert!((ext - 14.14).abs() < 1e-9, "extrapolated {ext}");
        // GCI_fine = 1.25 |φ₁ − φ₂| / φ₁ / (r₂₁ − 1), with φ₁ − φ_ext = 1.0 here.
        let r21 = h[1] / h[0];
        let expected = 1.25 * (phi[1] - phi[0]) / phi[0] / (r21 - 1.0);
        assert!((gci - expected).abs() < 1e-12, "{gci} vs {expected}");
        // For an exact power law the GCI is 1.25 times the true relative error of φ₁.
        assert!((gci - 1.25 * (phi[0] - 14.14) / phi[0]).abs() < 1e-9);
    }

    #[test]
    fn second_order_sequence_from_below() {
        // Approaching from below (negative C) and with unequal ratios r₂₁ ≠ r₃₂.
        let h = [0.00125, 0.00177, 0.0025];
        let phi = h.map(|h: f64| 214.0 - 3.0e5 * h * h);
        let (p, ext, gci) = monotone(three_grid(h, phi));
        assert!((p - 2.0).abs() < 1e-9, "p = {p}");
        assert!((ext - 214.0).abs() < 1e-8, "extrapolated {ext}");
        let true_err = ((phi[0] - 214.0) / phi[0]).abs();
        assert!((gci - 1.25 * true_err).abs() < 1e-9, "{gci} vs {true_err}");
    }

    #[test]
    fn oscillatory_and_divergent_are_flagged() {
        let h = [0.0025, 0.0035355, 0.005];
        let osc = three_grid(h, [1.0, 1.1, 0.95]);
        assert!(
            matches!(osc, Convergence::Oscillatory { ratio } if ratio < 0.0),
            "{osc}"
        );
        let div = three_grid(h, [1.0, 1.2, 1.3]);
        assert!(
            matches!(div, Convergence::Divergent { ratio } if (ratio - 2.0).abs() < 1e-9),
            "{div}"
        );
        // Error growing as h falls: φ = 1 + 1e-3/h.
        let grow = three_grid(h, h.map(|h| 1.0 + 1e-3 / h));
        assert!(matches!(grow, Convergence::Divergent { .. }), "{grow}");
        assert_eq!(three_grid(h, [2.0; 3]), Convergence::Unchanged);
        let close = three_grid([1.0, 1.2, 1.44], [1.0, 1.1, 1.3]);
        assert!(
            matches!(close, Convergence::RatioTooSmall { .. }),
            "{close}"
        );
    }

    #[test]
    fn slope_and_pareto_front() {
        let pts: Vec<(f64, f64)> = [0.01, 0.005, 0.0025]
            .iter()
            .map(|h| (*h, 3.0 * h * h))
            .collect();
        let (s, _) = log_log_slope(&pts).unwrap();
        assert!((s - 2.0).abs() < 1e-12, "{s}");
        assert!(log_log_slope(&pts[..1]).is_none());
        // (cost, error): index 2 is dominated by 0 (cheaper and better).
        let front = pareto_front(&[(1.0, 0.1), (10.0, 0.01), (5.0, 0.2), (20.0, 0.02)]);
        assert_eq!(front, vec![0, 1]);
    }
}
