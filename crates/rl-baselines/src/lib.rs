//! Baseline reinforcement learners to set beside the CL (Categorization and Learning) learner:
//! what a reinforcement-learning practitioner would try first on the same task.
//!
//! - [`QLearning`]: Watkins' tabular Q-learning over a complete discrete state space ([`StateSpace`], the
//!   product of a few features), a dense `f64` table of `states × actions` cells, with a constant or
//!   1/(1 + n) learning rate ([`LearningRate`]) and a zero or optimistic initial value.
//! - [`SarsaLambda`]: SARSA(λ) over a continuous input vector, a linear function of hashed tiles
//!   ([`TileCoder`]: several tilings with asymmetric offsets, a fixed portable hash into a fixed table),
//!   replacing or accumulating traces ([`TraceKind`]) kept sparse.
//! - [`epsilon_greedy`]: the exploration both use; [`Successor`] marks a terminal transition.
//! - [`ConfigError`] (a bad configuration, naming the field, its value and its range) and [`StepError`]
//!   (a bad call, or a divergence, which leaves the learner unchanged).
//!
//! The learners know nothing of the task: a state is an index or a vector of numbers, an action an index.
//! They expose steps (`select`, `learn`); the caller owns the episodes.
//! Randomness is always injected (`rng: &mut R` with `R: Rng + ?Sized`); nothing here keeps a generator.
//! Configurations are plain data with serde; they are checked once, when a learner is built.
//!
//! # Example
//!
//! Q-learning on a two-state chain whose second action ends the episode with reward 1:
//!
//! ```
//! use rand::SeedableRng;
//! use rand::rngs::Xoshiro256PlusPlus;
//! use rl_baselines::{LearningRate, QLearning, QLearningConfig, Successor};
//!
//! let config = QLearningConfig {
//!     discount: 0.9,
//!     epsilon: 0.2,
//!     rate: LearningRate::Constant(0.5),
//!     initial_value: 0.0,
//! };
//! let mut q = QLearning::new(2, 2, config).unwrap();
//! let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
//! for _ in 0..200 {
//!     let mut s = 0;
//!     loop {
//!         let a = q.select(s, &mut rng).unwrap();
//!         match (s, a) {
//!             (1, 1) => {
//!                 q.learn(s, a, 1.0, Successor::Terminal).unwrap();
//!                 break;
//!             }
//!             _ => {
//!                 let next = if a == 1 { 1 } else { 0 };
//!                 q.learn(s, a, 0.0, Successor::Continue(next)).unwrap();
//!                 s = next;
//!             }
//!         }
//!     }
//! }
//! assert_eq!(q.greedy(0).unwrap(), 1);
//! assert!((q.value(0, 1).unwrap() - 0.9).abs() < 1e-6);
//! ```
//!
//! # References
//!
//! R. S. Sutton and A. G. Barto (2018), *Reinforcement Learning: An Introduction*, 2nd ed., MIT Press:
//! section 6.5 (Q-learning), 9.5.4 (tile coding), 10.1 and 12.7 (SARSA(λ)).

mod error;
mod policy;
mod q_learning;
mod sarsa;
mod snapshot;
mod space;
mod tiles;
mod traces;

pub use error::{ConfigError, StepError};
pub use policy::{Successor, epsilon_greedy};
pub use q_learning::{LearningRate, MAX_CELLS, QLearning, QLearningConfig};
pub use sarsa::{MAX_WEIGHTS, NextStep, SarsaLambda, SarsaLambdaConfig};
pub use snapshot::{QLearningState, SarsaLambdaState};
pub use space::StateSpace;
pub use tiles::{Dimension, MAX_SLOTS, TileCoder, TilingConfig};
pub use traces::TraceKind;
