//! The command line: bad input gives a clear message and a non-zero exit, never a panic.

use std::process::Command;

fn cl_bench(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_cl-bench"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A file `name` holding `text` in a scratch directory removed with the guard returned with it.
fn temp(name: &str, text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let guard = tempfile::Builder::new()
        .prefix("cl-bench-cli-")
        .tempdir()
        .unwrap();
    let p = guard.path().join(name);
    std::fs::write(&p, text).unwrap();
    (guard, p)
}

#[test]
fn config_prints_a_configuration_that_parses_back() {
    let (ok, text, _) = cl_bench(&["config"]);
    assert!(ok);
    assert!(text.contains("[task.reference]") && text.contains("[learner]"));
    arm_task::config::BenchConfig::from_toml(&text).unwrap();
    let (ok, text, _) = cl_bench(&["config", "--learner", "paper"]);
    assert!(ok);
    assert!(text.contains("winner = \"dispersion\""), "{text}");
}

/// A preset carries its task: `--learner sample-efficient` trains and prints the learner on the task it was chosen on
/// (the comparison's row of that name), and `train` says which task it trains on.
#[test]
fn a_preset_gives_its_own_task_and_the_command_says_which() {
    use arm_task::config::BenchConfig;
    use arm_task::preset::Preset;
    let (ok, text, _) = cl_bench(&["config", "--learner", "sample-efficient"]);
    assert!(ok);
    let printed = BenchConfig::from_toml(&text).unwrap();
    assert_eq!(printed.task, Preset::SampleEfficient.task());
    assert_eq!(printed.learner, Preset::SampleEfficient.learner());
    let dir_guard = tempfile::Builder::new()
        .prefix("cl-bench-preset-")
        .tempdir()
        .unwrap();
    let dir = dir_guard.path().join("scratch");
    let out = dir.to_str().unwrap();
    let (ok, _, err) = cl_bench(&[
        "train",
        "--learner",
        "sample-efficient",
        "--runs",
        "1",
        "--iterations",
        "200",
        "--out",
        out,
    ]);
    assert!(ok, "{err}");
    assert!(
        err.contains("task: the paper's task with the fifth, finer position detector"),
        "{err}"
    );
    let train: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("train.json")).unwrap()).unwrap();
    let task: arm_task::config::TaskConfig =
        serde_json::from_value(train["config"]["task"].clone()).unwrap();
    assert_eq!(task, Preset::SampleEfficient.task());
    // With a configuration file, its task is kept and the command says it is not the preset's.
    let (_config_guard, config) = temp("paper-task.toml", &cl_bench(&["config"]).1);
    let (ok, _, err) = cl_bench(&[
        "train",
        "--config",
        config.to_str().unwrap(),
        "--learner",
        "sample-efficient",
        "--runs",
        "1",
        "--iterations",
        "200",
        "--out",
        out,
        "--force",
    ]);
    assert!(ok, "{err}");
    assert!(
        err.contains("task: the configuration's, not the paper's task with the fifth"),
        "{err}"
    );
}

#[test]
fn bad_configurations_fail_with_the_field_and_no_panic() {
    let (_, good, _) = cl_bench(&["config"]);
    let cases = [
        (
            "steepness",
            good.replace("steepness = 23.0", "steepness = -1.0"),
            "task.reference.steepness",
        ),
        (
            "gamma",
            good.replace("gamma = 0.7", "gamma = 1.5"),
            "learner.target.gamma",
        ),
        (
            "features",
            good.replacen("features = 22", "features = 0", 1),
            "task.detectors[0].features",
        ),
        (
            "unknown",
            good.replace("[task.integral]", "[task.integral]\nwindup = 3"),
            "windup",
        ),
        ("type", good.replace("runs = 10", "runs = \"many\""), "runs"),
        (
            "period",
            good.replace("control_period = 0.05", "control_period = 0.0"),
            "task.control_period",
        ),
        (
            "non-finite",
            good.replace("steepness = 23.0", "steepness = inf"),
            "task.reference.steepness",
        ),
        (
            "nan",
            good.replace("voltage_limit = 48.0", "voltage_limit = nan"),
            "task.voltage_limit",
        ),
        (
            "range",
            good.replace("duration_min = 1.5", "duration_min = 99.0"),
            "task.reference.duration_max",
        ),
        (
            "gamma-negative",
            good.replace("gamma = 0.7", "gamma = -0.1"),
            "learner.target.gamma",
        ),
    ];
    for (name, text, field) in cases {
        assert_ne!(text, good, "case {name} did not edit the configuration");
        let (_p_guard, p) = temp(&format!("{name}.toml"), &text);
        let (ok, _, err) = cl_bench(&["tune-pid", "--config", p.to_str().unwrap()]);
        assert!(!ok, "case {name} succeeded");
        assert!(err.contains(field), "case {name}: {err}");
        assert!(!err.contains("panicked"), "case {name}: {err}");
    }
    let (ok, _, err) = cl_bench(&["tune-pid", "--config", "/nonexistent/cl-bench.toml"]);
    assert!(
        !ok && err.contains("/nonexistent/cl-bench.toml") && !err.contains("panicked"),
        "{err}"
    );
}

