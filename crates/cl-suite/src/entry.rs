//! One task of the suite: how to build it, its fixed controllers, its training budget ([`Entry`]); and what the
//! suite does with any entry ([`SuiteTask`]): its grid of learners, run by shards, merged into a [`TaskResult`].

use std::path::{Path, PathBuf};

use bench_base::{BenchError, ProtocolTask};
use cl_compare::{Memory, checkpoints};
use cl_core::{Learner, Problem};
use cl_experiment::run_file::ResumableTask;
use cl_sweep::grid::{Grid, GridAgent, GridReport, Shard};
use learning_task::{Case, LearningTask, SetName};
use serde::{Deserialize, Serialize};

use crate::agents::{MAX_TABLE_VALUES, situations, table_values};
use crate::external;
use crate::learners::{ClSetting, Presets, Setting};
use crate::train::{EvalReport, TrainReport, TrainRequest};
use crate::tune::{TUNING_SEEDS, TuningResult, TuningRow, TuningView, mean_curve, settings};

/// A fixed controller of a task: its name and its score (the task's, lower is better) on one case.
pub struct Fixed<T> {
    /// Its name in the tables.
    pub name: &'static str,
    /// What it is, in a few words.
    pub about: &'static str,
    /// Its score on a case.
    pub score: fn(&T, Case) -> Result<f64, BenchError>,
}

/// A task of the suite: everything the suite needs of it, in one value (one entry of [`crate::registry()`]).
pub struct Entry<T> {
    /// Its name (a file-name component): the directory of its cells and its row in the tables.
    pub name: &'static str,
    /// What it is, in a sentence.
    pub about: &'static str,
    /// Builds the task.
    pub build: fn() -> Result<T, BenchError>,
    /// The simple baseline: normalised score 0.
    pub simple: Fixed<T>,
    /// The model-based reference: normalised score 1.
    pub reference: Fixed<T>,
    /// Its other classical controllers, scored and reported on this task only.
    pub classical: Vec<Fixed<T>>,
    /// Training periods of a learner's run: in the full suite and in the quick one (the tuning pass's too).
    pub iterations: Budget,
    /// The learners' settings on this task, chosen by the tuning pass on its tuning cases
    /// (`docs/results/suite/tuning/`).
    pub presets: Presets,
    /// Where its deep-RL rows come from.
    pub deep_rl: external::DeepRl,
}

/// Training periods of each learner's run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Budget {
    /// In the full suite.
    pub full: u64,
    /// In the quick suite.
    pub quick: u64,
}

/// What a run of the suite is: full or quick, its master seeds.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Plan {
    /// The quick suite (CI): shorter runs, fewer seeds.
    pub quick: bool,
    /// The master seeds of every learner's runs.
    pub seeds: Vec<u64>,
    /// Checkpoints per run (the last is its end).
    pub checkpoints: u64,
}

impl Plan {
    /// The tuning pass: the tuning master seeds ([`TUNING_SEEDS`]; the first only with `quick`).
    pub fn tuning(quick: bool) -> Self {
        let seeds = if quick {
            TUNING_SEEDS[..1].to_vec()
        } else {
            TUNING_SEEDS.to_vec()
        };
        Self {
            quick,
            seeds,
            checkpoints: 4,
        }
    }

    /// The full suite (5 master seeds) or the quick one (2).
    pub fn new(quick: bool) -> Self {
        let seeds = if quick {
            vec![2028, 2029]
        } else {
            (2028..2033).collect()
        };
        Self {
            quick,
            seeds,
            checkpoints: 4,
        }
    }
}

/// A fixed controller's scores on a task.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FixedRow {
    /// Its name.
    pub name: String,
    /// What it is.
    pub about: String,
    /// Its score on each test case.
    pub test: Vec<f64>,
    /// Their mean: the task's score of the controller.
    pub mean_test: f64,
    /// The mean of its scores on the tuning cases.
    pub mean_tuning: f64,
}

/// A learner's runs on a task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearnerRow {
    /// Its name.
    pub name: String,
    /// The mean of its final scores on the test cases, one per master seed.
    pub mean_test: Vec<f64>,
    /// The mean of its final scores on the tuning cases, one per master seed.
    pub mean_tuning: Vec<f64>,
    /// The mean test score at each checkpoint, averaged over master seeds.
    pub curve: Vec<f64>,
    /// Its memory at the end of the first master seed's run.
    pub memory: Memory,
}

/// A method that does not apply to a task, and why.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Absent {
    /// The method.
    pub name: String,
    /// Why its row is absent.
    pub reason: String,
}

