//! Training and evaluating a learner on the arm tracking task inside Rust: the harness's own training loop
//! (`TrainingRun`, as `cl-bench train` runs it) and evaluation loop (`Task::evaluate_on` with the greedy policy),
//! so that a whole run or a whole set of references crosses the Python boundary once.

use std::time::Instant;

use arm_task::config::TaskConfig;
use arm_task::control::Greedy;
use arm_task::reference::{ReferenceStream, SetName};
use arm_task::rng::{BenchRng, RunSeeds};
use arm_task::task::Task;
use arm_task::training::{Restore, TrainingRun};
use cl_core::{Learner, LearnerConfig};
use plant_dcmotor::ArmState;
use pyo3::prelude::*;

use crate::arm::{self, Choice, Summary};
use crate::errors::{self, ConfigError, LearnError, ProblemError};

/// Iterations between two checks for a pending signal (Ctrl-C) during a long training call.
const SIGNAL_CHECK_EVERY: u64 = 20_000;

/// A training episode on the arm between two calls of `Learner.train`: the paper's task and the state of the
/// harness's training run apart from the learner and its generator.
pub struct ArmTraining {
    task: Task,
    reference_seed: u64,
    stream: ReferenceStream,
    arm: ArmState,
    integral: f64,
    values: Vec<f64>,
    done: u64,
    last_reference_velocity: Option<f64>,
}

/// What one call of `Learner.train` did: iterations of this call, iterations of the episode so far, the mean
/// reward of this call's iterations.
pub type TrainSummary = (u64, u64, f64);

/// The paper's task.
fn paper_task() -> PyResult<Task> {
    Task::new(TaskConfig::paper()).map_err(errors::bench)
}

/// Refuses a learner whose problem is not the arm task's (`cl_control.arm_problem()`).
fn check_problem(task: &Task, learner: &Learner) -> PyResult<()> {
    if learner.problem() == task.problem() {
        Ok(())
    } else {
        Err(ProblemError::new_err(
            "this learner's problem is not the arm task's: build it with Learner(**cl_control.arm_problem(), ...) \
             to train or evaluate it on the arm",
        ))
    }
}

/// A fresh episode: the arm at rest on the start of the training stream of `reference_seed`, exactly as the
/// harness starts a run with that reference seed.
fn fresh(task: Task, config: &LearnerConfig, reference_seed: u64) -> PyResult<ArmTraining> {
    let seeds = RunSeeds {
        seed: 0,
        reference_seed,
        learner_seed: 0,
    };
    let run = TrainingRun::new(&task, config, seeds).map_err(errors::bench)?;
    let (stream, arm, integral) = (run.stream().clone(), run.state(), run.integral());
    let values = run.values().to_vec();
    let last_reference_velocity = run.last_reference_velocity();
    drop(run);
    Ok(ArmTraining {
        task,
        reference_seed,
        stream,
        arm,
        integral,
        values,
        done: 0,
        last_reference_velocity,
    })
}

/// Trains `learner` (drawing from `rng`) for `iterations` iterations of the harness's training loop on the training
/// stream of `reference_seed`, continuing the episode of `episode` when it follows the same stream, otherwise
/// starting one; the learner, the generator and the episode are left as the last finished iteration left them.
///
/// # Errors
/// `ProblemError` for a learner of another problem, `LearnError` or `SimulationError` for a failed iteration,
/// `KeyboardInterrupt` (and the other signals' exceptions) between iterations.
pub fn train(
    py: Python<'_>,
    learner: &mut Learner,
    rng: &mut BenchRng,
    episode: &mut Option<ArmTraining>,
    iterations: u64,
    reference_seed: u64,
) -> PyResult<TrainSummary> {
    let state = match episode.take() {
        Some(e) if e.reference_seed == reference_seed => e,
        _ => {
            let task = paper_task()?;
            check_problem(&task, learner)?;
            fresh(task, learner.config(), reference_seed)?
        }
    };
    let valid = learner
        .config()
        .clone()
        .check()
        .map_err(|e| ConfigError::new_err(e.to_string()))?;
    let placeholder = Learner::new(learner.problem().clone(), valid);
    let saved = Restore {
        learner: std::mem::replace(learner, placeholder),
        rng: rng.clone(),
        stream: state.stream,
        arm: state.arm,
        integral: state.integral,
        values: state.values,
        done: state.done,
        last_reference_velocity: state.last_reference_velocity,
    };
    let task = state.task;
    let (result, restore) = {
        let mut run = TrainingRun::resume(&task, saved).map_err(errors::bench)?;
        let result = iterate(py, &mut run, iterations);
        let restore = (
            run.stream().clone(),
            run.state(),
            run.integral(),
            run.values().to_vec(),
            run.done(),
            run.rng().clone(),
            run.last_reference_velocity(),
        );
        *learner = run.into_learner();
        (result, restore)
    };
    let (stream, arm, integral, values, done, generator, last_reference_velocity) = restore;
    *rng = generator;
    *episode = Some(ArmTraining {
        task,
        reference_seed,
        stream,
        arm,
        integral,
        values,
        done,
        last_reference_velocity,
    });
    let (count, reward_sum) = result?;
    let mean = if count == 0 {
        0.0
    } else {
        reward_sum / count as f64
    };
    Ok((count, done, mean))
}

