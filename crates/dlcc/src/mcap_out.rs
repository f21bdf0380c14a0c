//! The MCAP recording of simulations and DLCC searches, for Foxglove.
//!
//! Written with the `mcap` crate (zstd chunks). Every channel carries JSON
//! messages with a JSON Schema (`jsonschema` encoding) so Foxglove's Plot
//! panel can plot any field (`/end_effector.right.error_norm`,
//! `/torque.applied[1]`). Topics, under an optional run prefix such as
//! `/osmc`:
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `joint_states` | `foxglove.JointStates` | measured q, q_dot and applied torque by URDF joint name, so the 3D panel animates the URDF |
//! | `joints` | `cooparm.Joints` | q, q_dot, q_des, q_dot_des, q - q_des |
//! | `end_effector` | `cooparm.EndEffectors` | per arm (labelled by [`arm_labels`]: `right`, `left` on the Scout, the end-effector links on another robot): position, desired position, error vector, E(t) of eq (59) |
//! | `torque` | `cooparm.Torques` | applied, unclipped, limits of eq (52) at the current speed, clipped flags |
//! | `sliding_surface` | `cooparm.SlidingSurface` | s of eq (3) and its norm |
//! | `load_share` | `cooparm.LoadShares` | per arm: share in percent and force (eqs 43-46); the internal force along the line of two grippers |
//! | `/dlcc/trials` | `cooparm.DlccTrial` | one message per DLCC trial |
//! | `/robot_description` | `std_msgs/String` | the URDF once at t = 0 (Foxglove's URDF layer reads this topic) |
//!
//! Log time = publish time = simulation time in nanoseconds, and every
//! message has its own `timestamp` `{sec, nsec}` with the same time. The
//! configuration (`config.toml`) and the URDF (`robot.urdf`) are attachments.
//!
//! The file is an [`OutputFile`]: written to `.NAME.tmp-PID` beside the
//! requested `NAME` and renamed by [`McapRecorder::finish`]; dropping an
//! unfinished recorder removes the temporary file, so an interrupted run
//! never leaves a truncated file under the requested name. What the target
//! may be (a new or regular file, never a link, device, FIFO or an input of
//! the run) and how stale temporary files are cleaned is in
//! [`crate::output_file`]. [`McapRecorder::create`] opens the file at once,
//! so a refused path or an unwritable directory fails before any simulation.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use nalgebra::{DVector, Vector3};
use osmc::ARMS;
use serde_json::{json, Value};

use crate::error::{DlccError, Result};
use crate::output_file::{Input, OutputFile};
use crate::record::{internal_force_of, StepRecord, TrialRecord};

/// The schema name Foxglove recognises for joint states.
pub const JOINT_STATES_SCHEMA: &str = "foxglove.JointStates";

/// The Scout's arm labels (its Foxglove layout, `docs/foxglove-layout.json`,
/// plots `/end_effector.right.error_norm`).
const SCOUT_ARM_LABELS: [&str; ARMS] = ["right", "left"];

/// The labels of the per-arm fields of the `end_effector` and `load_share`
/// channels for `robot`: `right`, `left` for the Scout, the end-effector
/// link names for any other robot.
pub fn arm_labels(robot: &scout_dyn::Robot) -> Vec<String> {
    if robot.layout().is_scout() {
        SCOUT_ARM_LABELS.iter().map(|s| s.to_string()).collect()
    } else {
        robot
            .chains
            .iter()
            .map(|c| c.end_effector.clone())
            .collect()
    }
}

/// Writes one MCAP file; see the module docs.
pub struct McapRecorder {
    writer: Option<mcap::Writer<BufWriter<File>>>,
    /// `None` once finished.
    out: Option<OutputFile>,
    target: PathBuf,
    joint_names: Vec<String>,
    arm_labels: Vec<String>,
    channels: BTreeMap<String, u16>,
    schemas: BTreeMap<&'static str, u16>,
    sequence: u32,
    messages: u64,
}

