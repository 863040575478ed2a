//! The swing-up tasks of `task-swingup` stepped one period at a time: the cores of the Gymnasium environments
//! `PendulumSwingUp` and `CartPoleSwingUp` (the evaluation and training loops run from Python are in
//! [`crate::swingup_runs`]).
//!
//! The dynamics, the starts, the actions, the rewards and the episode ends are the Rust task's
//! ([`LearningTask::start`], [`LearningTask::reset`], [`LearningTask::step`]): nothing of them is computed here.

use arm_task::error::BenchError;
use arm_task::rng::BenchRng;
use learning_task::{Case, End, LearningTask, SetName};
use plant_cartpole::CartPoleState;
use plant_pendulum::PendulumState;
use pyo3::prelude::*;
use rand::SeedableRng;
use task_swingup::{CartPoleEpisode, CartPoleSwingUpTask, PendulumSwingUpTask, SwingEpisode};

use crate::args;
use crate::errors::{self, ConfigError, SimulationError};

/// A swing-up task as the environments step it: its observation, its bounds and how a held-out start becomes an
/// episode.
pub(crate) trait Swing: LearningTask<Input = f64, EvalError = BenchError> + Sized {
    /// The task's name in the native functions' `task` argument.
    const NAME: &'static str;
    /// Control periods per episode.
    const PERIODS: u64;
    /// The observation's upper bounds (the lower bounds are their negatives).
    const HIGH: &'static [f64];

    /// The task with its standard plant.
    fn build() -> Result<Self, BenchError>;
    /// The control period, s.
    fn period(&self) -> f64;
    /// The plant's state of `episode`.
    fn state(episode: &Self::Episode) -> Self::Observation;
    /// The periods of `episode` so far.
    fn periods(episode: &Self::Episode) -> u64;
    /// The generator of further starts `episode` carries.
    fn starts(episode: Self::Episode) -> BenchRng;
    /// An episode at `case`'s start whose generator of further starts is `starts`.
    fn held(&self, case: Case, starts: BenchRng) -> Self::Episode;
    /// The state as numbers (the plant's own variables, the angle not wrapped).
    fn numbers(state: &Self::Observation) -> Vec<f64>;
    /// The observation of `state`, before clipping to [`Swing::HIGH`].
    fn observation(state: &Self::Observation) -> Vec<f64>;
}

impl Swing for PendulumSwingUpTask {
    const NAME: &'static str = "pendulum";
    const PERIODS: u64 = task_swingup::pendulum::PERIODS;
    const HIGH: &'static [f64] = &[1.0, 1.0, PENDULUM_SPEED];

    fn build() -> Result<Self, BenchError> {
        Self::standard()
    }
    fn period(&self) -> f64 {
        self.plant().period()
    }
    fn state(episode: &SwingEpisode) -> PendulumState {
        episode.state
    }
    fn periods(episode: &SwingEpisode) -> u64 {
        episode.periods
    }
    fn starts(episode: SwingEpisode) -> BenchRng {
        episode.starts
    }
    fn held(&self, case: Case, starts: BenchRng) -> SwingEpisode {
        let state = self.case_start(case);
        let mut values = [0.0; 3];
        self.detector_values(&state, &mut values);
        SwingEpisode {
            state,
            starts,
            values,
            periods: 0,
        }
    }
    fn numbers(s: &PendulumState) -> Vec<f64> {
        vec![s.theta, s.omega]
    }
    fn observation(s: &PendulumState) -> Vec<f64> {
        vec![s.theta.cos(), s.theta.sin(), s.omega]
    }
}

impl Swing for CartPoleSwingUpTask {
    const NAME: &'static str = "cartpole";
    const PERIODS: u64 = task_swingup::cartpole::PERIODS;
    const HIGH: &'static [f64] = &[
        2.0 * task_swingup::cartpole::TRACK_LIMIT,
        CART_SPEED,
        1.0,
        1.0,
        POLE_SPEED,
    ];

    fn build() -> Result<Self, BenchError> {
        Self::standard()
    }
    fn period(&self) -> f64 {
        self.plant().period()
    }
    fn state(episode: &CartPoleEpisode) -> CartPoleState {
        episode.state
    }
    fn periods(episode: &CartPoleEpisode) -> u64 {
        episode.periods
    }
    fn starts(episode: CartPoleEpisode) -> BenchRng {
        episode.starts
    }
    fn held(&self, case: Case, starts: BenchRng) -> CartPoleEpisode {
        let state = self.case_start(case);
        let mut values = [0.0; 5];
        self.detector_values(&state, &mut values);
        CartPoleEpisode {
            state,
            starts,
            values,
            periods: 0,
        }
    }
    fn numbers(s: &CartPoleState) -> Vec<f64> {
        s.to_array().to_vec()
    }
    fn observation(s: &CartPoleState) -> Vec<f64> {
        vec![s.x, s.v, s.theta.cos(), s.theta.sin(), s.omega]
    }
}

