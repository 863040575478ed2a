//! The learner's configuration: every parameter the paper leaves open and every completion, in sections, checked
//! once into a [`ValidConfig`].
//!
//! Four named configurations: [`LearnerConfig::paper`], the literal reading of section 2;
//! [`LearnerConfig::recommended`] (also [`LearnerConfig::default`]), which completes the paper where the literal
//! reading fails; [`LearnerConfig::compact`], the recommended one with elimination on;
//! [`LearnerConfig::sample_efficient`], the recommended one with experience replay.
//! `docs/algorithm.md` gives each field's reason.

mod check;
mod legacy;
mod replay;
mod sections;

pub(crate) use check::Params;
pub use check::{MAX_TARGET_STEPS, ValidConfig};
pub use legacy::FlatConfig;
pub(crate) use replay::ReplayParams;
pub use replay::{MAX_REPLAY_CAPACITY, MAX_REPLAY_PER_STEP, Replay};
pub use sections::{
    Elimination, EliminationSchedule, Evaluation, Generation, GenerationProbability, Habituation,
    LearnerConfig, LearningRate, Need, NewViewRules, Pruning, RedundancyTest, Selection,
    Similarity, Target, TargetWinner, WinnerRule,
};
