//! The suite through its public API: its shards merge to the committed quick golden copy, the learning baselines it
//! adds to every task resume exactly from a stopped cell, and the committed deep-RL files match their tasks.

use std::path::{Path, PathBuf};

use cl_compare::checkpoints;
use cl_experiment::agents::Values;
use cl_suite::agents::{QParams, SarsaParams, TableQ, TileSarsa};
use cl_suite::registry::ZeroTorque;
use cl_suite::tune::{TuningReport, TuningView};
use cl_suite::{Plan, SuiteReport, TaskResult, output, registry};
use cl_sweep::grid::{Grid, Shard, agent};
use learning_task::{Case, LearningTask, SetName};
use task_pendulum::{Balance, Pendulum};

/// A fresh scratch path, not yet created, inside a directory removed with the guard returned with it.
fn dir(name: &str) -> (tempfile::TempDir, PathBuf) {
    let guard = tempfile::Builder::new()
        .prefix(&format!("cl-suite-{name}-"))
        .tempdir()
        .unwrap();
    let d = guard.path().join(name);
    (guard, d)
}

fn golden() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results/suite/quick")
}

#[test]
fn the_quick_suite_in_two_shards_merges_to_its_golden_copy() {
    let tasks = registry();
    let plan = Plan::new(true);
    let ((_g0, d0), (_g1, d1), (_g2, out)) = (dir("shard0"), dir("shard1"), dir("merged"));
    for (i, d) in [(1, &d1), (0, &d0)] {
        output::run_shard(&tasks, &plan, Shard::new(i, 2).unwrap(), d).unwrap();
    }
    let report = output::merge(&tasks, &plan, &[d0.clone(), d1.clone()]).unwrap();
    output::write(&out, &report).unwrap();
    output::check(&out.join("suite.json"), &golden()).unwrap();
    // One shard alone is missing cells, and says which.
    let missing = output::merge(&tasks, &plan, std::slice::from_ref(&d0))
        .err()
        .unwrap()
        .to_string();
    assert!(missing.contains("missing"), "{missing}");
}

#[test]
fn the_golden_check_names_a_changed_number() {
    let (_guard, out) = dir("changed");
    std::fs::create_dir_all(&out).unwrap();
    let text = std::fs::read_to_string(golden().join("suite.json")).unwrap();
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    let cost = &mut value["tasks"][0]["simple"]["mean_test"];
    *cost = serde_json::json!(cost.as_f64().unwrap() * (1.0 + 1e-6));
    std::fs::write(out.join("suite.json"), value.to_string()).unwrap();
    let err = output::check(&out.join("suite.json"), &golden())
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("tasks[0].simple.mean_test"), "{err}");
}

/// Every committed deep-RL file matches its task as the registry has it now (budget, checkpoints, cases, seeds):
/// a task whose budget or cases change makes its committed runs an error here, before the full suite meets it.
#[test]
fn the_committed_deep_rl_files_match_their_tasks() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../")
        .join(cl_suite::external::EXTERNAL_DIR);
    let full = Plan::new(false);
    for task in registry() {
        let (rows, absent) = task.external(&full, &dir).unwrap();
        assert_eq!(
            rows.len() + absent.len(),
            cl_suite::external::EXTERNAL_METHODS.len()
        );
        for row in &rows {
            assert!(!row.mean_test.is_empty() && row.mean_test.len() <= full.seeds.len());
            assert_eq!(row.curve.len() as u64, full.checkpoints);
        }
        // Every task, the paper's arm included, has a committed file of each.
        assert!(
            absent.is_empty(),
            "{}: {:?}",
            task.name(),
            absent.iter().map(|a| &a.reason).collect::<Vec<_>>()
        );
        // The quick plan reads none of them.
        let (rows, absent) = task.external(&Plan::new(true), &dir).unwrap();
        assert!(rows.is_empty() && absent.is_empty(), "{}", task.name());
    }
}

