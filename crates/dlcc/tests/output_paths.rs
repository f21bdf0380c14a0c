//! What `McapRecorder` does with what stands at the output path: a new or
//! regular file is written (by a rename of the finished temporary file);
//! a directory, a symbolic link, a FIFO, a device node or an input of the
//! run is refused and left exactly as it was; stale temporary files of dead
//! processes are removed by the next run, those of live processes kept.

use std::os::unix::fs::FileTypeExt as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use dlcc::output_file::{Input, OutputRefusal};
use dlcc::{DlccError, McapRecorder, StepRecord};
use test_support::names;

fn scratch(name: &str) -> PathBuf {
    test_support::scratch("dlcc-outpaths", name)
}

fn run(cmd: &str, args: &[&Path]) -> bool {
    Command::new(cmd)
        .args(args)
        .status()
        .is_ok_and(|s| s.success())
}

/// Writes a short recording to `path`.
fn record(path: &Path, inputs: Vec<Input>) -> Result<PathBuf, DlccError> {
    let mut rec = McapRecorder::create_with_inputs(path, vec!["j".into()], inputs)?;
    rec.write_step("", &StepRecord::default())?;
    rec.finish()
}

fn refusal(e: DlccError) -> OutputRefusal {
    match e {
        DlccError::OutputRefused { refusal, .. } => refusal,
        other => panic!("expected a refused output, got: {other}"),
    }
}

/// A complete recording with messages, each valid against its schema.
fn is_mcap(path: &Path) -> bool {
    let bytes = std::fs::read(path).expect("read");
    test_support::mcap::check(&bytes).is_ok_and(|r| !r.topics.is_empty())
}

#[test]
fn new_and_regular_files_are_written() {
    let dir = scratch("regular");
    let p = dir.join("run.mcap");
    record(&p, vec![]).expect("new file");
    assert!(is_mcap(&p));
    std::fs::write(&p, b"old").expect("write");
    record(&p, vec![]).expect("regular file replaced");
    assert!(is_mcap(&p));
    assert_eq!(names(&dir), ["run.mcap"]);
}

#[test]
fn fifo_is_refused_and_kept() {
    let dir = scratch("fifo");
    let p = dir.join("pipe.mcap");
    assert!(run("mkfifo", &[&p]), "mkfifo");
    let r = refusal(record(&p, vec![]).expect_err("a FIFO was accepted"));
    assert_eq!(
        r,
        OutputRefusal::Special {
            kind: "FIFO (named pipe)"
        }
    );
    assert!(std::fs::symlink_metadata(&p)
        .expect("still there")
        .file_type()
        .is_fifo());
    assert_eq!(names(&dir), ["pipe.mcap"], "no temporary file left");
}

#[test]
fn device_node_is_refused_and_kept() {
    let dir = scratch("dev");
    let p = dir.join("null");
    // mknod needs root (CI runs as root); elsewhere the case is skipped.
    if !run(
        "mknod",
        &[&p, Path::new("c"), Path::new("1"), Path::new("3")],
    ) {
        eprintln!("skipped: mknod needs root");
        return;
    }
    let r = refusal(record(&p, vec![]).expect_err("a device was accepted"));
    assert_eq!(
        r,
        OutputRefusal::Special {
            kind: "character device"
        }
    );
    assert!(std::fs::symlink_metadata(&p)
        .expect("still there")
        .file_type()
        .is_char_device());
    assert_eq!(names(&dir), ["null"]);
    // The device node is not left behind in the temporary directory.
    std::fs::remove_dir_all(&dir).expect("remove the scratch directory");
}

#[test]
fn symlinks_are_refused_whatever_they_point_to() {
    let dir = scratch("link");
    let real = dir.join("real.mcap");
    std::fs::write(&real, b"keep").expect("write");
    for (link, to) in [
        ("to-file.mcap", real.clone()),
        ("dangling.mcap", dir.join("nothing")),
        ("to-dir.mcap", dir.clone()),
    ] {
        let l = dir.join(link);
        std::os::unix::fs::symlink(&to, &l).expect("symlink");
        let r = refusal(record(&l, vec![]).expect_err("a link was accepted"));
        assert_eq!(
            r,
            OutputRefusal::Symlink {
                to: to.display().to_string()
            }
        );
        assert!(std::fs::symlink_metadata(&l)
            .expect("link kept")
            .file_type()
            .is_symlink());
    }
    assert_eq!(std::fs::read(&real).expect("read"), b"keep");
    assert!(
        !dir.join("nothing").exists(),
        "the dangling link was followed"
    );
    assert_eq!(
        names(&dir),
        ["dangling.mcap", "real.mcap", "to-dir.mcap", "to-file.mcap"]
    );
}

