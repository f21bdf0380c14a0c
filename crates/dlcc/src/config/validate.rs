//! [`Config::validate`]: every key in its ranges (from its definition in
//! `types.rs`), the relations between keys, the path's geometry and the work
//! a run may ask for ([`crate::limits`]).

use nalgebra::Vector3;

use super::schema::Section;
use super::{Attachment, Config, ControlTiming, PathKind};
use crate::error::{invalid, Result};
use crate::path::{Path, ZPath};

/// A requirement on a key that involves other keys. The template prints
/// `requirement` under `key`, and validation refuses the configuration with
/// the same text when `violated` returns the key's value.
pub(crate) struct Relation {
    /// The dotted key it constrains.
    pub key: &'static str,
    /// What the key must be, with the other keys' values.
    pub requirement: fn(&Config) -> String,
    /// The key's value when the relation does not hold.
    pub violated: fn(&Config) -> Option<f64>,
}

/// Half the distance between the rope attachments: the shortest ropes that
/// reach a payload held at its grip offsets (the grippers keep them on the
/// desired path).
fn rope_reach(c: &Config) -> f64 {
    let a = &c.payload.rope_attachments;
    0.5 * (Vector3::from(a[1]) - Vector3::from(a[0])).norm()
}

/// The relations, checked in order after every key's own ranges.
pub(crate) const RELATIONS: &[Relation] = &[
    Relation {
        key: "simulation.control_rate",
        requirement: |c| {
            format!(
                "a whole fraction of 1 / simulation.plant_step = {} Hz unless simulation.control = \"{}\"",
                1.0 / c.simulation.plant_step,
                ControlTiming::Continuous
            )
        },
        violated: |c| {
            let s = &c.simulation;
            let per = 1.0 / (s.control_rate * s.plant_step);
            let whole = per.round() >= 1.0 && (per - per.round()).abs() <= 1e-6 * per;
            (s.control != ControlTiming::Continuous && !whole).then_some(s.control_rate)
        },
    },
    Relation {
        key: "payload.rope_length",
        requirement: |c| {
            format!(
                "> half the distance between the two payload.rope_attachments = {} m with payload.attachment = \"{}\", so that both ropes reach the payload",
                rope_reach(c),
                Attachment::Ropes
            )
        },
        violated: |c| {
            let p = &c.payload;
            (p.attachment == Attachment::Ropes && p.rope_length <= rope_reach(c))
                .then_some(p.rope_length)
        },
    },
    Relation {
        key: "dlcc.refinement",
        requirement: |c| format!("<= dlcc.step = {}", c.dlcc.step),
        violated: |c| (c.dlcc.refinement > c.dlcc.step).then_some(c.dlcc.refinement),
    },
    Relation {
        key: "dlcc.max_payload",
        requirement: |c| format!("> dlcc.start_payload = {}", c.dlcc.start_payload),
        violated: |c| (c.dlcc.max_payload <= c.dlcc.start_payload).then_some(c.dlcc.max_payload),
    },
];

impl Config {
    /// Checks every value; the error names the first bad key.
    pub fn validate(&self) -> Result<()> {
        self.check_ranges("")?;
        self.robot.check_arms_replace()?;
        self.check_path()?;
        for r in RELATIONS {
            if let Some(value) = (r.violated)(self) {
                return Err(invalid(r.key, (r.requirement)(self), value));
            }
        }
        self.check_work()
    }

    /// The geometry of the chosen path (directions, counts), by building it.
    fn check_path(&self) -> Result<()> {
        let p = &self.path;
        // With `robot.arms` each arm brings its end effector.
        let (m, from) = if self.robot.arms.is_empty() {
            (self.robot.end_effectors.len(), "robot.end_effectors")
        } else {
            (self.robot.arms.len(), "robot.arms")
        };
        if p.grip_offsets.is_empty() && p.start.is_none() {
            return Err(invalid(
                "path.grip_offsets",
                format!(
                    "one offset per end effector ({m} in {from}), or empty with path.start set"
                ),
                "[]",
            ));
        }
        if !p.grip_offsets.is_empty() && p.grip_offsets.len() != m {
            return Err(invalid(
                "path.grip_offsets",
                format!("one offset per end effector ({m} in {from})"),
                format!("{} offsets", p.grip_offsets.len()),
            ));
        }
        match p.kind {
            PathKind::Waypoints => {
                let pts: Vec<Vector3<f64>> = p
                    .waypoints
                    .points
                    .iter()
                    .map(|x| Vector3::from(*x))
                    .collect();
                Path::waypoints(&pts, &p.waypoints.durations)?;
            }
            PathKind::Z => {
                Path::z_path(&ZPath {
                    start: Vector3::from(p.z.start),
                    across: Vector3::from(p.z.across),
                    down: Vector3::from(p.z.down),
                    width: p.z.width,
                    height: p.z.height,
                    duration: p.z.duration,
                    time_split: p.z.time_split,
                })?;
            }
            PathKind::Line => {}
        }
        Ok(())
    }

    /// The path's duration as configured (s), before the path is built, and
    /// the key that sets it.
    fn path_duration(&self) -> (f64, &'static str) {
        let p = &self.path;
        match p.kind {
            PathKind::Z => (p.z.duration, "path.z.duration"),
            PathKind::Line => (p.line.duration, "path.line.duration"),
            PathKind::Waypoints => (
                p.waypoints.durations.iter().sum(),
                "path.waypoints.durations",
            ),
        }
    }

