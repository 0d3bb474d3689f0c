//! Coupling each step: boundary particles placed from rapier's pose, the fluid's force on them
//! summed per body and handed to rapier.
//!
//! How a body stays consistent with the fluid through the step (see `Simulation::step`):
//! the fluid's kick–drift moves the fluid from n to n+1; rapier then advances every body from n
//! to n+1 with the hydrodynamic force and torque of the last evaluation (at n) plus gravity
//! (rapier's symplectic Euler: v^{n+1} = v^n + dt (F^n/m + g), x^{n+1} = x^n + dt v^{n+1});
//! the body particles are placed at the n+1 pose with velocity v + ω × r; the pair loop at n+1
//! then gives the fluid's rates and, from the same pair terms, the body's force F^{n+1}.
//! So every evaluation sees fluid and bodies at the same instant, and the force a body feels is
//! exactly the reaction of the force the fluid felt at that instant.

use super::rapier_edge::{BodyPose, BodyShape, World};
use super::{seeding, BodySpec, MotionSpec};
use crate::case::Case;
use crate::eos::Tait;
use crate::error::Error;
use crate::math::{Real, Vect};
use crate::particles::{Kind, Particles};
use nalgebra::Vector3;

/// A body's state as recorded.
#[derive(Debug, Clone)]
pub struct BodyState {
    pub name: String,
    /// Mass (kg; per metre of span in 2D).
    pub mass: Real,
    pub pose: BodyPose,
    /// Hydrodynamic force of the last evaluation (N; N/m in 2D), gravity excluded.
    pub force: Vector3<Real>,
    /// Its torque about the centre of mass (N·m; N·m/m in 2D).
    pub torque: Vector3<Real>,
    /// Boundary particles of the body.
    pub particles: usize,
    /// Volume of its shape (m³; m² × 1 m in 2D).
    pub volume: Real,
    /// For an `external` body: the pose and velocity the caller set for the end of the next step.
    pub commanded: Option<BodyPose>,
}

fn pad3<const D: usize>(v: &Vect<D>) -> Vector3<Real> {
    Vector3::from_fn(|k, _| if k < D { v[k] } else { 0.0 })
}

fn cut<const D: usize>(v: &Vector3<Real>) -> Vect<D> {
    Vect::<D>::from_fn(|k, _| v[k])
}

/// Seeds the case's bodies into `particles` (removing fluid particles closer than dp/2 to a
/// body), and builds their rapier world.
pub fn add_bodies<const D: usize>(
    case: &Case,
    eos: &Tait,
    particles: &mut Particles<D>,
) -> Result<(Option<World>, Vec<BodyState>), Error> {
    if case.bodies.is_empty() {
        return Ok((None, Vec::new()));
    }
    let dp = case.particle_spacing;
    let g = pad3(&case.gravity::<D>());
    let mut world = World::new(g);
    let mut states = Vec::new();
    let mass = eos.rho0 * dp.powi(D as i32);
    for (k, spec) in case.bodies.iter().enumerate() {
        let shape = BodyShape::new(&spec.shape, D, &case.base_dir)
            .map_err(|e| Error::CaseValue(e.at(&format!("bodies[{k}].shape"))))?;
        let origin = Vector3::from_fn(|i, _| if i < D { spec.position[i] } else { 0.0 });
        let rotvec = rotation_vector(spec, D);
        let idx = world.add(spec, D, &shape, origin, rotvec);
        let pose = world.pose(idx);
        // Fluid that overlaps the body (closer than dp/2 outside its surface) makes way. A
        // lattice row exactly dp/2 from a face stays: the tolerance absorbs the rounding of
        // its coordinates, which would otherwise remove it or not by chance and leave a gap
        // of 1.5 dp under the face (a body placed on the lattice then starts in free fall of
        // its fluid).
        let inv = pose.rotation.inverse();
        let keep: Vec<bool> = (0..particles.len())
            .map(|i| {
                !particles.kind[i].is_fluid() || {
                    let local = inv * (pad3(&particles.pos[i]) - pose.origin);
                    shape.outside_distance(&local) >= 0.5 * dp * (1.0 - 1e-6)
                }
            })
            .collect();
        particles.retain(|i| keep[i]);
        let mut seeds = seeding::seed(&shape, D, dp, spec.layers);
        if case.symmetry.is_some() {
            // The mirror half is the plane's business.
            seeds.retain(|s| s.local.x >= -1e-9 * dp);
        }
        for s in &seeds {
            let p = pose.origin + pose.rotation * s.local;
            particles.push(Kind::Body(k as u16), cut(&p), eos.rho0, mass);
            let last = particles.len() - 1;
            particles.local[last] = cut(&s.local);
            particles.vel[last] = cut(&(pose.linvel + pose.angvel.cross(&(p - pose.com))));
        }
        states.push(BodyState {
            name: spec.name.clone(),
            mass: world.mass(idx),
            pose,
            force: Vector3::zeros(),
            torque: Vector3::zeros(),
            particles: seeds.len(),
            volume: shape.volume(),
            commanded: None,
        });
    }
    Ok((Some(world), states))
}

