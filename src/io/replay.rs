//! Reading a recording back: the JSON history topics, metadata and attachments of an MCAP file,
//! also from a file whose writer was killed (no summary, a torn last chunk): reading goes
//! through the records in order and keeps every complete chunk before the damage.

use crate::error::Error;
use crate::sph::math::Real;
use mcap::records::Record;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One history topic: its schema name and its messages (simulated time in s, decoded JSON).
#[derive(Debug, Clone)]
pub struct History {
    pub topic: String,
    pub schema: String,
    pub messages: Vec<(Real, Value)>,
}

/// What a recording holds, as far as it could be read.
#[derive(Debug, Clone, Default)]
pub struct Recording {
    pub path: PathBuf,
    /// JSON topics, in the order their channels were registered.
    pub histories: Vec<History>,
    /// Message counts of every topic (JSON and protobuf).
    pub counts: BTreeMap<String, usize>,
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    pub attachments: BTreeMap<String, Vec<u8>>,
    /// Why reading stopped early (a killed writer), or None for a complete file.
    pub damage: Option<String>,
}

impl Recording {
    /// Reads `path`; only a file that is not MCAP at all, or unreadable, is an error.
    pub fn read(path: &Path) -> Result<Self, Error> {
        let bytes = std::fs::read(path).map_err(|e| Error::Io {
            context: format!("reading {}", path.display()),
            io: e,
        })?;
        let bad = |message: String| Error::Record {
            context: path.display().to_string(),
            message,
        };
        if bytes.len() < 8 || &bytes[..8] != mcap::MAGIC {
            return Err(bad("not an MCAP file (no MCAP magic at its start)".into()));
        }
        let options = mcap::read::Options::IgnoreEndMagic | mcap::read::Options::ValidateChunkCrcs;
        let reader = mcap::read::ChunkFlattener::new_with_options(&bytes, options)
            .map_err(|e| bad(e.to_string()))?;
        let mut out = Recording {
            path: path.to_path_buf(),
            ..Default::default()
        };
        let mut schemas: BTreeMap<u16, (String, String)> = BTreeMap::new();
        // channel id -> (topic, index into histories for JSON topics)
        let mut channels: BTreeMap<u16, (String, Option<usize>)> = BTreeMap::new();
        // A chunk is decompressed (and its CRC checked) only once all its bytes are there, so
        // a torn last chunk yields an error before any of its messages.
        let mut complete = true;
        for record in reader {
            let record = match record {
                Ok(r) => r,
                Err(e) => {
                    out.damage = Some(e.to_string());
                    complete = false;
                    break;
                }
            };
            match record {
                Record::Schema { header, .. } => {
                    schemas.insert(header.id, (header.name, header.encoding));
                }
                // The summary section repeats schema and channel records.
                Record::Channel(c) if channels.contains_key(&c.id) => {}
                Record::Channel(c) => {
                    let schema = schemas
                        .get(&c.schema_id)
                        .map(|s| s.0.clone())
                        .unwrap_or_default();
                    let index = (c.message_encoding == "json").then(|| {
                        out.histories.push(History {
                            topic: c.topic.clone(),
                            schema,
                            messages: Vec::new(),
                        });
                        out.histories.len() - 1
                    });
                    out.counts.entry(c.topic.clone()).or_insert(0);
                    channels.insert(c.id, (c.topic, index));
                }
                Record::Message { header, data } => {
                    let Some((topic, index)) = channels.get(&header.channel_id) else {
                        out.damage =
                            Some(format!("message on unknown channel {}", header.channel_id));
                        break;
                    };
                    *out.counts.entry(topic.clone()).or_insert(0) += 1;
                    if let Some(k) = *index {
                        let value: Value = serde_json::from_slice(&data)
                            .map_err(|e| bad(format!("message on {topic} is not JSON: {e}")))?;
                        out.histories[k]
                            .messages
                            .push((header.log_time as Real * 1e-9, value));
                    }
                }
                Record::Metadata(m) => {
                    out.metadata.insert(m.name, m.metadata);
                }
                Record::Attachment { header, data, .. } => {
                    out.attachments.insert(header.name, data.into_owned());
                }
                _ => {}
            }
        }
        if complete && !out.metadata.contains_key("splashdown.summary") {
            out.damage = Some("no summary metadata: the run did not finish".into());
        }
        Ok(out)
    }

    /// The history on `topic`, if recorded.
    pub fn history(&self, topic: &str) -> Option<&History> {
        self.histories.iter().find(|h| h.topic == topic)
    }

    /// The case the run was made from (its `case.json` attachment).
    pub fn case_json(&self) -> Option<&str> {
        self.attachments
            .get("case.json")
            .and_then(|b| std::str::from_utf8(b).ok())
    }

    /// The recorded case, parsed.
    pub fn case(&self) -> Result<crate::config::Case, Error> {
        let text = self.case_json().ok_or_else(|| Error::Record {
            context: self.path.display().to_string(),
            message: "no case.json attachment".into(),
        })?;
        let dir = self
            .metadata
            .get("splashdown.case")
            .and_then(|m| m.get("case_dir"))
            .map_or_else(|| std::path::PathBuf::from("."), std::path::PathBuf::from);
        crate::config::Case::from_json_in(text, &dir).map_err(|source| Error::Case {
            file: self.path.join("case.json"),
            source,
        })
    }
}

/// A numeric field of a JSON message by dotted path (`force.y`).
pub fn field(value: &Value, path: &str) -> Option<Real> {
    path.split('.')
        .try_fold(value, |v, k| v.get(k))
        .and_then(Value::as_f64)
}

impl History {
    /// Whether any message has the top-level field `name` (a field newer recordings add).
    pub fn has_field(&self, name: &str) -> bool {
        self.messages.iter().any(|(_, v)| v.get(name).is_some())
    }

    /// (time, value) of one numeric field of every message that has it.
    pub fn series(&self, path: &str) -> Vec<(Real, Real)> {
        self.messages
            .iter()
            .filter_map(|(t, v)| field(v, path).map(|x| (*t, x)))
            .collect()
    }
}
