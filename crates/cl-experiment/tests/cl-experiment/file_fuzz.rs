//! Fuzz targets over the files a protocol's results are read from: a run's result file and its rule set (kept by
//! `--resume`); the external methods' files are `cl-compare`'s targets, a sweep's cells `cl-sweep`'s.
//!
//! Each case mutates a valid file (`test_support::json_fuzz`) and reads it where the harness reads it. It must end in a
//! clear error naming the file, or in a result that passes the checks a report relies on: never a panic, and never
//! a figure no run can give. The normal test run tries a few dozen cases of each; `PROPTEST_CASES=N` is the long run
//! (`docs/reliability.md`).

use std::path::PathBuf;
use std::sync::OnceLock;

use arm_task::config::TaskConfig;
use arm_task::task::Task;
use bench_base::ProtocolConfig;
use cl_core::LearnerConfig;
use cl_experiment::protocol::{RunOptions, RunResult, run_protocol};
use cl_experiment::run_files::RunFiles;
use proptest::prelude::*;

use test_support::json_fuzz::{Mutation, cases, mutate, mutation};

/// A fresh, empty scratch directory for `name`, removed with the guard returned with it.
fn scratch(name: &str) -> (tempfile::TempDir, PathBuf) {
    test_support::scratch("cl-file-fuzz", name)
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

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(48), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_run_files_are_refused_naming_the_file_or_kept_valid(
        result in mutation(),
        rules in proptest::option::weighted(0.3, mutation()),
    ) {
        resume_mutated(&result, rules.as_ref())?;
    }
}

#[test]
fn the_unmutated_files_are_read_back() {
    let f = finished();
    usable(&f.run, &f.task).unwrap();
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
