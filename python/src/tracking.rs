//! The tracking tasks of the suite stepped one period at a time: the cores of the Gymnasium environments
//! `ArmVariableLoad` (`task-armload`, the paper's arm with a variable load) and `TwoLinkTracking` (`task-twolink`,
//! the two-link arm tracking a reference per joint). The evaluation and training loops run from Python and the
//! fixed controllers' scores are in [`crate::tracking_runs`].
//!
//! A training episode is the Rust task's own ([`LearningTask::start`], [`LearningTask::reset`],
//! [`LearningTask::step`]): its references, loads, rewards and ends are not computed here. An episode on one of
//! the task's cases (the fixed case or a held-out one) is the task's evaluation loop (`evaluate_case`) run one period
//! at a time: the case's start at rest, fresh error trackers, the task's plant and input of each action, the
//! errors at sample k against the case's reference at `k` periods; the tests check it against `evaluate` bit for
//! bit. The observation is what the task's learners see: the detectors' signals (per joint, the position error,
//! its rate and its integral), each clipped to the widest range of the detectors reading it. The tasks' side of
//! [`Tracked`] is in [`crate::tracking_tasks`].

use learning_task::{Case, End, LearningTask, SetName};
use pyo3::prelude::*;
use task_armload::{ArmLoadTask, BenchError};
use task_twolink::TwoLinkTask;

use crate::args;
use crate::errors::{self, ConfigError, SimulationError};
use crate::swingup::Start;

/// One observed signal: the first detector reading it and the bounds of the widest range of those reading it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Observed {
    /// The detector's index in the task's problem.
    pub detector: usize,
    /// The lower bound.
    pub low: f64,
    /// The upper bound.
    pub high: f64,
    /// Whether the signal is a joint's position error (the score's term).
    pub position: bool,
}

/// A tracking task as the environments step it: its observation, its case episodes and its fixed controllers.
pub(crate) trait Tracked: LearningTask<EvalError = BenchError> + Sized {
    /// The task's name in the native functions' `task` argument.
    const NAME: &'static str;
    /// What the task is in messages.
    const TITLE: &'static str;
    /// Periods per training episode.
    const TRAINING_PERIODS: u64;
    /// The plant's state.
    type State: Copy;
    /// The error trackers of the joints.
    type Trackers;

