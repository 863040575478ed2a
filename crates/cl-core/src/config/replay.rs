//! The `replay` section: experience replay (ours; off in every named configuration).

use serde::{Deserialize, Serialize};

use crate::ConfigError;

/// The most transitions a replay buffer may hold.
pub const MAX_REPLAY_CAPACITY: usize = 1 << 22;
/// The most replayed transitions per learning step.
pub const MAX_REPLAY_PER_STEP: u32 = 64;
/// The longest interval, in learning steps, between two replayed batches.
pub const MAX_REPLAY_EVERY: u32 = 1 << 16;

/// Experience replay: a bounded buffer of the last `capacity` transitions (situation, action, reward, next
/// situation); after each learning step, `per_step` transitions drawn uniformly from it (with replacement, from the
/// learner's generator) are learned again with the current winners' values in their Bellman target (equation 3).
///
/// A replayed transition moves only the q of its used rules, with the rate `rate` / (1 + n): n and e² stay as the
/// real samples made them, so the confidence of equations 1–2 does not grow from one sample seen many times.
/// Replayed transitions neither generate, eliminate, prune nor create rules, and leave habituation untouched.
///
/// With `every = k` > 1 the batch of `per_step` transitions follows only the learning steps whose clock (the
/// learner's step count after the step) is a multiple of k, so a replayed transition costs 1/k of a learning step
/// per step on average; every step's transition is still stored.
///
/// Defaults: `capacity = 50 000`, `per_step = 4`, `rate = 1`, `every = 1` (written only when it is not 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Replay {
    /// The buffer's size in transitions, in 1..=2²²; the oldest transition is overwritten when it is full.
    pub capacity: usize,
    /// Transitions replayed after each learning step, in 1..=64.
    pub per_step: u32,
    /// The scale ρ in (0, 1] of a replayed update's rate ρ / (1 + n).
    pub rate: f64,
    /// The interval k in 1..=65 536, in learning steps, between two replayed batches.
    #[serde(skip_serializing_if = "is_one")]
    pub every: u32,
}

fn is_one(k: &u32) -> bool {
    *k == 1
}

impl Default for Replay {
    fn default() -> Self {
        Replay {
            capacity: 50_000,
            per_step: 4,
            rate: 1.0,
            every: 1,
        }
    }
}

/// A checked replay section, as the learner reads it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ReplayParams {
    pub capacity: usize,
    pub per_step: u32,
    pub rate: f64,
    pub every: u32,
}

impl Replay {
    /// Checks the ranges, naming the dotted field.
    pub(crate) fn check(&self) -> Result<ReplayParams, ConfigError> {
        if !(1..=MAX_REPLAY_CAPACITY).contains(&self.capacity) {
            return Err(ConfigError::field(
                "replay.capacity",
                self.capacity,
                "in 1..=4194304",
            ));
        }
        if !(1..=MAX_REPLAY_PER_STEP).contains(&self.per_step) {
            return Err(ConfigError::field(
                "replay.per_step",
                self.per_step,
                "in 1..=64",
            ));
        }
        if !(self.rate > 0.0 && self.rate <= 1.0) {
            return Err(ConfigError::field("replay.rate", self.rate, "in (0, 1]"));
        }
        if !(1..=MAX_REPLAY_EVERY).contains(&self.every) {
            return Err(ConfigError::field(
                "replay.every",
                self.every,
                "in 1..=65536",
            ));
        }
        Ok(ReplayParams {
            capacity: self.capacity,
            per_step: self.per_step,
            rate: self.rate,
            every: self.every,
        })
    }
}
