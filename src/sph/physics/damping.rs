//! Absorbing layers (sponge layers) along tank walls: an absorbing far field, so that a tank
//! smaller than the distance sound travels during an impact does not send the impact's
//! pressure waves back into it.
//!
//! In a layer of width W along a wall, with s ∈ [0, 1] the depth into the layer (0 at its inner
//! edge, 1 at the wall), each fluid particle relaxes towards the still, hydrostatic state:
//!
//! - density:  dρ/dt = … − σ_ρ (ρ − ρ^H), σ_ρ = β_ρ f(s), ρ^H the hydrostatic density at the
//!   particle's depth below the still-water level, so the dynamic pressure decays;
//! - velocity: dv/dt = … − σ_v v, σ_v = β_v f(s), which absorbs free-surface waves;
//!
//! with the ramp f(s) = s² [the damping zone of DualSPHysics, Altomare et al. 2017, Coastal Eng.
//! 127:37]. Both are applied after the integrator, each step, by their exact solution over the
//! step, q ← q_ref + (q − q_ref) e^(−σ dt) (DualSPHysics applies the first-order 1 − σ dt,
//! clamped at zero), which is unconditionally stable and never overshoots. Where layers overlap
//! (a corner) their rates add. Sponge layers in general: Israeli & Orszag 1981, J. Comput. Phys.
//! 41:115; their tuning as a discrete problem: Modave, Deleersnijder & Delhez 2010, Ocean Dyn.
//! 60:65.
//!
//! Why the density carries the acoustic absorption, and the velocity only a weak rate: for the
//! linear acoustic system with damping on both fields, ∂u/∂t + ∇p/ρ₀ = −σ_v u and
//! ∂p/∂t + ρ₀c₀²∇·u = −σ_ρ p, a plane wave of angular frequency ω sees the impedance
//! Z = ρ₀c₀ √((1 + iσ_v/ω)/(1 + iσ_ρ/ω)). Equal rates give Z = ρ₀c₀ at every frequency, the
//! "matched" layer that reflects no plane wave; velocity damping alone gives Z ≫ ρ₀c₀ for
//! σ ≫ ω, a rigid wall; density relaxation alone gives Z ≪ ρ₀c₀ for σ ≫ ω, a pressure-release
//! surface. A tank much smaller than c₀T/2 (T the impact's duration) holds the impact in its near
//! field (distance ≪ the wavelength c₀T), where the unbounded exterior the layer stands for is a
//! soft, inertial load, not the plane-wave impedance ρ₀c₀: a layer that damps the velocity acts
//! as a wall there. Measured on the 30° wedge at 5 m/s in a tank of half the c₀T/2 that
//! `check` asks for (the scene of tests/validate_damping.rs at dp = 10 mm, layers W = 0.2 m
//! wide, β = 6 c₀/W), relative L2 of the force over the impact against a tank of 2.6 m:
//! velocity damped alone 22 %, both at the same rate 7.0 % (6.3 % at dp = 5 mm), density
//! relaxed alone 2.6 %, undamped 16.7 %. Hence density relaxation with β_ρ from the case's
//! `strength` (default 4 c₀/W, the best measured) and a velocity rate β_v sized for gravity
//! waves (default ≈ 9 /s for W = 0.2 m), which leaves the impact alone (it moved that L2 by
//! 0.01 %). That rate does absorb a free surface: on the dam break of `cases/dam_break_2d.json`
//! at dp = 20 mm with a 1 m layer on the far wall (velocity only, 4 /s), the surge ran up that
//! wall to 2.5 m instead of 8.3 m (undamped it spilled over the 3 m wall at 2.2 s); measured
//! once, not a test.
//!
//! ρ^H is taken below the case's one still-water level, so density relaxation is only for
//! still water filling the tank to that level (validation refuses it otherwise, a dam break
//! among them).

use crate::sph::eos::Tait;
use crate::sph::math::{Real, Vect};
use crate::sph::particles::Kind;
use crate::sph::physics::density_diffusion::hydrostatic_density;
use rayon::prelude::*;

/// One absorbing layer along a plane wall x_axis = `wall` (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampingZone {
    /// The axis normal to the wall (0 = x, 1 = y, 2 = z).
    pub axis: usize,
    /// Coordinate of the layer's inner edge on `axis` (m), where s = 0 and damping starts.
    pub inner: Real,
    /// Coordinate of the wall on `axis` (m), where s = 1 (the tank's inner face).
    pub wall: Real,
    /// Density relaxation rate β_ρ at the wall (1/s); σ_ρ = β_ρ s² in the layer.
    pub density_rate: Real,
    /// Velocity damping rate β_v at the wall (1/s); σ_v = β_v s² in the layer.
    pub velocity_rate: Real,
}

/// The absorbing layers of a run; no zones, no pass in the step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Damping {
    pub zones: Vec<DampingZone>,
}

