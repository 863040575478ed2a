//! One learner trained on one task of the suite (`cl-suite train`), and a saved rule file evaluated on a task's
//! cases (`cl-suite eval`): what `cl-bench train` and `eval` are on the paper's arm, on any entry of the registry.
//!
//! A training is the harness's protocol (`cl_experiment::protocol::run_protocol`) of the learner on the task: `runs`
//! independent runs under one master seed (run `k` has the seeds `run_seeds(seed, k)`, so run 0 of master seed `s`
//! is the suite's cell of that learner under `s`), each evaluated on the task's fixed case every `iterations /
//! checkpoints` periods and on its tuning and test cases at the end. The output directory is claimed as `cl-bench
//! train` claims its own (`cl_experiment::outdir`: locked, recorded in `runs/invocation.json`, so `--resume` continues
//! the same invocation only), and its run files are the protocol's (`cl_experiment::run_files`): each finished run's
//! result `runs/<name>-<k>.json`, a CL learner's rule file `runs/<name>-<k>.rules.json` beside it, a running run's
//! checkpoint `runs/<name>-<k>.checkpoint.json` (with `checkpoint_every`), all sealed and written atomically. The
//! summary, [`TrainReport`], goes to `train.json`: each run's mean scores on the test and tuning cases beside the
//! task's simple baseline and model-based reference, and its normalised score (0 at the baseline, 1 at the
//! reference, as the suite's report normalises).
//!
//! The learner is one of the task's named learners ([`LearnerChoice::Named`]: the names of the suite's rows on that
//! task, `entry::settings_of`) or a CL configuration of one's own ([`LearnerChoice::Config`]).

use std::path::{Path, PathBuf};

use arm_task::control::ClAgent;
use bench_base::rng::{BenchRng, RunSeeds};
use bench_base::{BenchError, ProtocolTask, read_text, write_json};
use cl_core::{Learner, LearnerConfig, Problem};
use cl_experiment::agents::Values;
use cl_experiment::outdir::{Invocation, OpenMode, OutputDir};
use cl_experiment::protocol::{
    AgentFactory, AgentSpec, CheckpointInterval, Events, RunOptions, RunStore, Saved, run_protocol,
};
use cl_experiment::report::{Checkpoint, FailedRun, RunSummary};
use cl_experiment::run_files::RunFiles;
use learning_task::{Case, Policy, SetName, TaskAgent};
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

use crate::agents::{TableQ, TileSarsa};
use crate::entry::{Entry, FixedRow, mean, settings_of};
use crate::learners::Setting;

/// Identifies `train.json`.
pub const TRAIN_FORMAT: &str = "cl-suite/train";
/// Version of its format.
pub const TRAIN_VERSION: u64 = 1;

/// The learner a training trains.
#[derive(Clone, Debug, PartialEq)]
pub enum LearnerChoice {
    /// One of the task's named learners (`cl-recommended`, `cl-tuned`, `q-tuned` where its table fits,
    /// `sarsa-tuned`).
    Named(String),
    /// A CL learner of this configuration.
    Config(Box<LearnerConfig>),
}

/// What to train, and how.
#[derive(Clone, Debug)]
pub struct TrainRequest {
    /// The learner.
    pub learner: LearnerChoice,
    /// The name of its runs (`runs/<name>-<k>.json`): a file-name component.
    pub name: String,
    /// Training runs.
    pub runs: usize,
    /// Training periods of each run.
    pub iterations: u64,
    /// Evaluations of each run on the task's fixed case (the last at its end).
    pub evaluations: u64,
    /// The master seed of the runs' seeds.
    pub seed: u64,
    /// Save each run's checkpoint every this many periods (0: never).
    pub checkpoint_every: u64,
    /// Keep the runs an interrupted invocation with the same arguments finished, continue the others.
    pub resume: bool,
    /// Stop every run after this many periods, its checkpoint saved.
    pub stop_after: Option<u64>,
    /// Write into a non-empty directory this tool did not write.
    pub force: bool,
    /// The output directory.
    pub out: PathBuf,
}

