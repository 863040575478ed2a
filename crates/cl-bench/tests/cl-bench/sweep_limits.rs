//! A sweep specification is bounded as a whole: learners × master seeds within each field's own limit can still be
//! too many cells to hold, and that is refused naming the specification and the limit, before anything is allocated
//! or written.

use std::fs;
use std::process::Command;

use crate::common::scratch;

/// A specification of `learners` learners × `seeds` master seeds.
fn spec(learners: usize, seeds: usize) -> String {
    let mut text = format!(
        "protocol = \"quick\"\nruns = 1\niterations = 10\n[seeds]\nfirst = 1\ncount = {seeds}\n"
    );
    for i in 0..learners {
        text.push_str(&format!(
            "[[learners]]\nname = \"l{i}\"\npreset = \"paper\"\n"
        ));
    }
    text
}

#[test]
fn a_sweep_of_too_many_cells_is_refused_naming_the_spec_and_the_limit() {
    let (_dir_guard, dir) = scratch("sweep-limits", "cells");
    fs::create_dir_all(&dir).unwrap();
    let path = dir.join("big.toml");
    // Each field at its own limit: 1 000 learners × 10 000 master seeds.
    fs::write(&path, spec(1_000, 10_000)).unwrap();
    let out = dir.join("out");
    // Under a 2 GB address-space limit, so that a regression aborts this process instead of exhausting the machine.
    let status = Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 2000000 && exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_cl-bench"))
        .args(["sweep", "--spec"])
        .arg(&path)
        .arg("--out")
        .arg(&out)
        .env("RAYON_NUM_THREADS", "1")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&status.stderr);
    assert_eq!(status.status.code(), Some(1), "{err}");
    for named in [
        "big.toml",
        "learners × seeds.count",
        "1000 × 10000 = 10000000 cells",
        "at most 100000 cells",
    ] {
        assert!(err.contains(named), "{named} not in: {err}");
    }
    assert!(!err.contains("panicked") && !out.exists(), "{err}");
}
