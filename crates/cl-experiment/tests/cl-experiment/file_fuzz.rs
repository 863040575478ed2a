//! Fuzz targets over the files results are read from: a run's result file and its rule set (kept by `--resume`),
//! an external method's file (`compare --external`) and a sweep's cell files (`merge`).
//!
//! Each case mutates a valid file ([`crate::json_fuzz`]) and reads it where the harness reads it. It must end in a
//! clear error naming the file, or in a result that passes the checks a report relies on: never a panic, and never
//! a figure no run can give. The normal test run tries a few dozen cases of each; `PROPTEST_CASES=N` is the long run
//! (`docs/reliability.md`).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use arm_task::config::TaskConfig;
use arm_task::task::Task;
use bench_base::ProtocolConfig;
use bench_base::error::chain;
use cl_core::LearnerConfig;
use cl_experiment::compare::ExternalMethod;
use cl_experiment::protocol::{RunOptions, RunResult, Silent, run_protocol};
use cl_experiment::run_files::RunFiles;
use cl_experiment::sweep::{CELLS_DIR, SPEC_FILE, Shard, SweepReport, SweepSpec};
use cl_experiment::sweep_run::{merge_dirs, run_shard};
use proptest::prelude::*;

use crate::json_fuzz::{Mutation, cases, mutate, mutation};

/// A fresh, empty scratch directory for `name`, removed with the guard returned with it.
fn scratch(name: &str) -> (tempfile::TempDir, PathBuf) {
    let guard = tempfile::Builder::new()
        .prefix(&format!("cl-file-fuzz-{name}-"))
        .tempdir()
        .unwrap();
    let dir = guard.path().to_path_buf();
    (guard, dir)
}

/// An edit of a file's JSON value, for the regression tests.
type JsonEdit = fn(&mut serde_json::Value);

/// Whether `v` is an MSE a run can give.
fn mse(v: f64) -> bool {
    v.is_finite() && v >= 0.0
}

// ---- run files ----

fn small_task() -> Task {
    let mut t = TaskConfig::paper();
    t.reference.eval_segments = 2;
    t.reference_sets.tuning.count = 1;
    t.reference_sets.test.count = 2;
    Task::new(t).unwrap()
}

fn run_protocol_config() -> ProtocolConfig {
    ProtocolConfig {
        runs: 1,
        iterations: 200,
        checkpoint_every: 100,
        reward_window: 50,
        seed: 7,
        acceptable_factor: 2.0,
    }
}

struct Finished {
    task: Task,
    learner: LearnerConfig,
    result: String,
    rules: String,
    run: RunResult,
}

/// Run 0 of `train`, finished with its rule set kept: its result file, its rule file and its result.
fn finished() -> &'static Finished {
    static F: OnceLock<Finished> = OnceLock::new();
    F.get_or_init(|| {
        let (task, learner) = (small_task(), LearnerConfig::recommended());
        let (_dir_guard, dir) = scratch("run-fixture");
        let options = RunOptions {
            keep_rules: true,
            ..RunOptions::default()
        };
        let files = RunFiles::new(Some(dir.clone()));
        let mut o = run_protocol(
            &task,
            "train",
            &learner,
            &run_protocol_config(),
            options,
            &files,
        );
        assert!(o.failed.is_empty(), "{:?}", o.failed);
        let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap();
        let (result, rules) = (read("train-0.json"), read("train-0.rules.json"));
        Finished {
            task,
            learner,
            result,
            rules,
            run: o.runs.remove(0),
        }
    })
}

/// A kept result the report can use: every MSE one a run can give, and one evaluation per reference.
fn usable(r: &RunResult, task: &Task) -> Result<(), String> {
    let s = &r.summary;
    let mses = s
        .scores
        .tuning
        .iter()
        .chain(s.scores.curve.iter().flatten())
        .chain(s.checkpoints.iter().map(|c| &c.mse))
        .chain([&s.mse, &r.evaluation.mse]);
    if let Some(bad) = mses.copied().find(|&v| !mse(v)) {
        return Err(format!("a kept MSE of {bad}"));
    }
    if s.scores.curve.len() != 1
        || s.scores.tuning.len() != task.set(arm_task::reference::SetName::Tuning).len()
        || s.scores.test().len() != task.set(arm_task::reference::SetName::Test).len()
    {
        return Err("a kept run without one MSE per reference".into());
    }
    Ok(())
}

