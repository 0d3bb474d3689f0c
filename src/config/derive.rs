//! The numbers a run derives from a case (SI units): gravity, h, the still-water level and
//! depth, c₀ and the rule that gave it, the domain, and the acoustic-clearance warnings.

use super::{Case, SoundSpeed, SoundSpeedChoice};
use crate::sph::math::{Real, Vect, UP};
use crate::sph::physics::damping::{Damping, DampingZone};

impl Case {
    /// Gravity as a D-vector (default −9.81 m/s² along y).
    pub fn gravity<const D: usize>(&self) -> Vect<D> {
        match &self.gravity {
            Some(g) => Vect::<D>::from_fn(|k, _| g[k]),
            None => {
                let mut g = Vect::<D>::zeros();
                g[UP] = -9.81;
                g
            }
        }
    }

    /// Smoothing length h = (h/dp)·dp, h/dp by default the kernel's own
    /// ([`KernelKind::default_h_over_dp`]).
    pub fn smoothing_length(&self) -> Real {
        self.sph
            .h_over_dp
            .unwrap_or(self.sph.kernel.default_h_over_dp(self.dim()))
            * self.particle_spacing
    }

    /// Depth of the deepest fluid column: highest block top minus lowest block bottom (m).
    pub fn still_water_depth(&self) -> Real {
        let top = self
            .fluid
            .blocks
            .iter()
            .map(|b| b.max[UP])
            .fold(Real::MIN, Real::max);
        let bottom = self
            .fluid
            .blocks
            .iter()
            .map(|b| b.min[UP])
            .fold(Real::MAX, Real::min);
        top - bottom
    }

    /// Level of the highest still-water surface (m), the reference of hydrostatic densities.
    pub fn still_water_level(&self) -> Real {
        self.fluid
            .blocks
            .iter()
            .map(|b| b.max[UP])
            .fold(Real::MIN, Real::max)
    }

    /// |g| (m/s²).
    pub fn gravity_magnitude(&self) -> Real {
        match &self.gravity {
            Some(g) => g.iter().map(|x| x * x).sum::<Real>().sqrt(),
            None => 9.81,
        }
    }

    /// c₀ from the case's rule, with the rule in words and the reference speed.
    pub fn sound_speed(&self) -> SoundSpeedChoice {
        let g = self.gravity_magnitude();
        let depth = self.still_water_depth();
        let free_fall = (2.0 * g * depth).sqrt();
        match self.sph.sound_speed {
            SoundSpeed::Explicit { value } => SoundSpeedChoice {
                c0: value,
                rule: format!("explicit: c0 = {value} m/s"),
                v_ref: free_fall,
            },
            SoundSpeed::StillWater { coef } => SoundSpeedChoice {
                c0: coef * (g * depth).sqrt(),
                rule: format!("still water (seed Table 6.1): c0 = {coef}·sqrt(g·{depth:.4} m)"),
                v_ref: free_fall,
            },
            SoundSpeed::Auto { reference_velocity } => {
                let (mut v, mut why) = match reference_velocity {
                    Some(v) => (v, format!("reference velocity {v} m/s")),
                    None => (
                        free_fall,
                        format!("free-fall speed sqrt(2g·{depth:.4} m) = {free_fall:.3} m/s"),
                    ),
                };
                if reference_velocity.is_none() {
                    let surface = self.still_water_level();
                    for b in &self.bodies {
                        let (speed, what) = b.reference_speed(self.dim(), g, surface);
                        if speed > v {
                            v = speed;
                            why = format!("{what} of body {} = {speed:.3} m/s", b.name);
                        }
                    }
                }
                let v = v.max(1e-3);
                SoundSpeedChoice {
                    c0: 10.0 * v,
                    rule: format!("auto: c0 = 10 × {why}"),
                    v_ref: v,
                }
            }
        }
    }

