//! The suite's balance task (`task_pendulum::Balance`, a torque-driven pendulum balanced from starts near upright)
//! stepped one period at a time, the core of the Gymnasium environment `PendulumBalance`, and its own loops run from
//! Python: an action list replayed through the task's evaluation loop, or through the harness's training loop.
//!
//! The dynamics, the starts, the actions, the rewards and the episode ends are the Rust task's
//! ([`LearningTask::start`], [`LearningTask::reset`], [`LearningTask::step`], [`LearningTask::evaluate`]): the
//! stepping core is [`crate::swingup`]'s, which this task shares with the swing-up tasks through [`Swing`].

use std::collections::HashMap;

use arm_task::error::BenchError;
use arm_task::rng::BenchRng;
use learning_task::{Case, LearningTask, SetName};
use pyo3::prelude::*;
use task_pendulum::{Balance, Episode, Pendulum, State};

use crate::errors::{self, ConfigError};
use crate::swingup::{Start, Swing, core_class, set_name};
use crate::swingup_runs::{Replay, TrainingResult, training_on};

/// The balance task's control period, s (ten semi-implicit Euler steps of 5 ms, `task_pendulum`'s plant).
pub const PERIOD: f64 = 0.05;
/// The bound of the observed angular velocity, rad/s: above what ±5 N·m and gravity reach in an episode of 5 s.
pub const SPEED: f64 = 30.0;

impl Swing for Balance {
    const NAME: &'static str = "balance";
    const PERIODS: u64 = task_pendulum::PERIODS;
    const HIGH: &'static [f64] = &[std::f64::consts::PI, SPEED];

    fn build() -> Result<Self, BenchError> {
        Balance::new(Pendulum::standard())
    }
    fn period(&self) -> f64 {
        PERIOD
    }
    fn state(episode: &Episode) -> State {
        episode.state
    }
    fn periods(episode: &Episode) -> u64 {
        episode.periods
    }
    fn starts(episode: Episode) -> BenchRng {
        episode.starts
    }
    fn held(&self, case: Case, starts: BenchRng) -> Episode {
        let state = self.case_start(case);
        let mut values = vec![0.0; 2];
        self.detector_values(&state, &mut values);
        Episode {
            state,
            starts,
            values,
            periods: 0,
        }
    }
    fn numbers(s: &State) -> Vec<f64> {
        vec![s.theta, s.omega]
    }
    /// What the task's learners see: the wrapped angle and the angular velocity (its detectors' signals).
    fn observation(s: &State) -> Vec<f64> {
        vec![task_pendulum::wrapped(s.theta), s.omega]
    }
}

core_class!(
    BalanceCore,
    Balance,
    "The balance task stepped by the caller (the core of `PendulumBalance`)."
);

/// An evaluation of a replayed action list: (mean θ² over the periods, the states at each period's start).
type BalanceReplay = (f64, Vec<Vec<f64>>);

/// Replays `actions` (indices; the zero torque after the list) on `start` of the balance task through the Rust
/// task's evaluation loop; `start` is `"fixed"` or `("tuning" | "test", index)`. Returns (the task's score, the mean
/// θ², rad²; the states at each period's start).
#[pyfunction]
pub fn balance_replay(
    actions: Vec<Bound<'_, PyAny>>,
    start: Bound<'_, PyAny>,
) -> PyResult<BalanceReplay> {
    let task = Balance::build().map_err(errors::bench)?;
    let case = match Start::from_arg(&task, Some(&start))? {
        Start::Case(case) => case,
        _ => {
            return Err(ConfigError::new_err(
                "start is invalid: an evaluation runs on \"fixed\" or (\"tuning\" | \"test\", index)",
            ));
        }
    };
    if actions.len() as u64 > Balance::PERIODS {
        return Err(ConfigError::new_err(format!(
            "actions holds {} actions: an evaluation lasts {} periods",
            actions.len(),
            Balance::PERIODS
        )));
    }
    let count = task.problem().actions().len() as u64;
    let inputs = actions
        .iter()
        .map(|a| Ok(task.input(crate::args::int_in(a, "action", 0, count - 1)? as usize)))
        .collect::<PyResult<Vec<f64>>>()?;
    let mut replay = Replay {
        inputs,
        states: Vec::new(),
    };
    let ev = task.evaluate(case, &mut replay).map_err(errors::bench)?;
    let states = replay.states.iter().map(Balance::numbers).collect();
    Ok((task.score(&ev), states))
}

/// Plays `actions` (indices) through the harness's training loop (`learning_task::Run`) on the balance task from the
/// training start of `seed`; returns the first start's state and, per period, (reward, terminal, time limit, the
/// state the run continues from).
#[pyfunction]
pub fn balance_training(
    seed: Bound<'_, PyAny>,
    actions: Vec<Bound<'_, PyAny>>,
) -> PyResult<TrainingResult> {
    let seed = crate::args::seed(&seed, "seed")?;
    training_on::<Balance>(seed, &actions)
}

/// The hand-written PD law's (`task_pendulum::Pd::BASELINE`) mean θ² on each start of `set`, in order: the task's
/// `baseline`.
#[pyfunction]
pub fn balance_baseline(set: &str) -> PyResult<Vec<f64>> {
    let set = set_name(set)?;
    Balance::build()
        .and_then(|t| t.baseline(set))
        .map_err(errors::bench)
}

/// The sizes of the balance task's held-out sets: `{"tuning": n, "test": m}`.
#[pyfunction]
pub fn balance_sets() -> PyResult<HashMap<&'static str, usize>> {
    let t = Balance::build().map_err(errors::bench)?;
    Ok([SetName::Tuning, SetName::Test]
        .into_iter()
        .map(|s| (s.as_str(), t.cases(s)))
        .collect())
}
