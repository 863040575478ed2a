//! The suite's report: every task's result, and the statistics across tasks of the methods every task has.
//!
//! A method's task score is the mean of its scores on the task's test cases (a cost); normalised per task,
//! `(simple − cost) / (simple − reference)`, it is 0 at the task's simple baseline and 1 at its model-based
//! reference, **higher is better** ([`eval_stats::normalise`]). The cross-task statistics are over the methods that
//! every task has: the simple baseline and the reference (one run each), and each learner that runs on every task
//! with the same number of runs (one per master seed): rliable's matrix of runs × tasks.
//!
//! Where a method runs on every task but with fewer runs on one task than on another (as a committed deep-RL row
//! may), a second set, [`SuiteReport::common`], has every method that runs on every task, each with as many runs on
//! every task: its first `k` on each (the runs of the first `k` master seeds), `k` the fewest it has on one task. A
//! method absent on some task (tabular Q where its table does not fit) is in neither set.

use bench_base::BenchError;
use eval_stats::{Bootstrap, Estimate, ImprovementMatrix, Profile, Scores, Statistic, normalise};
use serde::{Deserialize, Serialize};

use crate::entry::{Plan, TaskResult};

/// Identifies the suite's report.
pub const SUITE_FORMAT: &str = "cl-bench/suite";
/// Version of its format.
pub const SUITE_VERSION: u64 = 1;
/// The names of the simple baseline's and the reference's rows across tasks.
pub const SIMPLE: &str = "simple baseline";
/// See [`SIMPLE`].
pub const REFERENCE: &str = "model-based reference";

/// The thresholds of the score distributions: normalised scores from −1 to 1.5 in steps of 0.125.
pub fn taus() -> Vec<f64> {
    (0..=20).map(|k| -1.0 + 0.125 * k as f64).collect()
}

/// One method across tasks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CrossMethod {
    /// Its name.
    pub name: String,
    /// Its normalised score on each task (task-major, one per run).
    pub normalised: Vec<Vec<f64>>,
    /// The IQM of its normalised scores over tasks × runs, with its stratified bootstrap interval.
    pub iqm: Estimate,
    /// The fraction of its run–task pairs with a normalised score above each threshold of [`Cross::taus`].
    pub score_distribution: Profile,
}

/// The statistics across tasks.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Cross {
    /// The tasks, in the registry's order.
    pub tasks: Vec<String>,
    /// The bootstrap of every interval.
    pub bootstrap: Bootstrap,
    /// The thresholds of the score distributions.
    pub taus: Vec<f64>,
    /// The methods every task has.
    pub methods: Vec<CrossMethod>,
    /// The methods some task lacks (left out of the statistics across tasks).
    pub left_out: Vec<String>,
    /// `improvement.matrix[i][k]`: the probability that a run of method `i` scores higher than one of method `k`.
    pub improvement: ImprovementMatrix,
}

/// The suite's report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SuiteReport {
    /// Always [`SUITE_FORMAT`].
    pub format: String,
    /// [`SUITE_VERSION`].
    pub version: u64,
    /// The plan it ran.
    pub plan: Plan,
    /// Every task.
    pub tasks: Vec<TaskResult>,
    /// Across tasks.
    pub cross: Cross,
    /// Across tasks, every method that runs on every task with its first runs on each (absent when every such
    /// method is in [`SuiteReport::cross`]); its `left_out` are the methods absent on some task.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub common: Option<Cross>,
}

/// The method `name`'s costs on `task`, one per run: a fixed controller's one, a learner's one per master seed.
fn costs(task: &TaskResult, name: &str) -> Option<Vec<f64>> {
    match name {
        SIMPLE => Some(vec![task.simple.mean_test]),
        REFERENCE => Some(vec![task.reference.mean_test]),
        _ => task
            .learners
            .iter()
            .find(|l| l.name == name)
            .map(|l| l.mean_test.clone()),
    }
}

