//! The suite's tuning pass (`cargo xtask suite --tune`): on every task, each learner family's small grid of settings
//! ([`crate::learners::cl_grid`], [`crate::learners::q_grid`] where the complete table fits,
//! [`crate::learners::sarsa_grid`]) trained through the same shardable grid as the suite, with the suite's budget,
//! under the tuning master seeds ([`TUNING_SEEDS`], not the suite's), and scored on the task's **tuning cases only**:
//! the grid runs on a [`TuningView`] of the task, whose held-out "test" set is the task's tuning set and which has no
//! other, so no test case is run. The best setting of each family (the least mean tuning score at the end of
//! training, over the seeds) is what the task's entry of the registry carries as its [`Presets`]; the committed
//! `docs/results/suite/tuning/` is the record, and a test checks that the registry carries its choices.

use std::path::{Path, PathBuf};

use bench_base::BenchError;
use cl_experiment::run_file::ResumableTask;
use control_traits::Controller;
use learning_task::{Case, LearningTask, Period, SetName};
use serde::{Deserialize, Serialize};

use cl_sweep::grid::Shard;

use crate::entry::{Plan, SuiteTask, mean};
use crate::learners::{Presets, Setting, cl_grid, q_grid, sarsa_grid};

/// The master seeds of the tuning runs (the suite's are 2028–2032).
pub const TUNING_SEEDS: [u64; 3] = [2128, 2129, 2130];

/// A task seen by the tuning pass: the same task, whose "test" set is its tuning set, and no other held-out set.
pub struct TuningView<T>(pub T);

/// The identity of a [`TuningView`]: the task's, marked, so that no tuning cell is taken for a suite cell.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuningIdentity<I> {
    /// Always `tuning cases only`.
    pub view: String,
    /// The task's identity.
    pub task: I,
}

impl<T: LearningTask> LearningTask for TuningView<T> {
    type Observation = T::Observation;
    type Input = T::Input;
    type Episode = T::Episode;
    type Evaluation = T::Evaluation;
    type Error = T::Error;
    type EvalError = T::EvalError;

    fn problem(&self) -> &cl_core::Problem {
        self.0.problem()
    }
    fn start(&self, seed: u64) -> T::Episode {
        self.0.start(seed)
    }
    fn reset(&self, episode: &mut T::Episode) {
        self.0.reset(episode);
    }
    fn values<'e>(&self, episode: &'e T::Episode) -> &'e [f64] {
        self.0.values(episode)
    }
    fn step(&self, episode: &mut T::Episode, action: usize) -> Result<Period, T::Error> {
        self.0.step(episode, action)
    }
    fn detector_values(&self, observation: &T::Observation, out: &mut [f64]) {
        self.0.detector_values(observation, out);
    }
    fn input(&self, action: usize) -> T::Input {
        self.0.input(action)
    }
    /// The task's tuning cases as the view's test set; no tuning set of its own.
    fn cases(&self, set: SetName) -> usize {
        match set {
            SetName::Test => self.0.cases(SetName::Tuning),
            SetName::Tuning => 0,
        }
    }
    fn evaluate<C, CE>(&self, case: Case, controller: &mut C) -> Result<T::Evaluation, T::EvalError>
    where
        C: Controller<T::Observation, Action = T::Input, Error = CE>,
        T::EvalError: From<CE>,
    {
        let case = match case {
            Case::Held(_, i) => Case::Held(SetName::Tuning, i),
            Case::Fixed => Case::Fixed,
        };
        self.0.evaluate(case, controller)
    }
    fn score(&self, evaluation: &T::Evaluation) -> f64 {
        self.0.score(evaluation)
    }
    fn baseline(&self, set: SetName) -> Result<Vec<f64>, T::EvalError> {
        match set {
            SetName::Test => self.0.baseline(SetName::Tuning),
            SetName::Tuning => Ok(Vec::new()),
        }
    }
}

impl<T: ResumableTask> ResumableTask for TuningView<T> {
    type Identity = TuningIdentity<T::Identity>;
    type Saved = T::Saved;

    fn identity(&self) -> Self::Identity {
        TuningIdentity {
            view: "tuning cases only".into(),
            task: self.0.identity(),
        }
    }
    fn save_episode(&self, episode: &T::Episode) -> T::Saved {
        self.0.save_episode(episode)
    }
    fn restore_episode(&self, saved: T::Saved) -> Result<T::Episode, BenchError> {
        self.0.restore_episode(saved)
    }
}

