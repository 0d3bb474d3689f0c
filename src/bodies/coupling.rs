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

use super::rapier_edge::{BodyShape, World};
use super::seeding;
use crate::config::body::{BodySpec, MotionSpec};
use crate::config::size;
use crate::config::Case;
use crate::error::Error;
use crate::sph::eos::Tait;
use crate::sph::math::{Real, Vect};
use crate::sph::particles::{Kind, Particles};
use crate::sph::rigid::{BodyDynamics, BodyState, Drive, Section, Surface};
use nalgebra::Vector3;
use std::sync::Arc;

/// Facets around the axis of round shapes in the recorded surface.
const SUBDIVISIONS: u32 = 48;

/// The case's bodies in a rapier world, moved through each step ([`BodyDynamics`]).
pub struct RapierBodies {
    world: World,
    specs: Vec<BodySpec>,
    shapes: Vec<BodyShape>,
}

fn pad3<const D: usize>(v: &Vect<D>) -> Vector3<Real> {
    Vector3::from_fn(|k, _| if k < D { v[k] } else { 0.0 })
}

fn cut<const D: usize>(v: &Vector3<Real>) -> Vect<D> {
    Vect::<D>::from_fn(|k, _| v[k])
}

/// The case's bodies loaded and placed in a rapier world at their start poses, not yet seeded
/// with particles: the refinement regions around them are known only once their shapes are.
pub struct PreparedBodies {
    world: World,
    shapes: Vec<BodyShape>,
    states: Vec<BodyState>,
}

impl PreparedBodies {
    /// The bodies at their start poses (no particles yet).
    pub fn states(&self) -> &[BodyState] {
        &self.states
    }
}

/// Loads each body's shape (once) and puts it in a rapier world at its start pose.
pub fn prepare_bodies<const D: usize>(case: &Case) -> Result<Option<PreparedBodies>, Error> {
    if case.bodies.is_empty() {
        return Ok(None);
    }
    let d = D;
    let g = pad3(&case.gravity::<D>());
    let mut world = World::new(g);
    let mut shapes = Vec::new();
    let mut states = Vec::new();
    for (k, spec) in case.bodies.iter().enumerate() {
        let shape = BodyShape::new(&spec.shape, d, &case.base_dir)
            .map_err(|e| Error::CaseValue(e.at(&format!("bodies[{k}].shape"))))?;
        let origin = Vector3::from_fn(|i, _| if i < d { spec.position[i] } else { 0.0 });
        let rotvec = rotation_vector(spec, d);
        let idx = world.add(spec, d, &shape, origin, rotvec);
        let pose = world.pose(idx);
        let mp = world.mass_properties(idx);
        let (vertices, triangles) = shape.surface_mesh(SUBDIVISIONS);
        let surface = Surface {
            vertices,
            triangles,
            bounds: shape.bounds(),
            section: shape.polygon().map_or_else(Vec::new, |p| {
                p.points()
                    .iter()
                    .map(|q| Vector3::new(q[0], q[1], 0.0))
                    .collect()
            }),
        };
        states.push(BodyState {
            name: spec.name.clone(),
            drive: match spec.motion {
                MotionSpec::Fixed => Drive::Fixed,
                MotionSpec::Prescribed { .. } => Drive::Prescribed,
                MotionSpec::Free { .. } => Drive::Free,
                MotionSpec::External => Drive::External,
            },
            mass: world.mass(idx),
            pose,
            surface: Arc::new(surface),
            samples: Arc::default(),
            force: Vector3::zeros(),
            torque: Vector3::zeros(),
            force_viscous: None,
            torque_viscous: None,
            particles: 0,
            volume: shape.volume(),
            commanded: None,
            principal_inertia: mp.principal_inertia,
            principal_frame: mp.principal_frame,
            work_on_fluid: 0.0,
            thin: None,
            sections: spec
                .sections
                .iter()
                .map(|s| {
                    let corner = |v: &[Real], open: Real| {
                        Vector3::from_fn(|k, _| v.get(k).copied().unwrap_or(open))
                    };
                    Section {
                        name: s.name.clone(),
                        min: corner(&s.min, Real::NEG_INFINITY),
                        max: corner(&s.max, Real::INFINITY),
                    }
                })
                .collect(),
        });
        shapes.push(shape);
    }
    Ok(Some(PreparedBodies {
        world,
        shapes,
        states,
    }))
}

