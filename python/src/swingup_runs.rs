//! The swing-up tasks' own loops run from Python: an action list replayed through the task's evaluation loop
//! (`LearningTask::evaluate`) or through the harness's training loop (`learning_task::Run`), and the classical
//! baselines' scores: what the environments of [`crate::swingup`] are checked against and compared with.

use std::collections::HashMap;
use std::convert::Infallible;

use arm_task::error::BenchError;
use cl_core::ProblemError;
use control_traits::{Controller, Transition};
use learning_task::{End, LearningTask, Run, SetName, TaskAgent};
use pyo3::prelude::*;
use task_swingup::{CartPoleSwingUpTask, PendulumSwingUpTask};

use crate::args;
use crate::errors::{self, ConfigError, SimulationError};
use crate::swingup::{Start, Swing, set_name};

/// A controller that replays a list of actions' inputs (then the zero input) and records the states it sees.
pub(crate) struct Replay<S> {
    /// The inputs replayed, in order.
    pub(crate) inputs: Vec<f64>,
    /// The states seen, one per period.
    pub(crate) states: Vec<S>,
}

impl<S: Copy> Controller<S> for Replay<S> {
    type Action = f64;
    type Error = BenchError;

    fn act(&mut self, s: &S) -> Result<f64, BenchError> {
        let u = self.inputs.get(self.states.len()).copied().unwrap_or(0.0);
        self.states.push(*s);
        Ok(u)
    }
}

/// An evaluation of a replayed action list: (mean cost, upright fraction, the states at each period's start).
type ReplayResult = (f64, f64, Vec<Vec<f64>>);

