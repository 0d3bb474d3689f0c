//! Rigid bodies as the fluid sees them: a pose, a velocity, the wrench the fluid exerts, and
//! the geometry a recording needs. What moves them is behind [`BodyDynamics`] (rapier, in
//! [`crate::bodies`]); the fluid core only places the body particles from the pose and sums
//! their forces.

use super::math::{Real, Vect};
use super::mirror::Mirrors;
use super::particles::{BodyCoords, Kind};
use crate::sph::particles::Column;
use nalgebra::{UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::sync::Arc;

/// A body's pose and velocity.
#[derive(Debug, Clone, Copy)]
pub struct BodyPose {
    /// Origin of the body frame (m).
    pub origin: Vector3<Real>,
    pub rotation: UnitQuaternion<Real>,
    /// Centre of mass (m).
    pub com: Vector3<Real>,
    /// Velocity of the centre of mass (m/s).
    pub linvel: Vector3<Real>,
    /// Angular velocity (rad/s).
    pub angvel: Vector3<Real>,
}

/// How a body moves, as far as the fluid needs to know.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Drive {
    /// Does not move.
    Fixed,
    /// Velocity imposed by the case.
    Prescribed,
    /// Moved by gravity and the fluid.
    Free,
    /// Moved by the calling program ([`crate::Simulation::set_body_motion`]).
    External,
}

/// A body's surface in its own frame, loaded once (for viewers and for the analysis of a
/// recording, which needs the body's lowest point).
#[derive(Debug, Clone, Default)]
pub struct Surface {
    /// Triangle vertices (m, body frame); a 2D section is extruded over z ∈ [−½, ½] m.
    pub vertices: Vec<Vector3<Real>>,
    /// Vertex index triples.
    pub triangles: Vec<[u32; 3]>,
    /// Lower and upper corners of the shape's bounding box in the body frame (m).
    pub bounds: (Vector3<Real>, Vector3<Real>),
    /// The outline of a `polygon` section, counter-clockwise at z = 0 (m, body frame); empty
    /// for other shapes (a viewer draws their convex section from the triangles).
    pub section: Vec<Vector3<Real>>,
}

/// Where the body-surface pressure readout samples a body ([`crate::sph::probes::surface_pressure`]):
/// points on the surface in the body frame, one per boundary particle of the first layer (its
/// closest surface point), with the outward normal there, in order of `s`.
#[derive(Debug, Clone, Default)]
pub struct SurfaceSamples {
    /// Points on the surface (m, body frame).
    pub local: Vec<Vector3<Real>>,
    /// Outward unit normals (body frame).
    pub normal: Vec<Vector3<Real>>,
    /// In 2D the signed arc length along the section from the keel (its lowest point), positive
    /// towards +x (m); in 3D the distance from the body origin (m).
    pub s: Vec<Real>,
    /// Spacing of the body's particles (m): the readout samples the fluid this far outside.
    pub spacing: Real,
    /// How the fluid's force on the body's particles is spread over the samples for the load
    /// readout ([`crate::sph::probes::surface_loads`]).
    pub spread: LoadSpread,
}

/// What the surface-load readout ([`crate::sph::probes::surface_loads`]) weighs: for each
/// boundary particle of a body the samples it lies under with their kernel factors, and for
/// each sample the kernel-weighted surface area about it.
#[derive(Debug, Clone, Default)]
pub struct LoadSpread {
    /// Each boundary particle's body-frame coordinates (their bits) → its index in `start`.
    seed_of: HashMap<[u64; 3], u32>,
    /// Particle j's samples are `entries[start[j]..start[j + 1]]`.
    start: Vec<u32>,
    /// (sample, f(t/h)), t the particle's distance from the sample along the surface.
    entries: Vec<(u32, Real)>,
    /// Σ_k f(t_ks/h) a_k max(0, n_k·n_s) over the surface pieces (m²; m² per metre of span in
    /// 2D): the area the kernel estimate divides by.
    pub area: Vec<Real>,
}

