//! Seeding a body with boundary particles, `layers` layers inside its surface.
//!
//! In 2D (convex sections) the layers follow the surface: layer k is the curve at depth
//! (k + ½)dp, sampled at equal arc length as close to dp as the curve's length allows, so each
//! layer holds perimeter/dp particles and the body's surface is smooth at the particle scale.
//! In 3D (and for a 2D section that is not star-shaped about its centre) the particles are the
//! points of a lattice of spacing dp in the body frame, at (i + ½)dp on every axis, that lie
//! inside within `layers`·dp of the surface.

use super::rapier_edge::BodyShape;
use crate::sph::math::Real;
use nalgebra::Vector3;

/// A seeded particle: body-frame position and layer (0 at the surface).
#[derive(Debug, Clone, Copy)]
pub struct Seed {
    pub local: Vector3<Real>,
    pub layer: usize,
}

/// Boundary particles of a body (see the module doc).
pub fn seed(shape: &BodyShape, dim: usize, dp: Real, layers: usize) -> Vec<Seed> {
    if dim == 2 {
        if let Some(s) = seed_conforming_2d(shape, dp, layers) {
            return s;
        }
    }
    seed_lattice(shape, dim, dp, layers)
}

/// Layers along the surface of a 2D section, by rays from the centre of its bounds; None when
/// the centre is not deep enough inside for all layers.
fn seed_conforming_2d(shape: &BodyShape, dp: Real, layers: usize) -> Option<Vec<Seed>> {
    let (lo, hi) = shape.bounds();
    let mut c = (lo + hi) * 0.5;
    c.z = 0.0;
    let max_depth = layers as Real * dp;
    if shape.depth(&c)? < max_depth {
        return None;
    }
    let reach = (hi - lo).norm();
    let rays = 4096;
    let mut out = Vec::new();
    for layer in 0..layers {
        let d = (layer as Real + 0.5) * dp;
        // The curve at depth d, one point per ray: along each ray the depth is concave (the
        // distance to the boundary of a convex set), ≥ d at the centre and 0 on the surface,
        // so bisection finds the outer crossing.
        let curve: Vec<Vector3<Real>> = (0..rays)
            .map(|r| {
                let a = std::f64::consts::TAU * r as Real / rays as Real;
                let u = Vector3::new(a.cos(), a.sin(), 0.0);
                let (mut inside, mut outside) = (0.0, reach);
                for _ in 0..60 {
                    let s = 0.5 * (inside + outside);
                    if shape.depth(&(c + u * s)).is_some_and(|x| x >= d) {
                        inside = s;
                    } else {
                        outside = s;
                    }
                }
                c + u * inside
            })
            .collect();
        let seg: Vec<Real> = (0..rays)
            .map(|r| (curve[(r + 1) % rays] - curve[r]).norm())
            .collect();
        let length: Real = seg.iter().sum();
        let n = (length / dp).round().max(1.0) as usize;
        let step = length / n as Real;
        // Walk the closed polyline, dropping a particle every `step` of arc length.
        let (mut r, mut along) = (0usize, 0.0);
        for k in 0..n {
            let target = (k as Real + 0.5) * step;
            while along + seg[r] < target {
                along += seg[r];
                r += 1;
            }
            let t = (target - along) / seg[r];
            let p = curve[r] + (curve[(r + 1) % rays] - curve[r]) * t;
            out.push(Seed { local: p, layer });
        }
    }
    Some(out)
}