/// Simulation time (s) as nanoseconds.
fn nanos(t: f64) -> Result<u64> {
    if (0.0..1.8e10).contains(&t) {
        Ok((t * 1e9).round() as u64)
    } else {
        Err(crate::error::invalid(
            "recorded time",
            "finite and >= 0 s",
            t,
        ))
    }
}

fn stamp(ns: u64) -> Value {
    json!({ "sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000 })
}

fn v3(v: &Vector3<f64>) -> Value {
    json!({ "x": num(v.x), "y": num(v.y), "z": num(v.z) })
}

/// A number as JSON; a non-finite value (a diverged simulation) becomes
/// null, since JSON has no NaN.
fn num(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

fn arr(v: &DVector<f64>) -> Value {
    Value::Array(v.iter().map(|x| num(*x)).collect())
}

impl McapRecorder {
    /// Opens the temporary file beside `path` and writes the header. The
    /// joint names label `foxglove.JointStates` (use the URDF's joint names,
    /// `robot.joint_names()`, so Foxglove's 3D panel can move the model).
    pub fn create(path: impl AsRef<Path>, joint_names: Vec<String>) -> Result<McapRecorder> {
        McapRecorder::create_with_inputs(path, joint_names, Vec::new())
    }

    /// [`McapRecorder::create`], refusing a `path` that is the same file as
    /// one of the run's `inputs` (the configuration, the URDF).
    pub fn create_with_inputs(
        path: impl AsRef<Path>,
        joint_names: Vec<String>,
        inputs: Vec<Input>,
    ) -> Result<McapRecorder> {
        let (out, file) = OutputFile::create(path, inputs)?;
        let target = out.target().to_path_buf();
        // On error `out` is dropped here and removes the temporary file.
        let writer = mcap::WriteOptions::new()
            .profile("")
            .library(concat!("cooparm-dlcc ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(|e| DlccError::Recording {
                path: target.display().to_string(),
                reason: e.to_string(),
            })?;
        Ok(McapRecorder {
            writer: Some(writer),
            out: Some(out),
            target,
            joint_names,
            arm_labels: SCOUT_ARM_LABELS.iter().map(|s| s.to_string()).collect(),
            channels: BTreeMap::new(),
            schemas: BTreeMap::new(),
            sequence: 0,
            messages: 0,
        })
    }

    /// Labels the per-arm fields of the `end_effector` and `load_share`
    /// channels, one per end effector ([`arm_labels`] of the robot; the
    /// Scout's `right`, `left` unless set). Set it before the first step.
    pub fn with_arm_labels(mut self, labels: Vec<String>) -> McapRecorder {
        self.arm_labels = labels;
        self
    }

    /// The requested output file.
    pub fn path(&self) -> &Path {
        &self.target
    }

    /// Stale temporary files of the same name (left by killed runs) that
    /// [`McapRecorder::create`] removed.
    pub fn removed_stale(&self) -> &[PathBuf] {
        self.out.as_ref().map_or(&[], |o| o.removed_stale())
    }

    /// Messages written so far.
    pub fn message_count(&self) -> u64 {
        self.messages
    }

    fn fail(&self, reason: impl std::fmt::Display) -> DlccError {
        DlccError::Recording {
            path: self.target.display().to_string(),
            reason: reason.to_string(),
        }
    }

    fn writer(&mut self) -> Result<&mut mcap::Writer<BufWriter<File>>> {
        let path = self.target.display().to_string();
        self.writer.as_mut().ok_or(DlccError::Recording {
            path,
            reason: "the recording is already finished".into(),
        })
    }

    fn channel(&mut self, topic: &str, schema_name: &'static str) -> Result<u16> {
        if let Some(id) = self.channels.get(topic) {
            return Ok(*id);
        }
        let schema_id = match self.schemas.get(schema_name) {
            Some(id) => *id,
            None => {
                let labels: Vec<&str> = self.arm_labels.iter().map(String::as_str).collect();
                let text = schema_for(schema_name, &labels).to_string();
                let id = self
                    .writer()?
                    .add_schema(schema_name, "jsonschema", text.as_bytes())
                    .map_err(|e| self.fail(e))?;
                self.schemas.insert(schema_name, id);
                id
            }
        };
        let id = self
            .writer()?
            .add_channel(schema_id, topic, "json", &BTreeMap::new())
            .map_err(|e| self.fail(e))?;
        self.channels.insert(topic.to_string(), id);
        Ok(id)
    }

    fn publish(
        &mut self,
        topic: &str,
        schema_name: &'static str,
        ns: u64,
        message: &Value,
    ) -> Result<()> {
        let channel_id = self.channel(topic, schema_name)?;
        let data = serde_json::to_vec(message).map_err(|e| self.fail(e))?;
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: ns,
            publish_time: ns,
        };
        self.writer()?
            .write_to_known_channel(&header, &data)
            .map_err(|e| self.fail(e))?;
        self.sequence = self.sequence.wrapping_add(1);
        self.messages += 1;
        Ok(())
    }

    /// Attaches a file (e.g. the configuration, `application/toml`).
    pub fn attach(&mut self, name: &str, media_type: &str, data: &[u8]) -> Result<()> {
        let a = mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: name.into(),
            media_type: media_type.into(),
            data: std::borrow::Cow::Borrowed(data),
        };
        self.writer()?.attach(&a).map_err(|e| self.fail(e))
    }

    /// Attaches the configuration as `config.toml`.
    pub fn attach_config(&mut self, toml: &str) -> Result<()> {
        self.attach("config.toml", "application/toml", toml.as_bytes())
    }

    /// Attaches the URDF as `robot.urdf` and publishes it once on
    /// `/robot_description` at t = 0, where Foxglove's 3D panel finds it.
    pub fn attach_urdf(&mut self, urdf: &str) -> Result<()> {
        self.attach("robot.urdf", "application/xml", urdf.as_bytes())?;
        self.publish(
            "/robot_description",
            "std_msgs/String",
            0,
            &json!({ "data": urdf }),
        )
    }

    /// Writes a metadata record (e.g. name "cooparm" with versions and the
    /// command line).
    pub fn metadata(&mut self, name: &str, values: BTreeMap<String, String>) -> Result<()> {
        let m = mcap::records::Metadata {
            name: name.into(),
            metadata: values,
        };
        self.writer()?.write_metadata(&m).map_err(|e| self.fail(e))
    }

    /// Writes one step on every per-step channel under `prefix` (`""` or,
    /// e.g., `"/osmc"`; a trailing `/` is ignored).
    pub fn write_step(&mut self, prefix: &str, r: &StepRecord) -> Result<()> {
        if r.arms.len() != self.arm_labels.len() {
            return Err(crate::error::invalid(
                "step record",
                format!("one arm per label of the recording ({:?})", self.arm_labels),
                r.arms.len(),
            ));
        }
        let n = r.q.len();
        let lengths = [
            r.qd.len(),
            r.q_des.len(),
            r.qd_des.len(),
            r.torque.len(),
            r.torque_unclipped.len(),
            r.torque_min.len(),
            r.torque_max.len(),
            r.s.len(),
        ];
        if lengths.iter().any(|&k| k != n) {
            return Err(crate::error::invalid(
                "step record",
                format!("every joint vector of the length of q ({n})"),
                format!("{lengths:?}"),
            ));
        }
        let prefix = prefix.trim_end_matches('/');
        let ns = nanos(r.t)?;
        let ts = stamp(ns);
        let joints: Vec<Value> = (0..r.q.len())
            .map(|j| {
                let name = self
                    .joint_names
                    .get(j)
                    .cloned()
                    .unwrap_or_else(|| format!("joint{j}"));
                json!({
                    "name": name,
                    "position": num(r.q[j]),
                    "velocity": num(r.qd[j]),
                    "effort": num(r.torque[j]),
                })
            })
            .collect();
        self.publish(
            &format!("{prefix}/joint_states"),
            JOINT_STATES_SCHEMA,
            ns,
            &json!({ "timestamp": ts, "joints": joints }),
        )?;
        self.publish(
            &format!("{prefix}/joints"),
            "cooparm.Joints",
            ns,
            &json!({
                "timestamp": ts,
                "q": arr(&r.q),
                "qd": arr(&r.qd),
                "q_des": arr(&r.q_des),
                "qd_des": arr(&r.qd_des),
                "q_error": arr(&(&r.q - &r.q_des)),
            }),
        )?;
        let mut ee = serde_json::Map::new();
        let mut shares = serde_json::Map::new();
        ee.insert("timestamp".into(), ts.clone());
        shares.insert("timestamp".into(), ts.clone());
        for (a, name) in r.arms.iter().zip(self.arm_labels.clone()) {
            ee.insert(
                name.clone(),
                json!({
                    "position": v3(&a.position),
                    "desired": v3(&a.desired),
                    "error": v3(&a.error),
                    "error_norm": num(a.error_norm),
                }),
            );
            shares.insert(
                name,
                json!({ "percent": num(a.load_share), "force": v3(&a.load_force) }),
            );
        }
        shares.insert(
            "internal_force".into(),
            internal_force_of(&r.arms).map_or(Value::Null, num),
        );
        ee.insert("max_error_norm".into(), num(r.max_error()));
        self.publish(
            &format!("{prefix}/end_effector"),
            "cooparm.EndEffectors",
            ns,
            &Value::Object(ee),
        )?;
        let clipped: Vec<Value> = (0..r.q.len())
            .map(|j| json!(u8::from(j < 64 && r.clipped & (1u64 << j) != 0)))
            .collect();
        self.publish(
            &format!("{prefix}/torque"),
            "cooparm.Torques",
            ns,
            &json!({
                "timestamp": ts,
                "applied": arr(&r.torque),
                "unclipped": arr(&r.torque_unclipped),
                "min": arr(&r.torque_min),
                "max": arr(&r.torque_max),
                "clipped": clipped,
                "clipped_mask": r.clipped,
                "norm": num(r.torque.norm()),
            }),
        )?;
        self.publish(
            &format!("{prefix}/sliding_surface"),
            "cooparm.SlidingSurface",
            ns,
            &json!({ "timestamp": ts, "s": arr(&r.s), "norm": num(r.s.norm()) }),
        )?;
        self.publish(
            &format!("{prefix}/load_share"),
            "cooparm.LoadShares",
            ns,
            &Value::Object(shares),
        )
    }

    /// Publishes `message` (a JSON object) on `topic` at `t` (s), stamped
    /// like every other message, on a channel whose JSON Schema
    /// `schema_name` is `schema`: channels of another plant (the MuJoCo
    /// plant's payload pose and grip forces).
    pub fn write_json(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema: &Value,
        t: f64,
        message: Value,
    ) -> Result<()> {
        let ns = nanos(t)?;
        let channel_id = match self.channels.get(topic) {
            Some(id) => *id,
            None => {
                let text = schema.to_string();
                let schema_id = self
                    .writer()?
                    .add_schema(schema_name, "jsonschema", text.as_bytes())
                    .map_err(|e| self.fail(e))?;
                let id = self
                    .writer()?
                    .add_channel(schema_id, topic, "json", &BTreeMap::new())
                    .map_err(|e| self.fail(e))?;
                self.channels.insert(topic.to_string(), id);
                id
            }
        };
        let mut message = message;
        match &mut message {
            Value::Object(o) => {
                o.insert("timestamp".into(), stamp(ns));
            }
            _ => return Err(self.fail(format!("a message on {topic} must be a JSON object"))),
        }
        let data = serde_json::to_vec(&message).map_err(|e| self.fail(e))?;
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: ns,
            publish_time: ns,
        };
        self.writer()?
            .write_to_known_channel(&header, &data)
            .map_err(|e| self.fail(e))?;
        self.sequence = self.sequence.wrapping_add(1);
        self.messages += 1;
        Ok(())
    }

    /// Writes one DLCC trial summary on `/dlcc/trials`, logged at `t` (s;
    /// e.g. 0, or the failure time).
    pub fn write_trial(&mut self, t: f64, trial: &TrialRecord) -> Result<()> {
        let ns = nanos(t)?;
        let mut m = serde_json::to_value(trial).map_err(|e| self.fail(e))?;
        if let Value::Object(o) = &mut m {
            o.insert("timestamp".into(), stamp(ns));
            // JSON has no NaN: keep the field a number or null.
            o.insert("max_error".into(), num(trial.max_error));
        }
        self.publish("/dlcc/trials", "cooparm.DlccTrial", ns, &m)
    }

    /// Finishes the file (summary, index, footer), flushes it to disk and
    /// renames it to the requested name. Returns that name.
    pub fn finish(mut self) -> Result<PathBuf> {
        let mut writer = self
            .writer
            .take()
            .ok_or_else(|| self.fail("already finished"))?;
        writer.finish().map_err(|e| self.fail(e))?;
        let file = writer
            .into_inner()
            .into_inner()
            .map_err(|e| self.fail(format!("flush: {}", e.error())))?;
        let out = self
            .out
            .take()
            .ok_or_else(|| self.fail("already finished"))?;
        out.commit(file)
    }
}

