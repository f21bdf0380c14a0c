//! `cooparm layout`: the Scout's layout is the committed
//! `docs/foxglove-layout.json`; `--out` writes the file complete or not at
//! all, and never over the configuration.

mod common;

use common::*;
use serde_json::Value;

fn committed() -> Value {
    serde_json::from_str(include_str!("../docs/foxglove-layout.json"))
        .expect("docs/foxglove-layout.json")
}

#[test]
fn the_default_layout_printed_is_the_committed_one() {
    let o = run(cooparm().arg("layout"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let printed: Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
    assert_eq!(printed, committed());
}

#[test]
fn out_replaces_a_regular_file_and_never_the_configuration() {
    let dir = scratch("layout");
    let config = write(&dir, "run.toml", SHORT_RUN);
    let out = write(&dir, "layout.json", "old content");
    let o = run(cooparm()
        .args(["layout", "--config"])
        .arg(&config)
        .arg("--out")
        .arg(&out));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).expect("written");
    assert_eq!(
        serde_json::from_str::<Value>(&text).expect("JSON"),
        committed()
    );

    let o = run(cooparm()
        .args(["layout", "--config"])
        .arg(&config)
        .arg("--out")
        .arg(&config));
    assert_eq!(o.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("is the same file as the configuration"),
        "{stderr}"
    );
    assert_eq!(std::fs::read_to_string(&config).expect("kept"), SHORT_RUN);
    assert_eq!(names(&dir), ["layout.json", "run.toml"]);
}
