//! cl-core: the CL (Categorization and Learning) algorithm of Agostini & Celaya,
//! "Feasible control of complex systems using automatic learning" (ICINCO 2005), section 2.
//!
//! The learner perceives the world through detectors, each with a finite set of features; a *partial view* is a set
//! of features, at most one per detector, and a *partial rule* a view with an action, holding the statistics
//! q, e², n of the discounted return it predicts.
//! In every situation, each action's *winner* among the active rules predicts its value; the learner generates more
//! specific rules where they help and eliminates the redundant ones.
//! It knows nothing about any particular task.
//!
//! Main items: [`Problem`] (detectors, actions, exclusive detector pairs) and its [`Situation`]s;
//! [`LearnerConfig`], in sections ([`Selection`], [`Target`], [`Evaluation`], [`LearningRate`], [`Generation`],
//! [`Elimination`], [`Pruning`]), with three named configurations, checked by [`LearnerConfig::check`] into a
//! [`ValidConfig`]; [`Learner`] with [`Learner::select`], [`Learner::learn`], [`Learner::greedy`], introspection
//! ([`Learner::census`], [`Learner::rules`], [`Learner::counters`]) and persistence ([`Learner::to_json`],
//! [`Learner::from_json`], a versioned rule file with a checksum).
//! `docs/algorithm.md` maps every equation to its code and records every decision.
//!
//! # Named configurations
//!
//! | | winner | rules of a new view | exploration | elimination | habituation | rules |
//! |---|---|---|---|---|---|---|
//! | [`LearnerConfig::paper`] | lowest sampled dispersion | executed action | equations 1–2 only | on | on | unbounded |
//! | [`LearnerConfig::recommended`] (the default) | most specific, dispersion breaks ties | every action, stored at first use | + ε = 0.4 | off | off | unbounded |
//! | [`LearnerConfig::compact`] | as recommended | every action, stored at first use | + ε = 0.35 | off | off | at most 7 457, evicting |
//!
//! The step cost and memory per rule are printed by the benchmark (`cargo bench -p cl-core`) and recorded in
//! `docs/performance.md`.
//!
//! # Example
//!
//! ```
//! use cl_core::{Detector, Learner, LearnerConfig, Problem};
//! use rand::SeedableRng;
//! use rand::rngs::Xoshiro256PlusPlus;
//!
//! // Two detectors; only `x` matters: action 1 pays in the upper half of x, action 0 in the lower half.
//! let problem = Problem::new(
//!     vec![Detector::uniform("x", 2, 0.0, 1.0)?, Detector::uniform("noise", 3, 0.0, 1.0)?],
//!     vec!["low".into(), "high".into()],
//!     &[],
//! )?;
//! let mut learner = Learner::new(problem, LearnerConfig::recommended().check()?);
//! let mut rng = Xoshiro256PlusPlus::seed_from_u64(42);
//! for t in 0..2000u32 {
//!     let x = f64::from(t % 2) * 0.5 + 0.25;
//!     let s = learner.problem().situation(&[x, f64::from(t % 3) / 3.0])?;
//!     let a = learner.select(&s, &mut rng)?;
//!     let reward = if (a == 1) == (x > 0.5) { 1.0 } else { 0.0 };
//!     learner.learn(&s, a, reward, &s, &mut rng)?;
//! }
//! let high = learner.problem().situation(&[0.75, 0.5])?;
//! assert_eq!(learner.greedy(&high)?, 1);
//! println!("{} rules", learner.rules_total());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # References
//!
//! A. Agostini and E. Celaya (2005), ICINCO, pp. 284–287, section 2, equations 1–4.

mod config;
mod detectors;
mod error;
mod greedy_memo;
mod hash;
mod introspect;
mod learner;
mod persist;
mod persist_memory;
mod persist_state;
mod problem;
mod store;

pub use cl_stats::Estimate;
pub use config::{
    Capacity, CapacitySchedule, Consolidate, Dominated, Elimination, EliminationSchedule,
    ErrorScale, ErrorTrigger, Evaluation, ExplorationRamp, Generation, GenerationProbability,
    Habituation, LearnerConfig, LearningRate, MAX_REPLAY_CAPACITY, MAX_REPLAY_PER_STEP,
    MAX_SCHEDULE_STEPS, MAX_TARGET_STEPS, Need, NewViewRules, Parents, Protect, Pruning, RateFloor,
    RedundancyTest, Replay, Schedule, Selection, Similarity, Subsume, Target, TargetWinner,
    ValidConfig, Victim, WinnerRule,
};
pub use detectors::DetectorSet;
pub use error::{ConfigError, LearnError, PersistError, ProblemError};
pub use greedy_memo::GreedyMemo;
pub use introspect::{Census, Condition, Counters, RuleInfo};
pub use learner::Learner;
pub use problem::{Detector, Discretizer, MAX_ACTIONS, MAX_DETECTORS, Problem, Situation};
