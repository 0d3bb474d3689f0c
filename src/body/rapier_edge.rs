//! The rapier/parry edge: the only module that touches glam types. Everything it hands back is
//! plain `[f64; 3]` arrays or nalgebra types, so the SPH core stays in nalgebra.
//!
//! A 2D case runs a 3D rapier world in which each body is its section extruded 1 m along z,
//! with its motion locked to the x–y plane: masses, forces and inertias are then per metre of
//! span, as in the fluid.

use super::{BodySpec, Dof, MotionSpec, ShapeSpec};
use crate::math::Real;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use rapier3d_f64::glamx::{DQuat, DVec3};
use rapier3d_f64::parry::shape::SharedShape;
use rapier3d_f64::prelude::{
    ColliderBuilder, LockedAxes, PhysicsWorld, RigidBodyBuilder, RigidBodyHandle,
};

fn to_glam(v: &Vector3<Real>) -> DVec3 {
    DVec3::new(v.x, v.y, v.z)
}

fn from_glam(v: DVec3) -> Vector3<Real> {
    Vector3::new(v.x, v.y, v.z)
}

fn quat_from_glam(q: DQuat) -> UnitQuaternion<Real> {
    UnitQuaternion::new_unchecked(Quaternion::new(q.w, q.x, q.y, q.z))
}

/// A body's shape in its own frame (parry), with the queries seeding needs.
pub struct BodyShape {
    shape: SharedShape,
    /// Pose of the parry shape in the body frame (a cylinder's axis is y in parry, z here).
    local: rapier3d_f64::prelude::Pose,
}

impl BodyShape {
    /// The 3D shape of a body; in 2D the section is extruded 1 m along z (centred on z = 0).
    pub fn new(spec: &ShapeSpec, dim: usize) -> Option<Self> {
        let span2 = |span: Option<Real>| {
            if dim == 2 {
                0.5
            } else {
                0.5 * span.unwrap_or(1.0)
            }
        };
        let shape = match *spec {
            ShapeSpec::Wedge {
                deadrise_deg,
                half_breadth: b,
                side_height,
                span,
            } => {
                let (hz, k) = (span2(span), b * deadrise_deg.to_radians().tan());
                let top = k + side_height.max(1e-9);
                let mut pts = Vec::new();
                for z in [-hz, hz] {
                    for (x, y) in [(0.0, 0.0), (b, k), (b, top), (-b, top), (-b, k)] {
                        pts.push(DVec3::new(x, y, z));
                    }
                }
                SharedShape::convex_hull(&pts)?
            }
            ShapeSpec::Box { ref half_extents } => {
                let hz = if dim == 2 { 0.5 } else { half_extents[2] };
                SharedShape::cuboid(half_extents[0], half_extents[1], hz)
            }
            ShapeSpec::Sphere { radius } if dim == 3 => SharedShape::ball(radius),
            ShapeSpec::Sphere { radius } | ShapeSpec::Cylinder { radius, .. } => {
                let hz = match *spec {
                    ShapeSpec::Cylinder { span, .. } => span2(span),
                    _ => 0.5,
                };
                // parry's cylinder axis is y; turned by 90° about x it lies along z.
                let local = rapier3d_f64::prelude::Pose {
                    rotation: DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2),
                    translation: DVec3::ZERO,
                };
                return Some(Self {
                    shape: SharedShape::cylinder(hz, radius),
                    local,
                });
            }
        };
        Some(Self {
            shape,
            local: rapier3d_f64::prelude::Pose::IDENTITY,
        })
    }

    /// Depth below the surface of a point in the body frame, or None outside.
    pub fn depth(&self, p: &Vector3<Real>) -> Option<Real> {
        let pg = self.local.inverse_transform_point(to_glam(p));
        let proj = self.shape.project_local_point(pg, false);
        proj.is_inside.then(|| (proj.point - pg).length())
    }

    /// Distance from a point outside the body to its surface (0 inside).
    pub fn outside_distance(&self, p: &Vector3<Real>) -> Real {
        let pg = self.local.inverse_transform_point(to_glam(p));
        let proj = self.shape.project_local_point(pg, false);
        if proj.is_inside {
            0.0
        } else {
            (proj.point - pg).length()
        }
    }

    /// Axis-aligned bounds in the body frame (min, max).
    pub fn bounds(&self) -> (Vector3<Real>, Vector3<Real>) {
        let aabb = self.shape.compute_aabb(&self.local);
        (from_glam(aabb.mins), from_glam(aabb.maxs))
    }

    /// Volume (m³; m² × 1 m in 2D).
    pub fn volume(&self) -> Real {
        self.shape.mass_properties(1.0).mass()
    }
}

/// A body's pose and velocity as the core sees them.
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

/// The rapier world holding the case's bodies.
pub struct World {
    world: PhysicsWorld,
    handles: Vec<RigidBodyHandle>,
}

