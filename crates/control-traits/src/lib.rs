//! Small interfaces between plants, controllers and learning agents.
//!
//! - [`Plant`]: advances its state by one control period under an input.
//! - [`Controller`]: chooses an action from an observation (a PID, a learner's greedy policy, a hand-written law).
//! - [`Agent`]: a controller that also explores and learns from a [`Transition`], which says how the episode stands
//!   after it ([`End`]: it goes on, it ended at a terminal state, or a time limit cut it).
//! - [`integrator`]: the fixed-step schemes a plant integrates its dynamics with ([`integrator::Rk4`] and two lower
//!   orders), one step of `ẋ = f(x)` each.
//!
//! Each trait has one job, few methods and its own error type. What a controller observes is the caller's choice:
//! a plant's state, tracking errors against a reference, or a learner's discretized situation.
//! The crate depends on nothing, so plant and controller crates implement the traits without depending on a harness.
//!
//! # Example
//!
//! A first-order lag driven by a proportional controller:
//!
//! ```
//! use control_traits::{Controller, Plant};
//!
//! /// x' = u - x, integrated with one Euler step of 10 ms per period.
//! struct Lag;
//!
//! impl Plant for Lag {
//!     type State = f64;
//!     type Input = f64;
//!     type Error = std::convert::Infallible;
//!     fn step(&self, x: &mut f64, u: f64) -> Result<(), Self::Error> {
//!         *x += 0.01 * (u - *x);
//!         Ok(())
//!     }
//! }
//!
//! /// u = 2 (1 - x): drives x towards 1.
//! struct Proportional;
//!
//! impl Controller<f64> for Proportional {
//!     type Action = f64;
//!     type Error = std::convert::Infallible;
//!     fn act(&mut self, x: &f64) -> Result<f64, Self::Error> {
//!         Ok(2.0 * (1.0 - x))
//!     }
//! }
//!
//! let (plant, mut controller, mut x) = (Lag, Proportional, 0.0);
//! for _ in 0..2000 {
//!     let u = controller.act(&x).unwrap();
//!     plant.step(&mut x, u).unwrap();
//! }
//! assert!((x - 2.0 / 3.0).abs() < 1e-6);
//! ```

use std::error::Error;

pub mod integrator;

/// A dynamical system sampled at a fixed control period.
pub trait Plant {
    /// The state advanced by [`Plant::step`].
    type State;
    /// The input held over one control period.
    type Input;
    /// Why a step failed (a non-finite input or state, for example).
    type Error: Error + Send + Sync + 'static;

    /// Advances `state` by one control period under `input`.
    ///
    /// # Errors
    /// The plant's error; `state` then keeps a value the plant documents (typically its last finite one).
    fn step(&self, state: &mut Self::State, input: Self::Input) -> Result<(), Self::Error>;
}

/// Chooses an action from an observation of type `O`.
pub trait Controller<O: ?Sized> {
    /// What the controller returns: a plant input, or the index of one of a task's actions.
    type Action;
    /// Why no action could be chosen.
    type Error: Error + Send + Sync + 'static;

    /// The action for `observation`; a controller with memory (an integral, a filter) updates it.
    ///
    /// # Errors
    /// The controller's error (an observation it cannot handle, for example).
    fn act(&mut self, observation: &O) -> Result<Self::Action, Self::Error>;
}

/// How the episode stands after a [`Transition`].
///
/// A terminal `next` has no future (its value is 0: the target is the reward alone); a time limit cuts an episode
/// at a `next` that has one (its value is still estimated), and in both cases the next action starts a new episode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum End {
    /// The episode goes on from `next`.
    #[default]
    Continues,
    /// `next` is terminal: the episode ended there.
    Terminal,
    /// The episode was cut at `next` by a time limit; `next` is not terminal.
    TimeLimit,
}

impl End {
    /// Whether the episode ended here (terminal or cut): the next action is the first of a new episode.
    pub fn ends(self) -> bool {
        self != Self::Continues
    }
}

/// One step of experience: in `observation` the agent took `action`, received `reward` and then observed `next`;
/// `end` says whether the episode goes on from `next`, ended there, or was cut there by a time limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition<'a, O: ?Sized, A> {
    /// The observation the action was chosen on.
    pub observation: &'a O,
    /// The action taken.
    pub action: A,
    /// The reward received for it.
    pub reward: f64,
    /// The observation after the action.
    pub next: &'a O,
    /// Whether the episode goes on from `next`.
    pub end: End,
}

/// A controller that learns: it chooses actions to try and learns from their outcome.
///
/// [`Controller::act`] is the agent's current policy without exploration (its greedy policy, for evaluation).
pub trait Agent<O: ?Sized>: Controller<O> {
    /// The action to try in `observation` while learning (it may explore).
    ///
    /// # Errors
    /// As [`Controller::act`].
    fn explore(&mut self, observation: &O) -> Result<Self::Action, Self::Error>;

    /// Learns from one transition: without bootstrapping from `next` if it is terminal ([`End::Terminal`]), and
    /// with nothing carried from this episode into the next (an eligibility trace, a chosen next action) if the
    /// episode ended or was cut ([`End::ends`]).
    ///
    /// # Errors
    /// The agent's error (an inconsistent transition, a numeric failure).
    fn learn(&mut self, transition: Transition<'_, O, Self::Action>) -> Result<(), Self::Error>;
}
