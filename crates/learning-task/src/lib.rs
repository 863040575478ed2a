//! The interface between a control task and a learning harness, and the one training loop over it.
//!
//! - [`LearningTask`]: what a harness needs of a task: a seeded start ([`LearningTask::start`]), one control period
//!   under an action index ([`LearningTask::step`]: the reward and whether the episode ended or was cut), a new
//!   episode after an end ([`LearningTask::reset`]), the fixed evaluation cases ([`Case`]: one fixed case and the
//!   tuning and test sets by seed), the evaluation of any [`Controller`] on one of them, the detectors the CL learner
//!   sees ([`LearningTask::problem`]) and the task's fixed baseline ([`LearningTask::baseline`]).
//! - [`TaskAgent`]: an agent as the loop drives it: what it perceives of the detector values (CL's situation, the
//!   values themselves for a tabular or linear learner), how it explores and learns, and its greedy policy.
//! - [`Run`]: the one training loop of any agent on any task (explore, one period, perceive, learn; a new episode
//!   after an end), with its evaluation of the greedy policy on the task's cases.
//! - [`run_controller`]: the one evaluation loop of any [`Controller`] on any `control_traits::Plant`.
//!
//! Everything is static dispatch: the loop is monomorphized for each task and agent, as the hot path needs.
//! What an episode carries (a plant state, an integral, a reference stream) is the task's [`LearningTask::Episode`];
//! what an agent carries is its own. A harness saves both to resume a run exactly.
//!
//! # Example
//!
//! A task whose single detector is a counter that ends the episode at 3, with an agent that always picks action 0:
//!
//! ```
//! use cl_core::{Detector, Problem, ProblemError};
//! use control_traits::{Controller, End, Transition};
//! use learning_task::{Case, LearningTask, Period, Run, SetName, TaskAgent};
//!
//! struct Count(Problem);
//!
//! impl LearningTask for Count {
//!     type Observation = f64;
//!     type Input = f64;
//!     type Episode = [f64; 1];
//!     type Evaluation = f64;
//!     type Error = std::convert::Infallible;
//!     type EvalError = std::convert::Infallible;
//!     fn problem(&self) -> &Problem { &self.0 }
//!     fn start(&self, _seed: u64) -> [f64; 1] { [0.0] }
//!     fn reset(&self, e: &mut [f64; 1]) { e[0] = 0.0 }
//!     fn values<'e>(&self, e: &'e [f64; 1]) -> &'e [f64] { e }
//!     fn step(&self, e: &mut [f64; 1], _a: usize) -> Result<Period, Self::Error> {
//!         e[0] += 1.0;
//!         let end = if e[0] >= 3.0 { End::Terminal } else { End::Continues };
//!         Ok(Period { reward: -1.0, end })
//!     }
//!     fn detector_values(&self, o: &f64, out: &mut [f64]) { out[0] = *o }
//!     fn input(&self, a: usize) -> f64 { a as f64 }
//!     fn cases(&self, _set: SetName) -> usize { 0 }
//!     fn evaluate<C, CE>(&self, _case: Case, _c: &mut C) -> Result<f64, Self::EvalError>
//!     where C: Controller<f64, Action = f64, Error = CE>, Self::EvalError: From<CE> { Ok(0.0) }
//!     fn score(&self, e: &f64) -> f64 { *e }
//!     fn baseline(&self, _set: SetName) -> Result<Vec<f64>, Self::EvalError> { Ok(Vec::new()) }
//! }
//!
//! /// Always action 0; counts what it learned from.
//! struct First(u32);
//! struct Zero;
//! impl Controller<[f64]> for Zero {
//!     type Action = usize;
//!     type Error = std::convert::Infallible;
//!     fn act(&mut self, _: &[f64]) -> Result<usize, Self::Error> { Ok(0) }
//! }
//! impl TaskAgent for First {
//!     type Percept = f64;
//!     type Error = std::convert::Infallible;
//!     type PolicyError = std::convert::Infallible;
//!     type Policy<'a> = Zero;
//!     fn percept(&self, v: &[f64]) -> Result<f64, ProblemError> { Ok(v[0]) }
//!     fn perceive(&self, v: &[f64], p: &mut f64) -> Result<(), ProblemError> { *p = v[0]; Ok(()) }
//!     fn explore(&mut self, _: &f64) -> Result<usize, Self::Error> { Ok(0) }
//!     fn learn(&mut self, _: Transition<'_, f64, usize>) -> Result<(), Self::Error> { self.0 += 1; Ok(()) }
//!     fn policy(&mut self) -> Zero { Zero }
//! }
//!
//! let problem = Problem::new(vec![Detector::uniform("n", 4, 0.0, 4.0).unwrap()], vec!["a".into()], &[]).unwrap();
//! let task = Count(problem);
//! let mut run = Run::new(&task, First(0), 7).unwrap();
//! let ends: Vec<End> = (0..4).map(|_| run.iterate().unwrap().end).collect();
//! assert_eq!(ends, [End::Continues, End::Continues, End::Terminal, End::Continues]);
//! assert_eq!(run.agent().0, 4);
//! assert_eq!(run.episode()[0], 1.0, "a new episode started after the terminal step");
//! ```