impl Damping {
    /// Whether the step has anything to do.
    pub fn is_active(&self) -> bool {
        !self.zones.is_empty()
    }
}

/// The layer's ramp f(s) = s² (s ∈ [0, 1], the depth into the layer): zero with zero slope at
/// the inner edge, so the fluid sees no sudden change there [Altomare et al. 2017, Coastal Eng.
/// 127:37, the DualSPHysics damping zone].
#[inline(always)]
pub fn ramp(s: Real) -> Real {
    s * s
}

/// Depth into a layer, s = (x_axis − inner)/(wall − inner), clamped to [0, 1] (0 outside the
/// layer on the fluid side, 1 at or beyond the wall).
#[inline(always)]
pub fn layer_depth<const D: usize>(zone: &DampingZone, x: &Vect<D>) -> Real {
    ((x[zone.axis] - zone.inner) / (zone.wall - zone.inner)).clamp(0.0, 1.0)
}

/// Damping rates at a point, (σ_ρ, σ_v) = Σ_zones (β_ρ, β_v) f(s) (1/s): zero outside every
/// layer, the rates of overlapping layers (a corner) added.
#[inline(always)]
pub fn damping_rates<const D: usize>(zones: &[DampingZone], x: &Vect<D>) -> (Real, Real) {
    zones.iter().fold((0.0, 0.0), |(r, v), z| {
        let f = ramp(layer_depth(z, x));
        (r + z.density_rate * f, v + z.velocity_rate * f)
    })
}

/// Factor of one step of dq/dt = −σ (q − q_ref): the exact e^(−σ dt) ∈ [0, 1]
/// [Israeli & Orszag 1981], to first order DualSPHysics' 1 − σ dt clamped at 0, but never
/// negative and independent of how the run is split into steps. 1 where σ = 0.
#[inline(always)]
pub fn relaxation_factor(sigma: Real, dt: Real) -> Real {
    if sigma > 0.0 {
        (-sigma * dt).exp()
    } else {
        1.0
    }
}

/// Velocity damping: v ← v·e^(−σ_v dt), the fluid in the layer brought towards rest.
#[inline(always)]
pub fn damp_velocity<const D: usize>(v: &Vect<D>, factor: Real) -> Vect<D> {
    v * factor
}

/// Density relaxation towards hydrostatic: ρ ← ρ^H + (ρ − ρ^H)·e^(−σ_ρ dt), so the dynamic
/// pressure in the layer decays (see the module doc).
#[inline(always)]
pub fn relax_density(rho: Real, rho_h: Real, factor: Real) -> Real {
    rho_h + (rho - rho_h) * factor
}

