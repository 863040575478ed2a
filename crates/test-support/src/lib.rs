//! test-support: what the harness crates' tests share, and nothing else (a `[dev-dependencies]` entry only, never
//! published).
//!
//! - [`json_fuzz`]: adversarial edits of the JSON files the harness reads, for the file fuzz targets of
//!   `cl-experiment` (run files, checkpoints), `cl-compare` (external methods' files) and `cl-sweep` (cells).
//! - [`scratch`]: a test's own scratch directory, removed when the test ends, pass or fail.

use std::path::PathBuf;

pub mod json_fuzz;

/// A fresh, empty scratch directory named after `prefix` and `name`, removed with the guard returned with it (the
/// test keeps the guard for as long as it uses the directory).
///
/// # Panics
/// When the system's temporary directory cannot hold a new directory: the test cannot run.
pub fn scratch(prefix: &str, name: &str) -> (tempfile::TempDir, PathBuf) {
    let guard = tempfile::Builder::new()
        .prefix(&format!("{prefix}-{name}-"))
        .tempdir()
        .expect("a scratch directory in the system's temporary directory");
    let dir = guard.path().to_path_buf();
    (guard, dir)
}