/// A boundary particle's body-frame position and the samples it lies under, with their kernel
/// factors ([`LoadSpread::new`]).
pub type ParticleSamples = (Vector3<Real>, Vec<(u32, Real)>);

/// The key of a body-frame point in [`LoadSpread`]: its coordinates' bits (−0 taken as 0).
fn point_key(x: &Vector3<Real>) -> [u64; 3] {
    [0, 1, 2].map(|k| (x[k] + 0.0).to_bits())
}

impl LoadSpread {
    /// From each particle's (body-frame position, samples with their kernel factors) and the
    /// samples' weighted areas.
    pub fn new(particles: Vec<ParticleSamples>, area: Vec<Real>) -> Self {
        let mut spread = Self {
            area,
            start: vec![0],
            ..Self::default()
        };
        for (j, (x, weights)) in particles.into_iter().enumerate() {
            spread.seed_of.insert(point_key(&x), j as u32);
            spread.entries.extend(weights);
            spread.start.push(spread.entries.len() as u32);
        }
        spread
    }

    /// The samples within reach of the particle at body-frame position `local`, with their
    /// kernel factors; empty for a position that is not one of the body's particles.
    pub fn weights(&self, local: &Vector3<Real>) -> &[(u32, Real)] {
        match self.seed_of.get(&point_key(local)) {
            Some(&j) => {
                let j = j as usize;
                &self.entries[self.start[j] as usize..self.start[j + 1] as usize]
            }
            None => &[],
        }
    }
}

impl SurfaceSamples {
    pub fn len(&self) -> usize {
        self.local.len()
    }
    pub fn is_empty(&self) -> bool {
        self.local.is_empty()
    }
}

/// A body's state as recorded.
#[derive(Debug, Clone)]
pub struct BodyState {
    pub name: String,
    pub drive: Drive,
    /// Mass (kg; per metre of span in 2D).
    pub mass: Real,
    pub pose: BodyPose,
    /// Hydrodynamic force of the last evaluation (N; N/m in 2D), gravity excluded.
    pub force: Vector3<Real>,
    /// Its torque about the centre of mass (N·m; N·m/m in 2D).
    pub torque: Vector3<Real>,
    /// The viscous part of `force` and `torque` (the artificial viscosity's pair terms;
    /// the rest is the pressure part), when the run asked for the split
    /// ([`crate::sph::simulation::Simulation::split_body_wrenches`]).
    pub force_viscous: Option<Vector3<Real>>,
    pub torque_viscous: Option<Vector3<Real>>,
    /// Boundary particles of the body.
    pub particles: usize,
    /// Volume of its shape (m³; m² × 1 m in 2D).
    pub volume: Real,
    /// Its surface in the body frame.
    pub surface: Arc<Surface>,
    /// Where its surface pressure is read out.
    pub samples: Arc<SurfaceSamples>,
    /// For an `external` body: the pose and velocity the caller set for the end of the next step.
    pub commanded: Option<BodyPose>,
    /// Principal moments of inertia about the centre of mass (kg·m²; kg·m²/m in 2D).
    pub principal_inertia: Vector3<Real>,
    /// Orientation of the principal axes in the body frame.
    pub principal_frame: UnitQuaternion<Real>,
    /// Work the body has done on the fluid since the start (J; J/m in 2D), accumulated for
    /// prescribed and external bodies ([`BodyState::add_work_on_fluid`]); zero for the others.
    pub work_on_fluid: Real,
    /// For a body thinner than the kernel support: its thickness (m). The fluid on its two
    /// sides interacts through it and may pass through; a fluid particle inside it stops the
    /// run ([`crate::sph::guards::inside_thin_body`]). None for other bodies.
    pub thin: Option<Real>,
    /// Parts of the body whose load is read on its own ([`section_wrenches`]).
    pub sections: Vec<Section>,
}

/// A part of a body: the box `min` ≤ x < `max` in the body frame (m; in 2D z is unbounded).
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    pub name: String,
    pub min: Vector3<Real>,
    pub max: Vector3<Real>,
}