mod evaluate;
mod run;

use cl_core::Problem;
use control_traits::Controller;
use serde::{Deserialize, Serialize};

pub use control_traits::End;
pub use evaluate::{RunError, run_controller};
pub use run::{Policy, Run, Step, StepError, TaskAgent};

/// One of the two held-out sets of evaluation cases: the tuning set chooses parameters, the test set only reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SetName {
    /// The tuning set.
    Tuning,
    /// The test set.
    Test,
}

impl SetName {
    /// `"tuning"` or `"test"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Tuning => "tuning",
            Self::Test => "test",
        }
    }
}

/// One fixed evaluation case of a task.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Case {
    /// The task's one fixed case (the arm's Figure 2 reference): what a checkpoint's evaluation runs.
    Fixed,
    /// Case `index` of a held-out set, in seed order.
    Held(SetName, usize),
}

/// What one control period gave: the reward for arriving at the next observation, and how the episode stands there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Period {
    /// The reward.
    pub reward: f64,
    /// Whether the episode goes on, ended at a terminal observation, or was cut by a time limit.
    pub end: End,
}

/// A control task as a learning harness runs it: training episodes stepped under action indices, and fixed cases on
/// which any controller is evaluated.
///
/// One step is one control period: the agent sees the detector values at t_k, the task holds action `a`'s input over
/// [t_k, t_{k+1}), and the observation at t_{k+1} gives the reward and the next detector values.
/// A run's randomness beyond the agent's is the task's, drawn from the seed of [`LearningTask::start`] and carried
/// in the [`LearningTask::Episode`] (the arm's endless training reference, the pendulum's random starts), so a
/// saved episode continues exactly.
pub trait LearningTask: Sync {
    /// What a controller sees at each sample of an evaluation.
    type Observation;
    /// The plant input of one action.
    type Input;
    /// Everything a training run carries from one period to the next apart from the agent: the plant's state,
    /// what the observation accumulates, the generator of starts or references, and the current detector values.
    type Episode: Clone;
    /// One evaluation's result ([`LearningTask::score`] reads its score).
    type Evaluation;
    /// Why a training period failed (the plant diverged, for example).
    type Error: std::error::Error + Send + Sync + 'static;
    /// Why an evaluation failed.
    type EvalError: std::error::Error + Send + Sync + 'static;

    /// The detectors the CL learner sees and the actions, one per input.
    fn problem(&self) -> &Problem;

    /// A training run's first episode, its randomness seeded from `seed`.
    fn start(&self, seed: u64) -> Self::Episode;

    /// A new episode after one ended or was cut, from a start drawn from `episode`'s own generator.
    fn reset(&self, episode: &mut Self::Episode);

    /// The detector values of `episode`'s current observation, in detector order.
    fn values<'e>(&self, episode: &'e Self::Episode) -> &'e [f64];

    /// One control period of `episode` under action `action`'s input.
    ///
    /// # Errors
    /// The task's error; `episode` is then left as the task documents.
    ///
    /// # Panics
    /// If `action` is not below the number of actions.
    fn step(&self, episode: &mut Self::Episode, action: usize) -> Result<Period, Self::Error>;

    /// Writes the detector values of `observation` into `out` (one per detector).
    fn detector_values(&self, observation: &Self::Observation, out: &mut [f64]);

    /// The input of action `action`.
    fn input(&self, action: usize) -> Self::Input;

    /// The number of cases in `set`.
    fn cases(&self, set: SetName) -> usize;

    /// Runs `controller` on `case` from the case's start.
    ///
    /// # Errors
    /// The evaluation's error (the plant diverged), or the controller's.
    ///
    /// The controller's error type is the parameter `CE` (rather than `C::Error`) so that an implementation can
    /// name the conversion in its own terms.
    fn evaluate<C, CE>(
        &self,
        case: Case,
        controller: &mut C,
    ) -> Result<Self::Evaluation, Self::EvalError>
    where
        C: Controller<Self::Observation, Action = Self::Input, Error = CE>,
        Self::EvalError: From<CE>;

    /// The score of an evaluation (lower is better: the arm's mean squared error).
    fn score(&self, evaluation: &Self::Evaluation) -> f64;

    /// The task's fixed baseline's score on each case of `set`, in order: what a learner's scores are divided by.
    ///
    /// # Errors
    /// The baseline's error (its tuning or evaluation failed).
    fn baseline(&self, set: SetName) -> Result<Vec<f64>, Self::EvalError>;
}