/// The tuning grid on a task: each setting with its grid agent's name (`cl-g0.9-e0.4`, `q-g0.99-a1_visits`,
/// `sarsa-g0.99-a0.1`), tabular Q's only when `q_fits`.
pub fn settings(q_fits: bool) -> Vec<(String, Setting)> {
    let mut all: Vec<(String, Setting)> = cl_grid()
        .into_iter()
        .map(|c| {
            let name = format!("cl-g{}-e{}", c.gamma, c.exploration);
            (name, Setting::Cl(c))
        })
        .collect();
    if q_fits {
        all.extend(q_grid().into_iter().map(|q| {
            let rate = q.rate.map_or_else(|| "1_visits".into(), |a| a.to_string());
            (format!("q-g{}-a{rate}", q.gamma), Setting::Q(q))
        }));
    }
    all.extend(sarsa_grid().into_iter().map(|s| {
        let name = format!("sarsa-g{}-a{}", s.gamma, s.alpha);
        (name, Setting::Sarsa(s))
    }));
    all
}

/// One setting's tuning runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuningRow {
    /// Its grid agent's name.
    pub name: String,
    /// Its family and settings.
    pub setting: Setting,
    /// The settings in a few words.
    pub about: String,
    /// The mean over the tuning cases at the end of training, one per tuning master seed.
    pub tuning: Vec<f64>,
    /// Their mean: what the choice reads.
    pub mean: f64,
    /// The mean over the tuning cases at each checkpoint, averaged over the seeds.
    pub curve: Vec<f64>,
}

/// A task's tuning pass.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuningResult {
    /// The task's name.
    pub name: String,
    /// Training periods of each run.
    pub iterations: u64,
    /// The iterations of the checkpoints.
    pub at: Vec<u64>,
    /// Every setting tried.
    pub rows: Vec<TuningRow>,
    /// The best setting of each family (the least [`TuningRow::mean`]; the first of equals).
    pub chosen: Presets,
    /// The chosen rows' names, family by family.
    pub chosen_names: Vec<String>,
}

impl TuningResult {
    /// The result of `rows` (the grid's, in [`settings`]' order): the best of each family chosen.
    ///
    /// # Errors
    /// [`BenchError::Config`] naming the task if a family other than tabular Q has no row.
    pub fn new(
        name: &str,
        iterations: u64,
        at: Vec<u64>,
        rows: Vec<TuningRow>,
    ) -> Result<Self, BenchError> {
        let best = |family: &str| {
            rows.iter()
                .filter(|r| r.setting.family() == family)
                .fold(None::<&TuningRow>, |b, r| match b {
                    Some(b) if b.mean <= r.mean || r.mean.is_nan() => Some(b),
                    _ => Some(r),
                })
        };
        let missing = || BenchError::config("tuning", name, "a CL and a SARSA(λ) row");
        let (cl, q, sarsa) = (
            best("cl").ok_or_else(missing)?,
            best("q"),
            best("sarsa").ok_or_else(missing)?,
        );
        let (Setting::Cl(c), Setting::Sarsa(s)) = (cl.setting, sarsa.setting) else {
            return Err(missing());
        };
        let q_params = q.and_then(|r| match r.setting {
            Setting::Q(p) => Some(p),
            _ => None,
        });
        let chosen_names = [Some(cl), q, Some(sarsa)]
            .into_iter()
            .flatten()
            .map(|r| r.name.clone())
            .collect();
        Ok(Self {
            name: name.into(),
            iterations,
            at,
            chosen: Presets {
                cl: c,
                q: q_params,
                sarsa: s,
            },
            chosen_names,
            rows,
        })
    }
}

/// The tuning pass's report: every task's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuningReport {
    /// The tuning master seeds.
    pub seeds: Vec<u64>,
    /// The quick pass (the quick budgets).
    pub quick: bool,
    /// Each task's tuning.
    pub tasks: Vec<TuningResult>,
}

/// Writes `tuning.json` and `TUNING.md` into `out`; returns the files.
///
/// # Errors
/// I/O errors, naming the file.
pub fn write(out: &Path, report: &TuningReport) -> Result<Vec<PathBuf>, BenchError> {
    std::fs::create_dir_all(out).map_err(|e| BenchError::io(out, e))?;
    let json = out.join("tuning.json");
    bench_base::write_json(&json, report)?;
    let md = out.join("TUNING.md");
    bench_base::write_atomic(&md, markdown(report).as_bytes())?;
    Ok(vec![json, md])
}

