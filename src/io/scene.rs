//! Scene topics for viewers: particle snapshots, body frames and body shapes, as Foxglove schema
//! types in their protobuf encoding (Foxglove shows them in its 3D panel; Rerun converts the
//! protobuf forms, not the JSON ones).
//!
//! | topic | type | when |
//! |---|---|---|
//! | `/scene/particles` | `foxglove.PointCloud` | every `snapshot_interval`: fluid and body particles |
//! | `/scene/walls` | `foxglove.PointCloud` | once at t = 0: tank wall particles (they do not move) |
//! | `/bodies/<name>/frame` | `foxglove.FrameTransform` | with each body state: `world` → `<name>` |
//! | `/bodies/<name>/shape` | `foxglove.SceneUpdate` | once at t = 0: the body's surface in its own frame |
//! | `/bodies/<name>/pressure_cloud` | `foxglove.PointCloud` | 3D, every `pressure_interval`: the surface pressure points ([`pressure_cloud`]) |
//!
//! Each point carries `x, y, z` (m, float32; z = 0 in 2D), `pressure` (Pa), `speed` (m/s),
//! `density` (kg/m³), all float32, and `kind` (uint16: [`KIND_FLUID`], [`KIND_WALL`], or
//! [`KIND_BODY`] + body index). Decimation keeps particles by creation index (`id % n == 0`),
//! so the same particles appear in every frame.

use crate::error::Error;
use crate::io::record::{foxglove_channel, sec_nsec, Recorder};
use crate::sph::math::{to3, Real};
use crate::sph::particles::Kind;
use crate::sph::rigid::{BodyState, Surface};
use crate::sph::simulation::Simulation;
use foxglove::schemas::{
    line_primitive, packed_element_field::NumericType, Color, FrameTransform, LinePrimitive,
    PackedElementField, Point3, PointCloud, Pose, Quaternion, SceneEntity, SceneUpdate, Timestamp,
    TriangleListPrimitive, Vector3,
};
use foxglove::Encode;

/// `kind` of a fluid particle.
pub const KIND_FLUID: u16 = 0;
/// `kind` of a tank wall particle.
pub const KIND_WALL: u16 = 1;
/// `kind` of a particle of body k is `KIND_BODY + k`.
pub const KIND_BODY: u16 = 2;

/// Bytes per point: x, y, z, pressure, speed, density as float32, then kind as uint16.
const STRIDE: usize = 6 * 4 + 2;

fn kind_code(k: Kind) -> u16 {
    match k {
        Kind::Fluid => KIND_FLUID,
        Kind::Wall => KIND_WALL,
        Kind::Body(b) => KIND_BODY + b,
    }
}

fn stamp(time: Real) -> Option<Timestamp> {
    let (sec, nsec) = sec_nsec(time);
    Some(Timestamp::new(sec, nsec))
}

fn fields() -> Vec<PackedElementField> {
    let f = |name: &str, offset: usize, t: NumericType| PackedElementField {
        name: name.into(),
        offset: offset as u32,
        r#type: t as i32,
    };
    vec![
        f("x", 0, NumericType::Float32),
        f("y", 4, NumericType::Float32),
        f("z", 8, NumericType::Float32),
        f("pressure", 12, NumericType::Float32),
        f("speed", 16, NumericType::Float32),
        f("density", 20, NumericType::Float32),
        f("kind", 24, NumericType::Uint16),
    ]
}

/// The scene channels of one run and the buffers its snapshots reuse.
pub struct SceneRecorder {
    particles: u16,
    walls: u16,
    frames: Vec<u16>,
    shapes: Vec<(u16, Vec<u8>)>,
    names: Vec<String>,
    decimation: u32,
    data: Vec<u8>,
    /// The ids of the points in `data` (for a decomposed run's merge).
    ids: Vec<u32>,
    message: Vec<u8>,
}

/// Gathers a decomposed run's point records (`data`, `stride` bytes a point, and their ids)
/// from every rank into `data` in the order of the ids.
pub type Merge<'a> = dyn FnMut(&mut Vec<u8>, &mut Vec<u32>, usize) + 'a;

impl SceneRecorder {
    /// Registers the scene topics; `decimation` keeps every n-th particle.
    pub fn new<const D: usize>(
        recorder: &mut dyn Recorder,
        bodies: &[BodyState],
        decimation: u32,
    ) -> Result<Self, Error> {
        let particles = foxglove_channel::<PointCloud>(recorder, "/scene/particles")?;
        let walls = foxglove_channel::<PointCloud>(recorder, "/scene/walls")?;
        let mut frames = Vec::new();
        let mut shapes = Vec::new();
        for b in bodies {
            frames.push(foxglove_channel::<FrameTransform>(
                recorder,
                &format!("/bodies/{}/frame", b.name),
            )?);
            let channel =
                foxglove_channel::<SceneUpdate>(recorder, &format!("/bodies/{}/shape", b.name))?;
            let update = shape_update(&b.name, &b.surface, D);
            shapes.push((channel, encode(&update)));
        }
        Ok(Self {
            particles,
            walls,
            frames,
            shapes,
            names: bodies.iter().map(|b| b.name.clone()).collect(),
            decimation: decimation.max(1),
            data: Vec::new(),
            ids: Vec::new(),
            message: Vec::new(),
        })
    }

