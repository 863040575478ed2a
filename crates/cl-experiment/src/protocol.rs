//! The protocol: independent training runs of one learner configuration, evaluated at checkpoints, in parallel.
//!
//! Each run is one endless episode: the arm starts at rest on the reference's start angle with the integral at 0,
//! the training reference is an endless random stream, and the arm is never reset (wrapping the position error makes full turns harmless).
//! Every `checkpoint_every` iterations, and after the last, the greedy policy is evaluated on the fixed reference from a fresh start;
//! the evaluation leaves the training episode untouched.
//!
//! Runs execute in parallel with `rayon`; each run's randomness comes only from its own seeds ([`run_seeds`]),
//! and results are collected in run order, so the outcome does not depend on the number of threads.

use std::num::NonZeroU64;
use std::path::PathBuf;
use std::time::Instant;

use cl_core::LearnerConfig;
use control_traits::Plant;
use plant_dcmotor::{ArmState, SampledArm, SimError};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::checkpoint::{CHECKPOINT_FORMAT, CHECKPOINT_VERSION, Expected, RunState};
use crate::report::{Checkpoint, FailedRun, RunSummary};
use arm_task::config::ProtocolConfig;
use arm_task::control::{Greedy, StepError};
use arm_task::error::{BenchError, chain};
use arm_task::observe::Errors;
use arm_task::reference::SetName;
use arm_task::rng::{RunSeeds, run_seeds};
use arm_task::task::{Evaluation, Task};
use arm_task::training::{Restore, TrainingRun};

/// The progress events of running runs, for a display (called from several threads at once).
pub trait Events: Sync {
    /// A run started.
    fn started(&self, _config: &str, _run: usize, _iterations: u64) {}
    /// A run has done `done` iterations (called every few hundred iterations).
    fn progress(&self, _config: &str, _run: usize, _done: u64) {}
    /// A run evaluated a checkpoint.
    fn checkpoint(&self, _config: &str, _run: usize, _checkpoint: &Checkpoint) {}
    /// A run finished (its result is already stored).
    fn finished(&self, _config: &str, _result: &RunResult) {}
    /// A run finished by an earlier invocation was kept instead of run again.
    fn kept(&self, _config: &str, _result: &RunResult) {}
    /// A run failed.
    fn failed(&self, _config: &str, _failure: &FailedRun) {}
}

/// Where runs are kept: their results, checkpoints and failures, and what an earlier invocation kept
/// (called from several threads at once).
pub trait RunStore: Sync {
    /// Stores a finished run's result at once, so a later failure loses nothing.
    ///
    /// # Errors
    /// An error stops nothing but is reported with the run.
    fn save_result(&self, _config: &str, _result: &RunResult) -> Result<(), BenchError> {
        Ok(())
    }
    /// Stores a run's state ([`RunOptions::checkpoints`], [`RunOptions::stop_after`]).
    ///
    /// # Errors
    /// An error (the checkpoint could not be written) fails the run.
    fn save_state(&self, _state: &RunState) -> Result<(), BenchError> {
        Ok(())
    }
    /// Stores a failed run's record (best effort).
    fn save_failure(&self, _config: &str, _failure: &FailedRun) {}
    /// What an earlier invocation kept of run `run` of `config`: asked only when [`RunOptions::resume`] is set.
    ///
    /// # Errors
    /// An error (a kept file cannot be read) fails the run.
    fn saved(&self, _config: &str, _run: usize) -> Result<Option<Saved>, BenchError> {
        Ok(None)
    }
}

/// An observer of a protocol: its progress events and its store of runs.
pub trait Observer: Events + RunStore {}

impl<T: Events + RunStore> Observer for T {}

/// What an earlier invocation kept of a run.
#[derive(Clone, Debug)]
pub enum Saved {
    /// The run finished: its result.
    Finished(Box<RunResult>),
    /// The run had saved a checkpoint: the file and its text (parsed and checked by the protocol).
    Checkpoint {
        /// The checkpoint file.
        path: PathBuf,
        /// Its content.
        text: String,
    },
}