/// The tuning report as Markdown tables, one per task.
pub fn markdown(report: &TuningReport) -> String {
    let mut s = format!(
        "# The suite's tuning pass{}\n\nGenerated by `cargo xtask suite --tune{}`; `docs/suite.md` explains it. Every score is the task's cost (lower is better) of a learner's greedy policy on the task's **tuning cases** (no test case is run), the mean over the cases, averaged over the tuning master seeds {:?}. The chosen setting of each family (**bold**) is the least mean at the end of training; the registry carries it as the task's preset (`cl-tuned`, `q-tuned`, `sarsa-tuned`).\n",
        if report.quick { " (quick)" } else { "" },
        if report.quick { " --quick" } else { "" },
        report.seeds
    );
    for t in &report.tasks {
        s.push_str(&format!(
            "\n## {}\n\n{} periods per run, scored at {:?}.\n\n| setting | learner | per seed at the end | mean at the end | mean at each checkpoint |\n|---|---|---|---:|---|\n",
            t.name, t.iterations, t.at
        ));
        for r in &t.rows {
            let bold = if t.chosen_names.contains(&r.name) {
                "**"
            } else {
                ""
            };
            let list = |v: &[f64]| {
                v.iter()
                    .map(|&x| crate::markdown::cost(x))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            s.push_str(&format!(
                "| {bold}{}{bold} | {} | {} | {bold}{}{bold} | {} |\n",
                r.name,
                r.about,
                list(&r.tuning),
                crate::markdown::cost(r.mean),
                list(&r.curve)
            ));
        }
    }
    s
}

/// The mean of each checkpoint's scores over the cells of one setting (one per seed).
pub(crate) fn mean_curve(curves: &[Vec<Vec<f64>>]) -> Vec<f64> {
    let points = curves.first().map_or(0, Vec::len);
    (0..points)
        .map(|k| mean(&curves.iter().map(|c| mean(&c[k])).collect::<Vec<_>>()))
        .collect()
}

/// Runs the cells of `shard` of every task's tuning grid into `out`; returns the cell files.
///
/// # Errors
/// As [`SuiteTask::tune_shard`].
pub fn run_shard(
    tasks: &[Box<dyn SuiteTask>],
    plan: &Plan,
    shard: Shard,
    out: &Path,
) -> Result<Vec<PathBuf>, BenchError> {
    let mut files = Vec::new();
    for task in tasks {
        files.extend(task.tune_shard(plan, shard, out)?);
    }
    Ok(files)
}

/// Merges the tuning shard directories `dirs` into the tuning report.
///
/// # Errors
/// As [`SuiteTask::tune_merge`].
pub fn merge(
    tasks: &[Box<dyn SuiteTask>],
    plan: &Plan,
    dirs: &[PathBuf],
) -> Result<TuningReport, BenchError> {
    Ok(TuningReport {
        seeds: plan.seeds.clone(),
        quick: plan.quick,
        tasks: tasks
            .iter()
            .map(|t| t.tune_merge(plan, dirs))
            .collect::<Result<_, _>>()?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learners::{ClSetting, SarsaParams};

    fn row(name: &str, setting: Setting, mean: f64) -> TuningRow {
        TuningRow {
            name: name.into(),
            setting,
            about: String::new(),
            tuning: vec![mean],
            mean,
            curve: vec![mean],
        }
    }

    #[test]
    fn each_family_keeps_its_least_mean_the_first_of_equals_and_never_a_nan() {
        let cl = |gamma| {
            Setting::Cl(ClSetting {
                gamma,
                exploration: 0.4,
            })
        };
        let sarsa = |alpha| {
            Setting::Sarsa(SarsaParams {
                alpha,
                ..SarsaParams::UNTUNED
            })
        };
        let rows = vec![
            row("a", cl(0.7), 2.0),
            row("b", cl(0.9), 1.0),
            row("c", cl(0.99), 1.0),
            row("d", sarsa(0.1), f64::NAN),
            row("e", sarsa(0.2), 3.0),
        ];
        let r = TuningResult::new("t", 10, vec![10], rows).unwrap();
        assert_eq!(r.chosen_names, ["b", "e"]);
        assert_eq!(r.chosen.cl.gamma, 0.9);
        assert_eq!((r.chosen.q, r.chosen.sarsa.alpha), (None, 0.2));
        let err = TuningResult::new("t", 10, vec![10], vec![row("a", cl(0.7), 1.0)]);
        assert!(err.unwrap_err().to_string().contains("SARSA"));
    }
}
