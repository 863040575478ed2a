//! The `cl-suite` binary's commands on one task: `train` then `eval` on short budgets, a training stopped and resumed
//! into the uninterrupted one's files, run 0 of a master seed equal to the committed quick suite's cell, a task's
//! comparison checked against its section of the committed suite, and the refusals of a bad task, learner, rule file
//! or configuration.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

/// The workspace root: the binary reads the committed reports relative to it.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs cl-suite with `args` from the workspace root: its exit code, standard output and standard error; fails the
/// test on a signal or a panic.
fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_cl-suite"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    let code = out
        .status
        .code()
        .unwrap_or_else(|| panic!("{args:?} was killed by a signal: {stderr}"));
    assert!(!stderr.contains("panicked"), "{stderr}");
    (code, stdout, stderr)
}

/// Runs cl-suite and fails the test unless it succeeds; its standard output.
fn ok(args: &[&str]) -> String {
    let (code, stdout, stderr) = run(args);
    assert_eq!(code, 0, "{args:?}: {stderr}");
    stdout
}

/// A fresh scratch path for the test `name`, not yet created, inside a directory removed with the guard returned
/// with it.
fn scratch(name: &str) -> (tempfile::TempDir, PathBuf) {
    let guard = tempfile::Builder::new()
        .prefix(&format!("cl-suite-cli-{name}-"))
        .tempdir()
        .unwrap();
    let d = guard.path().join(name);
    (guard, d)
}

fn json(path: &Path) -> Value {
    serde_json::from_str(&fs::read_to_string(path).unwrap()).unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `text` for the rest of the test run (a test's scratch path in a table of arguments).
fn leak(text: &str) -> &'static str {
    Box::leak(text.to_string().into_boxed_str())
}

#[test]
fn train_then_eval_scores_the_saved_rules_as_the_training_did_on_two_tasks() {
    for (task, iterations) in [("pendulum-swingup", "3000"), ("two-link", "2000")] {
        let (_guard, out) = scratch(&format!("train-eval-{task}"));
        ok(&[
            "train",
            "--task",
            task,
            "--iterations",
            iterations,
            "--out",
            s(&out),
        ]);
        let train = json(&out.join("train.json"));
        assert_eq!(train["format"], "cl-suite/train");
        assert_eq!(train["task"], task);
        let run = &train["runs"][0];
        let rules = out.join(run["rules"].as_str().unwrap());
        assert!(rules.is_file(), "{}", rules.display());
        assert!(out.join("runs/cl-tuned-0.json").is_file());
        let scores = out.join("eval.json");
        ok(&["eval", "--task", task, s(&rules), "--json", s(&scores)]);
        let eval = json(&scores);
        assert_eq!(eval["test"], run["test"], "{task}");
        assert_eq!(eval["tuning"], run["tuning"], "{task}");
        assert_eq!(eval["normalised"], run["normalised"], "{task}");
        fs::remove_dir_all(&out).unwrap();
    }
}

#[test]
fn run_zero_of_a_master_seed_is_the_quick_suites_cell_of_that_seed() {
    let suite = json(&root().join("docs/results/suite/quick/suite.json"));
    let task = suite["tasks"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["name"] == "pendulum-balance")
        .unwrap();
    for learner in ["cl-tuned", "q-tuned"] {
        let (_guard, out) = scratch(&format!("cell-{learner}"));
        ok(&[
            "train",
            "--task",
            "pendulum-balance",
            "--quick",
            "--learner",
            learner,
            "--seed",
            "2029",
            "--out",
            s(&out),
        ]);
        let train = json(&out.join("train.json"));
        let row = task["learners"]
            .as_array()
            .unwrap()
            .iter()
            .find(|l| l["name"] == learner)
            .unwrap();
        assert_eq!(
            train["runs"][0]["mean_test"], row["mean_test"][1],
            "{learner}"
        );
        assert_eq!(
            train["runs"][0]["mean_tuning"], row["mean_tuning"][1],
            "{learner}"
        );
        assert_eq!(train["simple"], task["simple"]);
        assert_eq!(train["reference"], task["reference"]);
        fs::remove_dir_all(&out).unwrap();
    }
}

#[test]
fn a_stopped_training_resumes_into_the_uninterrupted_ones_files() {
    for (task, learner) in [
        ("two-link", "cl-tuned"),
        ("cartpole-swingup", "sarsa-tuned"),
    ] {
        let (task, learner): (&'static str, &'static str) = (task, learner);
        let ((_whole_guard, whole), (_sliced_guard, sliced)) = (
            scratch(&format!("whole-{task}")),
            scratch(&format!("sliced-{task}")),
        );
        let (w, sl) = (s(&whole), s(&sliced));
        let args = |out: &'static str, more: &[&'static str]| -> Vec<&'static str> {
            let mut a = vec![
                "train",
                "--task",
                task,
                "--learner",
                learner,
                "--iterations",
                "3000",
            ];
            a.extend(["--runs", "2", "--checkpoint-every", "1000", "--out", out]);
            a.extend(more);
            a
        };
        let (w, sl): (&'static str, &'static str) = (leak(w), leak(sl));
        ok(&args(w, &[]));
        let said = ok(&args(sl, &["--stop-after", "1000"]));
        assert!(
            said.contains("continue with: cl-suite train --task"),
            "{said}"
        );
        let hint = said.split("continue with: ").nth(1).unwrap_or_default();
        assert!(
            hint.trim_end().ends_with("--resume") && !hint.contains("--stop-after"),
            "{said}"
        );
        assert!(!sliced.join("train.json").exists());
        assert!(
            sliced
                .join(format!("runs/{learner}-0.checkpoint.json"))
                .is_file()
        );
        ok(&args(sl, &["--resume", "--stop-after", "1000"]));
        ok(&args(sl, &["--resume"]));
        let (a, b) = (
            json(&whole.join("train.json")),
            json(&sliced.join("train.json")),
        );
        assert_eq!(a["runs"], b["runs"], "{task}");
        for k in 0..2 {
            let file = format!("runs/{learner}-{k}.rules.json");
            if learner.starts_with("cl") {
                assert_eq!(
                    fs::read(whole.join(&file)).unwrap(),
                    fs::read(sliced.join(&file)).unwrap()
                );
            }
        }
        // A resume of another invocation is refused, naming what differs.
        let (code, _, err) = run(&args(sl, &["--seed", "7", "--resume"]));
        assert_eq!(code, 1, "{err}");
        assert!(err.contains("invocation"), "{err}");
        for d in [whole, sliced] {
            fs::remove_dir_all(d).unwrap();
        }
    }
}