/// An observer that shows nothing and stores nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;
impl Events for Silent {}
impl RunStore for Silent {}

/// The complete result of one run: the summary kept in the report, the final evaluation trace and, if asked, the rule set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// The summary.
    pub summary: RunSummary,
    /// The final evaluation on the reference.
    pub evaluation: Evaluation,
    /// The learned rule set (`cl-core`'s JSON), when the protocol was asked to keep it.
    #[serde(skip)]
    pub rules_json: Option<String>,
}

/// How often a run saves its state ([`RunStore::save_state`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CheckpointInterval {
    /// Never (a run still saves its state when it stops at [`RunOptions::stop_after`]).
    #[default]
    Never,
    /// Every this many iterations.
    Every(NonZeroU64),
}

impl CheckpointInterval {
    /// Every `n` iterations; [`CheckpointInterval::Never`] for 0.
    pub fn every(n: u64) -> Self {
        NonZeroU64::new(n).map_or(Self::Never, Self::Every)
    }

    /// Whether a run saves its state after `done` iterations.
    pub fn is_due(self, done: u64) -> bool {
        match self {
            Self::Never => false,
            Self::Every(n) => done.is_multiple_of(n.get()),
        }
    }
}

/// Options of [`run_protocol`] beyond the protocol itself; none of them changes the results.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// Keep each run's rule set as JSON in [`RunResult::rules_json`].
    pub keep_rules: bool,
    /// When each run saves its state.
    pub checkpoints: CheckpointInterval,
    /// Stop each run after this many iterations (counted from the run's start), saving its state first.
    pub stop_after: Option<u64>,
    /// Keep the runs an earlier invocation finished and continue those it checkpointed ([`RunStore::saved`]).
    pub resume: bool,
}

/// The arm a training run steps, as a trait object.
pub type ArmPlant<'a> = dyn Plant<State = ArmState, Input = f64, Error = SimError> + 'a;

/// Chooses the arm each training run of [`run_protocol_on`] steps: the task's own, or a wrapper around it
/// (an instrumented or perturbed arm, such as a fault injected to test divergence handling).
/// Evaluations always use the task's arm.
pub trait RunPlants: Sync {
    /// The plant run `run` trains on, wrapping the task's `arm`; `None` for the task's arm itself.
    fn plant<'a>(&'a self, run: usize, arm: &'a SampledArm) -> Option<Box<ArmPlant<'a>>>;
}

/// Every run trains on the task's arm (what [`run_protocol`] uses).
#[derive(Clone, Copy, Debug, Default)]
pub struct TaskArm;

impl RunPlants for TaskArm {
    fn plant<'a>(&'a self, _run: usize, _arm: &'a SampledArm) -> Option<Box<ArmPlant<'a>>> {
        None
    }
}

/// The outcome of one configuration's protocol.
#[derive(Clone, Debug)]
pub struct ProtocolOutcome {
    /// The finished runs, in run order.
    pub runs: Vec<RunResult>,
    /// The failed runs, in run order.
    pub failed: Vec<FailedRun>,
    /// The runs stopped by [`RunOptions::stop_after`] (their checkpoints are saved), in run order.
    pub stopped: Vec<usize>,
}

/// Runs `protocol.runs` independent training runs of `learner` on `task`, in parallel, in the current rayon pool.
///
/// A run that diverges stops with a [`FailedRun`] naming the iteration and the state; the other runs go on.
pub fn run_protocol(
    task: &Task,
    name: &str,
    learner: &LearnerConfig,
    protocol: &ProtocolConfig,
    options: RunOptions,
    observer: &dyn Observer,
) -> ProtocolOutcome {
    run_protocol_on(task, name, learner, protocol, options, observer, &TaskArm)
}