/// Evaluates the replayed `actions` on `case` through the task's own evaluation loop.
fn replay_on<T: Swing<Evaluation = task_swingup::Evaluation>>(
    actions: &[Bound<'_, PyAny>],
    start: &Bound<'_, PyAny>,
) -> PyResult<ReplayResult>
where
    T::Observation: Copy,
{
    let task = T::build().map_err(errors::bench)?;
    let case = match Start::from_arg(&task, Some(start))? {
        Start::Case(case) => case,
        _ => {
            return Err(ConfigError::new_err(
                "start is invalid: an evaluation runs on \"fixed\" or (\"tuning\" | \"test\", index)",
            ));
        }
    };
    if actions.len() as u64 > T::PERIODS {
        return Err(ConfigError::new_err(format!(
            "actions holds {} actions: an evaluation lasts {} periods",
            actions.len(),
            T::PERIODS
        )));
    }
    let count = task.problem().actions().len() as u64;
    let inputs = actions
        .iter()
        .map(|a| Ok(task.input(args::int_in(a, "action", 0, count - 1)? as usize)))
        .collect::<PyResult<Vec<f64>>>()?;
    let mut replay = Replay {
        inputs,
        states: Vec::new(),
    };
    let ev = task.evaluate(case, &mut replay).map_err(errors::bench)?;
    let states = replay.states.iter().map(T::numbers).collect();
    Ok((ev.mean_cost, ev.upright, states))
}

/// Replays `actions` (indices; the zero input after the list) on the start `start` of the swing-up task `task`
/// (`"pendulum"` or `"cartpole"`) through the Rust task's evaluation loop; `start` is `"fixed"` (hanging at rest)
/// or `("tuning" | "test", index)`. Returns (mean cost per period, upright fraction, states at each period's start).
#[pyfunction]
pub fn swingup_replay(
    task: &str,
    actions: Vec<Bound<'_, PyAny>>,
    start: Bound<'_, PyAny>,
) -> PyResult<ReplayResult> {
    match task_name(task)? {
        Name::Pendulum => replay_on::<PendulumSwingUpTask>(&actions, &start),
        Name::CartPole => replay_on::<CartPoleSwingUpTask>(&actions, &start),
    }
}

/// An agent of the training loop that plays a list of actions (then action 0) and learns nothing.
pub(crate) struct Scripted {
    actions: Vec<usize>,
    k: usize,
}

impl Scripted {
    /// The agent that plays `actions`.
    pub(crate) fn new(actions: Vec<usize>) -> Self {
        Self { actions, k: 0 }
    }
}

/// The policy of [`Scripted`]: action 0 (its evaluations are not used).
pub(crate) struct FirstAction;

impl Controller<[f64]> for FirstAction {
    type Action = usize;
    type Error = Infallible;

    fn act(&mut self, _: &[f64]) -> Result<usize, Infallible> {
        Ok(0)
    }
}

impl TaskAgent for Scripted {
    type Percept = ();
    type Error = Infallible;
    type PolicyError = Infallible;
    type Policy<'a> = FirstAction;

    fn percept(&self, _: &[f64]) -> Result<(), ProblemError> {
        Ok(())
    }
    fn perceive(&self, _: &[f64], _: &mut ()) -> Result<(), ProblemError> {
        Ok(())
    }
    fn explore(&mut self, _: &()) -> Result<usize, Infallible> {
        let a = self.actions.get(self.k).copied().unwrap_or(0);
        self.k += 1;
        Ok(a)
    }
    fn learn(&mut self, _: Transition<'_, (), usize>) -> Result<(), Infallible> {
        Ok(())
    }
    fn policy(&mut self) -> FirstAction {
        FirstAction
    }
}

/// A training run's periods: the first start's state, then per period (reward, terminal, time limit, the state the
/// run continues from: the next start after an end).
pub(crate) type TrainingResult = (Vec<f64>, Vec<(f64, bool, bool, Vec<f64>)>);

/// Plays `actions` through the harness's training loop ([`Run`]) on the task from the start of `seed`.
pub(crate) fn training_on<T: Swing>(
    seed: u64,
    actions: &[Bound<'_, PyAny>],
) -> PyResult<TrainingResult> {
    let task = T::build().map_err(errors::bench)?;
    if actions.len() as u64 > args::MAX_STEPS {
        return Err(ConfigError::new_err(format!(
            "actions holds {} actions: at most {} can be played",
            actions.len(),
            args::MAX_STEPS
        )));
    }
    let count = task.problem().actions().len() as u64;
    let actions = actions
        .iter()
        .map(|a| Ok(args::int_in(a, "action", 0, count - 1)? as usize))
        .collect::<PyResult<Vec<usize>>>()?;
    let n = actions.len();
    let agent = Scripted::new(actions);
    let mut run = Run::new(&task, agent, seed).map_err(|e| ConfigError::new_err(e.to_string()))?;
    let first = T::numbers(&T::state(run.episode()));
    let mut rows = Vec::with_capacity(n);
    for k in 0..n {
        let step = run.iterate().map_err(|e| {
            SimulationError::new_err(format!(
                "the {} diverged at period {k}: {}",
                T::NAME,
                errors::with_causes(&e)
            ))
        })?;
        rows.push((
            step.reward,
            step.end == End::Terminal,
            step.end == End::TimeLimit,
            T::numbers(&T::state(run.episode())),
        ));
    }
    Ok((first, rows))
}

/// Plays `actions` (indices) through the harness's training loop (`learning_task::Run`, which starts a new episode
/// after each end) on the swing-up task `task` from the training start of `seed`; returns the first start's state
/// and, per period, (reward, terminal, time limit, the state the run continues from).
#[pyfunction]
pub fn swingup_training(
    task: &str,
    seed: Bound<'_, PyAny>,
    actions: Vec<Bound<'_, PyAny>>,
) -> PyResult<TrainingResult> {
    let seed = args::seed(&seed, "seed")?;
    match task_name(task)? {
        Name::Pendulum => training_on::<PendulumSwingUpTask>(seed, &actions),
        Name::CartPole => training_on::<CartPoleSwingUpTask>(seed, &actions),
    }
}

/// The classical baseline's (energy swing-up with an LQR) mean cost on each start of the set `set` of the swing-up
/// task `task`, in order: the task's `baseline`.
#[pyfunction]
pub fn swingup_baseline(task: &str, set: &str) -> PyResult<Vec<f64>> {
    let set = set_name(set)?;
    match task_name(task)? {
        Name::Pendulum => PendulumSwingUpTask::build().and_then(|t| t.baseline(set)),
        Name::CartPole => CartPoleSwingUpTask::build().and_then(|t| t.baseline(set)),
    }
    .map_err(errors::bench)
}

/// The sizes of the swing-up task `task`'s held-out sets: `{"tuning": n, "test": m}`.
#[pyfunction]
pub fn swingup_sets(task: &str) -> PyResult<HashMap<&'static str, usize>> {
    fn sizes<T: Swing>() -> PyResult<HashMap<&'static str, usize>> {
        let t = T::build().map_err(errors::bench)?;
        Ok([SetName::Tuning, SetName::Test]
            .into_iter()
            .map(|s| (s.as_str(), t.cases(s)))
            .collect())
    }
    match task_name(task)? {
        Name::Pendulum => sizes::<PendulumSwingUpTask>(),
        Name::CartPole => sizes::<CartPoleSwingUpTask>(),
    }
}

/// The swing-up tasks.
enum Name {
    Pendulum,
    CartPole,
}

/// The task named `name`.
fn task_name(name: &str) -> PyResult<Name> {
    match name {
        PendulumSwingUpTask::NAME => Ok(Name::Pendulum),
        CartPoleSwingUpTask::NAME => Ok(Name::CartPole),
        _ => Err(ConfigError::new_err(format!(
            "task {name:?} is invalid: must be \"pendulum\" or \"cartpole\""
        ))),
    }
}
