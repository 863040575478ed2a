//! The learner's configuration: every parameter the paper leaves open and every completion, in sections, checked
//! once into a [`ValidConfig`].
//!
//! Four named configurations: [`LearnerConfig::paper`], the literal reading of section 2;
//! [`LearnerConfig::recommended`] (also [`LearnerConfig::default`]), which completes the paper where the literal
//! reading fails; [`LearnerConfig::compact`], the recommended one with at most the paper's 7 457 rules (a [`Capacity`]);
//! [`LearnerConfig::sample_efficient`], the recommended one with experience replay.
//! `docs/algorithm.md` gives each field's reason.

mod check;
mod economy;
mod eviction;
mod legacy;
mod named;
mod params;
mod replay;
mod schedule;
mod sections;

pub use check::{MAX_TARGET_STEPS, ValidConfig};
pub(crate) use eviction::Preferences;
pub use eviction::{CapacitySchedule, Consolidate, Dominated, Protect, Subsume};
pub(crate) use legacy::FlatConfig;
pub(crate) use params::{
    CapacityParams, CapacitySize, Compared, EliminationParams, NewViews, RuleBudget,
    SelectionParams, TargetSteps, TestParams, Trigger,
};
pub(crate) use replay::ReplayParams;
pub use replay::{MAX_REPLAY_CAPACITY, MAX_REPLAY_PER_STEP, Replay};
pub use schedule::{ExplorationRamp, MAX_SCHEDULE_STEPS, RateFloor, Schedule};
pub use sections::{
    Capacity, Elimination, EliminationSchedule, ErrorScale, ErrorTrigger, Evaluation, Generation,
    GenerationProbability, Habituation, LearnerConfig, LearningRate, Need, NewViewRules, Parents,
    Pruning, RedundancyTest, Selection, Similarity, Target, TargetWinner, Victim, WinnerRule,
};