/// The step's damping stage: for each fluid particle inside a layer, relaxes `rho` towards the
/// hydrostatic density below the still-water level `surface` (m) in gravity `g` (m/s²) and
/// damps `vel`, over particle i's step `dt_of(i)` (s; 0: its step goes on, per-level time
/// stepping, and it is left alone). Boundary particles are left alone. Allocates nothing.
#[allow(clippy::too_many_arguments)]
pub fn apply_damping<const D: usize>(
    damping: &Damping,
    eos: &Tait,
    g: &Vect<D>,
    surface: Real,
    dt_of: impl Fn(usize) -> Real + Sync,
    kind: &[Kind],
    pos: &[Vect<D>],
    vel: &mut [Vect<D>],
    rho: &mut [Real],
) {
    let zones = &damping.zones[..];
    (vel, rho, pos, kind)
        .into_par_iter()
        .with_min_len(1024)
        .enumerate()
        .for_each(|(i, (v, r, x, k))| {
            let dt = dt_of(i);
            if !k.is_fluid() || dt == 0.0 {
                return;
            }
            let (sigma_rho, sigma_v) = damping_rates(zones, x);
            if sigma_rho > 0.0 {
                let f = relaxation_factor(sigma_rho, dt);
                *r = relax_density(*r, hydrostatic_density(eos, g, surface, x), f);
            }
            if sigma_v > 0.0 {
                *v = damp_velocity(v, relaxation_factor(sigma_v, dt));
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn zone() -> DampingZone {
        // A layer 0.3 m wide along a wall at x = 1 (the high side).
        DampingZone {
            axis: 0,
            inner: 0.7,
            wall: 1.0,
            density_rate: 1000.0,
            velocity_rate: 10.0,
        }
    }

    #[test]
    fn rates_are_zero_outside_and_quadratic_inside() {
        let z = [zone()];
        let at = |x: Real, y: Real| damping_rates(&z, &Vect::<2>::new(x, y));
        assert_eq!(at(0.5, 0.3), (0.0, 0.0));
        assert_eq!(at(0.7, 0.3), (0.0, 0.0));
        let (r, v) = at(0.85, 0.3);
        assert!(
            (r - 250.0).abs() < 1e-9 && (v - 2.5).abs() < 1e-12,
            "{r} {v}"
        );
        assert!((at(1.0, 0.3).0 - 1000.0).abs() < 1e-9);
        // Beyond the wall (a wall particle's position) it stays at β.
        assert!((at(1.02, 0.3).0 - 1000.0).abs() < 1e-9);
        // A low-side wall: inner edge above the wall coordinate.
        let low = [DampingZone {
            axis: 1,
            inner: 0.3,
            wall: 0.0,
            ..zone()
        }];
        assert_eq!(damping_rates(&low, &Vect::<2>::new(0.5, 0.5)), (0.0, 0.0));
        assert!((damping_rates(&low, &Vect::<2>::new(0.5, 0.15)).0 - 250.0).abs() < 1e-9);
        // A corner: the rates add.
        let both = [zone(), low[0]];
        assert!((damping_rates(&both, &Vect::<2>::new(0.85, 0.15)).0 - 500.0).abs() < 1e-9);
        // The factor is 1 outside the layers.
        assert_eq!(relaxation_factor(0.0, 1e-5), 1.0);
    }

    /// n steps of e^(−σ dt) decay as e^(−σ n dt), whatever the step.
    #[test]
    fn relaxation_decays_at_the_rate_sigma() {
        let sigma = 400.0;
        for (dt, n) in [(1e-5, 500), (5e-5, 100), (1e-3, 5)] {
            let mut v = Vect::<2>::new(1.0, -2.0);
            let mut rho = 1010.0;
            for _ in 0..n {
                let f = relaxation_factor(sigma, dt);
                v = damp_velocity(&v, f);
                rho = relax_density(rho, 1000.0, f);
            }
            let expected = (-sigma * 5e-3).exp();
            assert!((v.x - expected).abs() < 1e-12, "dt {dt}: {}", v.x);
            assert!((v.y + 2.0 * expected).abs() < 1e-12);
            assert!(
                (rho - 1000.0 - 10.0 * expected).abs() < 1e-9,
                "dt {dt}: {rho}"
            );
        }
        // Never overshoots, even for σ dt ≫ 1.
        let f = relaxation_factor(sigma, 1.0);
        assert!((0.0..1e-100).contains(&f));
    }

    /// Fluid at rest and hydrostatic inside a layer stays so; outside nothing changes; boundary
    /// particles are never touched; a disturbed particle relaxes at its σ.
    #[test]
    fn hydrostatic_rest_is_kept_and_outside_is_untouched() {
        let eos = Tait::new(1000.0, 50.0, 7.0);
        let g = Vect::<2>::new(0.0, -9.81);
        let surface = 1.0;
        let damping = Damping {
            zones: vec![zone()],
        };
        let pos = vec![
            Vect::<2>::new(0.9, 0.4),
            Vect::<2>::new(0.5, 0.4),
            Vect::<2>::new(0.95, 0.2),
        ];
        let kind = vec![Kind::Fluid, Kind::Fluid, Kind::Wall];
        let rho_h = hydrostatic_density(&eos, &g, surface, &pos[0]);
        assert!(rho_h > 1000.0);
        let mut vel = vec![
            Vect::<2>::zeros(),
            Vect::<2>::new(0.3, 0.1),
            Vect::<2>::new(0.0, 1.0),
        ];
        let mut rho = vec![rho_h, 1003.0, 1007.0];
        for _ in 0..100 {
            apply_damping(
                &damping,
                &eos,
                &g,
                surface,
                |_| 1e-4,
                &kind,
                &pos,
                &mut vel,
                &mut rho,
            );
        }
        assert_eq!(vel[0], Vect::<2>::zeros());
        assert!((rho[0] - rho_h).abs() < 1e-12 * rho_h);
        assert_eq!(vel[1], Vect::<2>::new(0.3, 0.1));
        assert_eq!(rho[1], 1003.0);
        assert_eq!(vel[2], Vect::<2>::new(0.0, 1.0));
        assert_eq!(rho[2], 1007.0);
        // Disturbed, at s = 2/3 over 10 ms: σ_ρ = 444/s, σ_v = 4.44/s.
        let mut vel = vec![Vect::<2>::new(1.0, 0.0)];
        let mut rho = vec![rho_h + 5.0];
        for _ in 0..100 {
            apply_damping(
                &damping,
                &eos,
                &g,
                surface,
                |_| 1e-4,
                &kind[..1],
                &pos[..1],
                &mut vel,
                &mut rho,
            );
        }
        let f = |beta: Real| (-beta * (2.0 / 3.0 as Real).powi(2) * 1e-2).exp();
        assert!((vel[0].x - f(10.0)).abs() < 1e-12, "{}", vel[0].x);
        assert!((rho[0] - rho_h - 5.0 * f(1000.0)).abs() < 1e-9);
    }
}