/// One finished run of a training.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainRun {
    /// Its index.
    pub run: usize,
    /// The task's score of each test case at the end.
    pub test: Vec<f64>,
    /// Their mean.
    pub mean_test: f64,
    /// The task's score of each tuning case at the end.
    pub tuning: Vec<f64>,
    /// Their mean.
    pub mean_tuning: f64,
    /// The mean test score normalised: 0 at the simple baseline, 1 at the model-based reference.
    pub normalised: f64,
    /// The task's score on its fixed case at each evaluation, with the agent's size.
    pub checkpoints: Vec<Checkpoint>,
    /// Its rule file (CL), relative to the output directory.
    pub rules: Option<PathBuf>,
}

/// `train.json`: a training's summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainReport {
    /// Always [`TRAIN_FORMAT`].
    pub format: String,
    /// [`TRAIN_VERSION`].
    pub version: u64,
    /// The task's name in the registry.
    pub task: String,
    /// The name of the runs.
    pub name: String,
    /// The learner: its family and settings, or a CL configuration.
    pub learner: serde_json::Value,
    /// Runs, periods, evaluations and the master seed.
    pub protocol: serde_json::Value,
    /// The task's simple baseline on the same cases (normalised 0); empty when runs stopped.
    pub simple: FixedRow,
    /// The task's model-based reference (normalised 1).
    pub reference: FixedRow,
    /// The finished runs.
    pub runs: Vec<TrainRun>,
    /// The runs that failed.
    pub failed: Vec<FailedRun>,
    /// The runs stopped by `stop_after`, their checkpoints saved: then nothing else is reported, and `train.json`
    /// is not written.
    pub stopped: Vec<usize>,
}

/// A rule file's scores on a task's cases (`cl-suite eval`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvalReport {
    /// The task's name.
    pub task: String,
    /// The rule file.
    pub rules_file: PathBuf,
    /// Its rules.
    pub rules: usize,
    /// The task's score of each test case under the rules' greedy policy.
    pub test: Vec<f64>,
    /// Their mean.
    pub mean_test: f64,
    /// The scores of the tuning cases.
    pub tuning: Vec<f64>,
    /// Their mean.
    pub mean_tuning: f64,
    /// The mean test score normalised: 0 at the simple baseline, 1 at the model-based reference.
    pub normalised: f64,
    /// The task's simple baseline.
    pub simple: FixedRow,
    /// The task's model-based reference.
    pub reference: FixedRow,
}

/// `(simple − cost) / (simple − reference)`: 0 at the simple baseline, 1 at the reference.
fn normalised(simple: &FixedRow, reference: &FixedRow, cost: f64) -> f64 {
    (simple.mean_test - cost) / (simple.mean_test - reference.mean_test)
}

/// The protocol of `request`, checked.
fn protocol_of(request: &TrainRequest) -> Result<bench_base::ProtocolConfig, BenchError> {
    if request.evaluations == 0 || request.evaluations > request.iterations {
        return Err(BenchError::config(
            "evaluations",
            request.evaluations.to_string(),
            format!("1 to the run's {} periods", request.iterations),
        ));
    }
    let protocol = bench_base::ProtocolConfig {
        runs: request.runs,
        iterations: request.iterations,
        checkpoint_every: request.iterations.div_ceil(request.evaluations),
        reward_window: (request.iterations / 100).max(1),
        seed: request.seed,
        acceptable_factor: 2.0,
    };
    protocol.validate()?;
    Ok(protocol)
}

