//! What observes a protocol (its progress [`Events`] and its [`RunStore`]), the options of a run and its result.
//!
//! The observers are generic over the run's result `R`, by default the CL learner's on the arm ([`RunResult`]'s
//! defaults).

use std::num::NonZeroU64;
use std::path::PathBuf;

use cl_core::LearnerConfig;
use serde::{Deserialize, Serialize};

use crate::report::{Checkpoint, ClCensus, FailedRun, RunSummary};
use arm_task::task::Evaluation;
use bench_base::error::BenchError;

/// The progress events of running runs, for a display (called from several threads at once).
pub trait Events<R = RunResult>: Sync {
    /// A run started.
    fn started(&self, _config: &str, _run: usize, _iterations: u64) {}
    /// A run has done `done` iterations (called every few hundred iterations).
    fn progress(&self, _config: &str, _run: usize, _done: u64) {}
    /// A run evaluated a checkpoint.
    fn checkpoint(&self, _config: &str, _run: usize, _checkpoint: &Checkpoint) {}
    /// A run finished (its result is already stored).
    fn finished(&self, _config: &str, _result: &R) {}
    /// A run finished by an earlier invocation was kept instead of run again.
    fn kept(&self, _config: &str, _result: &R) {}
    /// A run failed.
    fn failed(&self, _config: &str, _failure: &FailedRun) {}
}

/// Where runs are kept: their results, checkpoints and failures, and what an earlier invocation kept
/// (called from several threads at once).
pub trait RunStore<R = RunResult>: Sync {
    /// Stores a finished run's result at once, so a later failure loses nothing.
    ///
    /// # Errors
    /// An error stops nothing but is reported with the run.
    fn save_result(&self, _config: &str, _result: &R) -> Result<(), BenchError> {
        Ok(())
    }
    /// Stores the state of run `run` of `config` ([`RunOptions::checkpoints`], [`RunOptions::stop_after`]): `text`
    /// is its checkpoint file, sealed ([`crate::checkpoint`]).
    ///
    /// # Errors
    /// An error (the checkpoint could not be written) fails the run.
    fn save_state(&self, _config: &str, _run: usize, _text: &str) -> Result<(), BenchError> {
        Ok(())
    }
    /// Stores a failed run's record (best effort).
    fn save_failure(&self, _config: &str, _failure: &FailedRun) {}
    /// What an earlier invocation kept of run `run` of `config`: asked only when [`RunOptions::resume`] is set.
    ///
    /// # Errors
    /// An error (a kept file cannot be read) fails the run.
    fn saved(&self, _config: &str, _run: usize) -> Result<Option<Saved<R>>, BenchError> {
        Ok(None)
    }
}

/// An observer of a protocol: its progress events and its store of runs.
pub trait Observer<R = RunResult>: Events<R> + RunStore<R> {}

impl<R, T: Events<R> + RunStore<R>> Observer<R> for T {}

/// What an earlier invocation kept of a run.
#[derive(Clone, Debug)]
pub enum Saved<R = RunResult> {
    /// The run finished: its result.
    Finished(Box<R>),
    /// The run had saved a checkpoint: the file and its text (parsed and checked by the protocol).
    Checkpoint {
        /// The checkpoint file.
        path: PathBuf,
        /// Its content.
        text: String,
    },
}

/// An observer that shows nothing and stores nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;
impl<R> Events<R> for Silent {}
impl<R> RunStore<R> for Silent {}

/// The complete result of one run: the summary kept in the report, the final evaluation on the task's fixed case
/// (`E`, the arm's trace) and, if asked, the agent's own file; `C` is the agent's census, `L` its configuration.
/// The defaults are the CL learner's on the arm.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunResult<E = Evaluation, C = ClCensus, L = LearnerConfig> {
    /// The summary.
    pub summary: RunSummary<C>,
    /// The final evaluation on the task's fixed case.
    pub evaluation: E,
    /// The agent's own file (CL: the learned rule set, `cl-core`'s JSON), when the protocol was asked to keep it.
    #[serde(skip)]
    pub rules_json: Option<String>,
    /// The agent configuration the run trained: what `--resume` holds a kept result to (a result file without it,
    /// written before it was recorded, is a run to do again).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub learner: Option<L>,
}

/// How often a run saves its state ([`RunStore::save_state`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CheckpointInterval {
    /// Never (a run still saves its state when it stops at [`RunOptions::stop_after`]).
    #[default]
    Never,
    /// Every this many iterations.
    Every(NonZeroU64),
}

impl CheckpointInterval {
    /// Every `n` iterations; [`CheckpointInterval::Never`] for 0.
    pub fn every(n: u64) -> Self {
        NonZeroU64::new(n).map_or(Self::Never, Self::Every)
    }

    /// Whether a run saves its state after `done` iterations.
    pub fn is_due(self, done: u64) -> bool {
        match self {
            Self::Never => false,
            Self::Every(n) => done.is_multiple_of(n.get()),
        }
    }
}

/// Options of [`run_protocol`](super::run_protocol) beyond the protocol itself; none of them changes the results.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// Keep each run's rule set as JSON in [`RunResult::rules_json`].
    pub keep_rules: bool,
    /// When each run saves its state.
    pub checkpoints: CheckpointInterval,
    /// Stop each run after this many iterations (counted from the run's start), saving its state first.
    pub stop_after: Option<u64>,
    /// Keep the runs an earlier invocation finished and continue those it checkpointed ([`RunStore::saved`]).
    pub resume: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkpoint_interval_zero_is_never_and_every_n_is_due_on_multiples() {
        assert_eq!(CheckpointInterval::every(0), CheckpointInterval::Never);
        assert!(!CheckpointInterval::Never.is_due(100));
        let every = CheckpointInterval::every(50);
        let due: Vec<u64> = (1..=160).filter(|&d| every.is_due(d)).collect();
        assert_eq!(due, vec![50, 100, 150]);
    }
}