/// The bound of the pendulum's observed angular velocity, rad/s (twice Gymnasium's `max_speed`, which the plant
/// does not clip).
pub const PENDULUM_SPEED: f64 = 16.0;
/// The bound of the cart's observed velocity, m/s (above what the 10 N force reaches across the track).
pub const CART_SPEED: f64 = 12.0;
/// The bound of the pole's observed angular velocity, rad/s.
pub const POLE_SPEED: f64 = 30.0;

/// Where an episode starts.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Start {
    /// The next start of the training generator (as a training run's next episode).
    Next,
    /// The training run's first start for this seed (`LearningTask::start`).
    Seeded(u64),
    /// A case of the task: the hanging rest or a held-out start.
    Case(Case),
}

impl Start {
    /// The start named by the native form (None: the next training start; a seed; `"fixed"`; `(set, index)`),
    /// every integer bounded before use.
    pub(crate) fn from_arg<T: LearningTask>(
        task: &T,
        arg: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let Some(arg) = arg.filter(|a| !a.is_none()) else {
            return Ok(Self::Next);
        };
        if let Ok(name) = arg.extract::<String>() {
            if name == "fixed" {
                return Ok(Self::Case(Case::Fixed));
            }
            return Err(ConfigError::new_err(format!(
                "start {name:?} is invalid: must be \"fixed\", a seed or (\"tuning\" | \"test\", index)"
            )));
        }
        if let Ok((name, index)) = arg.extract::<(String, Bound<'_, PyAny>)>() {
            return held_case(task, &name, &index).map(Self::Case);
        }
        Ok(Self::Seeded(args::seed(arg, "start seed")?))
    }
}

/// The case `(name, index)` of a held-out set of `task`, the index bounded by the set's size.
fn held_case<T: LearningTask>(task: &T, name: &str, index: &Bound<'_, PyAny>) -> PyResult<Case> {
    let set = set_name(name)?;
    let count = task.cases(set);
    let j = args::int_in(index, "start index", 0, count as u64 - 1).map_err(|e| {
        if e.is_instance_of::<ConfigError>(index.py()) {
            ConfigError::new_err(format!(
                "{} for the {name} set ({count} starts)",
                e.value(index.py())
            ))
        } else {
            e
        }
    })?;
    Ok(Case::Held(set, j as usize))
}

/// The set named `name`.
pub(crate) fn set_name(name: &str) -> PyResult<SetName> {
    match name {
        "tuning" => Ok(SetName::Tuning),
        "test" => Ok(SetName::Test),
        _ => Err(ConfigError::new_err(format!(
            "set {name:?} is invalid: must be \"tuning\" or \"test\""
        ))),
    }
}

/// One step's result: the observation, the reward, terminated, truncated, the state.
pub(crate) type StepResult = (Vec<f64>, f64, bool, bool, Vec<f64>);

/// A swing-up task stepped by the caller.
pub(crate) struct Core<T: Swing> {
    pub(crate) task: T,
    episode: Option<T::Episode>,
    /// Whether the episode's generator is a training run's (a seeded start was drawn since construction).
    pub(crate) seeded: bool,
    ended: bool,
}

impl<T: Swing> Core<T> {
    pub(crate) fn new() -> PyResult<Self> {
        Ok(Self {
            task: T::build().map_err(errors::bench)?,
            episode: None,
            seeded: false,
            ended: true,
        })
    }

    /// The observation of `state`, clipped to the bounds.
    fn observe(state: &T::Observation) -> Vec<f64> {
        T::observation(state)
            .into_iter()
            .zip(T::HIGH)
            .map(|(x, &h)| x.clamp(-h, h))
            .collect()
    }

