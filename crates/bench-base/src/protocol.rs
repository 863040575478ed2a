//! The training and evaluation protocol's configuration ([`ProtocolConfig`]): how many runs of how many iterations,
//! when they are evaluated, the master seed. It is the protocol's, whatever the task (`cl_experiment::protocol`
//! runs it on any task); a task's own configuration file holds it beside the task's (`arm_task::config`).

use serde::{Deserialize, Serialize};

use crate::error::BenchError;
use crate::limits::{
    MAX_ACCEPTABLE_FACTOR, MAX_EVALUATIONS, MAX_ITERATIONS, MAX_REWARD_WINDOWS, MAX_RUNS, count_in,
    in_range,
};

/// The training and evaluation protocol.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProtocolConfig {
    /// Training runs (the paper: 10).
    pub runs: usize,
    /// Iterations (control periods) per run (the paper: 50 000).
    pub iterations: u64,
    /// Iterations between evaluations on the reference; the last iteration is always evaluated.
    pub checkpoint_every: u64,
    /// Iterations per window of the reward curve (Figure 3).
    pub reward_window: u64,
    /// The master seed of every run seed.
    pub seed: u64,
    /// A checkpoint is "acceptable" when its mean MSE over runs is at most this factor times the PID's.
    pub acceptable_factor: f64,
}

impl ProtocolConfig {
    /// The paper's protocol: 10 runs of 50 000 iterations, evaluated every 5 000.
    pub fn paper() -> Self {
        Self {
            runs: 10,
            iterations: 50_000,
            checkpoint_every: 5_000,
            reward_window: 500,
            seed: 2005,
            acceptable_factor: 2.0,
        }
    }

    /// The reduced protocol of `--quick` (CI, first contact).
    pub fn quick() -> Self {
        Self {
            runs: 4,
            iterations: 20_000,
            checkpoint_every: 5_000,
            reward_window: 500,
            seed: 2005,
            acceptable_factor: 2.0,
        }
    }
}

impl ProtocolConfig {
    /// Checks every field, and that the run's reward curve and evaluations stay within their limits.
    ///
    /// # Errors
    /// [`BenchError::Config`] naming the first field out of range (and, for a count that is too large, which field to change).
    pub fn validate(&self) -> Result<(), BenchError> {
        count_in("protocol.runs", self.runs as u64, 1, MAX_RUNS as u64)?;
        count_in("protocol.iterations", self.iterations, 1, MAX_ITERATIONS)?;
        count_in(
            "protocol.checkpoint_every",
            self.checkpoint_every,
            1,
            u64::MAX,
        )?;
        if self.reward_window == 0 || self.reward_window > self.iterations {
            return Err(BenchError::config(
                "protocol.reward_window",
                self.reward_window,
                format!(
                    "an integer in 1..=protocol.iterations ({})",
                    self.iterations
                ),
            ));
        }
        let windows = self.iterations / self.reward_window;
        if windows > MAX_REWARD_WINDOWS {
            return Err(BenchError::config(
                "protocol.reward_window",
                self.reward_window,
                format!(
                    "at least protocol.iterations / {MAX_REWARD_WINDOWS} = {} (at most {MAX_REWARD_WINDOWS} reward windows): raise it or lower protocol.iterations",
                    self.iterations.div_ceil(MAX_REWARD_WINDOWS)
                ),
            ));
        }
        let evaluations = self.iterations / self.checkpoint_every;
        if evaluations > MAX_EVALUATIONS {
            return Err(BenchError::config(
                "protocol.checkpoint_every",
                self.checkpoint_every,
                format!(
                    "at least protocol.iterations / {MAX_EVALUATIONS} = {} (at most {MAX_EVALUATIONS} evaluations): raise it or lower protocol.iterations",
                    self.iterations.div_ceil(MAX_EVALUATIONS)
                ),
            ));
        }
        in_range(
            "protocol.acceptable_factor",
            self.acceptable_factor,
            1.0,
            MAX_ACCEPTABLE_FACTOR,
            "",
        )
    }
}