/// Seeds the prepared bodies into `particles`, body k at spacing `spacing[k]` = dp/2^level
/// (with h/2^level and the mass of that spacing), removing fluid particles closer than half
/// their own spacing to a body. Each body is sized before it is seeded and refused beyond
/// `max_memory` bytes (a mesh's size is only known here).
pub fn seed_bodies<const D: usize>(
    case: &Case,
    eos: &Tait,
    prepared: PreparedBodies,
    levels: &[u8],
    particles: &mut Particles<D>,
    max_memory: u64,
) -> Result<(RapierBodies, Vec<BodyState>), Error> {
    let PreparedBodies {
        world,
        shapes,
        mut states,
    } = prepared;
    let dp0 = case.particle_spacing;
    let h0 = case.smoothing_length();
    let spacing = |level: u8| dp0 / (1u32 << level) as Real;
    for (k, (spec, shape)) in case.bodies.iter().zip(&shapes).enumerate() {
        let level = levels[k];
        let dp = spacing(level);
        let (lo, hi) = shape.bounds();
        let extent: Vec<Real> = (0..D).map(|i| hi[i] - lo[i]).collect();
        size::check_body(
            &format!("bodies[{k}].shape"),
            &extent,
            D,
            dp,
            spec.layers,
            max_memory,
        )?;
        let pose = states[k].pose;
        // Fluid that overlaps the body (closer than half its spacing outside the surface)
        // makes way. A lattice row exactly dp/2 from a face stays: the tolerance absorbs the
        // rounding of its coordinates, which would otherwise remove it or not by chance and
        // leave a gap of 1.5 dp under the face (a body placed on the lattice then starts in
        // free fall of its fluid).
        let inv = pose.rotation.inverse();
        let keep: Vec<bool> = (0..particles.len())
            .map(|i| {
                !particles.kind[i].is_fluid() || {
                    let local = inv * (pad3(&particles.pos[i]) - pose.origin);
                    let own = spacing(particles.level[i]);
                    shape.outside_distance(&local) >= 0.5 * own * (1.0 - 1e-6)
                }
            })
            .collect();
        particles.retain(|i| keep[i]);
        let mirrors = case.mirrors();
        // A body cut by symmetry planes with images is seeded as far beyond them as the fluid
        // of the part reaches: the part's fluid meets its image as in the whole scene
        // (sph::mirror); with plain walls, only in the part. The fluid next to a body of level
        // ℓ is of that level, its h at most twice the level's (the ramp of
        // sph::refinement), so the reach is 2κh_ℓ plus a spacing, and never more than κh₀,
        // the reach of the coarsest fluid. Its surface
        // samples are the part's.
        let reach = if mirrors.images {
            let (kappa, h_level) = (case.sph.kernel.kappa(), h0 / (1u32 << level) as Real);
            (kappa * 2.0 * h_level + dp).min(kappa * h0)
        } else {
            1e-9 * dp
        };
        let seeds: Vec<seeding::Seed> = seeding::seed(shape, D, dp, spec.layers)
            .into_iter()
            .filter(|s| mirrors.keeps(&s.local, reach))
            .collect();
        let kept: Vec<seeding::Seed> = seeds
            .iter()
            .copied()
            .filter(|s| mirrors.keeps(&s.local, 1e-9 * dp))
            .collect();
        let mass = eos.rho0 * dp.powi(D as i32);
        let h = h0 / (1u32 << level) as Real;
        for s in &seeds {
            let p = pose.origin + pose.rotation * s.local;
            particles.push(Kind::Body(k as u16), cut(&p), eos.rho0, mass, h, level);
            let last = particles.len() - 1;
            let id = particles.id[last];
            particles.local.set(id, cut(&s.local));
            particles.vel[last] = cut(&(pose.linvel + pose.angvel.cross(&(p - pose.com))));
        }
        states[k].particles = seeds.len();
        // Thinner than the kernel support at its particles' spacing: guarded against leaks.
        let support = case.sph.kernel.kappa() * h;
        states[k].thin = spec.min_thickness(D).filter(|&t| t < support);
        states[k].samples = Arc::new(seeding::surface_samples(
            shape,
            D,
            dp,
            h,
            &kept,
            &states[k].surface,
            mirrors,
        ));
    }
    Ok((
        RapierBodies {
            world,
            specs: case.bodies.clone(),
            shapes,
        },
        states,
    ))
}

fn rotation_vector(spec: &BodySpec, dim: usize) -> Vector3<Real> {
    let r = &spec.rotation_deg;
    match (dim, r.len()) {
        (_, 0) => Vector3::zeros(),
        (2, _) => Vector3::new(0.0, 0.0, r[0].to_radians()),
        _ => Vector3::new(r[0].to_radians(), r[1].to_radians(), r[2].to_radians()),
    }
}

impl BodyDynamics for RapierBodies {
    /// Advances the bodies by dt with their last hydrodynamic wrench (prescribed ones at their
    /// velocity at t + dt/2; external ones to the pose their caller commanded).
    fn advance(&mut self, time: Real, dt: Real, states: &mut [BodyState]) {
        let world = &mut self.world;
        for (k, (spec, st)) in self.specs.iter().zip(states.iter()).enumerate() {
            if let Some(v) = spec.prescribed_velocity(time + 0.5 * dt) {
                world.set_velocity(k, Vector3::from(v));
            }
            world.set_wrench(k, st.force, st.torque);
        }
        world.step(dt);
        for (k, st) in states.iter_mut().enumerate() {
            st.pose = match st.drive {
                Drive::External => st.commanded.take().unwrap_or(st.pose),
                _ => world.pose(k),
            };
        }
    }

    fn depth(&self, k: usize, local: &Vector3<Real>) -> Option<Real> {
        self.shapes[k].depth(local)
    }
}
