//! The command line's limits and its output directory: every argument is checked before a file is touched,
//! a run whose files cannot be written is a failed run, only this tool's files are removed, one process at a time
//! writes a directory, and nothing hangs, aborts or dies of a signal.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Runs `cmd` and fails the test if it takes longer than a minute (a hang) or is killed by a signal.
fn finish(mut cmd: Command) -> (i32, String, String) {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(60);
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            child.kill().unwrap();
            panic!("{cmd:?} did not finish within a minute");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let Output {
        status,
        stdout,
        stderr,
    } = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&stderr).into_owned();
    let code = status
        .code()
        .unwrap_or_else(|| panic!("{cmd:?} was killed by a signal: {status:?}; {stderr}"));
    assert!(!stderr.contains("panicked"), "{stderr}");
    (code, String::from_utf8_lossy(&stdout).into_owned(), stderr)
}

fn cl_bench(args: &[&str]) -> (i32, String, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_cl-bench"));
    cmd.args(args);
    finish(cmd)
}

/// A fresh, empty scratch directory for one test, removed with the guard returned with it.
fn scratch(name: &str) -> (tempfile::TempDir, PathBuf) {
    let guard = tempfile::Builder::new()
        .prefix(&format!("cl-bench-out-{name}-"))
        .tempdir()
        .unwrap();
    let dir = guard.path().to_path_buf();
    (guard, dir)
}

/// A short `train` into `out` with extra arguments.
fn train(out: &Path, extra: &[&str]) -> (i32, String, String) {
    let out = out.to_str().unwrap();
    let mut args = vec![
        "train",
        "--runs",
        "1",
        "--iterations",
        "300",
        "--name",
        "t",
        "--out",
        out,
    ];
    args.extend_from_slice(extra);
    cl_bench(&args)
}

fn write_config(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let (_, good, _) = cl_bench(&["config"]);
    let text = edit(good.clone());
    assert_ne!(
        text, good,
        "{name}: the edit did not change the configuration"
    );
    let p = dir.join(format!("{name}.toml"));
    fs::write(&p, text).unwrap();
    p
}

/// An edit of the configuration's text.
type Edit = fn(String) -> String;

#[test]
fn values_that_would_abort_or_hang_later_are_refused_with_field_value_and_range() {
    let (_dir_guard, dir) = scratch("bounds");
    let cases: [(&str, Edit, &str, &str); 9] = [
        (
            "iterations",
            |t| t.replace("iterations = 50000", "iterations = 1000000000000"),
            "protocol.iterations",
            "1..=1000000000",
        ),
        (
            "duration-7",
            |t| t.replacen("duration_max = 5.5", "duration_max = 1e7", 1),
            "task.reference.duration_max",
            "10000] s",
        ),
        (
            "duration-308",
            |t| t.replacen("duration_max = 5.5", "duration_max = 1e308", 1),
            "task.reference.duration_max",
            "= 1e308",
        ),
        (
            "span",
            |t| {
                t.replacen("min = -0.39269908169872414", "min = -1.7e308", 1)
                    .replacen("max = 0.39269908169872414", "max = 1.7e308", 1)
            },
            "task.detectors[0].min",
            "= -1.7e308",
        ),
        (
            "target",
            |t| t.replacen("target_max = 1.0", "target_max = 1e308", 1),
            "task.reference.target_max",
            "[-1000, 1000] rad",
        ),
        (
            "start-plus",
            |t| t.replacen("start_angle = 0.0", "start_angle = 1e308", 1),
            "task.reference.start_angle",
            "= 1e308",
        ),
        (
            "start-minus",
            |t| t.replacen("start_angle = 0.0", "start_angle = -1e308", 1),
            "task.reference.start_angle",
            "= -1e308",
        ),
        (
            "steepness",
            |t| t.replacen("steepness = 23.0", "steepness = 1e-300", 1),
            "task.reference.steepness",
            "= 1e-300",
        ),
        (
            "exclusive-three",
            |t| {
                t.replace(
                    "exclusive = [[\"e_theta0\", \"e_theta\"]]",
                    "exclusive = [[\"e_theta0\", \"e_theta\", \"nope\"]]",
                )
            },
            "task.exclusive[0] names 3 detectors",
            "exactly two",
        ),
    ];
    for (name, edit, field, range) in cases {
        let p = write_config(&dir, name, edit);
        for command in ["tune-pid", "train"] {
            let out = dir.join(format!("out-{name}"));
            let mut args = vec![command, "--config", p.to_str().unwrap()];
            if command == "train" {
                args.extend(["--out", out.to_str().unwrap()]);
            }
            let (code, _, err) = cl_bench(&args);
            assert_eq!(code, 1, "{name} {command}: {err}");
            assert!(
                err.contains(field) && err.contains(range),
                "{name} {command}: {err}"
            );
            assert!(err.len() < 600, "{name} {command}: a long message: {err}");
            assert!(!out.exists(), "{name}: {command} touched the output");
        }
    }
}