fn rotation_vector(spec: &BodySpec, dim: usize) -> Vector3<Real> {
    let r = &spec.rotation_deg;
    match (dim, r.len()) {
        (_, 0) => Vector3::zeros(),
        (2, _) => Vector3::new(0.0, 0.0, r[0].to_radians()),
        _ => Vector3::new(r[0].to_radians(), r[1].to_radians(), r[2].to_radians()),
    }
}

/// Advances the bodies by dt with their last hydrodynamic wrench (prescribed ones at their
/// velocity at t + dt/2), and returns each body's acceleration over the step.
pub fn advance<const D: usize>(
    world: &mut World,
    specs: &[BodySpec],
    states: &mut [BodyState],
    time: Real,
    dt: Real,
    acc: &mut Vec<Vect<D>>,
) {
    acc.resize(states.len(), Vect::<D>::zeros());
    for (k, (spec, st)) in specs.iter().zip(states.iter()).enumerate() {
        if let Some(v) = spec.prescribed_velocity(time + 0.5 * dt) {
            world.set_velocity(k, Vector3::from_fn(|i, _| if i < D { v[i] } else { 0.0 }));
        }
        world.set_wrench(k, st.force, st.torque);
    }
    world.step(dt);
    for (k, (spec, st)) in specs.iter().zip(states.iter_mut()).enumerate() {
        let new = match spec.motion {
            MotionSpec::External => st.commanded.take().unwrap_or(st.pose),
            _ => world.pose(k),
        };
        acc[k] = cut(&((new.linvel - st.pose.linvel) / dt));
        st.pose = new;
    }
}

/// Places every body particle from its body's pose: r = x + R·r_local, v = v_c + ω × (r − x_c).
pub fn place<const D: usize>(
    states: &[BodyState],
    kind: &[Kind],
    local: &[Vect<D>],
    pos: &mut [Vect<D>],
    vel: &mut [Vect<D>],
) {
    for i in 0..kind.len() {
        if let Kind::Body(k) = kind[i] {
            let p = &states[k as usize].pose;
            let r = p.origin + p.rotation * pad3(&local[i]);
            pos[i] = cut(&r);
            vel[i] = cut(&(p.linvel + p.angvel.cross(&(r - p.com))));
        }
    }
}

/// Sums the fluid's force on each body's particles, F = Σ_b m_b a_b (a_b the body-particle
/// rate of the pair loop: the negated fluid-side pair terms), and its torque about the centre of
/// mass, in particle order (fixed for a given run).
pub fn sum_wrenches<const D: usize>(
    states: &mut [BodyState],
    kind: &[Kind],
    pos: &[Vect<D>],
    mass: &[Real],
    acc: impl Fn(usize) -> Vect<D>,
    symmetric: bool,
) {
    for st in states.iter_mut() {
        st.force = Vector3::zeros();
        st.torque = Vector3::zeros();
    }
    for i in 0..kind.len() {
        if let Kind::Body(k) = kind[i] {
            let st = &mut states[k as usize];
            let f = pad3(&acc(i)) * mass[i];
            st.force += f;
            st.torque += (pad3(&pos[i]) - st.pose.com).cross(&f);
        }
    }
    if symmetric {
        // Half body: add the mirror image about x = const. Force (−Fx, Fy, Fz); torque, a
        // pseudo-vector, (τx, −τy, −τz).
        for st in states.iter_mut() {
            st.force = Vector3::new(0.0, 2.0 * st.force.y, 2.0 * st.force.z);
            st.torque = Vector3::new(2.0 * st.torque.x, 0.0, 0.0);
        }
    }
}