/// Trains `request`'s learner on `entry`'s task and writes `train.json` (unless runs stopped at `stop_after`).
///
/// # Errors
/// [`BenchError::Config`] naming an unknown learner (with the task's learners) or a refused protocol; the output
/// directory's errors ([`OutputDir::open`]); the task's construction; I/O errors.
pub(crate) fn train<T>(entry: &Entry<T>, request: &TrainRequest) -> Result<TrainReport, BenchError>
where
    T: ProtocolTask<EvalError = BenchError, Evaluation: Sync> + 'static,
{
    let task = (entry.build)()?;
    let protocol = protocol_of(request)?;
    let chosen = match &request.learner {
        LearnerChoice::Named(name) => Chosen::Setting(named(entry, &task, name)?),
        LearnerChoice::Config(config) => {
            config.check()?;
            Chosen::Config(config.clone())
        }
    };
    let learner = match &chosen {
        Chosen::Setting(s) => serde_json::to_value(s),
        Chosen::Config(c) => serde_json::to_value(c),
    }
    .map_err(|e| BenchError::format("(learner)", "cannot serialize", e))?;
    let protocol_json = serde_json::json!({
        "runs": protocol.runs,
        "iterations": protocol.iterations,
        "evaluations": request.evaluations,
        "seed": protocol.seed,
    });
    let fixed = || -> Result<(FixedRow, FixedRow), BenchError> {
        Ok((
            entry.fixed_row(&task, &entry.simple)?,
            entry.fixed_row(&task, &entry.reference)?,
        ))
    };
    let context = Context {
        task: &task,
        name: entry.name,
        fixed: &fixed,
        request,
        protocol: &protocol,
        learner: &learner,
        protocol_json: &protocol_json,
    };
    match chosen {
        Chosen::Setting(Setting::Cl(c)) => context.run(&c.config()),
        Chosen::Config(c) => context.run(c.as_ref()),
        Chosen::Setting(Setting::Q(q)) => context
            .run(&AgentFactory::new(q, move |t: &T, s: RunSeeds| {
                Ok(Values(TableQ::new(t.problem(), &q, s.learner_seed)?))
            })),
        Chosen::Setting(Setting::Sarsa(p)) => context
            .run(&AgentFactory::new(p, move |t: &T, s: RunSeeds| {
                Ok(Values(TileSarsa::new(t.problem(), &p, s.learner_seed)?))
            })),
    }
}

/// A learner resolved: a named setting, or a checked CL configuration.
enum Chosen {
    Setting(Setting),
    Config(Box<LearnerConfig>),
}

/// The setting of the task's learner `name`.
fn named<T>(entry: &Entry<T>, task: &T, name: &str) -> Result<Setting, BenchError>
where
    T: ProtocolTask<EvalError = BenchError, Evaluation: Sync> + 'static,
{
    let (settings, absent) = settings_of(task, &entry.presets)?;
    if let Some((_, s)) = settings.iter().find(|(n, _)| *n == name) {
        return Ok(*s);
    }
    let known: Vec<&str> = settings.iter().map(|(n, _)| *n).collect();
    let why = absent
        .iter()
        .find(|a| a.name == name)
        .map_or(String::new(), |a| {
            format!(" ({} is absent here: {})", a.name, a.reason)
        });
    Err(BenchError::config(
        "learner",
        name,
        format!(
            "one of {} on {}{why}, or --config FILE",
            known.join(", "),
            entry.name
        ),
    ))
}

/// What every run of a training shares.
struct Context<'a, T> {
    task: &'a T,
    name: &'static str,
    /// The simple baseline's and the reference's rows, computed once the runs are done.
    fixed: &'a dyn Fn() -> Result<(FixedRow, FixedRow), BenchError>,
    request: &'a TrainRequest,
    protocol: &'a bench_base::ProtocolConfig,
    learner: &'a serde_json::Value,
    protocol_json: &'a serde_json::Value,
}