/// Writes the mutated run files into a fresh directory and resumes the protocol there.
fn resume_mutated(result: &Mutation, rules: Option<&Mutation>) -> Result<(), TestCaseError> {
    let f = finished();
    let (_dir_guard, dir) = scratch("runs");
    std::fs::write(dir.join("train-0.json"), mutate(&f.result, result, true)).unwrap();
    let rules_text = rules.map_or_else(|| f.rules.clone(), |m| mutate(&f.rules, m, false));
    std::fs::write(dir.join("train-0.rules.json"), rules_text).unwrap();
    let options = RunOptions {
        keep_rules: true,
        resume: true,
        ..RunOptions::default()
    };
    let files = RunFiles::new(Some(dir.clone()));
    let o = run_protocol(
        &f.task,
        "train",
        &f.learner,
        &run_protocol_config(),
        options,
        &files,
    );
    if let Some(failed) = o.failed.first() {
        let named =
            failed.error.contains("train-0.json") || failed.error.contains("train-0.rules.json");
        prop_assert!(named, "the error names no file: {}", failed.error);
        return Ok(());
    }
    prop_assert_eq!(o.runs.len(), 1);
    let kept = &o.runs[0];
    if kept.summary != f.run.summary {
        usable(kept, &f.task).map_err(TestCaseError::fail)?;
    }
    Ok(())
}

// ---- external method files ----

/// The committed DQN file, read back as the comparison it was made for.
fn dqn() -> &'static (String, ExternalMethod) {
    static F: OnceLock<(String, ExternalMethod)> = OnceLock::new();
    F.get_or_init(|| {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results/deep-rl/dqn.json");
        let text = std::fs::read_to_string(&path).unwrap();
        let m = ExternalMethod::read(&path).unwrap();
        (text, m)
    })
}

/// Reads and checks a mutated external file against the comparison of the committed one.
fn external_mutated(m: &Mutation) -> Result<(), TestCaseError> {
    let (text, ours) = dqn();
    let (_dir_guard, dir) = scratch("external");
    let path = dir.join("method.json");
    std::fs::write(&path, mutate(text, m, false)).unwrap();
    let tuning = ours.tuning.as_ref().unwrap();
    let outcome = ExternalMethod::read(&path).and_then(|e| {
        e.check(
            (&ours.test.reference_seeds, Some(&ours.test.pid_mse)),
            (&tuning.reference_seeds, Some(&tuning.pid_mse)),
            &["cl", "zn_pid"],
        )
        .map(|()| e)
    });
    match outcome {
        Err(e) => {
            let message = chain(&e);
            prop_assert!(message.contains("method.json"), "no file named: {message}");
        }
        Ok(e) => {
            prop_assert!(
                e.cpu_seconds_per_run.is_finite() && e.cpu_seconds_per_run >= 0.0,
                "a CPU time of {} s was accepted",
                e.cpu_seconds_per_run
            );
            prop_assert!(e.steps >= 1, "a method of 0 training steps was accepted");
            let steps: Vec<u64> = e.curve.iter().map(|c| c.steps).collect();
            prop_assert!(
                steps.windows(2).all(|w| w[0] < w[1]) && steps.last().is_none_or(|&s| s <= e.steps),
                "curve steps {steps:?} of a method of {} steps were accepted",
                e.steps
            );
            prop_assert!(
                e.curve.iter().all(|c| !c.runs.is_empty()),
                "a curve checkpoint without runs was accepted"
            );
            let plain = |s: &str| {
                !s.is_empty()
                    && !s.contains(['|', '\n', '\r', '`'])
                    && s.chars().all(|c| !c.is_control())
            };
            prop_assert!(
                plain(&e.method) && plain(&e.label),
                "method {:?}, label {:?} were accepted",
                e.method,
                e.label
            );
        }
    }
    Ok(())
}

