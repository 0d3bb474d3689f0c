//! CSV export of a recording's history topics: one file per topic, one row per message, a
//! header naming each column with its unit (`force.y [N/m]`).

use crate::error::Error;
use crate::io::replay::{History, Recording};
use serde_json::Value;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Unit of a history column, from the topic's schema and the run's dimension.
pub fn unit(schema: &str, column: &str, dim: usize) -> &'static str {
    let per_span = dim == 2;
    let head = column.split('.').next().unwrap_or(column);
    match (schema, head) {
        (_, "time") => "s",
        ("splashdown.ProbeSample", "pressure") => "Pa",
        ("splashdown.ProbeSample", "wet") => "1 = wet",
        (_, "position") => "m",
        ("splashdown.BodyWrench", "force" | "force_pressure" | "force_viscous") if per_span => {
            "N/m"
        }
        ("splashdown.BodyWrench", "force" | "force_pressure" | "force_viscous") => "N",
        ("splashdown.BodyWrench", "torque") if per_span => "N m/m",
        ("splashdown.BodyWrench", "torque") => "N m",
        ("splashdown.BodyState", "orientation") => "quaternion",
        ("splashdown.BodyState", "linear_velocity") => "m/s",
        ("splashdown.BodyState", "angular_velocity") => "rad/s",
        ("splashdown.Energy", _) if per_span => "J/m",
        ("splashdown.Energy", _) => "J",
        _ => "-",
    }
}

/// Leaf fields of a message in document order, dotted, without `time` (the first column
/// already) and `timestamp` (which repeats it).
fn columns(v: &Value, prefix: &str, out: &mut Vec<String>) {
    if let Value::Object(m) = v {
        for (k, x) in m {
            if prefix.is_empty() && (k == "timestamp" || k == "time") {
                continue;
            }
            let name = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match x {
                Value::Object(_) => columns(x, &name, out),
                _ => out.push(name),
            }
        }
    }
}

fn cell(v: &Value, path: &str) -> String {
    match path.split('.').try_fold(v, |v, k| v.get(k)) {
        Some(Value::Number(n)) => n.to_string(),
        Some(Value::Bool(b)) => (*b as u8).to_string(),
        Some(Value::String(s)) => s.clone(),
        _ => String::new(),
    }
}

/// File name for a topic: `/bodies/wedge/wrench` → `bodies_wedge_wrench.csv`.
pub fn file_name(topic: &str) -> String {
    let stem: String = topic
        .trim_start_matches('/')
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("{stem}.csv")
}

/// Writes one history as CSV.
pub fn write_history(h: &History, dim: usize, out: &mut impl Write) -> std::io::Result<()> {
    if h.schema == "splashdown.SurfacePressure" {
        return write_surface_pressure(h, out);
    }
    let mut cols = vec!["time".to_string()];
    if let Some((_, first)) = h.messages.first() {
        columns(first, "", &mut cols);
    }
    let header: Vec<String> = cols
        .iter()
        .map(|c| format!("{c} [{}]", unit(&h.schema, c, dim)))
        .collect();
    writeln!(out, "{}", header.join(","))?;
    for (t, v) in &h.messages {
        let row: Vec<String> = cols
            .iter()
            .map(|c| {
                if c == "time" && v.get("time").is_none() {
                    t.to_string()
                } else {
                    cell(v, c)
                }
            })
            .collect();
        writeln!(out, "{}", row.join(","))?;
    }
    Ok(())
}

/// Writes a body-surface pressure history as a long table, one row per point and sample:
/// time, s, position, normal, pressure, load, wet.
fn write_surface_pressure(h: &History, out: &mut impl Write) -> std::io::Result<()> {
    writeln!(
        out,
        "time [s],s [m],x [m],y [m],z [m],normal.x [-],normal.y [-],normal.z [-],pressure [Pa],load [Pa],wet [1 = wet]"
    )?;
    for (t, v) in &h.messages {
        let Some(points) = v.get("points").and_then(Value::as_array) else {
            continue;
        };
        for p in points {
            let row: Vec<String> = [
                "s",
                "position.x",
                "position.y",
                "position.z",
                "normal.x",
                "normal.y",
                "normal.z",
                "pressure",
                "load",
                "wet",
            ]
            .iter()
            .map(|c| cell(p, c))
            .collect();
            writeln!(out, "{t},{}", row.join(","))?;
        }
    }
    Ok(())
}