impl Drop for McapRecorder {
    /// An unfinished recording is discarded: its temporary file is removed.
    fn drop(&mut self) {
        // Dropping the mcap writer tries to finish it; the file goes anyway,
        // when the uncommitted `OutputFile` drops after it.
        drop(self.writer.take());
        drop(self.out.take());
    }
}

fn timestamp_schema() -> Value {
    json!({
        "type": "object",
        "title": "time",
        "properties": {
            "sec": { "type": "integer", "minimum": 0 },
            "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 }
        },
        "required": ["sec", "nsec"],
        "description": "Simulation time"
    })
}

/// A number as [`num`] writes it: null where the value is not finite (a
/// diverged run).
fn number(description: &str) -> Value {
    let mut n = json!({ "type": ["number", "null"] });
    if !description.is_empty() {
        n["description"] = json!(description);
    }
    n
}

fn numbers(description: &str) -> Value {
    json!({ "type": "array", "items": number(""), "description": description })
}

/// An object with `properties`, every one of them required (the recorder
/// writes them all).
fn fields(description: &str, properties: Value) -> Value {
    let required: Vec<String> = properties
        .as_object()
        .map(|o| o.keys().cloned().collect())
        .unwrap_or_default();
    json!({
        "type": "object",
        "description": description,
        "properties": properties,
        "required": required
    })
}

