//! A task whose runs can be saved and resumed exactly: the harness's `run_file` (in `cl-experiment`) keeps such a
//! task's episode, with its identity, beside the agent's state.

use learning_task::LearningTask;
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::error::BenchError;

/// A task whose training episodes can be saved and restored, continuing exactly.
pub trait ResumableTask: LearningTask {
    /// What names the task in a saved run (its configuration): a run is resumed on the same task only.
    type Identity: Serialize + DeserializeOwned + Clone + std::fmt::Debug + PartialEq;
    /// The saved form of an episode.
    type Saved: Serialize + DeserializeOwned + Clone + std::fmt::Debug + PartialEq;

    /// The task's identity.
    fn identity(&self) -> Self::Identity;

    /// The saved form of `episode`.
    fn save_episode(&self, episode: &Self::Episode) -> Self::Saved;

    /// The episode `saved` describes, on this task.
    ///
    /// # Errors
    /// [`BenchError::Config`] naming what does not fit the task.
    fn restore_episode(&self, saved: Self::Saved) -> Result<Self::Episode, BenchError>;
}

/// A task the harness's protocol runs (`cl_experiment::protocol`): a [`ResumableTask`] whose evaluations are kept
/// in a run's result, and whose episode state a divergence names.
pub trait ProtocolTask: ResumableTask<Evaluation: Scored> {
    /// The state of `episode` as a divergence reports it (the arm: its angle and velocity).
    fn describe(&self, episode: &Self::Episode) -> String;
}

/// A task's evaluation as a run's result keeps it: saved with the result, and its score checked when it is read
/// back.
pub trait Scored:
    Serialize + DeserializeOwned + Clone + std::fmt::Debug + PartialEq + Send
{
    /// The evaluation's score (the arm: its MSE).
    fn score(&self) -> f64;
}