/// Exports every history topic of `rec` into `dir` (created if missing); returns the files
/// written with their row counts.
pub fn export_csv(rec: &Recording, dir: &Path) -> Result<Vec<(PathBuf, usize)>, Error> {
    std::fs::create_dir_all(dir).map_err(|e| Error::Io {
        context: format!("creating {}", dir.display()),
        io: e,
    })?;
    let dim = rec
        .metadata
        .get("splashdown.summary")
        .and_then(|m| m.get("dimension"))
        .and_then(|d| d.parse().ok())
        .or_else(|| rec.case().ok().map(|c| c.dim()))
        .unwrap_or(3);
    let mut written = Vec::new();
    for h in &rec.histories {
        let path = dir.join(file_name(&h.topic));
        let io = |e| Error::Io {
            context: format!("writing {}", path.display()),
            io: e,
        };
        let mut f = std::io::BufWriter::new(std::fs::File::create(&path).map_err(io)?);
        write_history(h, dim, &mut f).map_err(io)?;
        f.flush().map_err(io)?;
        written.push((path.clone(), h.messages.len()));
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn wrench_csv_has_units_and_one_row_per_message() {
        let h = History {
            topic: "/bodies/w/wrench".into(),
            schema: "splashdown.BodyWrench".into(),
            messages: vec![
                (
                    0.0,
                    json!({"timestamp": {"sec": 0, "nsec": 0}, "time": 0.0, "force": {"x": 1, "y": 2.5, "z": 0}, "torque": {"x": 0, "y": 0, "z": -1}}),
                ),
                (
                    0.1,
                    json!({"timestamp": {"sec": 0, "nsec": 1}, "time": 0.1, "force": {"x": 1, "y": 3.5, "z": 0}, "torque": {"x": 0, "y": 0, "z": -2}}),
                ),
            ],
        };
        let mut out = Vec::new();
        write_history(&h, 2, &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        assert!(lines[0].starts_with("time [s],"), "{}", lines[0]);
        assert!(lines[0].contains("force.y [N/m]"), "{}", lines[0]);
        assert!(lines[0].contains("torque.z [N m/m]"), "{}", lines[0]);
        assert!(!lines[0].contains("timestamp"));
        let col = lines[0]
            .split(',')
            .position(|c| c == "force.y [N/m]")
            .unwrap();
        assert_eq!(lines[2].split(',').nth(col), Some("3.5"));
    }

    #[test]
    fn surface_pressure_csv_is_a_long_table() {
        let point = |s: f64, p: f64| json!({"s": s, "position": {"x": s, "y": 0.5, "z": 0}, "normal": {"x": 0, "y": -1, "z": 0}, "pressure": p, "load": 0.5 * p, "wet": p > 0.0});
        let h = History {
            topic: "/bodies/w/pressure".into(),
            schema: "splashdown.SurfacePressure".into(),
            messages: vec![
                (
                    0.0,
                    json!({"time": 0.0, "points": [point(0.0, 10.0), point(0.01, 0.0)]}),
                ),
                (
                    0.1,
                    json!({"time": 0.1, "points": [point(0.0, 12.0), point(0.01, 3.0)]}),
                ),
            ],
        };
        let mut out = Vec::new();
        write_history(&h, 2, &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 5, "{text}");
        assert!(lines[0].starts_with("time [s],s [m],x [m]"), "{}", lines[0]);
        assert_eq!(lines[4], "0.1,0.01,0.01,0.5,0,0,-1,0,3.0,1.5,1");
        assert_eq!(lines[2], "0,0.01,0.01,0.5,0,0,-1,0,0.0,0.0,0");
    }

    #[test]
    fn topic_file_names_are_flat() {
        assert_eq!(file_name("/bodies/wedge/wrench"), "bodies_wedge_wrench.csv");
        assert_eq!(file_name("/probes/p 1"), "probes_p_1.csv");
    }
}