impl SuiteReport {
    /// The report of `tasks` under `plan`, its intervals from a bootstrap seeded with the first master seed.
    ///
    /// # Errors
    /// [`BenchError::Statistics`] if a task's simple baseline and reference score the same, or a score is not finite.
    pub fn new(plan: &Plan, tasks: Vec<TaskResult>) -> Result<Self, BenchError> {
        let bootstrap = Bootstrap::new(plan.seeds[0]);
        let mut every = vec![SIMPLE.to_string(), REFERENCE.to_string()];
        for l in tasks.iter().flat_map(|t| &t.learners) {
            if !every.contains(&l.name) {
                every.push(l.name.clone());
            }
        }
        // Across tasks a method needs the same number of runs on every task (a committed external method may have
        // fewer seeds on some task than on another).
        let (names, left_out): (Vec<String>, Vec<String>) =
            every.iter().cloned().partition(|name| {
                let runs = tasks.first().and_then(|t| costs(t, name)).map(|c| c.len());
                runs.is_some()
                    && tasks
                        .iter()
                        .all(|t| costs(t, name).map(|c| c.len()) == runs)
            });
        let all: Vec<&TaskResult> = tasks.iter().collect();
        let cross = Cross::over(&all, &names, left_out, &bootstrap)?;
        let (everywhere, absent): (Vec<String>, Vec<String>) = every
            .iter()
            .cloned()
            .partition(|name| tasks.iter().all(|t| costs(t, name).is_some()));
        let common = if everywhere.len() > cross.methods.len() {
            Some(Cross::over(&all, &everywhere, absent, &bootstrap)?)
        } else {
            None
        };
        Ok(Self {
            format: SUITE_FORMAT.into(),
            version: SUITE_VERSION,
            plan: plan.clone(),
            cross,
            common,
            tasks,
        })
    }
}

impl Cross {
    /// The statistics over `tasks` of the methods `names` (each of which every task has), each with its first `k`
    /// runs on every task, `k` the fewest it has on one; `left_out` is recorded as given.
    fn over(
        tasks: &[&TaskResult],
        names: &[String],
        left_out: Vec<String>,
        bootstrap: &Bootstrap,
    ) -> Result<Self, BenchError> {
        let simple: Vec<f64> = tasks.iter().map(|t| t.simple.mean_test).collect();
        let reference: Vec<f64> = tasks.iter().map(|t| t.reference.mean_test).collect();
        let taus = taus();
        let mut methods = Vec::new();
        let mut matrices = Vec::new();
        for name in names {
            let per_task: Vec<Vec<f64>> = tasks
                .iter()
                .map(|t| costs(t, name).unwrap_or_default())
                .collect();
            let runs = per_task.iter().map(Vec::len).min().unwrap_or(0);
            let rows: Vec<Vec<f64>> = (0..runs)
                .map(|r| per_task.iter().map(|c| c[r]).collect())
                .collect();
            let scores = normalise(&Scores::from_runs(&rows)?, &simple, &reference)?;
            let normalised = (0..scores.references())
                .map(|j| scores.reference(j).unwrap_or_default().to_vec())
                .collect();
            methods.push(CrossMethod {
                name: name.clone(),
                normalised,
                iqm: bootstrap.estimate(&scores, Statistic::Iqm)?,
                score_distribution: bootstrap.score_distribution(&scores, &taus)?,
            });
            matrices.push(scores);
        }
        let improvement = bootstrap.improvement_matrix(&matrices)?;
        Ok(Self {
            tasks: tasks.iter().map(|t| t.name.clone()).collect(),
            bootstrap: *bootstrap,
            taus,
            methods,
            left_out,
            improvement,
        })
    }
}

#[cfg(test)]
mod tests {
    use cl_compare::{Memory, MemoryKind};

    use super::*;
    use crate::entry::{FixedRow, LearnerRow};

    fn fixed(cost: f64) -> FixedRow {
        FixedRow {
            name: "f".into(),
            about: String::new(),
            test: vec![cost],
            mean_test: cost,
            mean_tuning: cost,
        }
    }

    fn learner(name: &str, mean_test: Vec<f64>) -> LearnerRow {
        LearnerRow {
            name: name.into(),
            mean_tuning: mean_test.clone(),
            curve: vec![mean_test[0]],
            mean_test,
            memory: Memory {
                kind: MemoryKind::Weights,
                count: 1,
                bytes: 4,
            },
        }
    }

    fn task(name: &str, learners: Vec<LearnerRow>) -> TaskResult {
        TaskResult {
            name: name.into(),
            about: String::new(),
            iterations: 10,
            at: vec![10],
            simple: fixed(1.0),
            reference: fixed(0.0),
            classical: vec![],
            learners,
            absent: vec![],
        }
    }