/// Everything the suite reports of one task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskResult {
    /// The task's name.
    pub name: String,
    /// What it is.
    pub about: String,
    /// Training periods of each learner's run.
    pub iterations: u64,
    /// The iterations of the checkpoints.
    pub at: Vec<u64>,
    /// The simple baseline (normalised 0).
    pub simple: FixedRow,
    /// The model-based reference (normalised 1).
    pub reference: FixedRow,
    /// The other classical controllers.
    pub classical: Vec<FixedRow>,
    /// The learners.
    pub learners: Vec<LearnerRow>,
    /// The methods that do not apply.
    pub absent: Vec<Absent>,
}

/// What the suite does with a task, whatever its type: the object behind each entry of the registry.
pub trait SuiteTask {
    /// The task's name.
    fn name(&self) -> &'static str;

    /// The training periods of each learner's run, in the full suite and in the quick one.
    fn budget(&self) -> Budget;

    /// The task's external rows under `plan` from the files in `dir` ([`external::rows_in`]; none for the quick
    /// plan), and the external methods without a file.
    ///
    /// # Errors
    /// The task's construction; as [`external::rows_in`].
    fn external(
        &self,
        plan: &Plan,
        dir: &Path,
    ) -> Result<(Vec<LearnerRow>, Vec<Absent>), BenchError>;

    /// Runs the cells of `shard` of the task's grid under `plan` into `<out>/<name>/`. Returns the cell files.
    ///
    /// # Errors
    /// The task's construction, the grid's and the runs' errors.
    fn run_shard(&self, plan: &Plan, shard: Shard, out: &Path) -> Result<Vec<PathBuf>, BenchError>;

    /// Merges the task's cells of the shard directories `dirs` (each holding `<dir>/<name>/cells/`) and scores its
    /// fixed controllers.
    ///
    /// # Errors
    /// As [`Grid::merge`]; the fixed controllers' evaluations.
    fn merge(&self, plan: &Plan, dirs: &[PathBuf]) -> Result<TaskResult, BenchError>;

    /// The learners' settings the task's entry carries.
    fn presets(&self) -> Presets;

    /// Runs the cells of `shard` of the task's tuning grid under `plan` (a [`Plan::tuning`]) into
    /// `<out>/<name>/`, on the task's tuning cases only ([`TuningView`]). Returns the cell files.
    ///
    /// # Errors
    /// As [`SuiteTask::run_shard`].
    fn tune_shard(&self, plan: &Plan, shard: Shard, out: &Path)
    -> Result<Vec<PathBuf>, BenchError>;

    /// Merges the task's tuning cells of the shard directories `dirs` and chooses each family's setting.
    ///
    /// # Errors
    /// As [`Grid::merge`].
    fn tune_merge(&self, plan: &Plan, dirs: &[PathBuf]) -> Result<TuningResult, BenchError>;

    /// Trains one learner on the task through the harness's protocol (`cl-suite train`, [`crate::train`]).
    ///
    /// # Errors
    /// As [`crate::train`]'s training: an unknown learner (naming the task's), a refused protocol, the output
    /// directory's errors, the runs' I/O errors.
    fn train(&self, request: &TrainRequest) -> Result<TrainReport, BenchError>;

    /// The task's problem (its detectors and actions): what a rule file scored on it must have been learned on.
    ///
    /// # Errors
    /// The task's construction.
    fn problem(&self) -> Result<Problem, BenchError>;

    /// Scores `learner`'s greedy policy (read from `path`) on the task's test and tuning cases (`cl-suite eval`).
    ///
    /// # Errors
    /// [`BenchError::Format`] naming `path` if it was learned on another problem; the evaluations' errors.
    fn eval(&self, learner: Learner, path: &Path) -> Result<EvalReport, BenchError>;
}

/// Whether tabular Q's complete table fits on `task`, and why not when it does not.
fn q_table_fits<T: LearningTask>(task: &T) -> Result<(), String> {
    let problem = task.problem();
    let values = table_values(problem);
    if values.is_some_and(|v| v <= MAX_TABLE_VALUES) {
        return Ok(());
    }
    Err(match (situations(problem), values) {
        (Some(s), Some(v)) => format!(
            "the complete table has {s} situations × {} actions = {v} values, above the suite's limit of {MAX_TABLE_VALUES}",
            problem.num_actions()
        ),
        _ => "the task's detectors are exclusive: no product table describes its situations".into(),
    })
}

/// A task's learners (grid agents) and the methods absent from it.
type Learners<T> = (Vec<Box<dyn GridAgent<T>>>, Vec<Absent>);