    /// The work a run and a search would take, against [`crate::limits`].
    fn check_work(&self) -> Result<()> {
        use crate::limits::{MAX_PLANT_STEPS, MAX_RECORDED_SAMPLES, MAX_TRIALS};
        let (path, path_key) = self.path_duration();
        let s = &self.simulation;
        let run = path + s.extra_time;
        for (key, step) in [
            ("simulation.plant_step", s.plant_step),
            ("simulation.continuous_step", s.continuous_step),
        ] {
            let steps = run / step;
            if crate::limits::exceeds(steps, MAX_PLANT_STEPS) {
                return Err(invalid(
                    format!("{path_key} + simulation.extra_time"),
                    format!(
                        "at most {MAX_PLANT_STEPS:e} plant steps of {key} = {step} s per run \
                         ({steps:.3e} here): shorten the run or take a larger step"
                    ),
                    format!("{path} s + {} s", s.extra_time),
                ));
            }
        }
        let samples = run * self.output.record_rate;
        if crate::limits::exceeds(samples, MAX_RECORDED_SAMPLES) {
            return Err(invalid(
                "output.record_rate",
                format!(
                    "at most {MAX_RECORDED_SAMPLES:e} recorded samples per run: {run} s at \
                     this rate make {samples:.3e}; lower the rate"
                ),
                self.output.record_rate,
            ));
        }
        let d = &self.dlcc;
        let coarse = ((d.max_payload - d.start_payload) / d.step).ceil() + 1.0;
        let bisection = (d.step / d.refinement).log2().ceil().max(0.0);
        if crate::limits::exceeds(coarse + bisection, MAX_TRIALS) {
            return Err(invalid(
                "dlcc.step",
                format!(
                    "at most {MAX_TRIALS} trials per search: {coarse} coarse steps from \
                     dlcc.start_payload to dlcc.max_payload plus {bisection} bisections down \
                     to dlcc.refinement = {}; take a larger step or refinement",
                    d.refinement
                ),
                d.step,
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_is_valid() {
        Config::default().validate().expect("the paper's scenario");
    }

    #[test]
    fn out_of_range_values_name_the_key() {
        for (text, expected) in [
            (
                "[dlcc]\nerror_tolerance = -1.0\n",
                "dlcc.error_tolerance must be > 0 (got -1)",
            ),
            ("[dlcc]\nstep = 0.0\n", "dlcc.step must be > 0 (got 0)"),
            (
                "[dlcc]\nrefinement = 0.5\n",
                "dlcc.refinement must be <= dlcc.step = 0.1 (got 0.5)",
            ),
            (
                "[simulation]\nplant_step = -1e-4\n",
                "simulation.plant_step must be > 0 (got -0.0001)",
            ),
            (
                "[simulation]\ncontrol_rate = 3000.0\n",
                "simulation.control_rate must be a whole fraction",
            ),
            (
                "[controller]\nr = []\n",
                "controller.r must be one number for every joint or one per joint of the robot, each > 0 (got [])",
            ),
            (
                "[controller]\neta = [0.1, 0.1, 0.1, 0.1, 0.1, 0.0]\n",
                "controller.eta must be a list of numbers > 0",
            ),
            (
                "[controller.bounds]\ninertia = 1.5\n",
                "controller.bounds.inertia must be in [0, 1) (got 1.5)",
            ),
            (
                "[payload]\nmass = -0.2\n",
                "payload.mass must be >= 0 (got -0.2)",
            ),
            (
                "[path.z]\nduration = 0.0\n",
                "path.z.duration must be > 0 (got 0)",
            ),
            (
                "[path.z]\ndown = [1.0, 0.0, 0.0]\n",
                "path.z.down must be not parallel to path.z.across",
            ),
            (
                "[path]\nkind = \"waypoints\"\n[path.waypoints]\ndurations = [1.0]\n",
                "path.waypoints.durations must be one duration per stroke",
            ),
            (
                "[robot]\nend_effectors = []\n",
                "robot.end_effectors must be at least 1 link names",
            ),
            (
                "[payload]\ninertia = [[1.0, 2.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\n",
                "payload.inertia must be",
            ),
        ] {
            let msg = Config::from_toml_str(text).expect_err(expected).to_string();
            assert!(msg.contains(expected), "expected '{expected}' in '{msg}'");
        }
    }

    #[test]
    fn relations_name_the_key_and_the_other_keys_value() {
        for (text, expected) in [
            (
                "[dlcc]\nstart_payload = 1.0\nmax_payload = 1.0\n",
                "dlcc.max_payload must be > dlcc.start_payload = 1 (got 1)",
            ),
            (
                "[simulation]\nplant_step = 1e-4\ncontrol_rate = 3000.0\n",
                "simulation.control_rate must be a whole fraction of 1 / simulation.plant_step = 10000 Hz",
            ),
        ] {
            let msg = Config::from_toml_str(text).expect_err(expected).to_string();
            assert!(msg.contains(expected), "expected '{expected}' in '{msg}'");
        }
        // A rate the continuous loop does not use is not checked.
        Config::from_toml_str(
            "[simulation]\nplant_step = 1e-4\ncontrol_rate = 3000.0\ncontrol = \"continuous\"\n",
        )
        .expect("continuous only");
    }
}