/// As [`run_protocol`], each run training on the arm `plants` chooses for it.
pub fn run_protocol_on(
    task: &Task,
    name: &str,
    learner: &LearnerConfig,
    protocol: &ProtocolConfig,
    options: RunOptions,
    observer: &dyn Observer,
    plants: &dyn RunPlants,
) -> ProtocolOutcome {
    let runs = Runs {
        task,
        name,
        learner,
        protocol,
        options,
        observer,
        plants,
    };
    let results: Vec<Result<RunResult, Option<FailedRun>>> = (0..protocol.runs)
        .into_par_iter()
        .map(|k| runs.run(k))
        .collect();
    let mut outcome = ProtocolOutcome {
        runs: Vec::new(),
        failed: Vec::new(),
        stopped: Vec::new(),
    };
    for (k, r) in results.into_iter().enumerate() {
        match r {
            Ok(run) => outcome.runs.push(run),
            Err(Some(f)) => outcome.failed.push(f),
            Err(None) => outcome.stopped.push(k),
        }
    }
    outcome
}

/// The runs of one configuration's protocol: what each run needs.
struct Runs<'a> {
    task: &'a Task,
    name: &'a str,
    learner: &'a LearnerConfig,
    protocol: &'a ProtocolConfig,
    options: RunOptions,
    observer: &'a dyn Observer,
    plants: &'a dyn RunPlants,
}

impl Runs<'_> {
    /// Run `k`: kept, continued or trained from the start, stored, and reported to the observer;
    /// `Err(None)` when stopped by [`RunOptions::stop_after`].
    fn run(&self, k: usize) -> Result<RunResult, Option<FailedRun>> {
        let Runs {
            task,
            name,
            learner,
            protocol,
            options,
            observer,
            plants,
        } = *self;
        let seeds = run_seeds(protocol.seed, k);
        observer.started(name, k, protocol.iterations);
        let fail = |e: BenchError| {
            if matches!(e, BenchError::Stopped { .. }) {
                return None;
            }
            let failure = FailedRun {
                run: k,
                seed: seeds.seed,
                error: chain(&e),
            };
            observer.failed(name, &failure);
            observer.save_failure(name, &failure);
            Some(failure)
        };
        let saved = if options.resume {
            observer.saved(name, k).map_err(fail)?
        } else {
            None
        };
        let run = Expected {
            task,
            config: name,
            learner,
            protocol,
            run: k,
        };
        let result = match saved {
            // A result kept without the rule set or the set evaluations it must have is a run to do again.
            Some(Saved::Finished(r))
                if !(options.keep_rules && r.rules_json.is_none())
                    && has_set_evaluations(task, &r.summary) =>
            {
                let kept = check_kept(*r, &run, seeds).map_err(fail)?;
                observer.kept(name, &kept);
                return Ok(kept);
            }
            Some(Saved::Checkpoint { path, text }) => RunState::parse(&text, &path, &run)
                .and_then(|state| resume_on(task, learner, state, options, observer, plants)),
            Some(Saved::Finished(_)) | None => {
                run_from(&run, seeds, options, observer, None, plants)
            }
        };
        let result = result.map_err(fail)?;
        if let Err(e) = observer.save_result(name, &result) {
            let failure = FailedRun {
                run: k,
                seed: seeds.seed,
                error: format!("saving the result: {}", chain(&e)),
            };
            observer.failed(name, &failure);
            observer.save_failure(name, &failure);
            return Err(Some(failure));
        }
        observer.finished(name, &result);
        Ok(result)
    }
}

/// Whether `summary` holds one final MSE per reference of the task's tuning and test sets.
fn has_set_evaluations(task: &Task, summary: &RunSummary) -> bool {
    summary.tuning_mse.len() == task.set(SetName::Tuning).len()
        && summary.test_mse.len() == task.set(SetName::Test).len()
}