impl Section {
    /// Whether a body-frame point lies in the box (half-open, so that boxes that share a
    /// face partition it).
    pub fn holds(&self, x: &Vector3<Real>) -> bool {
        (0..3).all(|k| x[k] >= self.min[k] && x[k] < self.max[k])
    }
}

/// The force and torque (about the centre of mass) on each of body `k`'s sections (`state`),
/// into `out` (one per section, in order): F_S = Σ_{b ∈ S} m_b a_b over the body's particles
/// b whose body-frame position (`local`) lies in S. In a scene cut by symmetry planes the body
/// is seeded whole and a_b is its load from the part's fluid; the whole scene's load on S is
/// then Σ_R R(Σ_{b: R x_b ∈ S} F_b) over the reflections R the planes make (identity
/// included), torques as pseudo-vectors: the load of S from the image fluid R(part) is the
/// mirror of the load of R(S) from the part's. Sections that partition the body so sum to
/// [`sum_wrenches`]' whole-body load (to round-off: the order of the sums differs).
#[allow(clippy::too_many_arguments)]
pub fn section_wrenches<const D: usize>(
    state: &BodyState,
    k: u16,
    kind: &[Kind],
    pos: &[Vect<D>],
    local: impl Fn(usize) -> Vect<D>,
    mass: &Column,
    acc: impl Fn(usize) -> Vect<D>,
    mirrors: Mirrors,
    out: &mut Vec<(Vector3<Real>, Vector3<Real>)>,
) {
    out.clear();
    out.resize(state.sections.len(), (Vector3::zeros(), Vector3::zeros()));
    if state.sections.is_empty() {
        return;
    }
    let reflections = mirrors.reflections();
    for i in 0..kind.len() {
        if kind[i] != Kind::Body(k) {
            continue;
        }
        let f = pad3(&acc(i)) * mass[i];
        let t = (pad3(&pos[i]) - state.pose.com).cross(&f);
        let x = pad3(&local(i));
        for &r in reflections {
            let xr = Mirrors::reflect_vector(&x, r);
            if let Some(s) = state.sections.iter().position(|s| s.holds(&xr)) {
                out[s].0 += Mirrors::reflect_vector(&f, r);
                out[s].1 += Mirrors::reflect_torque(&t, r);
            }
        }
    }
}

impl BodyState {
    /// Kinetic energy ½ m |v|² + ½ Σ_k I_k (ω·e_k)², e_k the principal axes in the world
    /// (J; J/m in 2D).
    pub fn kinetic_energy(&self) -> Real {
        let v = &self.pose.linvel;
        let local = (self.pose.rotation * self.principal_frame).inverse() * self.pose.angvel;
        0.5 * self.mass * v.norm_squared()
            + 0.5
                * (0..3)
                    .map(|k| self.principal_inertia[k] * local[k] * local[k])
                    .sum::<Real>()
    }

    /// Potential energy −m g·x_com in gravity `g` (J; J/m in 2D), zero at the origin.
    pub fn potential_energy(&self, g: &Vector3<Real>) -> Real {
        -self.mass * g.dot(&self.pose.com)
    }

    /// Adds the work done on the fluid over a step of `dt` that took the body from velocities
    /// (v₀, ω₀) to its present ones under the fluid's last force F and torque τ:
    /// −(F·v̄ + τ·ω̄) dt with v̄, ω̄ the step's mean velocities (the force is held over the step).
    pub fn add_work_on_fluid(&mut self, v0: &Vector3<Real>, w0: &Vector3<Real>, dt: Real) {
        let v = 0.5 * (v0 + self.pose.linvel);
        let w = 0.5 * (w0 + self.pose.angvel);
        self.work_on_fluid -= (self.force.dot(&v) + self.torque.dot(&w)) * dt;
    }
}

/// Moves the bodies through one time step.
pub trait BodyDynamics: Send + Sync {
    /// Advances every body from `time` to `time + dt` with the wrench in its state (the
    /// fluid's force of the last evaluation) and writes the new poses into `states`.
    fn advance(&mut self, time: Real, dt: Real, states: &mut [BodyState]);

