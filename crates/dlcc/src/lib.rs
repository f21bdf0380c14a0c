//! # dlcc: the cooperative Scout arms in closed loop, and their load capacity
//!
//! Everything between the controllers of `osmc` and the `cooparm` CLI for the
//! paper's main experiment (sections 4.2 and 6): carry a payload with both
//! arms along the Z path, and raise it until the arms can no longer track
//! the path within the error tolerance of eq (59) with torques inside the
//! motor envelope of eq (52) — the dynamic load carrying capacity (DLCC,
//! Fig. 8).
//!
//! | module | job |
//! |---|---|
//! | [`path`] | task-space paths of the payload (Z path, line, waypoints) with a quintic time law, and the joint references `x_des` by closed-form IK |
//! | [`resolved_rate`] | the joint references of any robot along a path: IK start posture, resolved-rate motion, quintic Hermite interpolation |
//! | [`config`] | the TOML configuration with every default visible, validated at the door; its commented template generated from the same definitions |
//! | [`names`] | enumerations chosen by name (`named_enum!`): one parsing rule and error for the file, the CLI and Python |
//! | [`closed_chain`] | a payload held rigidly between the grippers, closing the chain: the internal force is the constraint's |
//! | [`rope`] | a payload hanging on two ropes from the grippers: its own states, tension-only rope forces |
//! | [`simplex`] | a small dense simplex method (Bland's rule): the physical limit's best internal forces of three grippers |
//! | [`record`] | per-step and per-trial records: states, references, torques and clipping, sliding variables, `E(t)` of eq (59), load shares |
//! | [`mcap_out`] | the MCAP recording (JSON channels for Foxglove, `foxglove.JointStates` for its 3D panel), written atomically |
//! | [`foxglove_layout`] | the Foxglove layout of a recording for any robot (`cooparm layout`; `docs/foxglove-layout.json` is the Scout's) |
//! | [`reference_source`] | what the closed loop asks of a desired motion, any layout |
//! | [`motion`] | a scenario's desired motion, chosen by the layout: the Scout's closed-form reference or any robot's resolved-rate one |
//! | [`stepper`] | a scenario's controller with its reference, stepped by an outside plant (Python, MuJoCo) |
//! | [`payload_search`] | which payloads the DLCC search tries and in what order (raise, then bisect), shared by every plant |
//! | [`trial`] | the trial predicate of the DLCC search (E(t) tolerance, torque criterion), shared by every plant |
//! | [`output_file`] | an output file written under a temporary name and renamed when complete; which targets are refused (links, devices, FIFOs, inputs), stale temporaries removed |
//!
//! The adaptor that drives the path on the robot's serial drive loop
//! (`cooparm drive`) is the `path-drive` crate, on top of this one and
//! `due-link`: the simulator has no serial port or real-time scheduling.
//!
//! Hand-written here: the path time law and the survey (no crate does IK-
//! checked task-space paths for this robot), and the simplex of a few dozen
//! constraints per instant of the physical limit. MCAP is the `mcap` crate, TOML
//! `toml` + `serde`, linear algebra `nalgebra`.
#![allow(non_snake_case)]

pub mod closed_chain;
pub mod config;
pub mod error;
mod fixed_len;
pub mod foxglove_layout;
pub mod limits;
mod lu_in_place;
pub mod mcap_out;
pub mod motion;
pub mod names;
pub mod output_file;
pub mod path;
pub mod payload_search;
pub mod perturbed_plant;
pub mod physical_limit;
pub mod record;
pub mod reference_source;
pub mod resolved_rate;
pub mod rope;
pub mod scenario;
pub mod search;
pub mod simplex;
pub mod simulate;
pub mod stepper;
pub mod trial;

pub use config::Config;
pub use error::{DlccError, Result};
pub use mcap_out::McapRecorder;
pub use motion::Motion;
pub use path::{
    JointReference, Path, PathSurvey, ReferenceSettings, ReferenceTable, TaskPoint, TimeSplit,
    ZPath,
};
pub use record::{internal_force, internal_force_of, ArmRecord, StepRecord, TrialRecord};
pub use reference_source::ReferenceSource;
pub use resolved_rate::{DynJointReference, DynPathSurvey, ResolvedRateSettings};