/// Checks that a result kept from an earlier invocation is run `run.run` of this protocol, finished, and that its rule
/// set, when kept, is whole (its checksum), of this task's problem and of this learner configuration.
fn check_kept(r: RunResult, run: &Expected<'_>, seeds: RunSeeds) -> Result<RunResult, BenchError> {
    let (name, k) = (run.config, run.run);
    let s = &r.summary;
    let last = s.checkpoints.last().map(|c| c.iteration);
    if s.run != k || s.seeds != seeds || last != Some(run.protocol.iterations) {
        return Err(BenchError::invalid(
            format!("{name}-{k}.json"),
            format!(
                "the kept result of {name} run {k} belongs to another protocol (run {}, seed {}, last evaluation at {:?}); remove it or run without --resume",
                s.run, s.seed, last
            ),
        ));
    }
    if let Some(rules) = &r.rules_json {
        let path = format!("{name}-{k}.rules.json");
        let learner = cl_core::Learner::from_json(rules).map_err(|e| {
            BenchError::format(
                &path,
                "the kept rule set is not a whole rule file (remove it to run the run again)",
                e,
            )
        })?;
        if learner.problem() != run.task.problem() || learner.config() != run.learner {
            return Err(BenchError::invalid(
                path,
                format!(
                    "the kept rule set of {name} run {k} was learned with another {} than this invocation's; remove it or run without --resume",
                    if learner.problem() != run.task.problem() {
                        "problem"
                    } else {
                        "learner configuration"
                    }
                ),
            ));
        }
    }
    Ok(r)
}

/// One training run (`run`, with `seeds`), from the start, with its evaluations (and its checkpoints if `options` asks).
///
/// # Errors
/// [`BenchError::Diverged`] naming the configuration, the run, the iteration and the state;
/// [`BenchError::Stopped`] when `options.stop_after` is reached (after the checkpoint is saved);
/// the observer's error if a checkpoint cannot be saved.
pub fn train_run(
    run: &Expected<'_>,
    seeds: RunSeeds,
    options: RunOptions,
    observer: &dyn Observer,
) -> Result<RunResult, BenchError> {
    run_from(run, seeds, options, observer, None, &TaskArm)
}

/// Continues a run from a checkpoint (see [`RunState::parse`]) to the end of its protocol.
///
/// The result is bit for bit the one the uninterrupted run gives (timing fields aside).
///
/// # Errors
/// As [`train_run`].
pub fn resume_run(
    task: &Task,
    learner_config: &LearnerConfig,
    state: RunState,
    options: RunOptions,
    observer: &dyn Observer,
) -> Result<RunResult, BenchError> {
    resume_on(task, learner_config, state, options, observer, &TaskArm)
}

/// As [`resume_run`], training on the arm `plants` chooses.
fn resume_on(
    task: &Task,
    learner_config: &LearnerConfig,
    state: RunState,
    options: RunOptions,
    observer: &dyn Observer,
    plants: &dyn RunPlants,
) -> Result<RunResult, BenchError> {
    let (name, protocol, seeds) = (state.config.clone(), state.protocol.clone(), state.seeds);
    let run = Expected {
        task,
        config: &name,
        learner: learner_config,
        protocol: &protocol,
        run: state.run,
    };
    run_from(&run, seeds, options, observer, Some(state), plants)
}

/// The bookkeeping of a run beside its training state: reward windows, evaluations and the clock.
struct Record {
    window_sum: f64,
    window_n: u64,
    reward_curve: Vec<f64>,
    checkpoints: Vec<Checkpoint>,
    wall_before: f64,
    started: Instant,
    last_eval: Option<Evaluation>,
    held_out: Option<(Vec<f64>, Vec<f64>)>,
}

impl Record {
    /// Adds one iteration's reward to the open window, closing it when full.
    fn reward(&mut self, reward: f64, window: u64) {
        self.window_sum += reward;
        self.window_n += 1;
        if self.window_n == window {
            self.reward_curve
                .push(self.window_sum / self.window_n as f64);
            self.window_sum = 0.0;
            self.window_n = 0;
        }
    }

    /// Wall-clock time of the run so far, s.
    fn wall_seconds(&self) -> f64 {
        self.wall_before + self.started.elapsed().as_secs_f64()
    }
}