/// A task's learners by name, with their settings, and the methods absent from it.
pub(crate) type Settings = (Vec<(&'static str, Setting)>, Vec<Absent>);

/// The learners on `task` under `presets` and the ones absent, with why: `cl-recommended` (the arm's learner,
/// untuned), `cl-tuned`, `q-tuned` if the complete table fits, `sarsa-tuned`. The suite's rows and `cl-suite train`'s
/// named learners are these.
///
/// # Errors
/// [`BenchError::Config`] if the presets carry tabular Q's settings where its table does not fit, or none where
/// it does.
pub(crate) fn settings_of<T: LearningTask>(
    task: &T,
    presets: &Presets,
) -> Result<Settings, BenchError> {
    let mut settings = vec![
        ("cl-recommended", Setting::Cl(ClSetting::RECOMMENDED)),
        ("cl-tuned", Setting::Cl(presets.cl)),
    ];
    let mut absent = Vec::new();
    match (q_table_fits(task), presets.q) {
        (Ok(()), Some(q)) => settings.push(("q-tuned", Setting::Q(q))),
        (Err(reason), None) => absent.push(Absent {
            name: "q-tuned".into(),
            reason,
        }),
        (fits, _) => {
            return Err(BenchError::config(
                "presets.q",
                format!("{:?}", presets.q),
                format!(
                    "tabular Q's settings exactly where its table fits ({})",
                    fits.err().unwrap_or_else(|| "it fits here".into())
                ),
            ));
        }
    }
    settings.push(("sarsa-tuned", Setting::Sarsa(presets.sarsa)));
    Ok((settings, absent))
}

/// The learners of [`settings_of`] as grid agents.
///
/// # Errors
/// As [`settings_of`].
fn learners<T>(task: &T, presets: &Presets) -> Result<Learners<T>, BenchError>
where
    T: ResumableTask<EvalError = BenchError> + 'static,
{
    let (settings, absent) = settings_of(task, presets)?;
    let agents = settings
        .into_iter()
        .map(|(name, setting)| setting.agent(name))
        .collect();
    Ok((agents, absent))
}

impl<T> Entry<T>
where
    T: ResumableTask<EvalError = BenchError> + 'static,
{
    fn iterations(&self, plan: &Plan) -> u64 {
        if plan.quick {
            self.iterations.quick
        } else {
            self.iterations.full
        }
    }

    /// The external rows of `task` under `plan` from `dir` (none for the quick plan).
    fn external_of(
        &self,
        task: &T,
        plan: &Plan,
        dir: &Path,
    ) -> Result<(Vec<LearnerRow>, Vec<Absent>), BenchError> {
        if plan.quick {
            return Ok((Vec::new(), Vec::new()));
        }
        if let external::DeepRl::Elsewhere(reason) = self.deep_rl {
            return Ok((Vec::new(), external::absent_all(reason)));
        }
        let at = checkpoints(self.iterations(plan), plan.checkpoints);
        let expected = external::Expected {
            task: self.name,
            iterations: self.iterations(plan),
            at: &at,
            tuning: task.cases(SetName::Tuning),
            test: task.cases(SetName::Test),
            seeds: &plan.seeds,
        };
        external::rows_in(dir, &expected)
    }

    /// `fixed`'s scores on the task's test and tuning cases.
    pub(crate) fn fixed_row(&self, task: &T, fixed: &Fixed<T>) -> Result<FixedRow, BenchError> {
        let scores = |set: SetName| -> Result<Vec<f64>, BenchError> {
            (0..task.cases(set))
                .map(|i| (fixed.score)(task, Case::Held(set, i)))
                .collect()
        };
        let test = scores(SetName::Test)?;
        Ok(FixedRow {
            name: fixed.name.into(),
            about: fixed.about.into(),
            mean_test: mean(&test),
            test,
            mean_tuning: mean(&scores(SetName::Tuning)?),
        })
    }
}

impl<T> SuiteTask for Entry<T>
where
    T: ProtocolTask<EvalError = BenchError, Evaluation: Sync> + 'static,
{
    fn name(&self) -> &'static str {
        self.name
    }

    fn budget(&self) -> Budget {
        self.iterations
    }

    fn external(
        &self,
        plan: &Plan,
        dir: &Path,
    ) -> Result<(Vec<LearnerRow>, Vec<Absent>), BenchError> {
        self.external_of(&(self.build)()?, plan, dir)
    }

    fn run_shard(&self, plan: &Plan, shard: Shard, out: &Path) -> Result<Vec<PathBuf>, BenchError> {
        let task = (self.build)()?;
        let (agents, _) = learners(&task, &self.presets)?;
        let at = checkpoints(self.iterations(plan), plan.checkpoints);
        let grid = Grid::new(&task, agents, plan.seeds.clone(), at)?;
        grid.run_shard(shard, &out.join(self.name))
    }

    fn merge(&self, plan: &Plan, dirs: &[PathBuf]) -> Result<TaskResult, BenchError> {
        let task = (self.build)()?;
        let (agents, absent) = learners(&task, &self.presets)?;
        let at = checkpoints(self.iterations(plan), plan.checkpoints);
        let grid = Grid::new(&task, agents, plan.seeds.clone(), at.clone())?;
        let dirs: Vec<PathBuf> = dirs.iter().map(|d| d.join(self.name)).collect();
        let report = grid.merge(&dirs)?;
        let classical = self
            .classical
            .iter()
            .map(|f| self.fixed_row(&task, f))
            .collect::<Result<_, _>>()?;
        let mut learners = learner_rows(&report);
        let mut absent = absent;
        let (rows, missing) = self.external_of(&task, plan, Path::new(external::EXTERNAL_DIR))?;
        learners.extend(rows);
        absent.extend(missing);
        Ok(TaskResult {
            name: self.name.into(),
            about: self.about.into(),
            iterations: self.iterations(plan),
            at,
            simple: self.fixed_row(&task, &self.simple)?,
            reference: self.fixed_row(&task, &self.reference)?,
            classical,
            learners,
            absent,
        })
    }

    fn presets(&self) -> Presets {
        self.presets
    }

    fn tune_shard(
        &self,
        plan: &Plan,
        shard: Shard,
        out: &Path,
    ) -> Result<Vec<PathBuf>, BenchError> {
        let view = TuningView((self.build)()?);
        let grid = tuning_grid(&view, self.iterations(plan), plan)?;
        grid.run_shard(shard, &out.join(self.name))
    }

    fn tune_merge(&self, plan: &Plan, dirs: &[PathBuf]) -> Result<TuningResult, BenchError> {
        let view = TuningView((self.build)()?);
        let iterations = self.iterations(plan);
        let grid = tuning_grid(&view, iterations, plan)?;
        let dirs: Vec<PathBuf> = dirs.iter().map(|d| d.join(self.name)).collect();
        let report = grid.merge(&dirs)?;
        let named = settings(q_table_fits(&view.0).is_ok());
        let seeds = report.grid.seeds.len();
        let rows = report
            .cells
            .chunks(seeds)
            .zip(named)
            .map(|(cells, (name, setting))| {
                let curves: Vec<Vec<Vec<f64>>> =
                    cells.iter().map(|c| c.scores.curve.clone()).collect();
                let tuning: Vec<f64> = curves
                    .iter()
                    .map(|c| c.last().map_or(f64::NAN, |s| mean(s)))
                    .collect();
                TuningRow {
                    about: setting.describe(),
                    mean: mean(&tuning),
                    curve: mean_curve(&curves),
                    tuning,
                    name,
                    setting,
                }
            })
            .collect();
        TuningResult::new(self.name, iterations, report.grid.at.clone(), rows)
    }

    fn train(&self, request: &TrainRequest) -> Result<TrainReport, BenchError> {
        crate::train::train(self, request)
    }

    fn problem(&self) -> Result<Problem, BenchError> {
        crate::train::problem(self)
    }

    fn eval(&self, learner: Learner, path: &Path) -> Result<EvalReport, BenchError> {
        crate::train::eval(self, learner, path)
    }
}

/// The tuning grid of [`settings`] on the tuning view of a task.
fn tuning_grid<'v, T>(
    view: &'v TuningView<T>,
    iterations: u64,
    plan: &Plan,
) -> Result<Grid<'v, TuningView<T>>, BenchError>
where
    T: ResumableTask<EvalError = BenchError> + 'static,
{
    let agents = settings(q_table_fits(&view.0).is_ok())
        .into_iter()
        .map(|(name, setting)| setting.agent(&name))
        .collect();
    Grid::new(
        view,
        agents,
        plan.seeds.clone(),
        checkpoints(iterations, plan.checkpoints),
    )
}

/// Each agent of a merged grid as a row: its cells' means over the test and tuning cases.
fn learner_rows(report: &GridReport) -> Vec<LearnerRow> {
    let seeds = report.grid.seeds.len();
    report
        .cells
        .chunks(seeds)
        .map(|cells| {
            let checkpoints = cells[0].scores.curve.len();
            let curve = (0..checkpoints)
                .map(|k| {
                    mean(
                        &cells
                            .iter()
                            .map(|c| mean(&c.scores.curve[k]))
                            .collect::<Vec<_>>(),
                    )
                })
                .collect();
            LearnerRow {
                name: cells[0].agent.clone(),
                mean_test: cells
                    .iter()
                    .map(|c| c.scores.curve.last().map_or(f64::NAN, |s| mean(s)))
                    .collect(),
                mean_tuning: cells.iter().map(|c| mean(&c.scores.tuning)).collect(),
                curve,
                memory: cells[0].scores.memory,
            }
        })
        .collect()
}

/// The mean of `values` (NaN for none).
pub(crate) fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}