#[test]
fn tune_pid_prints_the_ultimate_point_and_the_gains() {
    let (ok, text, err) = cl_bench(&["tune-pid"]);
    assert!(ok, "{err}");
    for needle in ["K_u =", "T_u =", "K_p =", "T_i =", "T_d =", "MSE"] {
        assert!(text.contains(needle), "missing {needle}: {text}");
    }
}

#[test]
fn train_then_eval_round_trips_a_rule_set() {
    let dir_guard = tempfile::Builder::new()
        .prefix("cl-bench-train-")
        .tempdir()
        .unwrap();
    let dir = dir_guard.path().join("scratch");
    let out = dir.to_str().unwrap();
    let (ok, text, err) = cl_bench(&[
        "train",
        "--runs",
        "1",
        "--iterations",
        "300",
        "--out",
        out,
        "--name",
        "t",
    ]);
    assert!(ok, "{err}");
    assert!(text.contains("outputs in"), "{text}");
    let rules = dir.join("runs").join("t-0.rules.json");
    assert!(rules.is_file());
    let (ok, text, err) = cl_bench(&["eval", rules.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(text.contains("MSE"), "{text}");
    let (_bad_guard, bad) = temp(
        "bad-rules.json",
        "{\"format\": \"cl-core/rules\", \"version\": 99}",
    );
    let (ok, _, err) = cl_bench(&["eval", bad.to_str().unwrap()]);
    assert!(!ok && !err.contains("panicked"), "{err}");
}

#[test]
fn train_stopped_and_resumed_gives_the_uninterrupted_rule_set() {
    let base_guard = tempfile::Builder::new()
        .prefix("cl-bench-resume-cli-")
        .tempdir()
        .unwrap();
    let base = base_guard.path().join("scratch");
    let out = |name: &str| base.join(name).to_str().unwrap().to_string();
    let train = |dir: &str, extra: &[&str]| {
        let mut args = vec![
            "train",
            "--runs",
            "2",
            "--iterations",
            "300",
            "--out",
            dir,
            "--name",
            "t",
        ];
        args.extend_from_slice(extra);
        cl_bench(&args)
    };
    let whole = out("whole");
    let (ok, _, err) = train(&whole, &[]);
    assert!(ok, "{err}");
    let sliced = out("sliced");
    let (ok, text, err) = train(
        &sliced,
        &["--stop-after", "120", "--checkpoint-every", "50"],
    );
    assert!(ok, "{err}");
    assert!(
        text.contains("--checkpoint-every 50 --resume") && !text.contains("--stop-after 120"),
        "{text}"
    );
    assert!(err.contains("continue with"), "{err}");
    // Resuming with another protocol is refused before anything runs.
    let (ok, _, err) = train(&sliced, &["--resume", "--seed", "8"]);
    assert!(
        !ok && err.contains("another task, protocol or learner"),
        "{err}"
    );
    let (ok, _, err) = train(&sliced, &["--resume"]);
    assert!(ok, "{err}");
    for k in 0..2 {
        let a = std::fs::read(base.join(format!("whole/runs/t-{k}.rules.json"))).unwrap();
        let b = std::fs::read(base.join(format!("sliced/runs/t-{k}.rules.json"))).unwrap();
        assert!(a == b, "run {k}: the resumed rule set differs");
    }
    // A truncated checkpoint fails that run with a clear message, and no panic.
    let broken = out("broken");
    let (ok, _, err) = train(&broken, &["--stop-after", "120"]);
    assert!(ok, "{err}");
    let ck = base.join("broken/runs/t-0.checkpoint.json");
    let text = std::fs::read_to_string(&ck).unwrap();
    std::fs::write(&ck, &text[..text.len() / 3]).unwrap();
    let (ok, _, err) = train(&broken, &["--resume"]);
    assert!(!ok, "a truncated checkpoint was accepted");
    assert!(
        err.contains("t-0.checkpoint.json") && err.contains("truncated"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

/// `compact()` at its capacity: the rule set and `train.json` (timing fields aside) of a run stopped and resumed while
/// it evicts are those of the uninterrupted run.
#[test]
fn a_compact_run_resumed_while_it_evicts_gives_the_uninterrupted_results() {
    let base_guard = tempfile::Builder::new()
        .prefix("cl-bench-resume-compact-")
        .tempdir()
        .unwrap();
    let base = base_guard.path().join("scratch");
    let out = |name: &str| base.join(name).to_str().unwrap().to_string();
    // The capacity (7 457 rules) is reached after about 11 600 iterations of the paper's task.
    let train = |dir: &str, extra: &[&str]| {
        let mut args = vec![
            "train",
            "--learner",
            "compact",
            "--runs",
            "1",
            "--iterations",
            "14000",
            "--out",
            dir,
        ];
        args.extend_from_slice(extra);
        let (ok, _, err) = cl_bench(&args);
        assert!(ok, "{err}");
    };
    let (whole, sliced) = (out("whole"), out("sliced"));
    train(&whole, &[]);
    train(&sliced, &["--stop-after", "12500"]);
    train(&sliced, &["--resume"]);
    let read = |dir: &str, file: &str| std::fs::read_to_string(base.join(dir).join(file)).unwrap();
    let rules = read("whole", "runs/train-0.rules.json");
    let evictions: serde_json::Value = serde_json::from_str(&rules).unwrap();
    assert!(
        evictions["counters"]["evictions"].as_u64().unwrap() > 0,
        "the run did not reach its capacity"
    );
    assert!(
        rules == read("sliced", "runs/train-0.rules.json"),
        "the resumed rule set differs"
    );
    let result = |dir: &str| {
        let v: serde_json::Value = serde_json::from_str(&read(dir, "train.json")).unwrap();
        cl_experiment::report::without_timing(&v)
    };
    assert_eq!(result("whole"), result("sliced"));
}

#[test]
fn bad_rule_sets_fail_clearly() {
    let base_guard = tempfile::Builder::new()
        .prefix("cl-bench-rules-")
        .tempdir()
        .unwrap();
    let base = base_guard.path().join("scratch");
    let out = base.to_str().unwrap();
    let (_, good_cfg, _) = cl_bench(&["config"]);
    let (_other_guard, other) = temp(
        "other-problem.toml",
        &good_cfg.replacen("features = 22", "features = 10", 1),
    );
    let (ok, _, err) = cl_bench(&[
        "train",
        "--runs",
        "1",
        "--iterations",
        "100",
        "--out",
        out,
        "--name",
        "r",
        "--config",
        other.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let other_rules = base.join("runs/r-0.rules.json");
    let text = std::fs::read_to_string(&other_rules).unwrap();
    let cases = [
        (
            "truncated",
            text[..text.len() / 2].to_string(),
            "r-truncated",
        ),
        ("not json", "rules".to_string(), "r-not json"),
        ("empty", String::new(), "r-empty"),
        (
            "version",
            text.replacen("\"version\": 2", "\"version\": 7", 1),
            "version",
        ),
        (
            "changed digit",
            text.replacen("\"gamma\": 0.7", "\"gamma\": 0.8", 1),
            "checksum",
        ),
        (
            "format",
            text.replacen("cl-core/rules", "cl-core/other", 1),
            "format",
        ),
    ];
    for (name, body, needle) in cases {
        assert_ne!(body, text, "case {name} did not change the file");
        let (_p_guard, p) = temp(&format!("r-{name}.json"), &body);
        let (ok, _, err) = cl_bench(&["eval", p.to_str().unwrap()]);
        assert!(!ok, "case {name} was accepted");
        assert!(
            err.contains(needle) || err.contains(&format!("r-{name}.json")),
            "case {name}: {err}"
        );
        assert!(!err.contains("panicked"), "case {name}: {err}");
    }
    // A rule set of another problem is refused against the default configuration.
    let (ok, _, err) = cl_bench(&["eval", other_rules.to_str().unwrap()]);
    assert!(
        !ok && err.contains("another problem") && !err.contains("panicked"),
        "{err}"
    );
}

/// Runs `cl-bench args` with its standard output a pipe whose reader has already gone.
fn with_closed_stdout(args: &[&str]) -> std::process::Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_cl-bench"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Close the read end before the command writes (tune-pid runs its experiments first).
    drop(child.stdout.take());
    child.wait_with_output().unwrap()
}

#[test]
fn a_closed_standard_output_is_not_a_panic() {
    for args in [&["tune-pid"][..], &["config"][..]] {
        let out = with_closed_stdout(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.success(),
            "{args:?}: {:?}, stderr: {stderr}",
            out.status
        );
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(!stderr.contains("warning"), "{args:?}: {stderr}");
    }
}

#[test]
fn compare_refuses_bad_counts_and_a_bad_external_file_before_writing() {
    let out_guard = tempfile::Builder::new()
        .prefix("cl-bench-cli-compare-")
        .tempdir()
        .unwrap();
    let out = out_guard.path().join("scratch");
    let out = out.to_str().unwrap();
    for (args, needle) in [
        (
            vec!["compare", "--runs", "0", "--out", out],
            "--runs 0: an integer in 1..=",
        ),
        (
            vec!["compare", "--iterations", "0", "--out", out],
            "--iterations 0: an integer in 1..=",
        ),
        (vec!["tune-baselines", "--runs", "0"], "--runs 0"),
        (
            vec!["compare", "--stop-after", "0", "--out", out],
            "--stop-after 0",
        ),
        (
            vec!["compare", "--quick", "--resume", "--out", out],
            "--resume needs",
        ),
    ] {
        let (ok, _, err) = cl_bench(&args);
        assert!(!ok && err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let (_bad_guard, bad) = temp(
        "external.json",
        "{\"format\": \"cl-control/external-method/1\"}",
    );
    let (ok, _, err) = cl_bench(&["compare", "--external", bad.to_str().unwrap(), "--out", out]);
    assert!(!ok && err.contains("external.json"), "{err}");
    assert!(
        !std::path::Path::new(out).exists(),
        "nothing is written before the inputs are checked"
    );
}