/// The training run and its record at the start: fresh, or continued from a checkpoint.
fn start_run<'t>(
    run: &Expected<'t>,
    seeds: RunSeeds,
    start: Option<RunState>,
) -> Result<(TrainingRun<'t>, Record), BenchError> {
    let protocol = run.protocol;
    let mut record = Record {
        window_sum: 0.0,
        window_n: 0,
        reward_curve: Vec::new(),
        checkpoints: Vec::new(),
        wall_before: 0.0,
        started: Instant::now(),
        last_eval: None,
        held_out: None,
    };
    let Some(saved) = start else {
        record.reward_curve =
            Vec::with_capacity((protocol.iterations / protocol.reward_window) as usize + 1);
        return Ok((TrainingRun::new(run.task, run.learner, seeds)?, record));
    };
    record.window_sum = saved.window_sum;
    record.window_n = saved.window_n;
    record.reward_curve = saved.reward_curve;
    record.checkpoints = saved.checkpoints;
    record.wall_before = saved.wall_seconds;
    let restore = Restore {
        learner: saved.learner,
        rng: saved.learner_rng,
        stream: saved.stream,
        arm: saved.arm,
        integral: saved.integral,
        values: saved.values,
        done: saved.done,
    };
    Ok((TrainingRun::resume(run.task, restore)?, record))
}

/// The [`BenchError::Diverged`] of iteration `iteration` of `run`, with the arm's state `state`.
fn diverged(
    run: &Expected<'_>,
    iteration: u64,
    state: ArmState,
    source: impl Into<Box<dyn std::error::Error + Send + Sync>>,
) -> BenchError {
    BenchError::Diverged {
        config: run.config.to_string(),
        run: run.run,
        iteration,
        state: format!("theta = {} rad, omega = {} rad/s", state.theta, state.omega),
        source: source.into(),
    }
}

/// The state of `training` and `record` after `done` iterations, as a checkpoint.
fn run_state(
    run: &Expected<'_>,
    seeds: RunSeeds,
    training: &TrainingRun<'_>,
    record: &Record,
) -> RunState {
    RunState {
        format: CHECKPOINT_FORMAT.into(),
        version: CHECKPOINT_VERSION,
        config: run.config.to_string(),
        run: run.run,
        seeds,
        protocol: run.protocol.clone(),
        task: run.task.config().clone(),
        done: training.done(),
        arm: training.state(),
        integral: training.integral(),
        values: training.values().to_vec(),
        stream: training.stream().clone(),
        learner_rng: training.rng().clone(),
        window_sum: record.window_sum,
        window_n: record.window_n,
        reward_curve: record.reward_curve.clone(),
        checkpoints: record.checkpoints.clone(),
        wall_seconds: record.wall_seconds(),
        learner: training.learner().clone(),
    }
}

fn run_from(
    run: &Expected<'_>,
    seeds: RunSeeds,
    options: RunOptions,
    observer: &dyn Observer,
    start: Option<RunState>,
    plants: &dyn RunPlants,
) -> Result<RunResult, BenchError> {
    let (name, protocol, k) = (run.config, run.protocol, run.run);
    let (mut training, mut record) = start_run(run, seeds, start)?;
    let plant = plants.plant(k, run.task.control().plant());
    while training.done() < protocol.iterations {
        let it = training.done();
        let before = training.state();
        let step = match &plant {
            Some(p) => training.iterate_on(&**p),
            None => training.iterate(),
        };
        let step = step.map_err(|e| match e {
            StepError::Plant(_) => diverged(run, it, before, e),
            _ => diverged(run, it, training.state(), e),
        })?;
        record.reward(step.reward, protocol.reward_window);
        let done = it + 1;
        if done % protocol.checkpoint_every == 0 || done == protocol.iterations {
            // One greedy policy (and its memo of actions) for the checkpoint's evaluations: after the last
            // iteration, the reference's and the held-out sets'.
            let mut greedy = Greedy::new(run.task.control(), training.learner());
            let ev = run
                .task
                .evaluate(&mut greedy)
                .map_err(|e| diverged(run, done, training.state(), e))?;
            if done == protocol.iterations {
                record.held_out = Some(held_out(run, &mut greedy)?);
            }
            let ck = Checkpoint {
                iteration: done,
                mse: ev.mse,
                rules_total: training.learner().rules_total(),
            };
            observer.checkpoint(name, k, &ck);
            record.checkpoints.push(ck);
            record.last_eval = Some(ev);
        }
        if done % 500 == 0 {
            observer.progress(name, k, done);
        }
        let stop = options.stop_after == Some(done);
        if done < protocol.iterations && (options.checkpoints.is_due(done) || stop) {
            observer.save_state(&run_state(run, seeds, &training, &record))?;
            if stop {
                return Err(BenchError::Stopped {
                    config: name.to_string(),
                    run: k,
                    iteration: done,
                });
            }
        }
    }
    finish_run(run, seeds, options, training, record)
}

