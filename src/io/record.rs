//! Recording: JSON history topics and run metadata in an MCAP file (zstd chunks).
//!
//! Histories are JSON messages with a `jsonschema` schema, `log_time` = simulated time in ns,
//! so Foxglove's Plot panel reads fields such as `/probes/<name>.pressure` directly.
//! Chunks are closed at least every [`FLUSH_EVERY`] of wall time, so a killed process leaves
//! every earlier chunk readable; an orderly stop writes the summary section too.

use crate::error::Error;
use crate::sph::math::Real;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Wall-clock interval after which the open chunk is closed and flushed to disk.
pub const FLUSH_EVERY: Duration = Duration::from_secs(2);

/// Where records go. [`McapRecorder`] writes a file; [`NullRecorder`] drops everything (tests).
pub trait Recorder: Send {
    /// Registers a topic with its schema (`schema_encoding` "jsonschema" or "protobuf", the
    /// schema's bytes) and message encoding ("json" or "protobuf"); returns its channel id.
    fn channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema_encoding: &str,
        schema_data: &[u8],
        message_encoding: &str,
    ) -> Result<u16, Error>;
    /// Registers a JSON topic with a JSON Schema; returns its channel id.
    fn json_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema: &Value,
    ) -> Result<u16, Error> {
        let data = serde_json::to_vec(schema).expect("schema serialises");
        self.channel(topic, schema_name, "jsonschema", &data, "json")
    }
    /// Writes one message (JSON or protobuf bytes) at simulated time `time` (s).
    fn message(&mut self, channel: u16, time: Real, data: &[u8]) -> Result<(), Error>;
    /// Stores a named string map (run summary, parameters).
    fn metadata(&mut self, name: &str, entries: BTreeMap<String, String>) -> Result<(), Error>;
    /// Stores a file, such as the case JSON.
    fn attach(&mut self, name: &str, media_type: &str, data: &[u8]) -> Result<(), Error>;
    /// Closes the current chunk if it is older than [`FLUSH_EVERY`].
    fn maybe_flush(&mut self) -> Result<(), Error>;
    /// Writes the summary section and closes the file.
    fn finish(&mut self) -> Result<(), Error>;
}

/// Registers a topic carrying the Foxglove schema type `T` in its protobuf encoding (the form
/// both Foxglove and Rerun recognise).
pub fn foxglove_channel<T: foxglove::Encode>(
    recorder: &mut dyn Recorder,
    topic: &str,
) -> Result<u16, Error> {
    let schema = T::get_schema().expect("foxglove types carry their schema");
    recorder.channel(
        topic,
        &schema.name,
        &schema.encoding,
        &schema.data,
        &T::get_message_encoding(),
    )
}

/// Records nothing.
#[derive(Debug, Default)]
pub struct NullRecorder {
    channels: u16,
}

impl Recorder for NullRecorder {
    fn channel(&mut self, _: &str, _: &str, _: &str, _: &[u8], _: &str) -> Result<u16, Error> {
        self.channels += 1;
        Ok(self.channels)
    }
    fn message(&mut self, _: u16, _: Real, _: &[u8]) -> Result<(), Error> {
        Ok(())
    }
    fn metadata(&mut self, _: &str, _: BTreeMap<String, String>) -> Result<(), Error> {
        Ok(())
    }
    fn attach(&mut self, _: &str, _: &str, _: &[u8]) -> Result<(), Error> {
        Ok(())
    }
    fn maybe_flush(&mut self) -> Result<(), Error> {
        Ok(())
    }
    fn finish(&mut self) -> Result<(), Error> {
        Ok(())
    }
}

/// An MCAP file being written.
pub struct McapRecorder {
    path: PathBuf,
    writer: Option<mcap::Writer<BufWriter<File>>>,
    sequence: u32,
    last_flush: Instant,
}

impl McapRecorder {
    pub fn create(path: &Path) -> Result<Self, Error> {
        let file = File::create(path).map_err(|e| Error::Io {
            context: format!("creating {}", path.display()),
            io: e,
        })?;
        let writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .library(concat!("splashdown ", env!("CARGO_PKG_VERSION")))
            .chunk_size(Some(1 << 20))
            // zstd level 1 (fast) rather than the default 3: the 2D dam break's whole run
            // 9.65 -> 9.0 s (two pairs), for a recording 2.4 % larger (64.8 -> 66.3 MB);
            // particle positions as f32 compress little at any level.
            .compression_level(1)
            .create(BufWriter::new(file))
            .map_err(|e| record_err(path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            writer: Some(writer),
            sequence: 0,
            last_flush: Instant::now(),
        })
    }

