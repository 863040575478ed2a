//! What the tests that run the `cl-bench` binary share.

use std::path::PathBuf;
use std::process::Command;

/// Runs cl-bench with `args` and the variables `env`: its exit code and standard error; fails the test on a
/// signal or a panic.
pub fn run(args: &[&str], env: &[(&str, &str)]) -> (i32, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_cl-bench"));
    cmd.args(args);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let out = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    let code = out
        .status
        .code()
        .unwrap_or_else(|| panic!("{args:?} was killed by a signal: {err}"));
    assert!(!err.contains("panicked"), "{err}");
    (code, err)
}

/// A fresh scratch path for the test `name` of the subject `subject`, not yet created, inside a temporary directory
/// that is removed with the guard returned with it (when the test ends, pass or fail).
pub fn scratch(subject: &str, name: &str) -> (tempfile::TempDir, PathBuf) {
    let guard = tempfile::Builder::new()
        .prefix(&format!("cl-bench-{subject}-{name}-"))
        .tempdir()
        .unwrap();
    let dir = guard.path().join(name);
    (guard, dir)
}
