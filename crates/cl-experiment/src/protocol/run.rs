//! One training run of the protocol, from the start or from a checkpoint: the one training loop
//! ([`learning_task::Run`]) with the protocol's segments around it (the evaluations at checkpoints, the reward
//! windows, the saved states) and the run's result.

use std::time::Instant;

use learning_task::{Case, Run, SetName, TaskAgent};

use crate::checkpoint::{
    CHECKPOINT_FORMAT, CHECKPOINT_VERSION, Expected, Restored, RunState, RunStateOf,
};
use crate::report::{Checkpoint, RunScores, RunSummary};
use crate::run_file;
use bench_base::error::BenchError;
use bench_base::rng::RunSeeds;

use super::*;

/// One training run (`run`, with `seeds`), from the start, with its evaluations (and its checkpoints if `options` asks).
///
/// # Errors
/// [`BenchError::Diverged`] naming the configuration, the run, the iteration and the state;
/// [`BenchError::Stopped`] when `options.stop_after` is reached (after the checkpoint is saved);
/// the observer's error if a checkpoint cannot be saved.
pub fn train_run<T, S>(
    run: &Expected<'_, T, S>,
    seeds: RunSeeds,
    options: RunOptions,
    observer: &dyn Observer<ResultOf<T, S>>,
) -> Result<ResultOf<T, S>, BenchError>
where
    T: ProtocolTask,
    S: AgentSpec<T>,
    BenchError: From<T::EvalError>,
    T::EvalError: From<<S::Agent as TaskAgent>::PolicyError>,
{
    run_from(run, seeds, options, observer, None, &TaskPeriods)
}

/// Continues a run from its checkpoint (parsed by [`RunState::parse`], restored by [`RunState::restore`]) to the
/// end of its protocol.
///
/// The result is bit for bit the one the uninterrupted run gives (timing fields aside).
///
/// # Errors
/// As [`train_run`].
pub fn resume_run<T, S>(
    run: &Expected<'_, T, S>,
    restored: Restored<'_, T, S>,
    options: RunOptions,
    observer: &dyn Observer<ResultOf<T, S>>,
) -> Result<ResultOf<T, S>, BenchError>
where
    T: ProtocolTask,
    S: AgentSpec<T>,
    BenchError: From<T::EvalError>,
    T::EvalError: From<<S::Agent as TaskAgent>::PolicyError>,
{
    let seeds = restored.record.seeds;
    run_from(run, seeds, options, observer, Some(restored), &TaskPeriods)
}

/// The bookkeeping of a run beside its training state: reward windows, evaluations and the clock.
struct Record<E> {
    window_sum: f64,
    window_n: u64,
    reward_curve: Vec<f64>,
    checkpoints: Vec<Checkpoint>,
    wall_before: f64,
    started: Instant,
    last_eval: Option<E>,
    held_out: Option<(Vec<f64>, Vec<f64>)>,
}

impl<E> Record<E> {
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

/// A run's training loop and its record.
type Started<'t, T, S> = (
    Run<'t, T, <S as AgentSpec<T>>::Agent>,
    Record<<T as learning_task::LearningTask>::Evaluation>,
);

/// The training run and its record at the start: fresh, or continued from a checkpoint.
fn start_run<'t, T, S>(
    run: &Expected<'t, T, S>,
    seeds: RunSeeds,
    start: Option<Restored<'t, T, S>>,
) -> Result<Started<'t, T, S>, BenchError>
where
    T: ProtocolTask,
    S: AgentSpec<T>,
{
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
    let Some(Restored {
        record: saved,
        run: training,
    }) = start
    else {
        record.reward_curve =
            Vec::with_capacity((protocol.iterations / protocol.reward_window) as usize + 1);
        let agent = run.agent.agent(run.task, seeds)?;
        return Ok((Run::new(run.task, agent, seeds.reference_seed)?, record));
    };
    record.window_sum = saved.window_sum;
    record.window_n = saved.window_n;
    record.reward_curve = saved.reward_curve;
    record.checkpoints = saved.checkpoints;
    record.wall_before = saved.wall_seconds;
    Ok((training, record))
}

/// The [`BenchError::Diverged`] of iteration `iteration` of `run`, with the state `state`.
fn diverged<T, S>(
    run: &Expected<'_, T, S>,
    iteration: u64,
    state: String,
    source: impl Into<Box<dyn std::error::Error + Send + Sync>>,
) -> BenchError {
    BenchError::Diverged {
        config: run.config.to_string(),
        run: run.run,
        iteration,
        state,
        source: source.into(),
    }
}

/// The state of `training` and `record` now, as a checkpoint.
fn run_state<T, S>(
    run: &Expected<'_, T, S>,
    seeds: RunSeeds,
    training: &Run<'_, T, S::Agent>,
    record: &Record<T::Evaluation>,
) -> RunStateOf<T, S>
where
    T: ProtocolTask,
    S: AgentSpec<T>,
{
    RunState {
        format: CHECKPOINT_FORMAT.into(),
        version: CHECKPOINT_VERSION,
        config: run.config.to_string(),
        run: run.run,
        seeds,
        protocol: run.protocol.clone(),
        window_sum: record.window_sum,
        window_n: record.window_n,
        reward_curve: record.reward_curve.clone(),
        checkpoints: record.checkpoints.clone(),
        wall_seconds: record.wall_seconds(),
        training: run_file::save(training),
    }
}

