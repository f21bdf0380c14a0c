//! Helpers of the CLI tests: the built binary, scratch directories, child
//! processes with a deadline, signals, and the MCAP files read back (every
//! message checked against its channel's schema).
#![allow(dead_code, unused_imports)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::time::{Duration, Instant};

/// How long a child may run before the test gives up on it (the machine is
/// shared: generous).
pub const DEADLINE: Duration = Duration::from_secs(300);

/// The `cooparm` binary under test.
pub fn cooparm() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cooparm"))
}

pub use test_support::mcap::read_checked as read_mcap;
pub use test_support::names;

/// A fresh, empty scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    test_support::scratch("cooparm-cli", name)
}

/// A configuration of a short run: a 1 s Z path (a simulation is a fraction
/// of a second) with the finite horizon matched to it.
pub const SHORT_RUN: &str = "[path.z]\nduration = 1.0\n[controller]\nfinal_time = 1.0\n";

/// A configuration whose DLCC search runs for tens of seconds: one
/// controller, one timing model, the paper's 6 s path.
pub const LONG_SEARCH: &str =
    "[controller]\nwhich = \"osmc\"\n[simulation]\ncontrol = \"continuous\"\n";

/// Writes `text` to `dir/name` and returns the path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p
}

/// Runs `cmd` to the end (within [`DEADLINE`]) and returns its output.
pub fn run(cmd: &mut Command) -> Output {
    let child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn cooparm");
    let pid = child.id();
    let watchdog = std::thread::spawn(move || {
        let start = Instant::now();
        while start.elapsed() < DEADLINE {
            std::thread::sleep(Duration::from_millis(200));
            if !Path::new(&format!("/proc/{pid}")).exists() {
                return;
            }
        }
        signal(pid, "KILL");
    });
    let out = child.wait_with_output().expect("wait");
    drop(watchdog);
    out
}

/// Sends `SIG<name>` to `pid` with kill(1).
pub fn signal(pid: u32, name: &str) {
    let ok = Command::new("kill")
        .args(["-s", name, &pid.to_string()])
        .status()
        .is_ok_and(|s| s.success());
    assert!(ok, "kill -s {name} {pid}");
}

/// Waits for `child` to exit within [`DEADLINE`]; kills it and panics otherwise.
pub fn wait(child: &mut Child) -> ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(s) = child.try_wait().expect("try_wait") {
            return s;
        }
        if start.elapsed() > DEADLINE {
            let _ = child.kill();
            panic!("cooparm did not exit within {DEADLINE:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Waits until `cond` holds (within [`DEADLINE`]); panics otherwise.
pub fn wait_until(what: &str, mut cond: impl FnMut() -> bool) {
    let start = Instant::now();
    while !cond() {
        assert!(start.elapsed() < DEADLINE, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The temporary file that a `cooparm` process `pid` writes for `target`.
pub fn temp_of(target: &Path, pid: u32) -> PathBuf {
    let name = target.file_name().expect("name").to_string_lossy();
    target.with_file_name(format!(".{name}.tmp-{pid}"))
}
