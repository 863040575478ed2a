//! One training run of the protocol, from the start or from a checkpoint: the training loop with its evaluations,
//! reward windows and checkpoints, and the run's result.

use std::time::Instant;

use cl_core::LearnerConfig;
use plant_dcmotor::{ArmState, SampledArm};

use crate::checkpoint::{CHECKPOINT_FORMAT, CHECKPOINT_VERSION, Expected, RunState};
use crate::report::{Checkpoint, RunSummary};
use arm_task::control::{Greedy, StepError};
use arm_task::observe::Errors;
use arm_task::reference::SetName;
use arm_task::task::{Evaluation, Task};
use arm_task::training::{Restore, TrainingRun};
use bench_base::error::BenchError;
use bench_base::rng::RunSeeds;

use super::*;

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
pub(super) fn resume_on(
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

pub(super) fn run_from(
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
        learner: Some(run.learner.clone()),
    })
}