impl<T> Context<'_, T>
where
    T: ProtocolTask<Evaluation: Sync> + 'static,
    BenchError: From<T::EvalError>,
{
    /// Claims the output directory, runs the protocol of `spec`, summarizes it and writes `train.json`.
    fn run<S>(&self, spec: &S) -> Result<TrainReport, BenchError>
    where
        S: AgentSpec<T>,
        T::EvalError: From<<S::Agent as TaskAgent>::PolicyError>,
        S::Config: Sync,
        <S::Agent as cl_experiment::protocol::ProtocolAgent<T>>::Census: Sync,
    {
        let r = self.request;
        let invocation = Invocation::new(
            "train",
            vec![r.name.clone()],
            r.runs,
            serde_json::json!({
                "suite_train": self.name,
                "task": serde_json::to_value(self.task.identity())
                    .map_err(|e| BenchError::format("(task)", "the task's identity is not JSON", e))?,
                "learner": self.learner,
                "protocol": self.protocol_json,
                "name": r.name,
            }),
        );
        let mode = OpenMode {
            resume: r.resume,
            force: r.force,
        };
        let dir = OutputDir::open(&r.out, mode, &invocation)?;
        let options = RunOptions {
            keep_rules: true,
            checkpoints: CheckpointInterval::every(r.checkpoint_every),
            stop_after: r.stop_after,
            resume: r.resume,
        };
        let observer = Shown(RunFiles::new(Some(dir.runs().to_path_buf())));
        let outcome = run_protocol(self.task, &r.name, spec, self.protocol, options, &observer);
        let mut report = TrainReport {
            format: TRAIN_FORMAT.into(),
            version: TRAIN_VERSION,
            task: self.name.into(),
            name: r.name.clone(),
            learner: self.learner.clone(),
            protocol: self.protocol_json.clone(),
            simple: FixedRow::default(),
            reference: FixedRow::default(),
            runs: Vec::new(),
            failed: outcome.failed,
            stopped: outcome.stopped,
        };
        if !report.stopped.is_empty() {
            return Ok(report);
        }
        (report.simple, report.reference) = (self.fixed)()?;
        let rules = |k: usize| {
            spec.keeps_file()
                .then(|| Path::new("runs").join(format!("{}-{k}.rules.json", r.name)))
        };
        report.runs = outcome
            .runs
            .iter()
            .map(|result| train_run(&result.summary, &report, rules(result.summary.run)))
            .collect();
        write_json(&r.out.join("train.json"), &report)?;
        Ok(report)
    }
}

/// A finished run's scores, normalised by `report`'s baseline and reference; `rules` its rule file.
fn train_run<C>(s: &RunSummary<C>, report: &TrainReport, rules: Option<PathBuf>) -> TrainRun {
    let test = s.scores.test().to_vec();
    let mean_test = mean(&test);
    TrainRun {
        run: s.run,
        normalised: normalised(&report.simple, &report.reference, mean_test),
        mean_test,
        test,
        mean_tuning: mean(&s.scores.tuning),
        tuning: s.scores.tuning.clone(),
        checkpoints: s.checkpoints.clone(),
        rules,
    }
}

/// The run files of a training, with a line on the standard error at each run's start, evaluation and end.
struct Shown(RunFiles);

impl<R> Events<R> for Shown {
    fn started(&self, config: &str, run: usize, iterations: u64) {
        eprintln!("{config}-{run}: training for {iterations} periods");
    }

    fn checkpoint(&self, config: &str, run: usize, c: &Checkpoint) {
        eprintln!(
            "{config}-{run}: {} periods, fixed case {:.4e}, size {}",
            c.iteration, c.mse, c.rules_total
        );
    }

    fn kept(&self, config: &str, _result: &R) {
        eprintln!("{config}: a run an earlier invocation finished is kept");
    }

    fn failed(&self, config: &str, failure: &FailedRun) {
        eprintln!("{config}-{}: failed: {}", failure.run, failure.error);
    }
}

impl<R> RunStore<R> for Shown
where
    RunFiles: RunStore<R>,
{
    fn save_result(&self, config: &str, result: &R) -> Result<(), BenchError> {
        self.0.save_result(config, result)
    }

    fn save_state(&self, config: &str, run: usize, text: &str) -> Result<(), BenchError> {
        self.0.save_state(config, run, text)
    }

    fn save_failure(&self, config: &str, failure: &FailedRun) {
        self.0.save_failure(config, failure);
    }

    fn saved(&self, config: &str, run: usize) -> Result<Option<Saved<R>>, BenchError> {
        self.0.saved(config, run)
    }
}

