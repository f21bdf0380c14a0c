//! The TOML configuration of `cooparm simulate` and `cooparm dlcc`.
//!
//! Every key has a default, and [`Config::default`] is the paper's scenario
//! (sections 4.2 and 6, Table IV) on the embedded Scout: `cooparm dlcc` with
//! no file runs it. A file needs only the keys it changes. Unknown keys are
//! errors (every section denies them) and [`Config::validate`] names the key
//! of any out-of-range value, e.g. `dlcc.error_tolerance must be > 0 (got
//! -1)`. [`Config::to_toml_string`] writes the whole file with every key's
//! doc comment, ranges and accepted names above it (`cooparm config
//! --print`).
//!
//! | file | job |
//! |---|---|
//! | `types.rs` | the sections and keys: doc comment, type, default and ranges of each |
//! | `schema.rs` | the `section!` macro that turns those lists into structs, defaults, range checks and the key table |
//! | `range.rs` | the ranges a key may take, each with the text that states it |
//! | `validate.rs` | [`Config::validate`]: the ranges, the relations between keys, the work a run may ask for |
//! | `template.rs` | [`Config::to_toml_string`], the commented file |
//! | `robot.rs` | the robot a configuration describes (the Scout, a URDF, composed arms) |
//! | `build.rs` | the path and the payload a configuration describes |
//! | `weights.rs` | `[controller]`'s per-joint lists at the loaded robot's sizes |
//!
//! Controller settings are kept as plain data here; `weights.rs` sizes the
//! per-joint lists for the loaded robot and the scenario maps them onto
//! `osmc::DynSettings`.

mod build;
pub use build::Task;
pub mod range;
mod robot;
pub use robot::parse_lock;
pub mod schema;
mod template;
mod types;
mod validate;
mod weights;
pub use weights::ControllerWeights;

pub use types::{
    ArmConfig, Attachment, BoundsConfig, Config, ControlTiming, ControllerChoice, ControllerConfig,
    DesignChoice, Distribution, DlccConfig, ElbowBranch, GainChoice, HorizonChoice, LimitReport,
    LineConfig, OutputConfig, PathConfig, PathKind, PayloadConfig, RobotConfig, SdreBaselineChoice,
    SimulationConfig, StartFrame, SwitchingChoice, TorqueCriterion, TrialRecording,
    UncertaintyConfig, WaypointsConfig, ZConfig,
};

use crate::error::{DlccError, Result};

/// Reads a UTF-8 text file of at most `limit` bytes; the error says why not.
/// Reads no more than `limit + 1` bytes, so a huge file or an endless stream
/// (a FIFO, `/dev/zero`) is refused without being read whole.
pub fn read_bounded(path: &std::path::Path, limit: u64) -> std::result::Result<String, String> {
    use std::io::Read;
    let file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > limit {
        return Err(format!(
            "larger than {limit} bytes, the most this reads (is it the right file?)"
        ));
    }
    String::from_utf8(bytes).map_err(|e| format!("not UTF-8 text: {e}"))
}

impl Config {
    /// Parses and validates a configuration from TOML text.
    pub fn from_toml_str(text: &str) -> Result<Config> {
        Self::parse(text, "")
    }

    /// Reads, parses and validates a configuration file; every error names
    /// the file. Relative URDF paths of `[robot]` are taken from the file's
    /// directory.
    pub fn load(path: impl AsRef<std::path::Path>) -> Result<Config> {
        let p = path.as_ref().display().to_string();
        let text =
            read_bounded(path.as_ref(), crate::limits::MAX_CONFIG_BYTES).map_err(|reason| {
                DlccError::ConfigRead {
                    path: p.clone(),
                    reason,
                }
            })?;
        let mut c = Self::parse(&text, &p)?;
        if let Some(dir) = path.as_ref().parent() {
            c.robot.resolve_paths(dir);
        }
        Ok(c)
    }