    /// The task, standard or (`quick`) the variant for CI.
    fn build(quick: bool) -> Result<Self, BenchError>;
    /// The control period, s.
    fn period(&self) -> f64;
    /// The observed signals, per joint the position error, its rate and its integral.
    fn observed(&self) -> Vec<Observed>;
    /// The input of `action` as numbers (V; or N·m per joint).
    fn input_numbers(&self, action: usize) -> Vec<f64>;
    /// The zero input, held after a replayed list of actions.
    fn zero() -> Self::Input;
    /// The plant's state of a training episode.
    fn training_state(episode: &Self::Episode) -> Self::State;
    /// The periods of a training episode so far.
    fn episode_periods(episode: &Self::Episode) -> u64;
    /// The state as numbers.
    fn numbers(state: &Self::State) -> Vec<f64>;
    /// The evaluation's observation's state.
    fn observation_state(observation: &Self::Observation) -> Self::State;
    /// The evaluation's observation's position errors, one per joint.
    fn observation_errors(observation: &Self::Observation) -> Vec<f64>;
    /// The periods of an evaluation of `case`.
    fn case_steps(&self, case: Case) -> usize;
    /// The state at the start of `case` (at rest on its reference) and fresh trackers.
    fn case_start(&self, case: Case) -> (Self::State, Self::Trackers);
    /// One period of the plant under `action`'s input.
    ///
    /// # Errors
    /// The plant's error.
    fn advance(&self, state: &mut Self::State, action: usize) -> Result<(), Self::Error>;
    /// The errors at sample `k` of `case` from `state` (the trackers advanced), their detector values written to
    /// `values`; returns the reward of arriving there.
    fn case_observe(
        &self,
        case: Case,
        k: usize,
        state: &Self::State,
        trackers: &mut Self::Trackers,
        values: &mut [f64],
    ) -> f64;
    /// The fixed controllers' names, in report order, and the names of the baseline and the reference.
    fn controllers() -> (Vec<&'static str>, &'static str, &'static str);
    /// The mean squared error of the fixed controller `name` (one of [`Tracked::controllers`]) on each case of `set`.
    ///
    /// # Errors
    /// The tuning's or an evaluation's error.
    fn fixed_mse(&self, name: &str, set: SetName) -> Result<Vec<f64>, BenchError>;
}

/// The observation of the detector values `values` (each signal clipped to its bounds) and the position errors
/// among them (not clipped).
pub(crate) fn observe_values(observed: &[Observed], values: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let obs = observed
        .iter()
        .map(|o| values[o.detector].clamp(o.low, o.high))
        .collect();
    let errors = observed
        .iter()
        .filter(|o| o.position)
        .map(|o| values[o.detector])
        .collect();
    (obs, errors)
}

/// Whether the variant named `name` is the quick one.
pub(crate) fn quick_variant(name: &str) -> PyResult<bool> {
    match name {
        "standard" => Ok(false),
        "quick" => Ok(true),
        _ => Err(ConfigError::new_err(format!(
            "variant {name:?} is invalid: must be \"standard\" or \"quick\""
        ))),
    }
}

/// An episode on one case, as the task's evaluation loop runs it.
struct CaseEpisode<T: Tracked> {
    case: Case,
    state: T::State,
    trackers: T::Trackers,
    values: Vec<f64>,
    /// The sample index.
    k: usize,
    /// The evaluation's periods.
    steps: usize,
}

/// The episode the core steps.
enum Current {
    /// The training episode.
    Training,
    /// A case's episode.
    Case,
}

/// What a reset gives: the observation, the state, the position errors.
type ResetResult = (Vec<f64>, Vec<f64>, Vec<f64>);
/// One step's result: the observation, the reward, terminated, truncated, the state, the position errors.
type StepResult = (Vec<f64>, f64, bool, bool, Vec<f64>, Vec<f64>);

/// A tracking task stepped by the caller.
pub(crate) struct Core<T: Tracked> {
    task: T,
    quick: bool,
    observed: Vec<Observed>,
    /// The training run's episode (kept while a case is stepped: the next training start follows on from it).
    training: Option<T::Episode>,
    case: Option<CaseEpisode<T>>,
    current: Current,
    ended: bool,
}

impl<T: Tracked> Core<T> {
    pub(crate) fn new(variant: &str) -> PyResult<Self> {
        let quick = quick_variant(variant)?;
        let task = T::build(quick).map_err(errors::bench)?;
        Ok(Self {
            observed: task.observed(),
            task,
            quick,
            training: None,
            case: None,
            current: Current::Training,
            ended: true,
        })
    }

    /// The task.
    pub(crate) fn task(&self) -> &T {
        &self.task
    }

    /// The observation, the state and the position errors of the current episode.
    fn view(&self) -> ResetResult {
        let (values, state) = match (&self.current, &self.case, &self.training) {
            (Current::Case, Some(c), _) => (c.values.as_slice(), T::numbers(&c.state)),
            (_, _, Some(e)) => (self.task.values(e), T::numbers(&T::training_state(e))),
            _ => return (Vec::new(), Vec::new(), Vec::new()),
        };
        let (obs, errors) = observe_values(&self.observed, values);
        (obs, state, errors)
    }