    fn writer(&mut self) -> Result<&mut mcap::Writer<BufWriter<File>>, Error> {
        let path = self.path.clone();
        self.writer.as_mut().ok_or_else(|| Error::Record {
            context: path.display().to_string(),
            message: "already finished".into(),
        })
    }
}

fn record_err(path: &Path, e: mcap::McapError) -> Error {
    Error::Record {
        context: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Simulated time in nanoseconds (log_time).
pub fn time_ns(t: Real) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

/// `{sec, nsec}` of a simulated time, as Foxglove's `timestamp` fields.
pub fn timestamp(t: Real) -> Value {
    let (sec, nsec) = sec_nsec(t);
    json!({ "sec": sec, "nsec": nsec })
}

/// Whole seconds and nanoseconds of a simulated time, as every timestamp field carries them.
pub fn sec_nsec(t: Real) -> (u32, u32) {
    let ns = time_ns(t);
    ((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

impl Recorder for McapRecorder {
    fn channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema_encoding: &str,
        schema_data: &[u8],
        message_encoding: &str,
    ) -> Result<u16, Error> {
        let path = self.path.clone();
        let w = self.writer()?;
        let sid = w
            .add_schema(schema_name, schema_encoding, schema_data)
            .map_err(|e| record_err(&path, e))?;
        w.add_channel(sid, topic, message_encoding, &BTreeMap::new())
            .map_err(|e| record_err(&path, e))
    }

    fn message(&mut self, channel: u16, time: Real, data: &[u8]) -> Result<(), Error> {
        let path = self.path.clone();
        self.sequence = self.sequence.wrapping_add(1);
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.sequence,
            log_time: time_ns(time),
            publish_time: time_ns(time),
        };
        self.writer()?
            .write_to_known_channel(&header, data)
            .map_err(|e| record_err(&path, e))
    }

    fn metadata(&mut self, name: &str, entries: BTreeMap<String, String>) -> Result<(), Error> {
        let path = self.path.clone();
        let m = mcap::records::Metadata {
            name: name.to_string(),
            metadata: entries,
        };
        self.writer()?
            .write_metadata(&m)
            .map_err(|e| record_err(&path, e))
    }

    fn attach(&mut self, name: &str, media_type: &str, data: &[u8]) -> Result<(), Error> {
        let path = self.path.clone();
        let a = mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: name.to_string(),
            media_type: media_type.to_string(),
            data: std::borrow::Cow::Borrowed(data),
        };
        self.writer()?.attach(&a).map_err(|e| record_err(&path, e))
    }

    fn maybe_flush(&mut self) -> Result<(), Error> {
        if self.last_flush.elapsed() >= FLUSH_EVERY {
            let path = self.path.clone();
            self.writer()?.flush().map_err(|e| record_err(&path, e))?;
            self.last_flush = Instant::now();
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), Error> {
        let path = self.path.clone();
        if let Some(mut w) = self.writer.take() {
            w.finish().map_err(|e| record_err(&path, e))?;
        }
        Ok(())
    }
}

impl Drop for McapRecorder {
    fn drop(&mut self) {
        // A recorder dropped on an error path still closes its file properly.
        let _ = self.finish();
    }
}

/// JSON Schema of a 3-vector {x, y, z}.
pub fn vector3_schema() -> Value {
    json!({
        "type": "object",
        "properties": { "x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"} },
        "required": ["x", "y", "z"]
    })
}

/// JSON Schema of a Foxglove-style timestamp {sec, nsec}.
pub fn timestamp_schema() -> Value {
    json!({
        "type": "object",
        "properties": { "sec": {"type": "integer", "minimum": 0}, "nsec": {"type": "integer", "minimum": 0} },
        "required": ["sec", "nsec"]
    })
}

/// Schema of `/probes/<name>` messages.
pub fn probe_schema() -> Value {
    json!({
        "title": "splashdown.ProbeSample",
        "type": "object",
        "properties": {
            "timestamp": timestamp_schema(),
            "time": {"type": "number", "description": "simulated time (s)"},
            "pressure": {"type": "number", "description": "kernel-interpolated pressure (Pa); 0 when dry"},
            "wet": {"type": "boolean", "description": "whether any fluid particle is within the kernel support"},
            "position": vector3_schema()
        },
        "required": ["timestamp", "time", "pressure", "position"]
    })
}

/// One probe message.
pub fn probe_message(time: Real, pressure: Option<Real>, position: [Real; 3]) -> Vec<u8> {
    serde_json::to_vec(&json!({
        "timestamp": timestamp(time),
        "time": time,
        "pressure": pressure.unwrap_or(0.0),
        "wet": pressure.is_some(),
        "position": {"x": position[0], "y": position[1], "z": position[2]},
    }))
    .expect("probe message serialises")
}

/// Schema of `/bodies/<name>/wrench` messages.
pub fn wrench_schema() -> Value {
    json!({
        "title": "splashdown.BodyWrench",
        "type": "object",
        "properties": {
            "timestamp": timestamp_schema(),
            "time": {"type": "number", "description": "simulated time (s)"},
            "force": vector3_schema(),
            "torque": vector3_schema(),
            "force_pressure": vector3_schema(),
            "force_viscous": vector3_schema()
        },
        "description": "hydrodynamic force (N; N per metre of span in 2D, gravity excluded) and its torque about the centre of mass (N m); force_viscous is the part of the force from the artificial viscosity's pair terms, force_pressure the rest (force = force_pressure + force_viscous)",
        "required": ["timestamp", "time", "force", "torque"]
    })
}

/// Schema of `/bodies/<name>/state` messages.
pub fn state_schema() -> Value {
    json!({
        "title": "splashdown.BodyState",
        "type": "object",
        "properties": {
            "timestamp": timestamp_schema(),
            "time": {"type": "number", "description": "simulated time (s)"},
            "position": vector3_schema(),
            "orientation": {
                "type": "object",
                "properties": { "x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}, "w": {"type": "number"} },
                "required": ["x", "y", "z", "w"]
            },
            "linear_velocity": vector3_schema(),
            "angular_velocity": vector3_schema()
        },
        "description": "position of the body frame's origin (m), orientation quaternion, velocity of the centre of mass (m/s), angular velocity (rad/s)",
        "required": ["timestamp", "time", "position", "orientation", "linear_velocity", "angular_velocity"]
    })
}

fn xyz(v: &nalgebra::Vector3<Real>) -> Value {
    json!({"x": v.x, "y": v.y, "z": v.z})
}

/// One wrench message.
pub fn wrench_message(time: Real, b: &crate::sph::rigid::BodyState) -> Vec<u8> {
    force_torque_message(time, &b.force, &b.torque, b.force_viscous.as_ref())
}

/// One wrench message from a force, its torque and the force's viscous part (a body's, or a
/// section's: `/bodies/<body>/sections/<section>/wrench`, the same schema).
pub fn force_torque_message(
    time: Real,
    force: &nalgebra::Vector3<Real>,
    torque: &nalgebra::Vector3<Real>,
    viscous: Option<&nalgebra::Vector3<Real>>,
) -> Vec<u8> {
    let mut m = json!({
        "timestamp": timestamp(time), "time": time, "force": xyz(force), "torque": xyz(torque),
    });
    if let Some(v) = viscous {
        m["force_pressure"] = xyz(&(force - v));
        m["force_viscous"] = xyz(v);
    }
    serde_json::to_vec(&m).expect("wrench serialises")
}

/// One state message.
pub fn state_message(time: Real, b: &crate::sph::rigid::BodyState) -> Vec<u8> {
    let q = b.pose.rotation.quaternion();
    serde_json::to_vec(&json!({
        "timestamp": timestamp(time), "time": time,
        "position": xyz(&b.pose.origin),
        "orientation": {"x": q.i, "y": q.j, "z": q.k, "w": q.w},
        "linear_velocity": xyz(&b.pose.linvel),
        "angular_velocity": xyz(&b.pose.angvel),
    }))
    .expect("state serialises")
}

/// Schema of the `/energy` topic.
pub fn energy_schema() -> Value {
    json!({
        "title": "splashdown.Energy",
        "type": "object",
        "properties": {
            "timestamp": timestamp_schema(),
            "time": {"type": "number", "description": "simulated time (s)"},
            "fluid_kinetic": {"type": "number"},
            "fluid_potential": {"type": "number"},
            "fluid_elastic": {"type": "number"},
            "bodies": {"type": "object", "additionalProperties": {
                "type": "object",
                "properties": {
                    "kinetic": {"type": "number"},
                    "potential": {"type": "number"},
                    "work_on_fluid": {"type": "number"}
                }
            }},
            "total": {"type": "number"}
        },
        "description": "energy of the whole scene (J; J/m in 2D): the fluid's kinetic, potential (zero at the origin) and Tait compression energy; each body's kinetic and potential energy and the work it has done on the fluid (prescribed and external bodies); total = fluid + free bodies - work of prescribed bodies, which only falls with fixed walls (sph::energy)",
        "required": ["timestamp", "time", "fluid_kinetic", "fluid_potential", "fluid_elastic", "bodies", "total"]
    })
}

/// One `/energy` message.
pub fn energy_message(time: Real, e: &crate::sph::energy::EnergyBudget) -> Vec<u8> {
    let bodies: serde_json::Map<String, Value> = e
        .bodies
        .iter()
        .map(|b| {
            (
                b.name.clone(),
                json!({"kinetic": b.kinetic, "potential": b.potential, "work_on_fluid": b.work_on_fluid}),
            )
        })
        .collect();
    serde_json::to_vec(&json!({
        "timestamp": timestamp(time), "time": time,
        "fluid_kinetic": e.fluid.kinetic,
        "fluid_potential": e.fluid.potential,
        "fluid_elastic": e.fluid.elastic,
        "bodies": bodies,
        "total": e.total(),
    }))
    .expect("energy serialises")
}

/// Schema of `/bodies/<name>/pressure` messages.
pub fn surface_pressure_schema() -> Value {
    json!({
        "title": "splashdown.SurfacePressure",
        "type": "object",
        "properties": {
            "timestamp": timestamp_schema(),
            "time": {"type": "number", "description": "simulated time (s)"},
            "points": {"type": "array", "items": {
                "type": "object",
                "properties": {
                    "s": {"type": "number", "description": "2D: signed arc length from the keel, positive towards +x (m); 3D: distance from the body origin (m)"},
                    "position": vector3_schema(),
                    "normal": vector3_schema(),
                    "pressure": {"type": "number", "description": "pressure of the fluid at the surface (Pa), 0 where dry"},
                    "load": {"type": "number", "description": "normal traction the fluid exerts on the body here (Pa): the pair loop's force on the body's particles spread over the surface; integrates to the body's normal force"},
                    "wet": {"type": "boolean"}
                },
                "required": ["s", "position", "normal", "pressure", "load", "wet"]
            }}
        },
        "description": "pressure along the body surface, one point per first-layer boundary particle: `pressure` read from the fluid one particle spacing outside and carried to the surface along the hydrostatic and body-acceleration gradient (sph::probes::surface_pressure); `load` the normal traction the body receives, its particles' pair-loop forces spread over the surface (sph::probes::surface_loads)",
        "required": ["timestamp", "time", "points"]
    })
}

/// One `/bodies/<name>/pressure` message, written into `out` (reused between samples).
pub fn surface_pressure_message(
    time: Real,
    points: &[crate::sph::probes::SurfacePoint],
    out: &mut Vec<u8>,
) {
    use std::io::Write;
    out.clear();
    let (sec, nsec) = sec_nsec(time);
    // Written by hand: a sample holds hundreds of points and the topic is sampled often.
    let _ = write!(
        out,
        r#"{{"timestamp":{{"sec":{sec},"nsec":{nsec}}},"time":{},"points":["#,
        json_number(time)
    );
    for (i, p) in points.iter().enumerate() {
        let _ = write!(
            out,
            r#"{}{{"s":{},"position":{{"x":{},"y":{},"z":{}}},"normal":{{"x":{},"y":{},"z":{}}},"pressure":{},"load":{},"wet":{}}}"#,
            if i == 0 { "" } else { "," },
            json_number(p.s),
            json_number(p.position.x),
            json_number(p.position.y),
            json_number(p.position.z),
            json_number(p.normal.x),
            json_number(p.normal.y),
            json_number(p.normal.z),
            json_number(p.pressure),
            json_number(p.load),
            p.wet
        );
    }
    out.extend_from_slice(b"]}");
}

/// A finite number as JSON (shortest round-trip form); a non-finite one, which JSON cannot hold,
/// as null.
fn json_number(x: Real) -> String {
    if x.is_finite() {
        serde_json::Number::from_f64(x)
            .map(|n| n.to_string())
            .unwrap_or_else(|| "null".into())
    } else {
        "null".into()
    }
}