/// Runs `iterations` iterations of `run`: the number done and the sum of their rewards, or the first error.
fn iterate(py: Python<'_>, run: &mut TrainingRun<'_>, iterations: u64) -> PyResult<(u64, f64)> {
    let mut reward_sum = 0.0;
    for k in 0..iterations {
        if k > 0 && k % SIGNAL_CHECK_EVERY == 0 {
            py.check_signals()?;
        }
        let step = run
            .iterate()
            .map_err(|e| LearnError::new_err(format!("iteration {}: {e}", run.done() + 1)))?;
        reward_sum += step.reward;
    }
    Ok((iterations, reward_sum))
}

/// The greedy policy of `learner` evaluated by the harness's loop on the reference of `choice`, cut to `steps`
/// control periods when given.
///
/// # Errors
/// `ProblemError` for a learner of another problem; the task's errors.
pub fn evaluate(learner: &Learner, choice: Choice, steps: Option<usize>) -> PyResult<Summary> {
    let ep = arm::episode(choice, steps)?;
    check_problem(&ep.task, learner)?;
    let mut policy = Greedy::new(ep.task.control(), learner);
    let ev = ep
        .task
        .evaluate_on(&ep.reference, &mut policy)
        .map_err(errors::bench)?;
    Ok(arm::summarize(&ev, ep.steps))
}

/// The MSE of the greedy policy of `learner` on every reference of the held-out set `name`, in seed order, as the
/// report computes `sets[].mse` of a run.
///
/// # Errors
/// `ConfigError` for an unknown set name, `ProblemError` for a learner of another problem; the task's errors.
pub fn evaluate_set(learner: &Learner, name: &str) -> PyResult<Vec<f64>> {
    let set = match name {
        "tuning" => SetName::Tuning,
        "test" => SetName::Test,
        _ => {
            return Err(ConfigError::new_err(format!(
                "reference set {name:?} is invalid: must be \"tuning\" or \"test\""
            )));
        }
    };
    let task = paper_task()?;
    check_problem(&task, learner)?;
    task.set_mse(set, || Ok(Greedy::new(task.control(), learner)))
        .map_err(errors::bench)
}

/// A run of the harness's own training loop as `cl-bench train` runs it (`TrainingRun::new`, then `iterate`):
/// the learner's rule file and the seconds per iteration of the loop alone. The reference of `Learner.train`'s
/// identity test and of its cost in `bench_step.py`.
///
/// # Errors
/// `ConfigError` for an unknown configuration name; a failed iteration's error.
#[pyfunction]
#[pyo3(name = "_harness_run")]
pub fn harness_run(
    config: &str,
    iterations: Bound<'_, PyAny>,
    learner_seed: Bound<'_, PyAny>,
    reference_seed: Bound<'_, PyAny>,
) -> PyResult<(String, f64)> {
    let iterations =
        crate::args::int_in(&iterations, "iterations", 0, crate::args::MAX_ITERATIONS)?;
    let seeds = RunSeeds {
        seed: 0,
        reference_seed: crate::args::seed(&reference_seed, "reference_seed")?,
        learner_seed: crate::args::seed(&learner_seed, "learner_seed")?,
    };
    let config = crate::core_api::named_config(config).map_err(ConfigError::new_err)?;
    let task = paper_task()?;
    let mut run = TrainingRun::new(&task, &config, seeds).map_err(errors::bench)?;
    let start = Instant::now();
    for _ in 0..iterations {
        run.iterate()
            .map_err(|e| LearnError::new_err(format!("iteration {}: {e}", run.done() + 1)))?;
    }
    let seconds = start.elapsed().as_secs_f64() / iterations.max(1) as f64;
    let json = crate::core_api::to_json(run.learner())
        .map_err(|e| crate::errors::PersistError::new_err(e.to_string()))?;
    Ok((json, seconds))
}