#[test]
fn flags_that_set_loop_bounds_are_refused_naming_the_flag() {
    let (_dir_guard, dir) = scratch("flags");
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let (code, _, err) = cl_bench(&["train", "--iterations", "18446744073709551615", "--out", o]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("--iterations") && err.contains("protocol.iterations"),
        "{err}"
    );
    let (code, _, err) = cl_bench(&["train", "--runs", "100000000", "--out", o]);
    assert!(
        code == 1 && err.contains("--runs") && err.contains("1..=10000"),
        "{err}"
    );
    for threads in ["0", "100000"] {
        let (code, _, err) = cl_bench(&["reproduce", "--quick", "--threads", threads, "--out", o]);
        assert!(
            code == 1 && err.contains("--threads") && err.contains("per available core"),
            "{err}"
        );
    }
    let long = "n".repeat(300);
    let (code, _, err) = cl_bench(&["train", "--name", &long, "--out", o]);
    assert!(code == 1 && err.contains("--name"), "{err}");
    assert!(!out.exists(), "a refused argument touched the output");
}

#[test]
fn a_refused_argument_deletes_nothing() {
    let (_dir_guard, dir) = scratch("nodelete");
    let runs = dir.join("runs");
    fs::create_dir_all(&runs).unwrap();
    fs::write(runs.join("invocation.json"), "{}").unwrap();
    fs::write(runs.join("cl-0.json"), "{}").unwrap();
    let (code, _, err) = cl_bench(&[
        "reproduce",
        "--quick",
        "--threads",
        "0",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        runs.join("cl-0.json").is_file(),
        "the earlier run file was deleted"
    );
    assert!(runs.join("invocation.json").is_file());
}

#[test]
fn a_run_whose_rule_set_cannot_be_written_fails_and_is_redone_on_resume() {
    let (_dir_guard, dir) = scratch("failedwrite");
    // A directory where the rule set goes makes its rename fail.
    let blocker = dir.join("runs").join("t-0.rules.json");
    fs::create_dir_all(&blocker).unwrap();
    let (code, _, err) = train(&dir, &["--force"]);
    assert_eq!(code, 1, "a failed write exited {code}: {err}");
    assert!(
        err.contains("t-0.rules.json") && err.contains("1 run(s) failed"),
        "{err}"
    );
    let report: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("train.json")).unwrap()).unwrap();
    assert_eq!(report["result"]["failed"][0]["run"], 0, "{report}");
    assert!(
        !dir.join("runs/t-0.json").exists(),
        "the run was kept as finished"
    );
    fs::remove_dir(&blocker).unwrap();
    let (code, _, err) = train(&dir, &["--resume"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("t run 0: done"), "{err}");
    assert!(dir.join("runs/t-0.rules.json").is_file());
    assert!(!dir.join("runs/t-0.failed.json").exists());
}

#[test]
fn a_write_past_the_file_size_limit_is_a_reported_error_not_a_signal() {
    let (_dir_guard, dir) = scratch("ulimit");
    let mut cmd = Command::new("bash");
    cmd.arg("-c").arg(format!(
        "ulimit -f 64 && exec '{}' train --runs 1 --iterations 300 --name t --out '{}'",
        env!("CARGO_BIN_EXE_cl-bench"),
        dir.display()
    ));
    let (code, _, err) = finish(cmd);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("File too large") && err.contains("1 run(s) failed"),
        "{err}"
    );
}