    /// A method with fewer runs on one task than on another (an external method's committed seeds) is left out
    /// across tasks, not an out-of-range run.
    #[test]
    fn a_method_with_other_run_counts_per_task_is_left_out_across_tasks() {
        let plan = Plan::new(true);
        let tasks = vec![
            task(
                "a",
                vec![
                    learner("both", vec![0.5, 0.4]),
                    learner("uneven", vec![0.2, 0.3]),
                ],
            ),
            task(
                "b",
                vec![
                    learner("both", vec![0.6, 0.7]),
                    learner("uneven", vec![0.1]),
                ],
            ),
        ];
        let r = SuiteReport::new(&plan, tasks).unwrap();
        let names: Vec<&str> = r.cross.methods.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, [SIMPLE, REFERENCE, "both"]);
        assert_eq!(r.cross.left_out, ["uneven"]);
        // Every method on every task, each with its first runs: "uneven" with one on each task, its first; "both"
        // with its two.
        let common = r.common.expect("a method is left out");
        assert_eq!(common.tasks, ["a", "b"]);
        assert!(common.left_out.is_empty());
        let names: Vec<&str> = common.methods.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, [SIMPLE, REFERENCE, "both", "uneven"]);
        let normalised = |name: &str| {
            common
                .methods
                .iter()
                .find(|m| m.name == name)
                .map(|m| m.normalised.clone())
                .unwrap()
        };
        // Simple 1, reference 0: the normalised score is 1 − cost.
        let close = |a: &[Vec<f64>], b: &[&[f64]]| {
            a.len() == b.len()
                && a.iter().zip(b).all(|(x, y)| {
                    x.len() == y.len() && x.iter().zip(*y).all(|(p, q)| (p - q).abs() < 1e-12)
                })
        };
        assert!(
            close(&normalised("uneven"), &[&[0.8], &[0.9]]),
            "{:?}",
            normalised("uneven")
        );
        assert!(
            close(&normalised("both"), &[&[0.5, 0.6], &[0.4, 0.3]]),
            "{:?}",
            normalised("both")
        );
        assert_eq!(common.improvement.matrix.len(), 4);
        // The first set is the same with or without the second.
        let first = Cross::over(
            &r.tasks.iter().collect::<Vec<_>>(),
            &[SIMPLE.into(), REFERENCE.into(), "both".into()],
            vec!["uneven".into()],
            &r.cross.bootstrap,
        )
        .unwrap();
        assert_eq!(first, r.cross);
    }

    /// A method absent on a task is in neither set; the second set is there only when a method that runs on every
    /// task is left out of the first by its numbers of runs.
    #[test]
    fn a_method_missing_on_a_task_is_in_neither_set() {
        let plan = Plan::new(true);
        let tasks = vec![
            task(
                "a",
                vec![
                    learner("all", vec![0.5]),
                    learner("some", vec![0.2]),
                    learner("uneven", vec![0.1, 0.2]),
                ],
            ),
            task(
                "b",
                vec![learner("all", vec![0.6]), learner("uneven", vec![0.3])],
            ),
            task(
                "c",
                vec![
                    learner("some", vec![0.3]),
                    learner("all", vec![0.7]),
                    learner("uneven", vec![0.4, 0.5]),
                ],
            ),
        ];
        let r = SuiteReport::new(&plan, tasks.clone()).unwrap();
        assert_eq!(r.cross.tasks, ["a", "b", "c"]);
        assert_eq!(r.cross.left_out, ["some", "uneven"]);
        let common = r.common.unwrap();
        assert_eq!(common.tasks, ["a", "b", "c"]);
        assert_eq!(common.left_out, ["some"]);
        let names: Vec<&str> = common.methods.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, [SIMPLE, REFERENCE, "all", "uneven"]);
        // Simple 1, reference 0: the normalised score is 1 − cost; "uneven" keeps its first run on each task.
        let uneven = &common.methods[3].normalised;
        let want = [0.9, 0.7, 0.6];
        assert!(
            uneven.len() == 3
                && uneven
                    .iter()
                    .zip(want)
                    .all(|(r, w)| r.len() == 1 && (r[0] - w).abs() < 1e-12),
            "{uneven:?}"
        );
        // Without the uneven method, every method on every task is in the first set: no second.
        let even: Vec<TaskResult> = tasks
            .into_iter()
            .map(|mut t| {
                t.learners.retain(|l| l.name != "uneven");
                t
            })
            .collect();
        let r = SuiteReport::new(&plan, even).unwrap();
        assert_eq!(r.cross.left_out, ["some"]);
        assert!(r.common.is_none());
        // No method on every task but the fixed ones: no second set either.
        let apart = vec![
            task("a", vec![learner("x", vec![0.5])]),
            task("b", vec![learner("y", vec![0.5])]),
        ];
        let r = SuiteReport::new(&plan, apart).unwrap();
        assert_eq!(r.cross.left_out, ["x", "y"]);
        assert!(r.common.is_none());
    }
}