// ---- sweep cells ----

const SPEC: &str = r#"
protocol = "quick"
runs = 2
iterations = 200
seeds = { first = 3, count = 2 }

[[learners]]
name = "cl"
preset = "recommended"
"#;

/// A finished sweep of [`SPEC`]: its directory, its report. The directory is shared by the tests of the process, so
/// it is not a scratch directory of one test: it lives in the tests' own directory under `target/` at a fixed path,
/// replaced by every run.
fn sweep() -> &'static (PathBuf, SweepReport) {
    static F: OnceLock<(PathBuf, SweepReport)> = OnceLock::new();
    F.get_or_init(|| {
        let spec = SweepSpec::from_toml(SPEC).unwrap();
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("file-fuzz-sweep-fixture");
        let _ = std::fs::remove_dir_all(&dir);
        run_shard(&spec, Shard::ALL, &dir, false, &Silent).unwrap();
        let report = merge_dirs(std::slice::from_ref(&dir)).unwrap();
        (dir, report)
    })
}

/// Merges the sweep with one cell mutated, alone or beside the original shard.
fn merge_mutated(m: &Mutation, which: bool, beside: bool) -> Result<(), TestCaseError> {
    let (whole, report) = sweep();
    let file = if which {
        "cl-seed3.json"
    } else {
        "cl-seed4.json"
    };
    let (_dir_guard, dir) = scratch("cells");
    std::fs::create_dir_all(dir.join(CELLS_DIR)).unwrap();
    std::fs::copy(whole.join(SPEC_FILE), dir.join(SPEC_FILE)).unwrap();
    for f in ["cl-seed3.json", "cl-seed4.json"] {
        let text = std::fs::read_to_string(whole.join(CELLS_DIR).join(f)).unwrap();
        let text = if f == file {
            mutate(&text, m, false)
        } else {
            text
        };
        std::fs::write(dir.join(CELLS_DIR).join(f), text).unwrap();
    }
    let dirs = if beside {
        vec![whole.clone(), dir.clone()]
    } else {
        vec![dir.clone()]
    };
    let outcome = merge_dirs(&dirs);
    match outcome {
        Err(e) => {
            let message = chain(&e);
            prop_assert!(
                message.contains(file) || message.contains(SPEC_FILE),
                "no file named: {message}"
            );
        }
        Ok(merged) => {
            if beside {
                prop_assert_eq!(
                    &merged,
                    report,
                    "two different copies of a cell were merged"
                );
            }
            let figures = merged.learners.iter().flat_map(|l| &l.figure2_mse);
            prop_assert!(figures.copied().all(mse), "{merged:?}");
            prop_assert!(serde_json::to_string(&merged).is_ok());
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(48), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_run_files_are_refused_naming_the_file_or_kept_valid(
        result in mutation(),
        rules in proptest::option::weighted(0.3, mutation()),
    ) {
        resume_mutated(&result, rules.as_ref())?;
    }

    #[test]
    fn mutated_external_files_are_refused_naming_the_file_or_valid(m in mutation()) {
        external_mutated(&m)?;
    }

    #[test]
    fn mutated_cells_are_refused_naming_the_file_or_merged_valid(
        m in mutation(),
        which in any::<bool>(),
        beside in any::<bool>(),
    ) {
        merge_mutated(&m, which, beside)?;
    }
}

#[test]
fn the_unmutated_files_are_read_back() {
    let f = finished();
    usable(&f.run, &f.task).unwrap();
    let (_, m) = dqn();
    assert_eq!(m.method, "dqn");
    // Every committed external file passes the checks against the comparison it was made for.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results/deep-rl");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|x| x == "json") {
            let e = ExternalMethod::read(&path).unwrap();
            let t = e.tuning.as_ref().unwrap();
            e.check(
                (&e.test.reference_seeds, Some(&e.test.pid_mse)),
                (&t.reference_seeds, Some(&t.pid_mse)),
                &["cl"],
            )
            .unwrap();
        }
    }
    let (_, report) = sweep();
    assert_eq!(report.learners.len(), 1);
}

