//! The tracking tasks' own loops run from Python: an action list replayed through the task's evaluation loop
//! (`LearningTask::evaluate`) or through the harness's training loop (`learning_task::Run`): what the environments
//! of [`crate::tracking`] are checked against.

use control_traits::Controller;
use learning_task::{End, LearningTask, Run};
use pyo3::prelude::*;
use task_armload::{ArmLoadTask, BenchError};
use task_twolink::TwoLinkTask;

use crate::args;
use crate::errors::{self, ConfigError, SimulationError};
use crate::swingup::Start;
use crate::swingup_runs::Scripted;
use crate::tracking::{Observed, Tracked, observe_values, quick_variant};

/// A controller that replays a list of inputs (then the zero input) and records the states and position errors it
/// sees.
struct Replay<T: Tracked> {
    inputs: Vec<T::Input>,
    states: Vec<Vec<f64>>,
    errors: Vec<Vec<f64>>,
}

impl<T: Tracked> Controller<T::Observation> for Replay<T>
where
    T::Input: Copy,
{
    type Action = T::Input;
    type Error = BenchError;

    fn act(&mut self, o: &T::Observation) -> Result<T::Input, BenchError> {
        let u = self
            .inputs
            .get(self.states.len())
            .copied()
            .unwrap_or_else(T::zero);
        self.states.push(T::numbers(&T::observation_state(o)));
        self.errors.push(T::observation_errors(o));
        Ok(u)
    }
}

/// An evaluation of a replayed action list: (score, the states and the position errors at each period's start).
type ReplayResult = (f64, Vec<Vec<f64>>, Vec<Vec<f64>>);

/// The action indices of `actions`, each bounded by the task's actions.
fn action_indices<T: LearningTask>(task: &T, actions: &[Bound<'_, PyAny>]) -> PyResult<Vec<usize>> {
    let count = task.problem().actions().len() as u64;
    actions
        .iter()
        .map(|a| Ok(args::int_in(a, "action", 0, count - 1)? as usize))
        .collect()
}

/// Evaluates the replayed `actions` on the case `start` of the task through its own evaluation loop.
fn replay_on<T: Tracked>(
    quick: bool,
    actions: &[Bound<'_, PyAny>],
    start: &Bound<'_, PyAny>,
) -> PyResult<ReplayResult>
where
    T::Input: Copy,
{
    let task = T::build(quick).map_err(errors::bench)?;
    let case = match Start::from_arg(&task, Some(start))? {
        Start::Case(case) => case,
        _ => {
            return Err(ConfigError::new_err(
                "start is invalid: an evaluation runs on \"fixed\" or (\"tuning\" | \"test\", index)",
            ));
        }
    };
    let steps = task.case_steps(case);
    if actions.len() > steps {
        return Err(ConfigError::new_err(format!(
            "actions holds {} actions: an evaluation of this case lasts {steps} periods",
            actions.len()
        )));
    }
    let inputs = action_indices(&task, actions)?
        .into_iter()
        .map(|a| task.input(a))
        .collect();
    let mut replay = Replay::<T> {
        inputs,
        states: Vec::new(),
        errors: Vec::new(),
    };
    let ev = task.evaluate(case, &mut replay).map_err(errors::bench)?;
    Ok((task.score(&ev), replay.states, replay.errors))
}

/// Replays `actions` (indices; the zero input after the list) on the case `start` of the tracking task `task`
/// (`"armload"` or `"twolink"`, its `variant` `"standard"` or `"quick"`) through the Rust task's evaluation loop;
/// `start` is `"fixed"` or `("tuning" | "test", index)`. Returns (the task's score, the mean squared position
/// error; the states and the position errors at each period's start).
#[pyfunction]
#[pyo3(signature = (task, actions, start, variant = "standard"))]
pub fn tracking_replay(
    task: &str,
    actions: Vec<Bound<'_, PyAny>>,
    start: Bound<'_, PyAny>,
    variant: &str,
) -> PyResult<ReplayResult> {
    let quick = quick_variant(variant)?;
    match task_name(task)? {
        Name::ArmLoad => replay_on::<ArmLoadTask>(quick, &actions, &start),
        Name::TwoLink => replay_on::<TwoLinkTask>(quick, &actions, &start),
    }
}

/// An observation and a state.
type View = (Vec<f64>, Vec<f64>);
/// A training run's periods: the first episode's observation and state, then per period (reward, terminal, time
/// limit, the observation and the state the run continues from: the next episode's after an end).
type TrainingResult = (View, Vec<(f64, bool, bool, Vec<f64>, Vec<f64>)>);

/// Plays `actions` through the harness's training loop ([`Run`]) on the task from the start of `seed`.
fn training_on<T: Tracked>(
    quick: bool,
    seed: u64,
    actions: &[Bound<'_, PyAny>],
) -> PyResult<TrainingResult> {
    let task = T::build(quick).map_err(errors::bench)?;
    if actions.len() as u64 > args::MAX_STEPS {
        return Err(ConfigError::new_err(format!(
            "actions holds {} actions: at most {} can be played",
            actions.len(),
            args::MAX_STEPS
        )));
    }
    let actions = action_indices(&task, actions)?;
    let observed: Vec<Observed> = task.observed();
    let view = |e: &T::Episode| {
        (
            observe_values(&observed, task.values(e)).0,
            T::numbers(&T::training_state(e)),
        )
    };
    let n = actions.len();
    let mut run = Run::new(&task, Scripted::new(actions), seed)
        .map_err(|e| ConfigError::new_err(e.to_string()))?;
    let first = view(run.episode());
    let mut rows = Vec::with_capacity(n);
    for k in 0..n {
        let step = run.iterate().map_err(|e| {
            SimulationError::new_err(format!(
                "the {} diverged at period {k}: {}",
                T::TITLE,
                errors::with_causes(&e)
            ))
        })?;
        let (obs, state) = view(run.episode());
        rows.push((
            step.reward,
            step.end == End::Terminal,
            step.end == End::TimeLimit,
            obs,
            state,
        ));
    }
    Ok((first, rows))
}

/// Plays `actions` (indices) through the harness's training loop (`learning_task::Run`, which starts a new episode
/// after each end) on the tracking task `task` (of `variant`) from the training start of `seed`; returns the first
/// episode's observation and state and, per period, (reward, terminal, time limit, the observation and the state
/// the run continues from).
#[pyfunction]
#[pyo3(signature = (task, seed, actions, variant = "standard"))]
pub fn tracking_training(
    task: &str,
    seed: Bound<'_, PyAny>,
    actions: Vec<Bound<'_, PyAny>>,
    variant: &str,
) -> PyResult<TrainingResult> {
    let seed = args::seed(&seed, "seed")?;
    let quick = quick_variant(variant)?;
    match task_name(task)? {
        Name::ArmLoad => training_on::<ArmLoadTask>(quick, seed, &actions),
        Name::TwoLink => training_on::<TwoLinkTask>(quick, seed, &actions),
    }
}

/// The tracking tasks.
enum Name {
    ArmLoad,
    TwoLink,
}

/// The task named `name`.
fn task_name(name: &str) -> PyResult<Name> {
    match name {
        ArmLoadTask::NAME => Ok(Name::ArmLoad),
        TwoLinkTask::NAME => Ok(Name::TwoLink),
        _ => Err(ConfigError::new_err(format!(
            "task {name:?} is invalid: must be \"armload\" or \"twolink\""
        ))),
    }
}