    pub(crate) fn reset(
        &mut self,
        start: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<(Vec<f64>, Vec<f64>)> {
        let episode = match (Start::from_arg(&self.task, start)?, self.episode.take()) {
            (Start::Seeded(seed), _) => {
                self.seeded = true;
                self.task.start(seed)
            }
            (Start::Next, Some(mut episode)) if self.seeded => {
                self.task.reset(&mut episode);
                episode
            }
            (Start::Next, episode) => {
                self.episode = episode;
                return Err(ConfigError::new_err(
                    "start = None is invalid before a seeded start: the next training start needs a seed first",
                ));
            }
            (Start::Case(case), episode) => {
                // A case's start does not draw from the training generator: the next training start follows on.
                let starts = match episode {
                    Some(e) if self.seeded => T::starts(e),
                    _ => BenchRng::seed_from_u64(0),
                };
                self.task.held(case, starts)
            }
        };
        let state = T::state(&episode);
        self.episode = Some(episode);
        self.ended = false;
        Ok((Self::observe(&state), T::numbers(&state)))
    }

    pub(crate) fn step(&mut self, action: &Bound<'_, PyAny>) -> PyResult<StepResult> {
        let count = self.task.problem().actions().len();
        let action = args::int_in(action, "action", 0, count as u64 - 1).map_err(|e| {
            if e.is_instance_of::<ConfigError>(action.py()) {
                SimulationError::new_err(format!(
                    "{} (the task has {count} actions)",
                    e.value(action.py())
                ))
            } else {
                e
            }
        })?;
        let episode = match self.episode.as_mut() {
            Some(e) if !self.ended => e,
            _ => {
                return Err(SimulationError::new_err(
                    "the episode is over (or not started): call reset() first",
                ));
            }
        };
        let period = self.task.step(episode, action as usize).map_err(|e| {
            SimulationError::new_err(format!(
                "the {} diverged at period {} under action {action}: {}",
                T::NAME,
                T::periods(episode),
                errors::with_causes(&e)
            ))
        })?;
        let state = T::state(episode);
        let terminated = period.end == End::Terminal;
        let truncated = period.end == End::TimeLimit;
        self.ended = terminated || truncated;
        Ok((
            Self::observe(&state),
            period.reward,
            terminated,
            truncated,
            T::numbers(&state),
        ))
    }

    pub(crate) fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (T::HIGH.iter().map(|h| -h).collect(), T::HIGH.to_vec())
    }

    pub(crate) fn inputs(&self) -> Vec<f64> {
        (0..self.task.problem().actions().len())
            .map(|a| self.task.input(a))
            .collect()
    }
}

/// A core class per task, delegating to [`Core`].
macro_rules! core_class {
    ($name:ident, $task:ty, $doc:literal) => {
        #[doc = $doc]
        #[pyclass(module = "cl_control._native")]
        pub struct $name($crate::swingup::Core<$task>);

        #[pymethods]
        impl $name {
            /// The task with its standard plant.
            #[new]
            fn new() -> PyResult<Self> {
                $crate::swingup::Core::new().map(Self)
            }

            /// The observation's lower and upper bounds.
            fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
                self.0.bounds()
            }

            /// The input of each action (N·m or N).
            fn inputs(&self) -> Vec<f64> {
                self.0.inputs()
            }

            /// The control period, s.
            fn period(&self) -> f64 {
                self.0.task.period()
            }

            /// Control periods per episode.
            fn periods(&self) -> u64 {
                <$task as $crate::swingup::Swing>::PERIODS
            }

            /// Whether a seeded start was drawn (then `reset(None)` draws the training run's next start).
            fn seeded(&self) -> bool {
                self.0.seeded
            }

            /// Starts an episode: the next start of the training generator (`start` None, after a seeded start),
            /// the training run's first start of a seed, `"fixed"` (hanging at rest) or `(set, index)`; returns
            /// the observation and the state.
            #[pyo3(signature = (start = None))]
            fn reset(&mut self, start: Option<Bound<'_, PyAny>>) -> PyResult<(Vec<f64>, Vec<f64>)> {
                self.0.reset(start.as_ref())
            }

            /// Applies action `action`'s input for one period (the task's `step`); returns the observation, the
            /// reward, terminated (`End::Terminal`), truncated (`End::TimeLimit`) and the state.
            fn step(&mut self, action: &Bound<'_, PyAny>) -> PyResult<$crate::swingup::StepResult> {
                self.0.step(action)
            }
        }
    };
}

pub(crate) use core_class;

core_class!(
    PendulumCore,
    PendulumSwingUpTask,
    "The torque-limited pendulum's swing-up task stepped by the caller (the core of `PendulumSwingUp`)."
);
core_class!(
    CartPoleCore,
    CartPoleSwingUpTask,
    "The cart-pole's swing-up task stepped by the caller (the core of `CartPoleSwingUp`)."
);