/// Found by `mutated_cells_are_refused_naming_the_file_or_merged_valid`: the PID figures of the first cell changed
/// were blamed on the second, which was whole.
#[test]
fn a_changed_pid_in_the_first_cell_names_that_cell() {
    let (whole, _) = sweep();
    let (_dir_guard, dir) = scratch("first-pid");
    std::fs::create_dir_all(dir.join(CELLS_DIR)).unwrap();
    std::fs::copy(whole.join(SPEC_FILE), dir.join(SPEC_FILE)).unwrap();
    for f in ["cl-seed3.json", "cl-seed4.json"] {
        let text = std::fs::read_to_string(whole.join(CELLS_DIR).join(f)).unwrap();
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        if f == "cl-seed3.json" {
            v["pid"]["mse"] = 0.25.into();
        }
        std::fs::write(dir.join(CELLS_DIR).join(f), v.to_string()).unwrap();
    }
    let e = chain(&merge_dirs(std::slice::from_ref(&dir)).unwrap_err());
    assert!(
        e.contains("cl-seed3.json") && e.contains("cl-seed4.json"),
        "{e}"
    );
}

/// Found by `mutated_cells_are_refused_naming_the_file_or_merged_valid`: a cell file whose master seed was edited
/// was named by the seed it claimed (`cells/cl-seed9007199254740992.json`), a file that does not exist.
#[test]
fn a_cell_file_of_another_cell_is_refused_naming_the_file() {
    let (whole, _) = sweep();
    let (_dir_guard, dir) = scratch("renamed");
    std::fs::create_dir_all(dir.join(CELLS_DIR)).unwrap();
    std::fs::copy(whole.join(SPEC_FILE), dir.join(SPEC_FILE)).unwrap();
    for f in ["cl-seed3.json", "cl-seed4.json"] {
        let text = std::fs::read_to_string(whole.join(CELLS_DIR).join(f)).unwrap();
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        if f == "cl-seed4.json" {
            v["master_seed"] = 9_007_199_254_740_992u64.into();
        }
        std::fs::write(dir.join(CELLS_DIR).join(f), v.to_string()).unwrap();
    }
    let file = dir
        .join(CELLS_DIR)
        .join("cl-seed4.json")
        .display()
        .to_string();
    for dirs in [vec![dir.clone()], vec![whole.clone(), dir.clone()]] {
        let e = chain(&merge_dirs(&dirs).unwrap_err());
        assert!(e.contains(&file) && e.contains("master_seed"), "{e}");
    }
}

/// Found by `mutated_run_files_are_refused_naming_the_file_or_kept_valid`: a result file edited to a negative MSE and
/// sealed again was kept by `--resume`.
#[test]
fn a_kept_result_with_a_negative_mse_is_refused_naming_the_field() {
    let f = finished();
    let cases: [(&str, JsonEdit); 3] = [
        ("summary.mse", |v| v["summary"]["mse"] = (-1.3e-83).into()),
        ("summary.scores.curve[0][1]", |v| {
            v["summary"]["scores"]["curve"][0][1] = (-2.0).into()
        }),
        ("summary.checkpoints[0].mse", |v| {
            v["summary"]["checkpoints"][0]["mse"] = (-0.5).into()
        }),
    ];
    for (field, edit) in cases {
        let mut v: serde_json::Value =
            serde_json::from_str(&bench_base::checksum::unseal(&f.result).unwrap()).unwrap();
        edit(&mut v);
        let (_dir_guard, dir) = scratch("negative");
        let text = bench_base::checksum::seal(&v.to_string());
        std::fs::write(dir.join("train-0.json"), text).unwrap();
        std::fs::write(dir.join("train-0.rules.json"), &f.rules).unwrap();
        let options = RunOptions {
            keep_rules: true,
            resume: true,
            ..RunOptions::default()
        };
        let files = RunFiles::new(Some(dir.clone()));
        let o = run_protocol(
            &f.task,
            "train",
            &f.learner,
            &run_protocol_config(),
            options,
            &files,
        );
        let error = &o
            .failed
            .first()
            .unwrap_or_else(|| panic!("{field}: kept"))
            .error;
        assert!(
            error.contains("train-0.json") && error.contains(field),
            "{error}"
        );
    }
}

