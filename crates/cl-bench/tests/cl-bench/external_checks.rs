//! `compare --external` checks each external method's file against the comparison before any learner is trained.

use std::fs;
use std::process::Command;
use std::time::Instant;

#[test]
fn an_external_method_named_like_a_harness_method_is_refused_before_training() {
    let dir_guard = tempfile::Builder::new()
        .prefix("cl-bench-external-cli-")
        .tempdir()
        .unwrap();
    let dir = dir_guard.path().join("scratch");
    fs::create_dir_all(&dir).unwrap();
    let file = dir.join("cl.json");
    fs::write(
        &file,
        r#"{"format": "cl-control/external-method/1", "method": "cl", "label": "mine", "steps": 10,
           "memory": {"kind": "weights", "count": 1, "bytes": 8}, "cpu_seconds_per_run": 1.0,
           "test": {"reference_seeds": [1], "pid_mse": [1.0], "runs": [{"seed": 1, "mse": [1.0]}]}}"#,
    )
    .unwrap();
    let out = dir.join("out");
    let started = Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_cl-bench"))
        .args(["compare", "--quick", "--external"])
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let seconds = started.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("`method` = \"cl\"") && err.contains("cl.json"),
        "{err}"
    );
    assert!(!out.join("comparison.json").exists());
    eprintln!("refused after {seconds:.1} s");
}