    /// Depth (m) below the surface of body `k` of a point in its own frame, None outside.
    /// Asked only for thin bodies' guard, for points inside their bounds.
    fn depth(&self, k: usize, local: &Vector3<Real>) -> Option<Real>;
}

fn pad3<const D: usize>(v: &Vect<D>) -> Vector3<Real> {
    Vector3::from_fn(|k, _| if k < D { v[k] } else { 0.0 })
}

fn cut<const D: usize>(v: &Vector3<Real>) -> Vect<D> {
    Vect::<D>::from_fn(|k, _| v[k])
}

/// Places every body particle from its body's pose: r = x + R·r_local, v = v_c + ω × (r − x_c).
pub fn place<const D: usize>(
    states: &[BodyState],
    kind: &[Kind],
    id: &[u32],
    local: &BodyCoords<D>,
    pos: &mut [Vect<D>],
    vel: &mut [Vect<D>],
) {
    for i in 0..kind.len() {
        if let Kind::Body(k) = kind[i] {
            let p = &states[k as usize].pose;
            let r = p.origin + p.rotation * pad3(&local.of(id[i]));
            pos[i] = cut(&r);
            vel[i] = cut(&(p.linvel + p.angvel.cross(&(r - p.com))));
        }
    }
}

/// Sums the fluid's force on each body's particles, F = Σ_b m_b a_b (a_b the body-particle
/// rate of the pair loop: the negated fluid-side pair terms), and its torque about the centre of
/// mass, in particle order (fixed for a given run); for a scene cut by symmetry planes, the
/// whole body's ([`Mirrors::whole`]). A body of a cut scene is seeded whole, so that the fluid
/// of the part meets all of it: the sum is then the whole body's load from the part's fluid,
/// and the images of the fluid give the rest.
pub fn sum_wrenches<const D: usize>(
    states: &mut [BodyState],
    kind: &[Kind],
    pos: &[Vect<D>],
    mass: &Column,
    acc: impl Fn(usize) -> Vect<D>,
    mirrors: Mirrors,
) {
    for st in states.iter_mut() {
        st.force = Vector3::zeros();
        st.torque = Vector3::zeros();
    }
    for_body_particle(kind, pos, mass, acc, |k, x, f| {
        let st = &mut states[k];
        st.force += f;
        st.torque += (x - st.pose.com).cross(&f);
    });
    if mirrors.any() {
        for st in states.iter_mut() {
            (st.force, st.torque) = mirrors.whole(st.force, st.torque);
        }
    }
}

/// Calls `f(body, x_b, m_b a_b)` for every body particle b in particle order.
#[inline]
fn for_body_particle<const D: usize>(
    kind: &[Kind],
    pos: &[Vect<D>],
    mass: &Column,
    acc: impl Fn(usize) -> Vect<D>,
    mut f: impl FnMut(usize, Vector3<Real>, Vector3<Real>),
) {
    for i in 0..kind.len() {
        if let Kind::Body(k) = kind[i] {
            f(k as usize, pad3(&pos[i]), pad3(&acc(i)) * mass[i]);
        }
    }
}

/// The sums of [`sum_wrenches`] for an acceleration `acc` of the body particles, into `out`
/// (one force and torque per body, in the bodies' order).
pub fn wrenches<const D: usize>(
    states: &[BodyState],
    kind: &[Kind],
    pos: &[Vect<D>],
    mass: &Column,
    acc: impl Fn(usize) -> Vect<D>,
    mirrors: Mirrors,
    out: &mut Vec<(Vector3<Real>, Vector3<Real>)>,
) {
    out.clear();
    out.resize(states.len(), (Vector3::zeros(), Vector3::zeros()));
    for_body_particle(kind, pos, mass, acc, |k, x, f| {
        out[k].0 += f;
        out[k].1 += (x - states[k].pose.com).cross(&f);
    });
    if mirrors.any() {
        for w in out.iter_mut() {
            *w = mirrors.whole(w.0, w.1);
        }
    }
}