/// The CL learner of the rule file `path`.
///
/// # Errors
/// [`BenchError::Io`] naming the file; [`BenchError::Format`] if it is not a whole rule file of this build.
pub fn read_rules(path: &Path) -> Result<Learner, BenchError> {
    let text = read_text(path)?;
    Learner::from_json(&text).map_err(|e| {
        BenchError::format(
            path,
            "not a rule file of this build (`cl-suite train` writes runs/<name>-<k>.rules.json)",
            e,
        )
    })
}

/// The task's problem (its detectors and actions): what a rule file must have been learned on.
///
/// # Errors
/// The task's construction.
pub(crate) fn problem<T>(entry: &Entry<T>) -> Result<Problem, BenchError>
where
    T: ProtocolTask<EvalError = BenchError, Evaluation: Sync> + 'static,
{
    Ok((entry.build)()?.problem().clone())
}

/// Scores `learner`'s greedy policy (read from `path`) on `entry`'s tuning and test cases.
///
/// # Errors
/// [`BenchError::Format`] naming `path` if the rules were learned on another problem; the evaluations' errors.
pub(crate) fn eval<T>(
    entry: &Entry<T>,
    learner: Learner,
    path: &Path,
) -> Result<EvalReport, BenchError>
where
    T: ProtocolTask<EvalError = BenchError, Evaluation: Sync> + 'static,
{
    let task = (entry.build)()?;
    if learner.problem() != task.problem() {
        return Err(BenchError::invalid(
            path,
            format!(
                "rules learned on another problem than {}'s (its detectors or actions differ)",
                entry.name
            ),
        ));
    }
    let rules = learner.rules_total();
    let mut agent = ClAgent::new(learner, BenchRng::seed_from_u64(0));
    let mut policy = Policy::new(&task, agent.policy());
    let mut scores = |set: SetName| -> Result<Vec<f64>, BenchError> {
        (0..task.cases(set))
            .map(|i| Ok(task.score(&task.evaluate(Case::Held(set, i), &mut policy)?)))
            .collect()
    };
    let test = scores(SetName::Test)?;
    let tuning = scores(SetName::Tuning)?;
    let simple = entry.fixed_row(&task, &entry.simple)?;
    let reference = entry.fixed_row(&task, &entry.reference)?;
    let mean_test = mean(&test);
    Ok(EvalReport {
        task: entry.name.into(),
        rules_file: path.to_path_buf(),
        rules,
        normalised: normalised(&simple, &reference, mean_test),
        mean_test,
        test,
        mean_tuning: mean(&tuning),
        tuning,
        simple,
        reference,
    })
}

/// The tables of a `cl-bench` configuration that `cl-suite train --config` reads past: the arm's task and protocol.
pub const IGNORED_TABLES: [&str; 2] = ["task", "protocol"];

/// The CL configuration of the TOML text `text` (read from `path`): its `[learner]` table, as `cl-bench config`
/// prints it. Returns the names of the tables beside it that are not used ([`IGNORED_TABLES`]: a `cl-bench`
/// configuration's arm task and protocol; the task is `--task`'s, the protocol the flags').
///
/// # Errors
/// [`BenchError::ConfigParse`] for malformed TOML, an unknown field or a wrong type; [`BenchError::Config`] for a
/// missing `[learner]` table, another table, or a value out of range, naming `path`.
pub fn learner_from_toml(
    text: &str,
    path: &Path,
) -> Result<(LearnerConfig, Vec<String>), BenchError> {
    let mut table: toml::Table = toml::from_str(text)?;
    let file = path.display().to_string();
    let Some(learner) = table.remove("learner") else {
        return Err(BenchError::config(
            "learner",
            format!("(no [learner] table in {file})"),
            "a [learner] table: cl-core's configuration, as `cl-bench config` prints it",
        ));
    };
    if let Some(other) = table.keys().find(|k| !IGNORED_TABLES.contains(&k.as_str())) {
        return Err(BenchError::config(
            other,
            format!("(a table of {file})"),
            "a [learner] table, and [task] or [protocol] of a cl-bench configuration only (not used)",
        ));
    }
    let config: LearnerConfig = learner.try_into()?;
    arm_task::config::validate_learner("learner", &config)?;
    Ok((config, table.keys().cloned().collect()))
}