/// The final policy's MSE on each reference of the tuning set and of the test set, in that order.
fn held_out(
    run: &Expected<'_>,
    greedy: &mut Greedy<'_, SampledArm, Errors>,
) -> Result<(Vec<f64>, Vec<f64>), BenchError> {
    let task = run.task;
    let mut on_set = |set: SetName| {
        task.set(set)
            .iter()
            .map(|r| Ok(task.evaluate_on(r, greedy)?.mse))
            .collect::<Result<Vec<f64>, BenchError>>()
            .map_err(|e| BenchError::Diverged {
                config: run.config.to_string(),
                run: run.run,
                iteration: run.protocol.iterations,
                state: format!("the final policy on the {} set", set.as_str()),
                source: Box::new(e),
            })
    };
    Ok((on_set(SetName::Tuning)?, on_set(SetName::Test)?))
}

/// The result of a run after its last iteration: the last evaluation, the summary and the rules if kept.
fn finish_run(
    run: &Expected<'_>,
    seeds: RunSeeds,
    options: RunOptions,
    training: TrainingRun<'_>,
    mut record: Record,
) -> Result<RunResult, BenchError> {
    // The last iteration is always evaluated: its evaluation is the run's final one.
    let evaluation = match record.last_eval.take() {
        Some(ev) => ev,
        None => training
            .evaluate()
            .map_err(|e| diverged(run, run.protocol.iterations, training.state(), e))?,
    };
    let (tuning_mse, test_mse) = match record.held_out.take() {
        Some(mse) => mse,
        None => held_out(
            run,
            &mut Greedy::new(run.task.control(), training.learner()),
        )?,
    };
    let learner = training.into_learner();
    let wall_seconds = record.wall_seconds();
    let census = learner.census();
    let rules_json = if options.keep_rules {
        Some(learner.to_json()?)
    } else {
        None
    };
    let summary = RunSummary {
        run: run.run,
        seed: seeds.seed,
        seeds,
        mse: evaluation.mse,
        rules_total: learner.rules_total(),
        rules_by_detectors: census.by_detectors.clone(),
        rules_by_order: census
            .by_order
            .iter()
            .map(|(k, v)| (k.to_string(), *v))
            .collect(),
        counters: learner.counters(),
        checkpoints: record.checkpoints,
        tuning_mse,
        test_mse,
        reward_curve: record.reward_curve,
        wall_seconds,
    };
    Ok(RunResult {
        summary,
        evaluation,
        rules_json,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkpoint_interval_zero_is_never_and_every_n_is_due_on_multiples() {
        assert_eq!(CheckpointInterval::every(0), CheckpointInterval::Never);
        assert!(!CheckpointInterval::Never.is_due(100));
        let every = CheckpointInterval::every(50);
        let due: Vec<u64> = (1..=160).filter(|&d| every.is_due(d)).collect();
        assert_eq!(due, vec![50, 100, 150]);
    }
}