    /// Writes what does not change: the wall particles and the body shapes (at t = 0).
    pub fn write_static<const D: usize>(
        &mut self,
        recorder: &mut dyn Recorder,
        sim: &Simulation<D>,
        merge: Option<&mut Merge<'_>>,
    ) -> Result<(), Error> {
        self.cloud(sim, |k| k == Kind::Wall, merge);
        recorder.message(self.walls, 0.0, &self.message)?;
        for (channel, data) in &self.shapes {
            recorder.message(*channel, 0.0, data)?;
        }
        Ok(())
    }

    /// Writes a snapshot of the fluid and body particles at the simulation's time.
    pub fn snapshot<const D: usize>(
        &mut self,
        recorder: &mut dyn Recorder,
        sim: &Simulation<D>,
        merge: Option<&mut Merge<'_>>,
    ) -> Result<(), Error> {
        self.cloud(sim, |k| k != Kind::Wall, merge);
        recorder.message(self.particles, sim.time, &self.message)
    }

    /// Writes each body's frame (world → body) at the simulation's time.
    pub fn frames<const D: usize>(
        &mut self,
        recorder: &mut dyn Recorder,
        sim: &Simulation<D>,
    ) -> Result<(), Error> {
        for ((b, &channel), name) in sim.bodies.iter().zip(&self.frames).zip(&self.names) {
            let q = b.pose.rotation.quaternion();
            let o = b.pose.origin;
            let tf = FrameTransform {
                timestamp: stamp(sim.time),
                parent_frame_id: "world".into(),
                child_frame_id: name.clone(),
                translation: Some(Vector3 {
                    x: o.x,
                    y: o.y,
                    z: o.z,
                }),
                rotation: Some(Quaternion {
                    x: q.i,
                    y: q.j,
                    z: q.k,
                    w: q.w,
                }),
            };
            self.message.clear();
            tf.encode(&mut self.message).expect("Vec grows");
            recorder.message(channel, sim.time, &self.message)?;
        }
        Ok(())
    }

    /// Packs the particles `keep` selects (and decimation keeps) into `self.message`.
    /// In a decomposed run (`merge` given) every rank packs its own particles and `merge`
    /// gathers them all, in the order of their ids, whatever the number of ranks.
    fn cloud<const D: usize>(
        &mut self,
        sim: &Simulation<D>,
        keep: impl Fn(Kind) -> bool,
        merge: Option<&mut Merge<'_>>,
    ) {
        let p = &sim.particles;
        let press = sim.pressure();
        self.data.clear();
        self.ids.clear();
        for i in 0..p.len() {
            if !keep(p.kind[i]) || !p.id[i].is_multiple_of(self.decimation) || sim.is_ghost(i) {
                continue;
            }
            self.ids.push(p.id[i]);
            let r = to3(&p.pos[i]);
            let values = [
                r[0],
                r[1],
                r[2],
                press.get(i).copied().unwrap_or(0.0),
                p.vel[i].norm(),
                p.rho[i],
            ];
            for v in values {
                self.data.extend_from_slice(&(v as f32).to_le_bytes());
            }
            self.data
                .extend_from_slice(&kind_code(p.kind[i]).to_le_bytes());
        }
        if let Some(merge) = merge {
            merge(&mut self.data, &mut self.ids, STRIDE);
        }
        let cloud = PointCloud {
            timestamp: stamp(sim.time),
            frame_id: "world".into(),
            pose: Some(identity()),
            point_stride: STRIDE as u32,
            fields: fields(),
            data: bytes::Bytes::copy_from_slice(&self.data),
        };
        self.message.clear();
        cloud.encode(&mut self.message).expect("Vec grows");
    }
}

/// The `/bodies/<name>/pressure_cloud` message (3D): the body-surface points of one pressure
/// sample as a `foxglove.PointCloud` in the world frame, `x, y, z, pressure, load` (float32)
/// and `wet` (uint8), for colouring the surface by pressure or load in the 3D panel.
pub fn pressure_cloud(
    time: Real,
    points: &[crate::sph::probes::SurfacePoint],
    data: &mut Vec<u8>,
    out: &mut Vec<u8>,
) {
    data.clear();
    for p in points {
        for v in [p.position.x, p.position.y, p.position.z, p.pressure, p.load] {
            data.extend_from_slice(&(v as f32).to_le_bytes());
        }
        data.push(p.wet as u8);
    }
    let f = |name: &str, offset: u32, t: NumericType| PackedElementField {
        name: name.into(),
        offset,
        r#type: t as i32,
    };
    let cloud = PointCloud {
        timestamp: stamp(time),
        frame_id: "world".into(),
        pose: Some(identity()),
        point_stride: 21,
        fields: vec![
            f("x", 0, NumericType::Float32),
            f("y", 4, NumericType::Float32),
            f("z", 8, NumericType::Float32),
            f("pressure", 12, NumericType::Float32),
            f("load", 16, NumericType::Float32),
            f("wet", 20, NumericType::Uint8),
        ],
        data: bytes::Bytes::copy_from_slice(data),
    };
    out.clear();
    cloud.encode(out).expect("Vec grows");
}

