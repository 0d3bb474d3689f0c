//! A program that owns its rapier bodies and uses splashdown only for the water.
//!
//! The floating-box case (`cases/floating_box_2d.json`) is loaded, its box switched to motion
//! `external`, and the box's dynamics are done here, in this program's own rapier world: each
//! step reads the fluid's force and torque on the box from the simulation, applies them to the
//! rapier body with gravity, steps rapier by the simulation's next time step, and hands the new
//! pose and velocity back with `Simulation::set_body_motion`.
//!
//!     cargo run --release --example drop_box [END_TIME_S]
//!
//! It prints the box's height and roll as it drops and settles, and the final draft against
//! Archimedes' (ρ_box/ρ_water · height).

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use rapier3d_f64::glamx::{DQuat, DVec3};
use rapier3d_f64::prelude::{ColliderBuilder, LockedAxes, PhysicsWorld, Pose, RigidBodyBuilder};
use splashdown::config::body::{MotionSpec, ShapeSpec};
use splashdown::sph::rigid::BodyPose;
use splashdown::{Case, Simulation};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let end_time: f64 = std::env::args().nth(1).map_or(Ok(1.5), |a| a.parse())?;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases");
    let mut case = Case::load(&dir.join("floating_box_2d.json"))?;
    let spec = &mut case.bodies[0];
    spec.motion = MotionSpec::External;
    let ShapeSpec::Box { half_extents } = spec.shape.clone() else {
        return Err("the floating-box case has a box".into());
    };
    let (hx, hy) = (half_extents[0], half_extents[1]);
    let density = spec.density.unwrap_or(500.0);
    let start = DVec3::new(spec.position[0], spec.position[1], 0.0);
    let mut sim = Simulation::<2>::from_case(&case)?;

    // Our own world: the box section extruded 1 m along z (so forces are per metre, as the 2D
    // simulation gives them), free in the x–y plane.
    let mut world = PhysicsWorld::new();
    world.gravity = DVec3::new(0.0, -9.81, 0.0);
    let body = world.bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(Pose {
                rotation: DQuat::IDENTITY,
                translation: start,
            })
            .locked_axes(
                LockedAxes::TRANSLATION_LOCKED_Z
                    | LockedAxes::ROTATION_LOCKED_X
                    | LockedAxes::ROTATION_LOCKED_Y,
            )
            .can_sleep(false),
    );
    let collider = ColliderBuilder::cuboid(hx, hy, 0.5)
        .density(density)
        .sensor(true);
    let (bodies, colliders) = (&mut world.bodies, &mut world.colliders);
    colliders.insert_with_parent(collider, body, bodies);

    let v3 = |v: DVec3| Vector3::new(v.x, v.y, v.z);
    let g3 = |v: &Vector3<f64>| DVec3::new(v.x, v.y, v.z);
    let mut next_print = 0.0;
    while sim.time < end_time {
        // 1. The fluid's wrench on the box from the last evaluation, onto our body.
        let (force, torque) = (sim.bodies[0].force, sim.bodies[0].torque);
        let rb = &mut world.bodies[body];
        rb.reset_forces(true);
        rb.reset_torques(true);
        rb.add_force(g3(&force), true);
        rb.add_torque(g3(&torque), true);
        // 2. Our rapier step, as long as the simulation's next one.
        world.integration_parameters.dt = sim.dt;
        world.step();
        // 3. The new pose back to the simulation, then its step.
        let rb = &world.bodies[body];
        let (p, q) = (rb.position().translation, rb.position().rotation);
        sim.set_body_motion(
            0,
            BodyPose {
                origin: v3(p),
                rotation: UnitQuaternion::new_unchecked(Quaternion::new(q.w, q.x, q.y, q.z)),
                com: v3(rb.center_of_mass()),
                linvel: v3(rb.linvel()),
                angvel: v3(rb.angvel()),
            },
        )?;
        sim.step()?;
        if sim.time >= next_print {
            let roll = 2.0 * q.z.atan2(q.w);
            println!(
                "t = {:.3} s  box centre y = {:.4} m  roll = {:+.3}°  fluid force y = {:.1} N/m",
                sim.time,
                p.y,
                roll.to_degrees(),
                force.y
            );
            next_print += 0.1;
        }
    }
    // The free surface away from the box: the highest fluid particle of each dp-wide column
    // within 0.15 m of the side walls, averaged, plus dp/2 (the box raised the level).
    let dp = case.particle_spacing;
    let (x_lo, x_hi) = (case.fluid.blocks[0].min[0], case.fluid.blocks[0].max[0]);
    let mut tops = std::collections::BTreeMap::new();
    let p = &sim.particles;
    for i in 0..p.len() {
        let x = p.pos[i];
        if p.kind[i].is_fluid() && (x[0] < x_lo + 0.15 || x[0] > x_hi - 0.15) {
            let top = tops.entry((x[0] / dp).floor() as i64).or_insert(f64::MIN);
            *top = top.max(x[1]);
        }
    }
    let surface = tops.values().sum::<f64>() / tops.len().max(1) as f64 + 0.5 * dp;
    let y = world.bodies[body].position().translation.y;
    let draft = surface - (y - hy);
    let archimedes = density / case.fluid.density * 2.0 * hy;
    println!(
        "draft {draft:.4} m against Archimedes {archimedes:.4} m ({:+.1} %)",
        100.0 * (draft / archimedes - 1.0)
    );
    Ok(())
}
