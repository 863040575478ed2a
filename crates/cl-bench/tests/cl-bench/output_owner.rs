//! An output directory is its command's: the thread count of the environment is bounded before any file is touched,
//! and a directory written by one command is refused by another, naming the owner, with its files kept.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

fn cl_bench(args: &[&str], env: &[(&str, &str)]) -> (i32, String) {
    crate::common::run(args, env)
}

fn scratch(name: &str) -> (tempfile::TempDir, PathBuf) {
    crate::common::scratch("owner", name)
}

fn train(out: &Path, env: &[(&str, &str)]) -> (i32, String) {
    let args = [
        "train",
        "--runs",
        "1",
        "--iterations",
        "300",
        "--name",
        "t",
        "--out",
        out.to_str().unwrap(),
    ];
    cl_bench(&args, env)
}

#[test]
fn a_thread_count_from_the_environment_out_of_bounds_is_refused_before_any_file_is_touched() {
    let (_dir_guard, dir) = scratch("env");
    let (code, err) = train(&dir, &[]);
    assert_eq!(code, 0, "{err}");
    let run = dir.join("runs/t-0.json");
    let kept = fs::read(&run).unwrap();
    for bad in ["100000", "0", "-3", "many", "1025"] {
        let (code, err) = train(&dir, &[("RAYON_NUM_THREADS", bad)]);
        assert_eq!(code, 1, "RAYON_NUM_THREADS={bad}: {err}");
        assert!(err.contains("RAYON_NUM_THREADS"), "{bad}: {err}");
        assert_eq!(
            fs::read(&run).unwrap(),
            kept,
            "{bad}: the earlier run was touched"
        );
    }
    let (code, err) = train(&dir, &[("RAYON_NUM_THREADS", "1")]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn a_train_directory_is_refused_by_compare_naming_train() {
    let (_dir_guard, dir) = scratch("compare");
    let (code, err) = train(&dir, &[]);
    assert_eq!(code, 0, "{err}");
    let out = dir.to_str().unwrap();
    for force in [false, true] {
        let mut args = vec!["compare", "--quick", "--out", out];
        if force {
            args.push("--force");
        }
        let (code, err) = cl_bench(&args, &[]);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains("`cl-bench train`"), "{err}");
        assert!(dir.join("runs/t-0.json").is_file());
        assert!(dir.join("runs/t-0.rules.json").is_file());
    }
}

#[test]
fn a_train_whose_runs_all_failed_says_that_no_run_finished() {
    let (_dir_guard, dir) = scratch("allfailed");
    // A directory where the rule set goes makes its rename fail, so the only run fails.
    fs::create_dir_all(dir.join("runs/t-0.rules.json")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_cl-bench"))
        .args([
            "train",
            "--runs",
            "1",
            "--iterations",
            "300",
            "--name",
            "t",
            "--force",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(text.contains("no run finished"), "{text}");
    assert!(!text.contains("NaN"), "{text}");
}