fn identity() -> Pose {
    Pose {
        position: Some(Vector3 {
            x: 0.0,
            y: 0.0,
            z: 0.0,
        }),
        orientation: Some(Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }),
    }
}

fn encode(m: &impl Encode) -> Vec<u8> {
    let mut v = Vec::new();
    m.encode(&mut v).expect("Vec grows");
    v
}

/// The body's surface in its own frame: in 3D its triangles; in 2D the outline of the section
/// z = 0 (a line loop) and its filled polygon (a `polygon` body's own outline and cap
/// triangles; other sections are convex: a fan).
fn shape_update(name: &str, surface: &Surface, dim: usize) -> SceneUpdate {
    let (vertices, indices) = (&surface.vertices, &surface.triangles);
    let color = Some(Color {
        r: 0.85,
        g: 0.45,
        b: 0.15,
        a: 0.6,
    });
    let point = |v: &nalgebra::Vector3<Real>| Point3 {
        x: v.x,
        y: v.y,
        z: v.z,
    };
    let mut entity = SceneEntity {
        frame_id: name.into(),
        id: name.into(),
        frame_locked: true,
        ..Default::default()
    };
    if dim == 3 {
        entity.triangles.push(TriangleListPrimitive {
            pose: Some(identity()),
            points: indices
                .iter()
                .flat_map(|t| t.iter().map(|&i| point(&vertices[i as usize])))
                .collect(),
            color,
            ..Default::default()
        });
    } else {
        // A polygon's own outline, filled by its prism's top cap; a convex section's outline
        // from the vertices, filled by a fan.
        let outline = if surface.section.is_empty() {
            section_outline(vertices)
        } else {
            surface.section.clone()
        };
        if outline.len() >= 3 {
            let c = outline.iter().sum::<nalgebra::Vector3<Real>>() / outline.len() as Real;
            let n = outline.len();
            let flat = |v: &nalgebra::Vector3<Real>| Point3 {
                x: v.x,
                y: v.y,
                z: 0.0,
            };
            let points = if surface.section.is_empty() {
                (0..n)
                    .flat_map(|k| [point(&c), point(&outline[k]), point(&outline[(k + 1) % n])])
                    .collect()
            } else {
                indices
                    .iter()
                    .filter(|t| t.iter().all(|&i| vertices[i as usize].z > 0.0))
                    .flat_map(|t| t.iter().map(|&i| flat(&vertices[i as usize])))
                    .collect()
            };
            entity.triangles.push(TriangleListPrimitive {
                pose: Some(identity()),
                points,
                color,
                ..Default::default()
            });
            entity.lines.push(LinePrimitive {
                r#type: line_primitive::Type::LineLoop as i32,
                pose: Some(identity()),
                thickness: 2.0,
                scale_invariant: true,
                points: outline.iter().map(point).collect(),
                color: Some(Color {
                    r: 0.1,
                    g: 0.1,
                    b: 0.1,
                    a: 1.0,
                }),
                ..Default::default()
            });
        }
    }
    SceneUpdate {
        entities: vec![entity],
        ..Default::default()
    }
}

/// Convex outline (counter-clockwise, z = 0) of an extruded section's vertices projected onto
/// z = 0 (Andrew's monotone chain).
fn section_outline(vertices: &[nalgebra::Vector3<Real>]) -> Vec<nalgebra::Vector3<Real>> {
    let mut pts: Vec<(Real, Real)> = vertices.iter().map(|v| (v.x, v.y)).collect();
    pts.sort_by(|a, b| a.partial_cmp(b).expect("finite vertices"));
    pts.dedup_by(|a, b| (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12);
    if pts.len() < 3 {
        return Vec::new();
    }
    let cross = |o: (Real, Real), a: (Real, Real), b: (Real, Real)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let mut hull: Vec<(Real, Real)> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(Real, Real)>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull.into_iter()
        .map(|(x, y)| nalgebra::Vector3::new(x, y, 0.0))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outline_of_a_square_prism_is_its_four_corners() {
        let mut v = Vec::new();
        for z in [-0.5, 0.5] {
            for (x, y) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (0.5, 0.5)] {
                v.push(nalgebra::Vector3::new(x, y, z));
            }
        }
        let o = section_outline(&v);
        assert_eq!(o.len(), 4, "{o:?}");
        // Counter-clockwise: positive shoelace area 1.
        let area: Real = (0..4)
            .map(|k| o[k].x * o[(k + 1) % 4].y - o[(k + 1) % 4].x * o[k].y)
            .sum::<Real>()
            * 0.5;
        assert!((area - 1.0).abs() < 1e-12, "{area}");
    }

    #[test]
    fn point_layout_matches_its_fields() {
        let f = fields();
        let last = f.last().unwrap();
        assert_eq!(last.offset as usize + 2, STRIDE);
        assert_eq!(f.len(), 7);
    }
}
