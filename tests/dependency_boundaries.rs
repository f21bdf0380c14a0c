//! The simulator (`dlcc`) and the Python wheel (`cooparm-py`) do not pull in
//! the serial port or real-time scheduling: those are `due-link`'s, and the
//! drive adaptor that needs both sides is the `path-drive` crate. Checked on
//! the dependency graph `cargo tree` prints (normal, build and dev edges),
//! against `due-link`'s, which must show both (or the check finds nothing).

use std::collections::BTreeSet;
use std::process::Command;

/// Crates only the serial link and its drive loop may depend on.
const LINK_ONLY: [&str; 2] = ["serialport", "thread-priority"];

/// The names of the packages in `package`'s dependency tree.
fn tree(package: &str) -> BTreeSet<String> {
    let o = Command::new(env!("CARGO"))
        .args([
            "tree",
            "--offline",
            "--locked",
            "--manifest-path",
            concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml"),
            "-p",
            package,
            "-e",
            "normal,build,dev",
            "--prefix",
            "none",
            "--format",
            "{p}",
        ])
        .output()
        .expect("run cargo tree");
    assert!(
        o.status.success(),
        "cargo tree -p {package}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .map(str::to_owned)
        .collect()
}

#[test]
fn the_simulator_and_the_python_wheel_have_no_serial_port_or_real_time_scheduling() {
    let link = tree("due-link");
    for name in LINK_ONLY {
        assert!(
            link.contains(name),
            "due-link's tree lacks {name}: {link:?}"
        );
    }
    for package in ["dlcc", "cooparm-py"] {
        let deps = tree(package);
        assert!(deps.contains("osmc"), "{package}'s tree: {deps:?}");
        let found: Vec<&str> = LINK_ONLY
            .into_iter()
            .filter(|n| deps.contains(*n))
            .collect();
        assert!(
            found.is_empty(),
            "{package} depends on {found:?} (through due-link?): keep the drive loop's side in path-drive"
        );
    }
}