    /// Starts an episode (see [`Start`]).
    pub(crate) fn reset(&mut self, start: Option<&Bound<'_, PyAny>>) -> PyResult<ResetResult> {
        match Start::from_arg(&self.task, start)? {
            Start::Seeded(seed) => {
                self.training = Some(self.task.start(seed));
                self.current = Current::Training;
            }
            Start::Next => {
                let Some(episode) = self.training.as_mut() else {
                    return Err(ConfigError::new_err(
                        "start = None is invalid before a seeded start: the next training start needs a seed first",
                    ));
                };
                self.task.reset(episode);
                self.current = Current::Training;
            }
            Start::Case(case) => {
                let (state, mut trackers) = self.task.case_start(case);
                let mut values = vec![0.0; self.task.problem().detectors().len()];
                self.task
                    .case_observe(case, 0, &state, &mut trackers, &mut values);
                self.case = Some(CaseEpisode {
                    case,
                    state,
                    trackers,
                    values,
                    k: 0,
                    steps: self.task.case_steps(case),
                });
                self.current = Current::Case;
            }
        }
        self.ended = false;
        Ok(self.view())
    }

    /// The action index of `action`, bounded by the task's actions.
    fn action(&self, action: &Bound<'_, PyAny>) -> PyResult<usize> {
        let count = self.task.problem().actions().len();
        args::int_in(action, "action", 0, count as u64 - 1)
            .map(|a| a as usize)
            .map_err(|e| {
                if e.is_instance_of::<ConfigError>(action.py()) {
                    SimulationError::new_err(format!(
                        "{} (the task has {count} actions)",
                        e.value(action.py())
                    ))
                } else {
                    e
                }
            })
    }

    /// One period under `action`: the task's `step` on the training episode, the evaluation loop's on a case.
    pub(crate) fn step(&mut self, action: &Bound<'_, PyAny>) -> PyResult<StepResult> {
        let action = self.action(action)?;
        if self.ended {
            return Err(SimulationError::new_err(
                "the episode is over (or not started): call reset() first",
            ));
        }
        let diverged = |k: u64, e: &(dyn std::error::Error + 'static)| {
            SimulationError::new_err(format!(
                "the {} diverged at period {k} under action {action}: {}",
                T::TITLE,
                errors::with_causes(e)
            ))
        };
        let (reward, terminated, truncated) = match (&self.current, self.case.as_mut()) {
            (Current::Case, Some(c)) => {
                let task = &self.task;
                task.advance(&mut c.state, action)
                    .map_err(|e| diverged(c.k as u64, &e))?;
                c.k += 1;
                let r = task.case_observe(c.case, c.k, &c.state, &mut c.trackers, &mut c.values);
                (r, false, c.k >= c.steps)
            }
            _ => {
                let Some(episode) = self.training.as_mut() else {
                    return Err(SimulationError::new_err(
                        "the episode is over (or not started): call reset() first",
                    ));
                };
                let k = T::episode_periods(episode);
                let period = self
                    .task
                    .step(episode, action)
                    .map_err(|e| diverged(k, &e))?;
                (
                    period.reward,
                    period.end == End::Terminal,
                    period.end == End::TimeLimit,
                )
            }
        };
        self.ended = terminated || truncated;
        let (obs, state, errors) = self.view();
        Ok((obs, reward, terminated, truncated, state, errors))
    }

    /// The observation's bounds.
    pub(crate) fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
        (
            self.observed.iter().map(|o| o.low).collect(),
            self.observed.iter().map(|o| o.high).collect(),
        )
    }

    /// Each action's input as numbers.
    pub(crate) fn inputs(&self) -> Vec<Vec<f64>> {
        (0..self.task.problem().actions().len())
            .map(|a| self.task.input_numbers(a))
            .collect()
    }

    /// The periods of the current (or, before any reset, a training) episode.
    pub(crate) fn periods(&self) -> u64 {
        match (&self.current, &self.case) {
            (Current::Case, Some(c)) => c.steps as u64,
            _ => T::TRAINING_PERIODS,
        }
    }

