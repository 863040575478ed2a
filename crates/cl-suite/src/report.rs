//! The suite's report: every task's result, and the statistics across tasks of the methods every task has.
//!
//! A method's task score is the mean of its scores on the task's test cases (a cost); normalised per task,
//! `(simple − cost) / (simple − reference)`, it is 0 at the task's simple baseline and 1 at its model-based
//! reference, **higher is better** ([`eval_stats::normalise`]). The cross-task statistics are over the methods that
//! every task has: the simple baseline and the reference (one run each), and each learner that runs on every task
//! (one run per master seed).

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
        let mut names = vec![SIMPLE.to_string(), REFERENCE.to_string()];
        let mut left_out = Vec::new();
        for l in tasks.iter().flat_map(|t| &t.learners) {
            if names.contains(&l.name) || left_out.contains(&l.name) {
                continue;
            }
            // Across tasks a method needs the same number of runs on every task (a committed external method may
            // have fewer seeds on some task than on another).
            let runs = l.mean_test.len();
            if tasks
                .iter()
                .all(|t| costs(t, &l.name).is_some_and(|c| c.len() == runs))
            {
                names.push(l.name.clone());
            } else {
                left_out.push(l.name.clone());
            }
        }
        let simple: Vec<f64> = tasks.iter().map(|t| t.simple.mean_test).collect();
        let reference: Vec<f64> = tasks.iter().map(|t| t.reference.mean_test).collect();
        let taus = taus();
        let mut methods = Vec::new();
        let mut matrices = Vec::new();
        for name in &names {
            let per_task: Vec<Vec<f64>> = tasks
                .iter()
                .map(|t| costs(t, name).unwrap_or_default())
                .collect();
            let runs = per_task[0].len();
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
            format: SUITE_FORMAT.into(),
            version: SUITE_VERSION,
            plan: plan.clone(),
            cross: Cross {
                tasks: tasks.iter().map(|t| t.name.clone()).collect(),
                bootstrap,
                taus,
                methods,
                left_out,
                improvement,
            },
            tasks,
        })
    }
}

#[cfg(test)]
mod tests {
    use cl_experiment::compare::{Memory, MemoryKind};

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
    }
}