/// A result file of the layout before version 4 (no version; the scores beside the census as `tuning_mse` and
/// `test_mse`), or of version 3, is refused on `--resume` naming the file and both versions, not read as corrupt.
#[test]
fn a_result_file_of_another_version_is_refused_naming_both_versions() {
    let f = finished();
    let mut old: serde_json::Value =
        serde_json::from_str(&bench_base::checksum::unseal(&f.result).unwrap()).unwrap();
    assert_eq!(old["version"], cl_experiment::report::REPORT_VERSION);
    let o = old.as_object_mut().unwrap();
    o.remove("format");
    o.remove("version");
    let summary = old["summary"].as_object_mut().unwrap();
    let scores = summary.remove("scores").unwrap();
    summary.insert("tuning_mse".into(), scores["tuning"].clone());
    summary.insert("test_mse".into(), scores["curve"][0].clone());
    for (k, v) in scores["memory"].as_object().unwrap() {
        summary.insert(k.clone(), v.clone());
    }
    for (version, found) in [(None, "no version"), (Some(3), "version 3")] {
        if let Some(v) = version {
            old["version"] = v.into();
        }
        let (_dir_guard, dir) = scratch("old-version");
        let text = bench_base::checksum::seal(&old.to_string());
        std::fs::write(dir.join("train-0.json"), text).unwrap();
        std::fs::write(dir.join("train-0.rules.json"), &f.rules).unwrap();
        let options = RunOptions {
            keep_rules: true,
            resume: true,
            ..RunOptions::default()
        };
        let files = RunFiles::new(Some(dir.clone()));
        let cfg = run_protocol_config();
        let o = run_protocol(&f.task, "train", &f.learner, &cfg, options, &files);
        let error = &o.failed.first().expect("an old file is not kept").error;
        let now = format!("reads version {}", cl_experiment::report::REPORT_VERSION);
        assert!(
            error.contains("train-0.json") && error.contains(found) && error.contains(&now),
            "{error}"
        );
    }
}

/// Found by `mutated_external_files_are_refused_naming_the_file_or_valid`: curve checkpoints out of order were
/// accepted; and the other fields of the row are checked the same way.
#[test]
fn an_external_row_that_would_show_wrong_is_refused_naming_the_field() {
    let (text, ours) = dqn();
    let tuning = ours.tuning.as_ref().unwrap();
    let (_dir_guard, dir) = scratch("external-row");
    let path = dir.join("method.json");
    let cases: [(&str, JsonEdit); 6] = [
        ("curve[8].steps", |v| v["curve"][8]["steps"] = 1.into()),
        ("curve[9].steps", |v| v["curve"][9]["steps"] = 50_001.into()),
        ("curve[0].runs", |v| {
            v["curve"][0]["runs"] = serde_json::json!([])
        }),
        ("cpu_seconds_per_run", |v| {
            v["cpu_seconds_per_run"] = (-1.0).into()
        }),
        ("steps", |v| v["steps"] = 0.into()),
        ("label", |v| v["label"] = "a | b".into()),
    ];
    for (field, edit) in cases {
        let mut v: serde_json::Value = serde_json::from_str(text).unwrap();
        edit(&mut v);
        std::fs::write(&path, v.to_string()).unwrap();
        let e = ExternalMethod::read(&path)
            .unwrap()
            .check(
                (&ours.test.reference_seeds, Some(&ours.test.pid_mse)),
                (&tuning.reference_seeds, Some(&tuning.pid_mse)),
                &["cl"],
            )
            .unwrap_err();
        let e = chain(&e);
        assert!(
            e.contains(&format!("`{field}`")) && e.contains("method.json"),
            "{field}: {e}"
        );
    }
}