#[test]
fn directory_is_refused() {
    let dir = scratch("dir");
    let sub = dir.join("sub");
    std::fs::create_dir(&sub).expect("mkdir");
    let e = record(&sub, vec![]).expect_err("a directory was accepted");
    assert!(e.to_string().contains("is a directory"), "{e}");
    assert!(matches!(refusal(e), OutputRefusal::Directory(_)));
    assert!(sub.is_dir());
    assert_eq!(names(&dir), ["sub"]);
}

#[test]
fn an_input_is_never_the_output() {
    let dir = scratch("input");
    let config = dir.join("run.toml");
    std::fs::write(&config, b"[dlcc]\n").expect("write");
    let hard = dir.join("hard.toml");
    std::fs::hard_link(&config, &hard).expect("hard link");
    let input = || {
        vec![Input {
            what: "configuration".into(),
            path: config.clone(),
        }]
    };
    for out in [
        config.clone(),
        dir.join(".").join("run.toml"),
        dir.join("..")
            .join(dir.file_name().expect("name"))
            .join("run.toml"),
        hard.clone(),
    ] {
        let r = refusal(record(&out, input()).expect_err("an input was overwritten"));
        assert_eq!(
            r,
            OutputRefusal::IsInput {
                what: "configuration".into(),
                input: config.display().to_string()
            },
            "{}",
            out.display()
        );
    }
    assert_eq!(std::fs::read(&config).expect("read"), b"[dlcc]\n");
    record(&dir.join("other.mcap"), input()).expect("another path is fine");
}

#[test]
fn a_target_changed_during_the_run_is_checked_again() {
    let dir = scratch("late");
    let p = dir.join("late.mcap");
    let mut rec = McapRecorder::create(&p, vec![]).expect("create");
    rec.write_step("", &StepRecord::default()).expect("write");
    assert!(run("mkfifo", &[&p]), "mkfifo");
    let r = refusal(rec.finish().expect_err("renamed over a FIFO"));
    assert!(matches!(r, OutputRefusal::Special { .. }), "{r}");
    assert!(std::fs::symlink_metadata(&p)
        .expect("kept")
        .file_type()
        .is_fifo());
    assert_eq!(names(&dir), ["late.mcap"], "the temporary file is removed");
}

#[test]
fn stale_temp_files_of_dead_processes_are_removed() {
    let dir = scratch("stale");
    // A PID that is gone: a child that has exited and been reaped.
    let mut child = Command::new("true").spawn().expect("spawn");
    let dead = child.id();
    child.wait().expect("wait");
    // A PID that is alive for the duration of the test.
    let mut sleeper = Command::new("sleep").arg("60").spawn().expect("spawn");
    let live = sleeper.id();
    let me = std::process::id();
    let stale = |pid: u32| format!(".run.mcap.tmp-{pid}");
    for f in [
        stale(dead),
        stale(live),
        stale(me),
        // Not our exact pattern for this target: kept.
        format!(".run.mcap.tmp-{dead}x"),
        format!(".other.mcap.tmp-{dead}"),
        format!("run.mcap.tmp-{dead}"),
    ] {
        std::fs::write(dir.join(f), b"partial").expect("write");
    }
    // A link that has the pattern is not a file of ours either.
    let linked = format!(".run.mcap.tmp-{}", u32::MAX);
    std::os::unix::fs::symlink(dir.join("nowhere"), dir.join(&linked)).expect("symlink");
    let mut rec = McapRecorder::create(dir.join("run.mcap"), vec![]).expect("create");
    let mut removed: Vec<String> = rec
        .removed_stale()
        .iter()
        .map(|p| p.file_name().expect("name").to_string_lossy().to_string())
        .collect();
    removed.sort();
    let mut expected = vec![stale(dead), stale(me)];
    expected.sort();
    assert_eq!(removed, expected);
    rec.write_step("", &StepRecord::default()).expect("write");
    rec.finish().expect("finish");
    let _ = sleeper.kill();
    let _ = sleeper.wait();
    let mut kept = vec![
        stale(live),
        format!(".run.mcap.tmp-{dead}x"),
        format!(".other.mcap.tmp-{dead}"),
        format!("run.mcap.tmp-{dead}"),
        linked,
        "run.mcap".to_string(),
    ];
    kept.sort();
    assert_eq!(names(&dir), kept);
}
