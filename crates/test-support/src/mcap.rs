//! An MCAP file as cooparm writes it, read back and checked message by
//! message against its channel's JSON Schema.
//!
//! [`check`] (and [`check_each`], which also hands each message to the
//! caller) requires:
//!
//! - the file is complete (a footer) and every chunk's CRC holds;
//! - every channel has a `jsonschema` schema that compiles, and carries
//!   `json` messages;
//! - every message is JSON and valid against its channel's schema;
//! - log time equals publish time, and a message's own `timestamp`
//!   `{sec, nsec}`, where it has one, equals its log time.

use std::collections::hash_map::Entry;
use std::collections::{BTreeMap, HashMap};

use serde_json::Value;
use thiserror::Error;

/// Why a recording failed the check.
#[derive(Debug, Error)]
pub enum McapError {
    /// The mcap reader refused the file (magic, record, CRC).
    #[error("the file does not read as MCAP: {0}")]
    Unreadable(String),
    /// The summary's footer is missing: the file was not finished.
    #[error("no footer: the file is not complete")]
    Incomplete,
    /// A channel without a schema, or whose schema is not JSON Schema.
    #[error("{topic}: {reason}")]
    Schema {
        /// The channel's topic.
        topic: String,
        /// What is wrong with its schema.
        reason: String,
    },
    /// A message that is not JSON, or whose times disagree.
    #[error("{topic}, message {index}: {reason}")]
    Message {
        /// The channel's topic.
        topic: String,
        /// The message's index within its channel, from 0.
        index: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// A message that its channel's schema rejects.
    #[error("{topic}, message {index}, schema {schema}: {}", errors.join("; "))]
    Violates {
        /// The channel's topic.
        topic: String,
        /// The message's index within its channel, from 0.
        index: usize,
        /// The schema's name.
        schema: String,
        /// Each violation, `JSON pointer: what`.
        errors: Vec<String>,
    },
}

/// What a checked recording holds.
#[derive(Debug, Default)]
pub struct Recording {
    /// Messages per topic.
    pub topics: HashMap<String, usize>,
    /// Metadata records by name.
    pub metadata: HashMap<String, BTreeMap<String, String>>,
}

/// Checks a whole recording (see the module docs).
pub fn check(bytes: &[u8]) -> Result<Recording, McapError> {
    check_each(bytes, |_, _| {})
}

/// [`check`], handing each message that passed, with its JSON value, to
/// `each`.
pub fn check_each(
    bytes: &[u8],
    mut each: impl FnMut(&mcap::Message<'_>, &Value),
) -> Result<Recording, McapError> {
    let unreadable = |e: mcap::McapError| McapError::Unreadable(e.to_string());
    let mut rec = Recording::default();
    let mut footer = false;
    for r in mcap::read::LinearReader::new(bytes).map_err(unreadable)? {
        match r.map_err(unreadable)? {
            mcap::records::Record::Metadata(m) => {
                rec.metadata.insert(m.name, m.metadata);
            }
            mcap::records::Record::Footer(_) => footer = true,
            _ => {}
        }
    }
    if !footer {
        return Err(McapError::Incomplete);
    }
    let mut validators: HashMap<u16, jsonschema::Validator> = HashMap::new();
    let stream =
        mcap::MessageStream::new_with_options(bytes, mcap::read::Options::ValidateChunkCrcs.into())
            .map_err(unreadable)?;
    for m in stream {
        let m = m.map_err(unreadable)?;
        let topic = &m.channel.topic;
        let count = rec.topics.entry(topic.clone()).or_default();
        let index = *count;
        *count += 1;
        let schema = m.channel.schema.as_ref().ok_or_else(|| McapError::Schema {
            topic: topic.clone(),
            reason: "no schema".into(),
        })?;
        let validator = match validators.entry(schema.id) {
            Entry::Occupied(e) => e.into_mut(),
            Entry::Vacant(e) => e.insert(compile(topic, schema)?),
        };
        let bad = |reason: String| McapError::Message {
            topic: topic.clone(),
            index,
            reason,
        };
        if m.channel.message_encoding != "json" {
            return Err(bad(format!(
                "message encoding {:?}, expected \"json\"",
                m.channel.message_encoding
            )));
        }
        let value: Value =
            serde_json::from_slice(&m.data).map_err(|e| bad(format!("not JSON: {e}")))?;
        let errors: Vec<String> = validator
            .iter_errors(&value)
            .map(|e| format!("{}: {e}", e.instance_path()))
            .collect();
        if !errors.is_empty() {
            return Err(McapError::Violates {
                topic: topic.clone(),
                index,
                schema: schema.name.clone(),
                errors,
            });
        }
        if m.log_time != m.publish_time {
            return Err(bad(format!(
                "log time {} ns != publish time {} ns",
                m.log_time, m.publish_time
            )));
        }
        if let Some(ts) = value.get("timestamp") {
            let ns = ts["sec"]
                .as_u64()
                .zip(ts["nsec"].as_u64())
                .map(|(s, n)| s * 1_000_000_000 + n);
            if ns != Some(m.log_time) {
                return Err(bad(format!(
                    "timestamp {ts} is not the log time {} ns",
                    m.log_time
                )));
            }
        }
        each(&m, &value);
    }
    Ok(rec)
}

fn compile(topic: &str, schema: &mcap::Schema<'_>) -> Result<jsonschema::Validator, McapError> {
    let fail = |reason: String| McapError::Schema {
        topic: topic.to_string(),
        reason,
    };
    if schema.encoding != "jsonschema" {
        return Err(fail(format!(
            "schema {} has encoding {:?}, expected \"jsonschema\"",
            schema.name, schema.encoding
        )));
    }
    let value: Value = serde_json::from_slice(&schema.data)
        .map_err(|e| fail(format!("schema {} is not JSON: {e}", schema.name)))?;
    jsonschema::validator_for(&value).map_err(|e| {
        fail(format!(
            "schema {} is not a valid JSON Schema: {e}",
            schema.name
        ))
    })
}

/// Reads the file at `path` and [`check`]s it.
///
/// # Panics
/// When the file cannot be read or fails the check, with the reason.
pub fn read_checked(path: &std::path::Path) -> Recording {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("read {}: {e}", path.display()));
    check(&bytes).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}