#[test]
fn a_tasks_quick_comparison_matches_its_section_of_the_committed_suite() {
    let (_guard, out) = scratch("compare");
    let said = ok(&[
        "compare",
        "--task",
        "pendulum-balance",
        "--quick",
        "--check",
        "--out",
        s(&out),
    ]);
    assert!(said.contains("matches its section"), "{said}");
    assert!(out.join("pendulum-balance/cells").is_dir());
    let md = fs::read_to_string(out.join("COMPARISON.md")).unwrap();
    assert!(md.contains("| cl-tuned | 2 |"), "{md}");
    // A changed section of the golden copy would be named: the check compares numbers, not just shapes.
    let report = json(&out.join("comparison.json"));
    assert_eq!(report["task"]["name"], "pendulum-balance");
    assert_eq!(report["plan"]["seeds"], serde_json::json!([2028, 2029]));
    fs::remove_dir_all(&out).unwrap();
}

#[test]
fn a_config_file_trains_its_own_learner_and_a_bad_one_is_refused() {
    let (_guard, out) = scratch("config");
    fs::create_dir_all(&out).unwrap();
    let toml = out.join("mine.toml");
    let printed = ok(&["--help"]);
    assert!(
        printed.contains("tasks: arm, pendulum-swingup"),
        "{printed}"
    );
    // `cl-bench config`'s file: its arm task and protocol are said to be unused.
    fs::write(
        &toml,
        arm_task::config::BenchConfig::paper().to_toml().unwrap(),
    )
    .unwrap();
    let run_dir = out.join("run");
    ok(&[
        "train",
        "--task",
        "pendulum-balance",
        "--config",
        s(&toml),
        "--iterations",
        "2000",
        "--out",
        s(&run_dir),
    ]);
    let train = json(&run_dir.join("train.json"));
    assert_eq!(train["name"], "custom");
    assert!(run_dir.join("runs/custom-0.rules.json").is_file());
    fs::write(&toml, "[learner]\nno_such_field = 1\n").unwrap();
    let (code, _, err) = run(&["train", "--task", "pendulum-balance", "--config", s(&toml)]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("mine.toml") && err.contains("no_such_field"),
        "{err}"
    );
    fs::write(&toml, "[plant]\nmass = 1\n").unwrap();
    let (code, _, err) = run(&["train", "--task", "pendulum-balance", "--config", s(&toml)]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("[learner]"), "{err}");
    fs::remove_dir_all(&out).unwrap();
}

#[test]
fn bad_tasks_learners_and_rule_files_are_refused_with_what_and_where() {
    let (code, _, err) = run(&["train", "--task", "acrobot"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("acrobot") && err.contains("pendulum-swingup, cartpole-swingup"),
        "{err}"
    );
    let (code, _, err) = run(&["train"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--task is required") && err.contains("two-link"),
        "{err}"
    );
    let (code, _, err) = run(&["train", "--task", "two-link", "--learner", "dqn"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("cl-recommended, cl-tuned, sarsa-tuned"),
        "{err}"
    );
    let (code, _, err) = run(&["train", "--task", "two-link", "--learner", "q-tuned"]);
    assert_eq!(code, 1);
    assert!(err.contains("q-tuned is absent here"), "{err}");
    let (code, _, err) = run(&["train", "--task", "two-link", "--frobnicate"]);
    assert_eq!(code, 2);
    assert!(err.contains("--frobnicate"), "{err}");
    let (code, _, err) = run(&["compare", "--task", "two-link", "--shard", "0/2", "--check"]);
    assert_eq!(code, 2, "{err}");
    // Rules learned on one task, evaluated on another: refused, naming the file and the task they fit.
    let (_guard, out) = scratch("foreign");
    ok(&[
        "train",
        "--task",
        "pendulum-balance",
        "--iterations",
        "1000",
        "--out",
        s(&out),
    ]);
    let rules = out.join("runs/cl-tuned-0.rules.json");
    let (code, _, err) = run(&["eval", "--task", "cartpole-swingup", s(&rules)]);
    assert_eq!(code, 1);
    assert!(
        err.contains("cl-tuned-0.rules.json")
            && err.contains("learned on pendulum-balance, not on cartpole-swingup"),
        "{err}"
    );
    // A file that is not a rule file: refused, naming it.
    let train = out.join("train.json");
    let (code, _, err) = run(&["eval", "--task", "pendulum-balance", s(&train)]);
    assert_eq!(code, 1);
    assert!(
        err.contains("train.json") && err.contains("not a rule file"),
        "{err}"
    );
    let (code, _, err) = run(&[
        "eval",
        "--task",
        "pendulum-balance",
        s(&out.join("missing.json")),
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("missing.json"), "{err}");
    fs::remove_dir_all(&out).unwrap();
}
