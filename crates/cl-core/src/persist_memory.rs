//! The `memory` field of a rule file: the transitions a learner holds besides its rules, so that a loaded
//! learner continues exactly: the replay buffer ([`crate::Replay`]) and the transitions waiting for their n-step
//! targets (`target.steps`). Written only when one of them is not empty.
//!
//! ```text
//! "memory": {
//!   "replay": { "head": 0, "transitions": [ { "situation": [3, 9, 10, 11], "action": 5, "reward": -0.2,
//!                                              "next": [3, 9, 11, 11] }, ... ] },
//!   "waiting": [ { "situation": [...], "action": 2, "reward": -0.1 } ], "waiting_end": [...]
//! }
//! ```
//!
//! A situation is its feature index per detector; `next` is `null` for a terminal transition.

use serde::{Deserialize, Serialize};

use crate::learner::{ReplayBuffer, Transition, Waiting};
use crate::{Learner, PersistError};

/// The transitions of a learner.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MemoryRepr {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    replay: Option<ReplayRepr>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    waiting: Vec<WaitingRepr>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    waiting_end: Option<Vec<u16>>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ReplayRepr {
    head: usize,
    transitions: Vec<TransitionRepr>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TransitionRepr {
    situation: Vec<u16>,
    action: u16,
    reward: f64,
    next: Option<Vec<u16>>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct WaitingRepr {
    situation: Vec<u16>,
    action: u16,
    reward: f64,
}

impl Learner {
    /// The `memory` field, `None` when there is nothing to keep.
    pub(crate) fn memory_repr(&self) -> Option<MemoryRepr> {
        let features = |key: u64| {
            (0..self.problem.detectors().len())
                .map(|i| self.problem.feature_in_key(key, i))
                .collect::<Vec<u16>>()
        };
        let replay = (self.replay.len() > 0).then(|| ReplayRepr {
            head: self.replay.head(),
            transitions: self
                .replay
                .slots()
                .iter()
                .map(|t| TransitionRepr {
                    situation: features(t.key),
                    action: t.action,
                    reward: t.reward,
                    next: t.next.map(features),
                })
                .collect(),
        });
        let waiting: Vec<WaitingRepr> = self
            .pending
            .items
            .iter()
            .map(|w| WaitingRepr {
                situation: features(w.key),
                action: w.action,
                reward: w.reward,
            })
            .collect();
        if replay.is_none() && waiting.is_empty() {
            return None;
        }
        let waiting_end = (!waiting.is_empty()).then(|| features(self.pending.end));
        Some(MemoryRepr {
            replay,
            waiting,
            waiting_end,
        })
    }

    /// Restores the `memory` field, every situation, action and reward checked against the problem and the
    /// configuration.
    pub(crate) fn load_memory(&mut self, memory: Option<&MemoryRepr>) -> Result<(), PersistError> {
        let Some(m) = memory else {
            return Ok(());
        };
        if let Some(r) = &m.replay {
            let Some(p) = self.config.p.replay else {
                return bad("memory.replay: the configuration has no replay section".into());
            };
            let mut slots = Vec::with_capacity(r.transitions.len());
            for (k, t) in r.transitions.iter().enumerate() {
                let at = format!("memory.replay.transitions[{k}]");
                slots.push(Transition {
                    key: self.situation_key(&t.situation, &at)?,
                    action: self.checked_action(t.action, &at)?,
                    reward: checked_reward(t.reward, &at)?,
                    next: match &t.next {
                        Some(n) => Some(self.situation_key(n, &format!("{at}.next"))?),
                        None => None,
                    },
                });
            }
            let len = slots.len();
            self.replay = ReplayBuffer::from_slots(slots, r.head, p.capacity).ok_or_else(|| {
                PersistError::Inconsistent(format!(
                    "memory.replay: {len} transitions with head {} do not fit replay.capacity = {}",
                    r.head, p.capacity
                ))
            })?;
        }
        self.load_waiting(m)
    }

    /// The waiting transitions of n-step targets: at most `target.steps` − 1, with the situation they end in.
    fn load_waiting(&mut self, m: &MemoryRepr) -> Result<(), PersistError> {
        if m.waiting.len() >= self.config.p.target_steps as usize {
            return bad(format!(
                "memory.waiting: {} transitions, target.steps = {} allows at most {}",
                m.waiting.len(),
                self.config.p.target_steps,
                self.config.p.target_steps - 1
            ));
        }
        for (k, w) in m.waiting.iter().enumerate() {
            let at = format!("memory.waiting[{k}]");
            self.pending.items.push_back(Waiting {
                key: self.situation_key(&w.situation, &at)?,
                action: self.checked_action(w.action, &at)?,
                reward: checked_reward(w.reward, &at)?,
            });
        }
        match (&m.waiting_end, m.waiting.is_empty()) {
            (Some(end), false) => {
                self.pending.end = self.situation_key(end, "memory.waiting_end")?
            }
            (None, true) => {}
            _ => {
                return bad(
                    "memory.waiting_end: given exactly when memory.waiting is not empty".into(),
                );
            }
        }
        Ok(())
    }

    /// The packed key of a saved situation, every feature checked against its detector.
    fn situation_key(&self, features: &[u16], at: &str) -> Result<u64, PersistError> {
        let s = self
            .problem
            .situation_from_features(features)
            .map_err(|e| PersistError::Inconsistent(format!("{at}: {e}")))?;
        self.problem.key(&s).ok_or_else(|| {
            PersistError::Inconsistent(format!("{at}: not a situation of the problem"))
        })
    }

    fn checked_action(&self, action: u16, at: &str) -> Result<u16, PersistError> {
        let na = self.problem.num_actions();
        if usize::from(action) < na {
            Ok(action)
        } else {
            bad(format!(
                "{at}: action {action} is out of range (the problem has {na})"
            ))
        }
    }
}

fn checked_reward(reward: f64, at: &str) -> Result<f64, PersistError> {
    if reward.is_finite() {
        Ok(reward)
    } else {
        bad(format!("{at}: reward {reward} is not finite"))
    }
}

fn bad<T>(msg: String) -> Result<T, PersistError> {
    Err(PersistError::Inconsistent(msg))
}