/// The committed full results with the committed deep-RL rows added make a report: each method is across tasks
/// exactly when every task has it with the same number of runs, and is left out otherwise.
#[test]
fn the_full_results_with_the_deep_rl_rows_make_a_report() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../");
    let text = std::fs::read_to_string(root.join("docs/results/suite/full/suite.json")).unwrap();
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    let full = Plan::new(false);
    let mut tasks: Vec<TaskResult> = serde_json::from_value(value["tasks"].clone()).unwrap();
    let registry = registry();
    let external = |name: &str| {
        cl_suite::external::EXTERNAL_METHODS
            .iter()
            .any(|(_, n)| *n == name)
    };
    for task in &mut tasks {
        // A golden copy blessed with the rows already has them: they are read afresh here.
        task.learners.retain(|l| !external(&l.name));
        task.absent.retain(|a| !external(&a.name));
        let entry = registry.iter().find(|t| t.name() == task.name).unwrap();
        let (rows, absent) = entry
            .external(&full, &root.join(cl_suite::external::EXTERNAL_DIR))
            .unwrap();
        task.learners.extend(rows);
        task.absent.extend(absent);
    }
    let report = SuiteReport::new(&full, tasks.clone()).unwrap();
    for (_, name) in cl_suite::external::EXTERNAL_METHODS {
        let runs: Vec<Option<usize>> = tasks
            .iter()
            .map(|t| {
                t.learners
                    .iter()
                    .find(|l| l.name == name)
                    .map(|l| l.mean_test.len())
            })
            .collect();
        let everywhere = runs.iter().all(|r| r.is_some() && *r == runs[0]);
        let across = report.cross.methods.iter().any(|m| m.name == name);
        let left_out = report.cross.left_out.iter().any(|m| m == name);
        assert_eq!(across, everywhere, "{name}: {runs:?}");
        assert_eq!(
            left_out,
            !everywhere && runs.iter().any(Option::is_some),
            "{name}: {runs:?}"
        );
        // With each method's first runs, a method on every task is there with the fewest runs it has on one.
        let on_every = runs.iter().all(Option::is_some);
        let common = report.common.as_ref();
        let in_common = common.and_then(|c| c.methods.iter().find(|m| m.name == name));
        assert_eq!(
            in_common.is_some(),
            on_every && common.is_some(),
            "{name}: {runs:?}"
        );
        assert!(
            everywhere || !on_every || common.is_some(),
            "{name}: {runs:?}"
        );
        if let Some(m) = in_common {
            let k = runs.iter().flatten().min().copied().unwrap();
            assert!(
                m.normalised.iter().all(|r| r.len() == k),
                "{name}: {runs:?}"
            );
            assert_eq!(m.normalised.len(), tasks.len());
        }
    }
}

#[test]
fn the_registry_names_distinct_tasks() {
    let tasks = registry();
    let mut names: Vec<&str> = tasks.iter().map(|t| t.name()).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), tasks.len());
}

#[test]
fn a_stopped_cell_of_either_learning_baseline_resumes_exactly() {
    let task = Balance::new(Pendulum::standard()).unwrap();
    assert!(task.problem().num_actions() > 1);
    let grid = Grid::new(
        &task,
        vec![
            agent("q", |t: &Balance, s| {
                Ok(Values(TableQ::new(
                    t.problem(),
                    &QParams::UNTUNED,
                    s.learner_seed,
                )?))
            }),
            agent("sarsa", |t: &Balance, s| {
                Ok(Values(TileSarsa::new(
                    t.problem(),
                    &SarsaParams::UNTUNED,
                    s.learner_seed,
                )?))
            }),
        ],
        vec![7],
        checkpoints(6_000, 3),
    )
    .unwrap();
    let ((_g0, whole), (_g1, stopped)) = (dir("whole"), dir("stopped"));
    for cell in grid.cells() {
        let straight = grid.run_cell(cell.index, &whole, None).unwrap().unwrap();
        assert_eq!(grid.run_cell(cell.index, &stopped, Some(1)).unwrap(), None);
        let resumed = grid.run_cell(cell.index, &stopped, None).unwrap().unwrap();
        assert_eq!(
            std::fs::read(straight).unwrap(),
            std::fs::read(resumed).unwrap(),
            "{}: the resumed cell is the uninterrupted one",
            cell.agent
        );
    }
}

#[test]
fn the_tuning_view_runs_the_tuning_cases_as_its_test_set_and_nothing_else() {
    let task = Balance::new(Pendulum::standard()).unwrap();
    let tuning = task.cases(SetName::Tuning);
    let view = TuningView(Balance::new(Pendulum::standard()).unwrap());
    assert!(tuning > 0 && task.cases(SetName::Test) > 0);
    assert_eq!(
        (view.cases(SetName::Test), view.cases(SetName::Tuning)),
        (tuning, 0)
    );
    for i in 0..tuning {
        let direct = task.score(
            &task
                .evaluate(Case::Held(SetName::Tuning, i), &mut ZeroTorque)
                .unwrap(),
        );
        let seen = view.score(
            &view
                .evaluate(Case::Held(SetName::Test, i), &mut ZeroTorque)
                .unwrap(),
        );
        assert_eq!(direct.to_bits(), seen.to_bits(), "tuning case {i}");
    }
    assert_eq!(
        view.baseline(SetName::Test).unwrap(),
        task.baseline(SetName::Tuning).unwrap()
    );
}

#[test]
fn every_entry_carries_the_settings_its_committed_tuning_pass_chose() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results/suite/tuning/tuning.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let report: TuningReport = serde_json::from_str(&text).unwrap();
    assert!(!report.quick && report.seeds.len() >= 3);
    let tasks = registry();
    assert_eq!(report.tasks.len(), tasks.len(), "every task is tuned");
    for (t, r) in tasks.iter().zip(&report.tasks) {
        assert_eq!(t.name(), r.name);
        assert_eq!(
            t.presets(),
            r.chosen,
            "{}: the registry's presets are the tuning's choice",
            r.name
        );
    }
}