#[test]
fn only_this_tools_files_are_removed_and_a_foreign_directory_needs_force() {
    let (_dir_guard, dir) = scratch("foreign");
    fs::write(dir.join("mine.txt"), "keep").unwrap();
    let (code, _, err) = train(&dir, &[]);
    assert_eq!(code, 1);
    assert!(
        err.contains("not written by cl-bench") && err.contains("--force"),
        "{err}"
    );
    assert!(!dir.join("runs").exists());
    let (code, _, err) = train(&dir, &["--force"]);
    assert_eq!(code, 0, "{err}");
    let runs = dir.join("runs");
    for name in ["notes.json", "t-x.json", "other-0.json", "t-7.json"] {
        fs::write(runs.join(name), "{}").unwrap();
    }
    let (code, _, err) = train(&dir, &[]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(fs::read_to_string(dir.join("mine.txt")).unwrap(), "keep");
    for name in ["notes.json", "t-x.json", "other-0.json", "t-7.json"] {
        assert!(runs.join(name).is_file(), "{name} was removed");
    }
    assert!(runs.join("t-0.json").is_file() && runs.join("t-0.rules.json").is_file());
}

#[test]
fn resume_without_the_invocation_record_is_refused() {
    let (_dir_guard, dir) = scratch("noinvocation");
    let (code, _, err) = train(&dir, &[]);
    assert_eq!(code, 0, "{err}");
    fs::remove_file(dir.join("runs/invocation.json")).unwrap();
    let (code, _, err) = train(&dir, &["--resume"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("invocation.json") && err.contains("--resume"),
        "{err}"
    );
    let (_empty_guard, empty) = scratch("noinvocation-empty");
    let (code, _, err) = train(&empty, &["--resume"]);
    assert!(code == 1 && err.contains("invocation.json"), "{err}");
}

#[test]
fn a_second_process_on_the_same_directory_fails_at_once_naming_the_holder() {
    let (_dir_guard, dir) = scratch("lock");
    let mut holder = fs::OpenOptions::new()
        .create(true)
        .truncate(true)
        .write(true)
        .open(dir.join(".cl-bench.lock"))
        .unwrap();
    holder.try_lock().unwrap();
    std::io::Write::write_all(&mut holder, b"4242\n").unwrap();
    let started = Instant::now();
    let (code, _, err) = train(&dir, &[]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("pid 4242") && err.contains("another cl-bench"),
        "{err}"
    );
    assert!(started.elapsed() < Duration::from_secs(10));
    assert!(!dir.join("runs/t-0.json").exists() && !dir.join("train.json").exists());
    drop(holder);
    let (code, _, err) = train(&dir, &[]);
    assert_eq!(code, 0, "{err}");
    let pid = fs::read_to_string(dir.join(".cl-bench.lock")).unwrap();
    assert!(pid.trim().parse::<u32>().is_ok(), "{pid}");
}

#[test]
fn stale_temporaries_are_removed_at_start() {
    let (_dir_guard, dir) = scratch("stale");
    let (code, _, err) = train(&dir, &["--stop-after", "150"]);
    assert_eq!(code, 0, "{err}");
    let stale = [
        dir.join("runs/.t-0.json.tmp-99999"),
        dir.join(".figure2.tmp-99999.png"),
        dir.join(".train.json.tmp-1"),
    ];
    for p in &stale {
        fs::write(p, "partial").unwrap();
    }
    let (code, _, err) = train(&dir, &["--resume"]);
    assert_eq!(code, 0, "{err}");
    for p in &stale {
        assert!(!p.exists(), "{} was kept", p.display());
    }
}

/// The checkpoint of a stopped `train`, edited as JSON and sealed again with a valid checksum.
fn reseal(path: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let text = fs::read_to_string(path).unwrap();
    let object = bench_base::checksum::unseal(&text).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&object).unwrap();
    edit(&mut v);
    fs::write(
        path,
        bench_base::checksum::seal(&serde_json::to_string(&v).unwrap()),
    )
    .unwrap();
}

#[test]
fn a_hand_edited_checkpoint_is_refused_on_resume_instead_of_hanging() {
    let (_dir_guard, dir) = scratch("edited");
    let (code, _, err) = train(&dir, &["--stop-after", "150"]);
    assert_eq!(code, 0, "{err}");
    let ck = dir.join("runs/t-0.checkpoint.json");
    reseal(&ck, |v| {
        v["training"]["episode"]["stream"]["current"]["start_time"] = (-1e300).into()
    });
    let (code, _, err) = train(&dir, &["--resume"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("t-0.checkpoint.json") && err.contains("`stream`"),
        "{err}"
    );
    assert!(err.contains("-1e300") && err.len() < 800, "{err}");
}

#[test]
fn a_checkpoint_with_a_flipped_bit_is_refused_naming_the_file() {
    let (_dir_guard, dir) = scratch("flipped");
    let (code, _, err) = train(&dir, &["--stop-after", "150"]);
    assert_eq!(code, 0, "{err}");
    let ck = dir.join("runs/t-0.checkpoint.json");
    let mut bytes = fs::read(&ck).unwrap();
    // A digit of a number deep inside the file: still valid JSON, another value.
    let at = bytes.len() / 2
        + bytes[bytes.len() / 2..]
            .iter()
            .position(u8::is_ascii_digit)
            .unwrap();
    bytes[at] ^= 1;
    fs::write(&ck, &bytes).unwrap();
    let (code, _, err) = train(&dir, &["--resume"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("t-0.checkpoint.json") && err.contains("checksum mismatch"),
        "{err}"
    );
}

#[test]
fn a_kept_run_without_its_rule_set_is_done_again_on_resume() {
    let (_dir_guard, dir) = scratch("norules");
    let (code, _, err) = train(&dir, &[]);
    assert_eq!(code, 0, "{err}");
    let rules = dir.join("runs/t-0.rules.json");
    let before = fs::read(&rules).unwrap();
    fs::remove_file(&rules).unwrap();
    let (code, _, err) = train(&dir, &["--resume"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("t run 0: done") && !err.contains("kept from an earlier"),
        "{err}"
    );
    assert_eq!(fs::read(&rules).unwrap(), before, "the redone run differs");
}