impl World {
    pub fn new(gravity: Vector3<Real>) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = to_glam(&gravity);
        Self {
            world,
            handles: Vec::new(),
        }
    }

    /// Adds a body; returns its index.
    pub fn add(
        &mut self,
        spec: &BodySpec,
        dim: usize,
        shape: &BodyShape,
        origin: Vector3<Real>,
        rotvec: Vector3<Real>,
    ) -> usize {
        let velocity = |v: &Option<Vec<Real>>| {
            v.as_ref().map_or(DVec3::ZERO, |v| {
                DVec3::new(v[0], v[1], if dim == 3 { v[2] } else { 0.0 })
            })
        };
        let builder = match &spec.motion {
            MotionSpec::Fixed => RigidBodyBuilder::fixed(),
            MotionSpec::Prescribed { .. } => {
                let v = spec.prescribed_velocity(0.0).unwrap_or_default();
                RigidBodyBuilder::kinematic_velocity_based().linvel(velocity(&Some(v)))
            }
            MotionSpec::Free {
                velocity: v,
                angular_velocity: w,
            } => {
                let w = w.as_ref().map_or(DVec3::ZERO, |w| {
                    if dim == 2 {
                        DVec3::new(0.0, 0.0, w[0])
                    } else {
                        DVec3::new(w[0], w[1], w[2])
                    }
                });
                let locked = match spec.dof(dim) {
                    Dof::All => LockedAxes::empty(),
                    Dof::Planar => {
                        LockedAxes::TRANSLATION_LOCKED_Z
                            | LockedAxes::ROTATION_LOCKED_X
                            | LockedAxes::ROTATION_LOCKED_Y
                    }
                    Dof::Heave => {
                        LockedAxes::TRANSLATION_LOCKED_X
                            | LockedAxes::TRANSLATION_LOCKED_Z
                            | LockedAxes::ROTATION_LOCKED
                    }
                };
                RigidBodyBuilder::dynamic()
                    .linvel(velocity(v))
                    .angvel(w)
                    .locked_axes(locked)
                    .linear_damping(0.0)
                    .angular_damping(0.0)
            }
        };
        let pose = rapier3d_f64::prelude::Pose {
            rotation: DQuat::from_scaled_axis(to_glam(&rotvec)),
            translation: to_glam(&origin),
        };
        let handle = self
            .world
            .bodies
            .insert(builder.pose(pose).can_sleep(false));
        let density = match (spec.mass, spec.density) {
            (_, Some(r)) => r,
            (Some(m), None) => m / shape.volume(),
            (None, None) => 1000.0,
        };
        // The collider gives mass and inertia; bodies do not collide with each other here.
        let collider = ColliderBuilder::new(shape.shape.clone())
            .position(shape.local)
            .density(density)
            .sensor(true);
        let (bodies, colliders) = (&mut self.world.bodies, &mut self.world.colliders);
        colliders.insert_with_parent(collider, handle, bodies);
        self.handles.push(handle);
        self.handles.len() - 1
    }

    /// Mass of body k (kg).
    pub fn mass(&self, k: usize) -> Real {
        self.world.bodies[self.handles[k]].mass()
    }

    /// Sets the velocity of a prescribed (kinematic) body.
    pub fn set_velocity(&mut self, k: usize, v: Vector3<Real>) {
        self.world.bodies[self.handles[k]].set_linvel(to_glam(&v), true);
    }

    /// Replaces the user force and torque (about the centre of mass) of body k.
    pub fn set_wrench(&mut self, k: usize, force: Vector3<Real>, torque: Vector3<Real>) {
        let rb = &mut self.world.bodies[self.handles[k]];
        rb.reset_forces(true);
        rb.reset_torques(true);
        rb.add_force(to_glam(&force), true);
        rb.add_torque(to_glam(&torque), true);
    }

    /// Advances every body by dt.
    pub fn step(&mut self, dt: Real) {
        self.world.integration_parameters.dt = dt;
        self.world.step();
    }

    pub fn pose(&self, k: usize) -> BodyPose {
        let rb = &self.world.bodies[self.handles[k]];
        let p = rb.position();
        BodyPose {
            origin: from_glam(p.translation),
            rotation: quat_from_glam(p.rotation),
            com: from_glam(rb.center_of_mass()),
            linvel: from_glam(rb.linvel()),
            angvel: from_glam(rb.angvel()),
        }
    }
}

impl BodyShape {
    /// The surface as triangles in the body frame (vertices, index triples), for drawing the
    /// body in a viewer: round shapes are faceted (`subdivisions` around their axis).
    pub fn surface_mesh(&self, subdivisions: u32) -> (Vec<Vector3<Real>>, Vec<[u32; 3]>) {
        use rapier3d_f64::parry::shape::TypedShape;
        let (vertices, indices) = match self.shape.as_typed_shape() {
            TypedShape::Cuboid(s) => s.to_trimesh(),
            TypedShape::Ball(s) => s.to_trimesh(subdivisions, subdivisions / 2),
            TypedShape::Cylinder(s) => s.to_trimesh(subdivisions),
            TypedShape::Cone(s) => s.to_trimesh(subdivisions),
            TypedShape::ConvexPolyhedron(s) => s.to_trimesh(),
            TypedShape::TriMesh(s) => (s.vertices().to_vec(), s.indices().to_vec()),
            _ => (Vec::new(), Vec::new()),
        };
        let vertices = vertices
            .into_iter()
            .map(|v| from_glam(self.local.transform_point(v)))
            .collect();
        (vertices, indices)
    }
}
