//! Scratch directories of the tests.

use std::path::{Path, PathBuf};

/// A fresh, empty directory `<temp>/<prefix>-<pid>-<name>` for one test
/// (`prefix` names the test binary, `name` the test).
///
/// # Panics
/// When the directory cannot be made.
pub fn scratch(prefix: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("{prefix}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d)
        .unwrap_or_else(|e| panic!("scratch directory {}: {e}", d.display()));
    d
}

/// The names in `dir`, sorted.
///
/// # Panics
/// When `dir` cannot be listed.
pub fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("list {}: {e}", dir.display()))
        .map(|e| match e {
            Ok(e) => e.file_name().to_string_lossy().to_string(),
            Err(e) => panic!("list {}: {e}", dir.display()),
        })
        .collect();
    v.sort();
    v
}