/// Lattice points inside `shape` with depth below its surface in (0, layers·dp].
fn seed_lattice(shape: &BodyShape, dim: usize, dp: Real, layers: usize) -> Vec<Seed> {
    let (lo, hi) = shape.bounds();
    let range = |k: usize| {
        let a = (lo[k] / dp - 0.5).floor() as i64;
        let b = (hi[k] / dp - 0.5).ceil() as i64;
        a..=b
    };
    let zs: Vec<Real> = if dim == 2 {
        vec![0.0]
    } else {
        range(2).map(|k| (k as Real + 0.5) * dp).collect()
    };
    let max_depth = layers as Real * dp;
    let mut out = Vec::new();
    for &z in &zs {
        for j in range(1) {
            for i in range(0) {
                let p = Vector3::new((i as Real + 0.5) * dp, (j as Real + 0.5) * dp, z);
                if let Some(d) = shape.depth(&p) {
                    if d > 0.0 && d <= max_depth {
                        out.push(Seed {
                            local: p,
                            layer: ((d / dp) as usize).min(layers - 1),
                        });
                    }
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::body::ShapeSpec;

    /// Each layer holds perimeter/dp particles within 5 % (the seeding criterion), for
    /// the 30° wedge of Zhao et al. (1996) and a circle.
    #[test]
    fn layer_counts_match_perimeter_over_spacing_2d() {
        let dp = 0.005;
        let (b, beta, side): (Real, Real, Real) = (0.25, 30f64.to_radians(), 0.15);
        let wedge = ShapeSpec::Wedge {
            deadrise_deg: 30.0,
            half_breadth: b,
            side_height: side,
            span: None,
        };
        let shape = BodyShape::new(&wedge, 2, std::path::Path::new("")).unwrap();
        let seeds = seed(&shape, 2, dp, 3);
        for layer in 0..3 {
            // The perimeter of the polygon at depth (layer + ½)dp inside the surface.
            let d = (layer as Real + 0.5) * dp;
            let outer = 2.0 * b / beta.cos() + 2.0 * side + 2.0 * b;
            // Inset of a convex polygon by d: the perimeter shrinks by 2d Σ tan(φ_i/2), φ_i the
            // exterior (turning) angle π − interior angle at each corner.
            let corners = [
                std::f64::consts::PI - 2.0 * beta,
                std::f64::consts::FRAC_PI_2 + beta,
                std::f64::consts::FRAC_PI_2,
                std::f64::consts::FRAC_PI_2,
                std::f64::consts::FRAC_PI_2 + beta,
            ];
            let shrink: Real = corners
                .iter()
                .map(|a| ((std::f64::consts::PI - a) / 2.0).tan())
                .sum::<Real>()
                * 2.0
                * d;
            let expected = (outer - shrink) / dp;
            let n = seeds.iter().filter(|s| s.layer == layer).count() as Real;
            assert!(
                (n / expected - 1.0).abs() < 0.05,
                "wedge layer {layer}: {n} particles, perimeter/dp = {expected:.1}"
            );
        }
        let r = 0.1;
        let circle = BodyShape::new(
            &ShapeSpec::Cylinder {
                radius: r,
                span: None,
            },
            2,
            std::path::Path::new(""),
        )
        .unwrap();
        let seeds = seed(&circle, 2, dp, 3);
        for layer in 0..3 {
            let expected = std::f64::consts::TAU * (r - (layer as Real + 0.5) * dp) / dp;
            let n = seeds.iter().filter(|s| s.layer == layer).count() as Real;
            assert!(
                (n / expected - 1.0).abs() < 0.05,
                "circle layer {layer}: {n} vs {expected:.1}"
            );
        }
        // Every seeded particle lies inside the body, at its layer's depth.
        for s in &seeds {
            let d = circle.depth(&s.local).expect("inside");
            assert!(
                (d - (s.layer as Real + 0.5) * dp).abs() < 1e-3 * dp,
                "depth {d}"
            );
        }
    }

    /// In 3D each layer holds area/dp² particles within 5 %: a sphere.
    #[test]
    fn layer_counts_match_area_over_spacing_3d() {
        let (r, dp) = (0.1, 0.01);
        let shape = BodyShape::new(
            &ShapeSpec::Sphere { radius: r },
            3,
            std::path::Path::new(""),
        )
        .unwrap();
        let seeds = seed(&shape, 3, dp, 3);
        for layer in 0..3 {
            let rr = r - (layer as Real + 0.5) * dp;
            let expected = 4.0 * std::f64::consts::PI * rr * rr / (dp * dp);
            let n = seeds.iter().filter(|s| s.layer == layer).count() as Real;
            assert!(
                (n / expected - 1.0).abs() < 0.05,
                "sphere layer {layer}: {n} vs {expected:.1}"
            );
        }
        assert!(seeds.iter().all(|s| shape.depth(&s.local).is_some()));
    }
}