pub(super) fn run_from<'t, T, S>(
    run: &Expected<'t, T, S>,
    seeds: RunSeeds,
    options: RunOptions,
    observer: &dyn Observer<ResultOf<T, S>>,
    start: Option<Restored<'t, T, S>>,
    plants: &dyn RunPeriods<T>,
) -> Result<ResultOf<T, S>, BenchError>
where
    T: ProtocolTask,
    S: AgentSpec<T>,
    BenchError: From<T::EvalError>,
    T::EvalError: From<<S::Agent as TaskAgent>::PolicyError>,
{
    let (name, protocol, k) = (run.config, run.protocol, run.run);
    let task = run.task;
    let (mut training, mut record) = start_run(run, seeds, start)?;
    let mut period = plants.periods(k, task);
    while training.done() < protocol.iterations {
        let it = training.done();
        let step = match &mut period {
            Some(p) => training.iterate_with(|_, episode, action| p(episode, action)),
            None => training.iterate(),
        };
        let step = step.map_err(|e| diverged(run, it, task.describe(training.episode()), e))?;
        record.reward(step.reward, protocol.reward_window);
        let done = it + 1;
        if done % protocol.checkpoint_every == 0 || done == protocol.iterations {
            evaluate(run, &mut training, &mut record, done == protocol.iterations)?;
            if let Some(ck) = record.checkpoints.last() {
                observer.checkpoint(name, k, ck);
            }
        }
        if done % 500 == 0 {
            observer.progress(name, k, done);
        }
        let stop = options.stop_after == Some(done);
        if done < protocol.iterations && (options.checkpoints.is_due(done) || stop) {
            let path = std::path::PathBuf::from(format!("{name}-{k}.checkpoint.json"));
            let text = run_state(run, seeds, &training, &record).to_json(&path)?;
            observer.save_state(name, k, &text)?;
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

/// The checkpoint after `done` iterations: the greedy policy on the task's fixed case and, after the last iteration,
/// on every case of the tuning set and of the test set, in that order, with one policy (and its memo of actions).
fn evaluate<T, S>(
    run: &Expected<'_, T, S>,
    training: &mut Run<'_, T, S::Agent>,
    record: &mut Record<T::Evaluation>,
    last: bool,
) -> Result<(), BenchError>
where
    T: ProtocolTask,
    S: AgentSpec<T>,
    BenchError: From<T::EvalError>,
    T::EvalError: From<<S::Agent as TaskAgent>::PolicyError>,
{
    let task = run.task;
    let done = training.done();
    let mut cases = vec![Case::Fixed];
    if last {
        for set in [SetName::Tuning, SetName::Test] {
            cases.extend((0..task.cases(set)).map(|i| Case::Held(set, i)));
        }
    }
    let (mut fixed, mut tuning, mut test) = (None, Vec::new(), Vec::new());
    let mut evaluated = 0;
    let outcome = training.evaluate_each(&cases, |i, e| {
        evaluated = i + 1;
        match cases[i] {
            Case::Fixed => fixed = Some(e),
            Case::Held(SetName::Tuning, _) => tuning.push(task.score(&e)),
            Case::Held(SetName::Test, _) => test.push(task.score(&e)),
        }
    });
    if let Err(e) = outcome {
        let state = match cases[evaluated] {
            Case::Fixed => task.describe(training.episode()),
            Case::Held(set, _) => format!("the final policy on the {} set", set.as_str()),
        };
        return Err(diverged(run, done, state, BenchError::from(e)));
    }
    let Some(fixed) = fixed else {
        unreachable!("the fixed case is evaluated first");
    };
    record.checkpoints.push(Checkpoint {
        iteration: done,
        mse: task.score(&fixed),
        rules_total: training.agent().size(),
    });
    record.last_eval = Some(fixed);
    if last {
        record.held_out = Some((tuning, test));
    }
    Ok(())
}

/// The result of a run after its last iteration: the last evaluation, the summary and the agent's file if kept.
fn finish_run<T, S>(
    run: &Expected<'_, T, S>,
    seeds: RunSeeds,
    options: RunOptions,
    mut training: Run<'_, T, S::Agent>,
    mut record: Record<T::Evaluation>,
) -> Result<ResultOf<T, S>, BenchError>
where
    T: ProtocolTask,
    S: AgentSpec<T>,
    BenchError: From<T::EvalError>,
    T::EvalError: From<<S::Agent as TaskAgent>::PolicyError>,
{
    // The last iteration is always evaluated: its evaluation is the run's final one.
    if record.last_eval.is_none() || record.held_out.is_none() {
        evaluate(run, &mut training, &mut record, true)?;
    }
    let (Some(evaluation), Some((tuning_mse, test_mse))) =
        (record.last_eval.take(), record.held_out.take())
    else {
        unreachable!("the final evaluation was just made");
    };
    let agent = training.agent();
    let wall_seconds = record.wall_seconds();
    let rules_json = if options.keep_rules {
        agent.kept_file()?
    } else {
        None
    };
    let summary = RunSummary {
        run: run.run,
        seed: seeds.seed,
        seeds,
        mse: run.task.score(&evaluation),
        checkpoints: record.checkpoints,
        scores: RunScores {
            curve: vec![test_mse],
            tuning: tuning_mse,
            memory: agent.census(),
        },
        reward_curve: record.reward_curve,
        wall_seconds,
    };
    Ok(RunResult {
        summary,
        evaluation,
        rules_json,
        learner: Some(run.agent.config().clone()),
    })
}
