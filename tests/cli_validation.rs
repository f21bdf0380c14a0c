//! The CLI refuses what it cannot run before it starts (a missing URDF, a
//! path through a singularity, a loop rate out of range), names the cause of
//! a failure once, and `cooparm emulate` shows what the device does.

use std::path::PathBuf;
use std::process::{Command, Output};

fn cooparm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cooparm"))
        .args(args)
        .output()
        .expect("run cooparm")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A fresh directory for one test's files.
fn temp_dir(name: &str) -> PathBuf {
    test_support::scratch("cooparm-cli-validation", name)
}

#[test]
fn config_check_loads_the_robot_and_surveys_the_path() {
    let d = temp_dir("check");
    let missing = d.join("missing.toml");
    std::fs::write(&missing, "[robot]\nurdf = \"/nonexistent/robot.urdf\"\n").expect("write");
    let o = cooparm(&["config", "--check", missing.to_str().expect("path")]);
    assert!(!o.status.success(), "a missing URDF passed the check");
    assert!(
        stderr(&o).contains("/nonexistent/robot.urdf"),
        "{}",
        stderr(&o)
    );

    let wide = d.join("wide.toml");
    std::fs::write(&wide, "[path.z]\nwidth = 10\n").expect("write");
    let o = cooparm(&["config", "--check", wide.to_str().expect("path")]);
    assert!(!o.status.success(), "an unreachable path passed the check");

    let fine = d.join("fine.toml");
    std::fs::write(&fine, "[payload]\nmass = 0.2\n").expect("write");
    let o = cooparm(&["config", "--check", fine.to_str().expect("path")]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn info_applies_end_effectors_to_the_embedded_scout() {
    let o = cooparm(&["info", "--ee", "bogus"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("'bogus'"), "{}", stderr(&o));
    let o = cooparm(&["info", "--ee", "r_ee,l_ee"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn drive_refuses_a_rate_before_it_opens_the_port() {
    for rate in ["100000", "19", "1e-9", "nan"] {
        let o = cooparm(&["drive", "--port", "/nonexistent/tty", "--rate", rate]);
        let e = stderr(&o);
        assert!(!o.status.success(), "--rate {rate} accepted");
        assert!(
            e.contains("--rate") && !e.contains("/nonexistent/tty"),
            "--rate {rate}: {e}"
        );
    }
}

#[test]
fn a_port_that_is_no_serial_port_is_named_once() {
    let d = temp_dir("port");
    let file = d.join("not-a-tty");
    std::fs::write(&file, "").expect("write");
    let o = cooparm(&["drive", "--port", file.to_str().expect("path")]);
    let e = stderr(&o);
    assert!(!o.status.success());
    let last = e.lines().last().unwrap_or_default();
    let reason = last.rsplit(": ").next().unwrap_or_default();
    assert!(!reason.is_empty(), "{e}");
    assert_eq!(last.matches(reason).count(), 1, "{last}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_payload_beyond_the_physical_limit_is_named() {
    let d = temp_dir("payload");
    let out = d.join("run.mcap");
    let o = cooparm(&[
        "simulate",
        "--payload",
        "1e9",
        "--out",
        out.to_str().expect("path"),
    ]);
    let e = stderr(&o);
    assert!(!o.status.success());
    assert!(e.contains("payload") && e.contains("physical limit"), "{e}");
    assert!(!out.exists(), "a failed run left {}", out.display());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn emulate_prints_the_device_state_as_it_runs() {
    let o = cooparm(&["emulate", "--faults", "disconnect@1500ms"]);
    let e = stderr(&o);
    assert!(e.contains("status: Disconnected"), "{e}");
}

/// A bad name gets the message of the enumeration's own parser (the one the
/// configuration file and the Python binding use), listing every accepted
/// name, and the help lists the same names.
#[test]
fn a_bad_name_gives_the_enumerations_own_message() {
    use dlcc::names::Named;
    use dlcc::scenario::ControllerKind;
    use dlcc::simulate::TimingKind;

    fn refused<T: Named>(args: &[&str], bad: &str) {
        let own = T::from_name(bad).expect_err("a bad name").to_string();
        let o = cooparm(args);
        assert!(!o.status.success(), "{args:?} accepted");
        assert!(stderr(&o).contains(&own), "'{own}' not in {}", stderr(&o));
        for name in T::NAMES {
            assert!(own.contains(&format!("'{name}'")), "{own}");
        }
    }
    refused::<ControllerKind>(&["simulate", "--controller", "pid"], "pid");
    refused::<ControllerKind>(&["drive", "--controller", "PID"], "PID");
    refused::<TimingKind>(&["simulate", "--timing", "hourly"], "hourly");

    let help = String::from_utf8_lossy(&cooparm(&["simulate", "--help"]).stdout).into_owned();
    for name in ControllerKind::NAMES.iter().chain(TimingKind::NAMES) {
        assert!(help.contains(&format!("- {name}:")), "{name} not in {help}");
    }

    // In a configuration file: the message of the key's enumeration.
    let d = temp_dir("names");
    let file = d.join("bad-name.toml");
    std::fs::write(&file, "[simulation]\ncontrol = \"hourly\"\n").expect("write");
    let own = dlcc::config::ControlTiming::from_name("hourly")
        .expect_err("a bad name")
        .to_string();
    let o = cooparm(&["config", "--check", file.to_str().expect("path")]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains(&own), "'{own}' not in {}", stderr(&o));
    std::fs::remove_dir_all(&d).ok();
}

/// The README's command table spells the names of `--controller` and
/// `--timing` as the CLI accepts them.
#[test]
fn the_readme_lists_the_accepted_names() {
    use dlcc::scenario::ControllerKind;
    use dlcc::simulate::TimingKind;
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"))
        .expect("README.md");
    for synopsis in [
        format!("--controller {}", ControllerKind::NAMES.join("\\|")),
        format!("--timing {}", TimingKind::NAMES.join("\\|")),
    ] {
        assert!(readme.contains(&synopsis), "README lacks '{synopsis}'");
    }
}