    fn parse(text: &str, path: &str) -> Result<Config> {
        let c: Config = toml::from_str(text).map_err(|e| DlccError::ConfigParse {
            path: path.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        c.validate().map_err(|e| DlccError::ConfigValue {
            path: path.to_string(),
            problem: Box::new(e),
        })?;
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::names::Named;

    #[test]
    fn empty_file_is_the_default_and_partial_files_override() {
        assert_eq!(Config::from_toml_str("").expect("empty"), Config::default());
        let c = Config::from_toml_str("[dlcc]\nstep = 0.05\n[path.z]\nwidth = 0.08\n")
            .expect("partial");
        assert_eq!(c.dlcc.step, 0.05);
        assert_eq!(c.path.z.width, 0.08);
        assert_eq!(c.dlcc.refinement, 0.001);
    }

    #[test]
    fn unknown_keys_are_errors_naming_the_key() {
        for (text, key) in [
            ("[dlcc]\nerror_tolerence = 0.01\n", "error_tolerence"),
            ("[path.z]\nwidht = 0.1\n", "widht"),
            ("[simulaton]\nplant_step = 1e-4\n", "simulaton"),
            ("[controller.bounds]\nmass = 0.1\n", "mass"),
        ] {
            let msg = Config::from_toml_str(text).expect_err(key).to_string();
            assert!(msg.contains(key), "{msg}");
            assert!(msg.contains("unknown field"), "{msg}");
        }
        let msg = Config::from_toml_str("[path]\nkind = \"s\"\n")
            .expect_err("bad enum")
            .to_string();
        assert!(
            msg.contains("kind") || msg.contains("unknown variant"),
            "{msg}"
        );
    }

    /// A bad name in the file gives the message of the enumeration's own
    /// parser (`FromStr`), the one the CLI and the Python binding use.
    #[test]
    fn a_bad_name_in_the_file_lists_the_accepted_names() {
        fn check<T: Named + std::str::FromStr<Err = crate::names::UnknownName>>(
            section: &str,
            key: &str,
        ) {
            let own = "bogus".parse::<T>().expect_err("bogus").to_string();
            let msg = Config::from_toml_str(&format!("[{section}]\n{key} = \"bogus\"\n"))
                .expect_err(key)
                .to_string();
            assert!(msg.contains(&own), "{section}.{key}: '{own}' not in {msg}");
            for name in T::NAMES {
                assert!(msg.contains(&format!("'{name}'")), "{name}: {msg}");
                let good = format!("[{section}]\n{key} = \"{name}\"\n");
                assert!(Config::from_toml_str(&good).is_ok(), "{good}");
            }
        }
        check::<PathKind>("path", "kind");
        check::<ElbowBranch>("path", "elbow");
        check::<StartFrame>("path.z", "start_frame");
        check::<crate::path::TimeSplit>("path.z", "time_split");
        check::<ControllerChoice>("controller", "which");
        check::<GainChoice>("controller", "gain");
        check::<HorizonChoice>("controller", "horizon");
        check::<DesignChoice>("controller", "design");
        check::<SwitchingChoice>("controller", "switching");
        check::<ControlTiming>("simulation", "control");
        check::<TorqueCriterion>("dlcc", "torque_criterion");
        check::<TrialRecording>("output", "trials");
    }

    #[test]
    fn load_names_the_file() {
        let dir = std::env::temp_dir().join(format!("dlcc-config-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let missing = dir.join("missing.toml");
        let msg = Config::load(&missing).expect_err("missing").to_string();
        assert!(msg.contains("missing.toml"), "{msg}");
        let bad = dir.join("bad.toml");
        std::fs::write(&bad, "[dlcc]\nerror_tolerance = -1.0\n").expect("write");
        let msg = Config::load(&bad).expect_err("bad").to_string();
        assert!(
            msg.contains("bad.toml") && msg.contains("dlcc.error_tolerance"),
            "{msg}"
        );
        let typo = dir.join("typo.toml");
        std::fs::write(&typo, "[output]\nmcapp = \"x.mcap\"\n").expect("write");
        let msg = Config::load(&typo).expect_err("typo").to_string();
        assert!(msg.contains("typo.toml") && msg.contains("mcapp"), "{msg}");
        let good = dir.join("good.toml");
        std::fs::write(&good, Config::default().to_toml_string()).expect("write");
        assert_eq!(Config::load(&good).expect("good"), Config::default());
        std::fs::remove_dir_all(&dir).ok();
    }
}