fn vector3(description: &str) -> Value {
    fields(
        description,
        json!({ "x": number(""), "y": number(""), "z": number("") }),
    )
}

fn object(title: &str, description: &str, properties: Value) -> Value {
    let mut o = fields(description, properties);
    o["title"] = json!(title);
    o
}

/// The JSON Schema of each channel, with the Scout's arm labels.
pub fn schema(name: &str) -> Value {
    schema_for(name, &SCOUT_ARM_LABELS)
}

/// The JSON Schema of each channel, the per-arm fields named `arms`.
pub fn schema_for(name: &str, arms: &[&str]) -> Value {
    let ts = timestamp_schema();
    let per_arm = |arm: &Value, mut rest: serde_json::Map<String, Value>| {
        for a in arms {
            rest.insert((*a).to_string(), arm.clone());
        }
        Value::Object(rest)
    };
    match name {
        // Foxglove's well-known schema (foxglove-sdk schemas/jsonschema/JointStates.json).
        JOINT_STATES_SCHEMA => json!({
            "title": JOINT_STATES_SCHEMA,
            "description": "The state of a set of joints at a given time.",
            "type": "object",
            "properties": {
                "timestamp": ts,
                "joints": {
                    "type": "array",
                    "description": "Joint states",
                    "items": {
                        "title": "foxglove.JointState",
                        "type": "object",
                        "properties": {
                            "name": { "type": "string", "description": "Joint name" },
                            "position": number("rad"),
                            "velocity": number("rad/s"),
                            "acceleration": number("rad/s^2"),
                            "effort": number("N m")
                        },
                        "required": ["name"]
                    }
                }
            },
            "required": ["timestamp", "joints"]
        }),
        "cooparm.Joints" => object(
            "cooparm.Joints",
            "Measured and desired joint states in the robot's joint order (the Scout: right arm then left arm, eq 53)",
            json!({
                "timestamp": ts,
                "q": numbers("rad"),
                "qd": numbers("rad/s"),
                "q_des": numbers("rad"),
                "qd_des": numbers("rad/s"),
                "q_error": numbers("q - q_des, rad")
            }),
        ),
        "cooparm.EndEffectors" => {
            let arm = fields(
                "One arm's end effector",
                json!({
                    "position": vector3("R_e, world, m"),
                    "desired": vector3("R_ed, world, m"),
                    "error": vector3("R_e - R_ed, m"),
                    "error_norm": number("E(t) of eq (59), m")
                }),
            );
            let mut rest = serde_json::Map::new();
            rest.insert("timestamp".into(), ts);
            rest.insert(
                "max_error_norm".into(),
                number("max of the arms' E(t), m"),
            );
            object(
                "cooparm.EndEffectors",
                "End-effector tracking, eq (59)",
                per_arm(&arm, rest),
            )
        }
        "cooparm.Torques" => object(
            "cooparm.Torques",
            "Joint torques and the motor envelope of eq (52) at the current speed, N m",
            json!({
                "timestamp": ts,
                "applied": numbers("clipped torque, N m"),
                "unclipped": numbers("commanded torque, N m"),
                "min": numbers("tau_min(w), N m"),
                "max": numbers("tau_max(w), N m"),
                "clipped": { "type": "array", "items": { "type": "integer" }, "description": "1 if clipped" },
                "clipped_mask": { "type": "integer", "description": "bit k: joint k clipped" },
                "norm": number("|applied|, N m")
            }),
        ),
        "cooparm.SlidingSurface" => object(
            "cooparm.SlidingSurface",
            "Sliding variable s = B^T K x_tilde, eq (3)",
            json!({ "timestamp": ts, "s": numbers("s"), "norm": number("|s|") }),
        ),
        "cooparm.LoadShares" => {
            let arm = fields(
                "One arm's share of the payload",
                json!({
                    "percent": number("share of the payload, %"),
                    "force": vector3("force on the end effector, N")
                }),
            );
            let mut rest = serde_json::Map::new();
            rest.insert("timestamp".into(), ts);
            rest.insert(
                "internal_force".into(),
                number(
                    "internal force of two grippers along the line from the first to the second (the Scout: right to left), N (> 0: the arms pull the payload apart); null for another number of grippers",
                ),
            );
            object(
                "cooparm.LoadShares",
                "Load distribution, eqs (43)-(46)",
                per_arm(&arm, rest),
            )
        }
        "cooparm.DlccTrial" => {
            let opt_num = json!({ "type": ["number", "null"] });
            let opt_str = json!({ "type": ["string", "null"] });
            object(
                "cooparm.DlccTrial",
                "One trial of the DLCC search, Fig. 8",
                json!({
                    "timestamp": ts,
                    "index": { "type": "integer" },
                    "controller": { "type": "string" },
                    "timing": { "type": "string" },
                    "payload": { "type": "number", "description": "kg" },
                    "passed": { "type": "boolean" },
                    "binding": opt_str,
                    "time": opt_num,
                    "joint": opt_str,
                    "max_error": opt_num,
                    "saturated_time": { "type": "number", "description": "s" },
                    "message": { "type": "string" }
                }),
            )
        }
        "std_msgs/String" => object(
            "std_msgs/String",
            "The URDF",
            json!({ "data": { "type": "string" } }),
        ),
        _ => json!({ "type": "object" }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::BindingLimit;
    use crate::record::{internal_force, ArmRecord};
    use std::collections::HashMap;

    fn step(t: f64) -> StepRecord {
        let mut r = StepRecord {
            t,
            q: DVector::from_fn(6, |j, _| 0.1 * j as f64 + t),
            qd: DVector::repeat(6, 0.5),
            torque: DVector::repeat(6, 0.2),
            torque_unclipped: DVector::repeat(6, 0.3),
            clipped: 0b100001,
            torque_min: DVector::repeat(6, -0.9),
            torque_max: DVector::repeat(6, 0.9),
            s: DVector::repeat(6, 0.01),
            ..Default::default()
        };
        r.arms[0] = ArmRecord {
            position: Vector3::new(0.05, -0.15, 0.3),
            desired: Vector3::new(0.05, -0.15, 0.31),
            error: Vector3::new(0.0, 0.0, -0.01),
            error_norm: 0.01,
            load_share: 50.0,
            load_force: Vector3::new(0.0, 0.0, -0.5),
        };
        r
    }

    fn dir() -> PathBuf {
        let d = std::env::temp_dir().join(format!("dlcc-mcap-unit-{}", std::process::id()));
        std::fs::create_dir_all(&d).expect("dir");
        d
    }

    #[test]
    fn write_and_read_back() {
        let path = dir().join("unit.mcap");
        let names: Vec<String> = [
            "r_joint1", "r_joint2", "r_joint3", "l_joint1", "l_joint2", "l_joint3",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let mut rec = McapRecorder::create(&path, names).expect("create");
        rec.attach_config("[dlcc]\nstep = 0.1\n").expect("config");
        rec.attach_urdf("<robot name=\"x\"/>").expect("urdf");
        for k in 0..10 {
            rec.write_step("", &step(k as f64 * 0.001)).expect("step");
        }
        let trial = TrialRecord {
            index: 0,
            controller: "osmc".into(),
            timing: "continuous".into(),
            payload: 0.7,
            passed: false,
            binding: Some(BindingLimit::Torque),
            time: Some(1.25),
            joint: Some("r_joint2".into()),
            max_error: 0.012,
            saturated_time: 0.3,
            message: String::new(),
        };
        rec.write_trial(0.0, &trial).expect("trial");
        assert!(!path.exists(), "the final name appears only on finish");
        let out = rec.finish().expect("finish");
        assert_eq!(out, path);
        let bytes = std::fs::read(&path).expect("read");
        let mut counts: HashMap<String, usize> = HashMap::new();
        for m in mcap::MessageStream::new(&bytes).expect("stream") {
            let m = m.expect("message");
            let v: Value = serde_json::from_slice(&m.data).expect("json");
            *counts.entry(m.channel.topic.clone()).or_default() += 1;
            assert_eq!(m.log_time, m.publish_time);
            let schema = m.channel.schema.as_ref().expect("schema");
            assert_eq!(schema.encoding, "jsonschema");
            assert_eq!(m.channel.message_encoding, "json");
            if m.channel.topic == "/joint_states" {
                assert_eq!(schema.name, "foxglove.JointStates");
                assert_eq!(v["joints"][1]["name"], "r_joint2");
                let ns = v["timestamp"]["sec"].as_u64().expect("sec") * 1_000_000_000
                    + v["timestamp"]["nsec"].as_u64().expect("nsec");
                assert_eq!(ns, m.log_time);
            }
        }
        assert_eq!(counts["/joint_states"], 10);
        assert_eq!(counts["/torque"], 10);
        assert_eq!(counts["/dlcc/trials"], 1);
        assert_eq!(counts["/robot_description"], 1);
        std::fs::remove_file(&path).ok();
    }

    /// Two Pandas: 14 joints named by the URDF on `foxglove.JointStates`,
    /// the per-arm fields named by the end effectors in the messages and
    /// in their schemas, no internal force for other than two grippers.
    #[test]
    fn a_robot_of_other_arms_names_its_channels() {
        let path = dir().join("pandas.mcap");
        let joints: Vec<String> = (0..14).map(|k| format!("p_joint{k}")).collect();
        let labels = vec!["l_panda_hand".to_string(), "r_panda_hand".to_string()];
        let mut rec = McapRecorder::create(&path, joints)
            .expect("create")
            .with_arm_labels(labels.clone());
        let mut r = StepRecord::zeros(14, 2);
        r.q[13] = 0.25;
        r.arms[1].error_norm = 0.004;
        rec.write_step("/osmc", &r).expect("step");
        // A record of three arms does not fit two labels.
        let e = rec
            .write_step("/osmc", &StepRecord::zeros(14, 3))
            .expect_err("three arms");
        assert!(e.to_string().contains("l_panda_hand"), "{e}");
        rec.finish().expect("finish");
        let bytes = std::fs::read(&path).expect("read");
        let mut seen = 0;
        for m in mcap::MessageStream::new(&bytes).expect("stream") {
            let m = m.expect("message");
            let v: Value = serde_json::from_slice(&m.data).expect("json");
            let schema: Value =
                serde_json::from_slice(&m.channel.schema.as_ref().expect("schema").data)
                    .expect("schema json");
            match m.channel.topic.as_str() {
                "/osmc/joint_states" => {
                    assert_eq!(v["joints"].as_array().expect("joints").len(), 14);
                    assert_eq!(v["joints"][13]["name"], "p_joint13");
                    assert_eq!(v["joints"][13]["position"], 0.25);
                    seen += 1;
                }
                "/osmc/end_effector" => {
                    assert_eq!(v["r_panda_hand"]["error_norm"], 0.004);
                    assert!(v.get("right").is_none());
                    assert!(schema["properties"]["l_panda_hand"].is_object());
                    assert!(schema["properties"].get("right").is_none());
                    seen += 1;
                }
                "/osmc/load_share" => {
                    assert!(v["l_panda_hand"]["percent"].is_number());
                    assert!(schema["properties"]["r_panda_hand"].is_object());
                    seen += 1;
                }
                _ => {}
            }
        }
        assert_eq!(seen, 3);
        assert_eq!(
            arm_labels(&scout_dyn::Robot::scout()),
            vec!["right".to_string(), "left".to_string()]
        );
        let three = StepRecord::zeros(3, 3);
        assert_eq!(internal_force_of(&three.arms), None);
        std::fs::remove_file(&path).ok();
    }

    #[test]
    fn dropped_recorder_leaves_nothing() {
        let d = dir().join("dropped");
        std::fs::create_dir_all(&d).expect("dir");
        let path = d.join("dropped.mcap");
        {
            let mut rec = McapRecorder::create(&path, vec![]).expect("create");
            rec.write_step("/osmc", &step(0.0)).expect("step");
        }
        assert!(!path.exists());
        assert_eq!(
            std::fs::read_dir(&d).expect("ls").count(),
            0,
            "temp file left behind"
        );
    }

    #[test]
    fn bad_times_and_paths_are_errors() {
        let path = dir().join("bad.mcap");
        let mut rec = McapRecorder::create(&path, vec![]).expect("create");
        assert!(rec.write_step("", &step(-1.0)).is_err());
        assert!(rec.write_step("", &step(f64::NAN)).is_err());
        drop(rec);
        assert!(McapRecorder::create(dir().join("no/such/dir/x.mcap"), vec![]).is_err());
        assert!(McapRecorder::create(dir(), vec![]).is_err());
    }

    /// Two grippers 0.3 m apart, tilted: each pulled 2 N toward the other
    /// along their line (the arms pull the payload apart) on top of the same
    /// weight share: an internal force of +2 N; pushed, -2 N.
    #[test]
    fn internal_force_is_the_pull_along_the_grip_line() {
        let e = Vector3::new(0.0, 0.8, 0.6);
        let weight = Vector3::new(0.3, 0.0, -4.0);
        let arm = |p: Vector3<f64>, f: Vector3<f64>| ArmRecord {
            position: p,
            load_force: f,
            ..ArmRecord::default()
        };
        let a = Vector3::new(0.1, -0.1, 0.2);
        let b = a + e * 0.3;
        let pulled = [arm(a, weight + e * 2.0), arm(b, weight - e * 2.0)];
        assert!((internal_force(&pulled) - 2.0).abs() < 1e-12);
        let pushed = [arm(a, weight - e * 2.0), arm(b, weight + e * 2.0)];
        assert!((internal_force(&pushed) + 2.0).abs() < 1e-12);
        assert_eq!(internal_force(&[arm(a, weight), arm(a, weight)]), 0.0);
    }
}