    /// Whether a seeded start was drawn.
    pub(crate) fn seeded(&self) -> bool {
        self.training.is_some()
    }

    /// Whether the task is the quick variant.
    pub(crate) fn quick(&self) -> bool {
        self.quick
    }
}

/// A core class per task, delegating to [`Core`].
macro_rules! core_class {
    ($name:ident, $task:ty, $doc:literal) => {
        #[doc = $doc]
        #[pyclass(module = "cl_control._native")]
        pub struct $name(pub(crate) Core<$task>);

        #[pymethods]
        impl $name {
            /// The task, `"standard"` or `"quick"` (the variant for CI: shorter references, fewer cases).
            #[new]
            #[pyo3(signature = (variant = "standard"))]
            fn new(variant: &str) -> PyResult<Self> {
                Core::new(variant).map(Self)
            }

            /// The observation's lower and upper bounds.
            fn bounds(&self) -> (Vec<f64>, Vec<f64>) {
                self.0.bounds()
            }

            /// The input of each action as numbers (V, or N·m per joint).
            fn inputs(&self) -> Vec<Vec<f64>> {
                self.0.inputs()
            }

            /// The control period, s.
            fn period(&self) -> f64 {
                self.0.task().period()
            }

            /// The periods of the current episode (before any reset, a training episode's).
            fn periods(&self) -> u64 {
                self.0.periods()
            }

            /// Periods per training episode.
            fn training_periods(&self) -> u64 {
                <$task as Tracked>::TRAINING_PERIODS
            }

            /// Whether a seeded start was drawn (then `reset(None)` draws the training run's next episode).
            fn seeded(&self) -> bool {
                self.0.seeded()
            }

            /// The variant, `"standard"` or `"quick"`.
            fn variant(&self) -> &'static str {
                if self.0.quick() { "quick" } else { "standard" }
            }

            /// The sizes of the held-out sets: `{"tuning": n, "test": m}`.
            fn sets(&self) -> std::collections::HashMap<&'static str, usize> {
                [SetName::Tuning, SetName::Test]
                    .into_iter()
                    .map(|s| (s.as_str(), self.0.task().cases(s)))
                    .collect()
            }

            /// Starts an episode: the training run's next episode (`start` None, after a seeded start), the
            /// training run's first episode of a seed, `"fixed"` (the fixed case) or `(set, index)` (a held-out
            /// case); returns the observation, the state and the position errors.
            #[pyo3(signature = (start = None))]
            fn reset(&mut self, start: Option<Bound<'_, PyAny>>) -> PyResult<ResetResult> {
                self.0.reset(start.as_ref())
            }

            /// Applies action `action`'s input for one period; returns the observation, the reward, terminated
            /// (`End::Terminal`), truncated (`End::TimeLimit`, or a case's last period), the state and the
            /// position errors.
            fn step(&mut self, action: &Bound<'_, PyAny>) -> PyResult<StepResult> {
                self.0.step(action)
            }

            /// The fixed controllers' names, the baseline's and the reference's.
            #[staticmethod]
            fn controllers() -> (Vec<&'static str>, &'static str, &'static str) {
                <$task as Tracked>::controllers()
            }

            /// The mean squared error of the fixed controller `name` on each case of `set` (`"tuning"` or
            /// `"test"`), in order; the tuned gains are computed on the first call and kept.
            fn fixed_mse(&self, name: &str, set: &str) -> PyResult<Vec<f64>> {
                let set = crate::swingup::set_name(set)?;
                Tracked::fixed_mse(self.0.task(), name, set).map_err(errors::bench)
            }
        }
    };
}

core_class!(
    ArmLoadCore,
    ArmLoadTask,
    "The arm with a variable load stepped by the caller (the core of `ArmVariableLoad`)."
);
core_class!(
    TwoLinkCore,
    TwoLinkTask,
    "The two-link arm's tracking task stepped by the caller (the core of `TwoLinkTracking`)."
);
