//! Configuration values that would lose input or ask for unbounded work are
//! refused at the door, with an error naming the key; a run checks its cancel
//! flag inside long integration loops, not only at control instants.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use dlcc::config::ControlTiming;
use dlcc::scenario::{ControllerKind, Scenario};
use dlcc::simulate::Timing;
use dlcc::{Config, DlccError};

/// The message of the error `text` gives, which must exist.
fn refused(text: &str) -> String {
    match Config::from_toml_str(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn lists_of_the_wrong_length_are_errors_naming_the_key() {
    for (text, key, expected) in [
        (
            "[path.z]\nstart = [0.05, -0.05, 0.3, 99]\n",
            "start",
            "exactly 3 numbers, found 4",
        ),
        (
            "[path.z]\ndown = [0, -1]\n",
            "down",
            "exactly 3 numbers, found 2",
        ),
        (
            "[path]\ngrip_offsets = [[0, -0.15, 0], [0, 0.15, 0], [1, 1, 1]]\n",
            "path.grip_offsets",
            "one offset per end effector (2 in robot.end_effectors) (got 3 offsets)",
        ),
        (
            "[path]\ngrip_offsets = [[0, -0.15, 0, 7], [0, 0.15, 0]]\n",
            "grip_offsets",
            "point 0 to be a list of exactly 3 numbers, found 4",
        ),
        (
            "[payload]\ninertia = [[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]]\n",
            "inertia",
            "3 rows of 3 numbers, found 4 rows",
        ),
        (
            "[path.waypoints]\npoints = [[0, 0, 0.3], [0.1, 0, 0.3, 5]]\n",
            "points",
            "point 1 to be a list of exactly 3 numbers, found 4",
        ),
        (
            "[path.line]\nend = [0.15, 0, 0.2, 0]\n",
            "end",
            "exactly 3 numbers, found 4",
        ),
    ] {
        let m = refused(text);
        assert!(m.contains(key) && m.contains(expected), "{text}: {m}");
    }
    // Exact lengths still pass.
    Config::from_toml_str("[path.z]\nstart = [0.05, -0.05, 0.3]\n").expect("valid");
}

#[test]
fn an_oversized_file_is_refused_before_it_is_parsed() {
    let dir = std::env::temp_dir().join(format!("cooparm-config-bounds-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("huge.toml");
    let rows = vec!["[0, 0, 0]"; 200_000].join(", ");
    std::fs::write(&path, format!("[payload]\ninertia = [{rows}]\n")).expect("write");
    let e = Config::load(&path).expect_err("a 2 MB configuration");
    assert!(
        matches!(e, DlccError::ConfigRead { .. }) && e.to_string().contains("larger than"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn work_beyond_the_bounds_is_an_error_naming_the_key() {
    for (text, key) in [
        ("[path.z]\nduration = 1e9\n", "path.z.duration"),
        ("[simulation]\nextra_time = 1e9\n", "simulation.extra_time"),
        (
            "[simulation]\nplant_step = 1e-12\ncontrol_rate = 1e3\n",
            "simulation.plant_step",
        ),
        ("[dlcc]\nstep = 1e-9\nrefinement = 1e-9\n", "dlcc.step"),
        ("[dlcc]\nstep = 0.1\nrefinement = 1e-300\n", "dlcc.step"),
        ("[output]\nrecord_rate = 1e9\n", "output.record_rate"),
        (
            "[path]\nkind = \"waypoints\"\n[path.waypoints]\npoints = [[0.05, 0, 0.3], [0.1, 0, 0.3]]\ndurations = [1e12]\n",
            "path.waypoints.durations",
        ),
    ] {
        let m = refused(text);
        assert!(m.contains(key) && m.contains("at most"), "{text}: {m}");
    }
}

#[test]
fn an_inertia_no_rigid_body_has_is_refused() {
    // Principal moments 1, 1, 3: 1 + 1 < 3.
    let m = refused("[payload]\ninertia = [[1, 0, 0], [0, 1, 0], [0, 0, 3]]\n");
    assert!(
        m.contains("payload.inertia") && m.contains("triangle"),
        "{m}"
    );
    // A thin rod (0, 1, 1) and a flat plate (1, 2, 3) are rigid bodies.
    Config::from_toml_str("[payload]\ninertia = [[0, 0, 0], [0, 1, 0], [0, 0, 1]]\n").expect("rod");
    Config::from_toml_str("[payload]\ninertia = [[1, 0, 0], [0, 2, 0], [0, 0, 3]]\n")
        .expect("plate");
}

/// A control period of a million plant steps: the cancel flag, set while the
/// first period is being integrated, ends the run inside that period.
#[test]
fn cancellation_is_checked_between_control_instants() {
    let mut c = Config::default();
    c.simulation.plant_step = 1e-6;
    c.simulation.control_rate = 1.0;
    c.simulation.control = ControlTiming::Sampled;
    let s = Scenario::new(&c).expect("scenario");
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = cancel.clone();
    let setter = std::thread::spawn(move || {
        std::thread::sleep(std::time::Duration::from_millis(200));
        flag.store(true, Ordering::Relaxed);
    });
    let o = s
        .simulate(
            ControllerKind::Osmc,
            Timing::Sampled { rate: 1.0 },
            0.0,
            false,
            Some(cancel),
        )
        .expect("a cancelled run is not an error");
    setter.join().expect("setter");
    assert!(o.cancelled);
    assert!(
        o.simulated_time < 1.0,
        "ran to the next control instant: t = {}",
        o.simulated_time
    );
}