    /// Warnings for tank walls so close to a body that pressure waves from its impact reflect
    /// back within the impact: a wall nearer than c₀T/2, T the impact's duration (for a wedge,
    /// the time for Wagner's wetted half-width to reach the knuckles, b·tanβ/((π/2)V); for
    /// other shapes, the time to immerse their half-width at the entry speed).
    pub fn acoustic_clearance_warnings(&self) -> Vec<String> {
        let c0 = self.sound_speed().c0;
        let g = self.gravity_magnitude();
        let surface = self.still_water_level();
        let d = self.dim();
        let mut out = Vec::new();
        let free_fall = (2.0 * g * self.still_water_depth()).sqrt();
        for b in &self.bodies {
            let (v, _) = b.reference_speed(d, g, surface);
            // Only impacts: a body slower than the fluid's own free-fall speed (a floating or
            // slowly lowered body) makes no acoustic pulse worth the warning.
            if v <= free_fall {
                continue;
            }
            // The impact lasts while the body enters at its entry speed (not the contact-point
            // speed that `reference_speed` may return).
            let entry = b.impact_duration(d, b.entry_speed(g, surface));
            let Some(t) = entry else { continue };
            let need = 0.5 * c0 * t;
            let mut nearest = Real::INFINITY;
            for k in 0..d {
                if k == UP {
                    nearest = nearest.min(surface - self.tank.min[k]);
                } else {
                    // The symmetry plane is no wall: the mirror half lies beyond it.
                    if !(k == 0 && self.symmetry.is_some()) {
                        nearest = nearest.min(b.position[k] - self.tank.min[k]);
                    }
                    nearest = nearest.min(self.tank.max[k] - b.position[k]);
                }
            }
            if nearest < need {
                out.push(format!(
                    "body {}: a tank wall is {nearest:.3} m away, closer than c0·T/2 = {need:.3} m (c0 = {c0:.1} m/s, impact T ≈ {:.2} ms): pressure waves reflect back into the impact; make the tank reach at least {need:.3} m from the body (water depth and each side)",
                    b.name,
                    1e3 * t
                ));
            }
        }
        out
    }

    /// The absorbing layers of `tank.damping` as the fluid core takes them: one zone per damped
    /// wall, from `width` inside the tank's inner face to the face, with β_ρ = strength·c₀/width
    /// and β_v = [`DampingSpec::velocity_rate`](super::DampingSpec::velocity_rate) (1/s). No
    /// zones without `tank.damping`.
    pub fn damping(&self) -> Damping {
        let Some(spec) = &self.tank.damping else {
            return Damping::default();
        };
        let density_rate = spec.strength * self.sound_speed().c0 / spec.width;
        let velocity_rate = spec.velocity_rate(self.gravity_magnitude());
        let zones = spec
            .walls
            .iter()
            .map(|w| {
                let (axis, high) = w.axis_and_side();
                let (wall, inner) = if high {
                    (self.tank.max[axis], self.tank.max[axis] - spec.width)
                } else {
                    (self.tank.min[axis], self.tank.min[axis] + spec.width)
                };
                DampingZone {
                    axis,
                    inner,
                    wall,
                    density_rate,
                    velocity_rate,
                }
            })
            .collect();
        Damping { zones }
    }

    /// The box outside which a particle counts as lost: the tank with its wall layers, plus
    /// headroom above an open top.
    pub fn domain<const D: usize>(&self) -> (Vect<D>, Vect<D>) {
        let wall = (self.tank.layers as Real + 1.0) * self.particle_spacing;
        let mut lo = Vect::<D>::from_fn(|k, _| self.tank.min[k] - wall);
        let mut hi = Vect::<D>::from_fn(|k, _| self.tank.max[k] + wall);
        if self.tank.open_top {
            let height = self.tank.max[UP] - self.tank.min[UP];
            hi[UP] += self.guards.headroom.unwrap_or(height);
        }
        lo[UP] = lo[UP].min(self.tank.min[UP] - wall);
        (lo, hi)
    }
}
