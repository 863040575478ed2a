//! The `memory` field of a rule file: the transitions a learner holds besides its rules, so that a loaded
//! learner continues exactly: the replay buffer ([`crate::Replay`]) and the transitions waiting for their n-step
//! targets (`target.steps`), and the situations kept for a one-time reduction ([`crate::Consolidate`]). Written only
//! when one of them is not empty.
//!
//! ```text
//! "memory": {
//!   "replay": { "head": 0, "transitions": [ "3 9 10 11;5;-0.2;3 9 11 11", ... ] },
//!   "waiting": [ { "situation": [...], "action": 2, "reward": -0.1 } ], "waiting_end": [...],
//!   "recent": [ "3 9 10 11", ... ]
//! }
//! ```
//!
//! A situation is its feature index per detector. A replayed transition is one string (a buffer holds up to
//! millions of them): the situation's features separated by spaces, the action, the reward (written so that it
//! reads back bit for bit) and the next situation's features, separated by `;`; the last part is empty for a
//! terminal transition.

use std::fmt::Write;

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
    /// The situations kept for a one-time reduction, oldest first, each its features separated by spaces.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    recent: Vec<String>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ReplayRepr {
    head: usize,
    transitions: Vec<String>,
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
        // Each transition is written into one string, with no allocation per feature.
        let words = |out: &mut String, key: u64| {
            for i in 0..self.problem.detectors().len() {
                if i > 0 {
                    out.push(' ');
                }
                let _ = write!(out, "{}", self.problem.feature_in_key(key, i));
            }
        };
        let buffer = self.replay.as_ref().map(|r| &r.buffer);
        let replay = buffer.filter(|b| b.len() > 0).map(|buffer| ReplayRepr {
            head: buffer.head(),
            transitions: buffer
                .slots()
                .iter()
                .map(|t| {
                    let mut s = String::with_capacity(48);
                    words(&mut s, t.key);
                    let _ = write!(s, ";{};{:?};", t.action, t.reward);
                    if let Some(next) = t.next {
                        words(&mut s, next);
                    }
                    s
                })
                .collect(),
        });
        let pending = self.nstep.as_ref();
        let waiting: Vec<WaitingRepr> = pending
            .iter()
            .flat_map(|p| p.items.iter())
            .map(|w| WaitingRepr {
                situation: features(w.key),
                action: w.action,
                reward: w.reward,
            })
            .collect();
        let recent: Vec<String> = self
            .capacity
            .iter()
            .flat_map(|c| c.recent.iter())
            .map(|&k| {
                let mut s = String::with_capacity(16);
                words(&mut s, k);
                s
            })
            .collect();
        if replay.is_none() && waiting.is_empty() && recent.is_empty() {
            return None;
        }
        let waiting_end = pending
            .filter(|p| !p.items.is_empty())
            .map(|p| features(p.end));
        Some(MemoryRepr {
            replay,
            waiting,
            waiting_end,
            recent,
        })
    }

    /// Restores the `memory` field, every situation, action and reward checked against the problem and the
    /// configuration.
    pub(crate) fn load_memory(&mut self, memory: Option<&MemoryRepr>) -> Result<(), PersistError> {
        let Some(m) = memory else {
            return Ok(());
        };
        if let Some(r) = &m.replay {
            let Some(p) = self.config.params.replay else {
                return bad("memory.replay: the configuration has no replay section".into());
            };
            let mut slots = Vec::with_capacity(r.transitions.len());
            for (k, t) in r.transitions.iter().enumerate() {
                slots.push(self.parse_transition(t, &format!("memory.replay.transitions[{k}]"))?);
            }
            let len = slots.len();
            let buffer = ReplayBuffer::from_slots(slots, r.head, p.capacity).ok_or_else(|| {
                PersistError::Inconsistent(format!(
                    "memory.replay: {len} transitions with head {} do not fit replay.capacity = {}",
                    r.head, p.capacity
                ))
            })?;
            // The configuration has a replay section, so the learner has its replay state.
            if let Some(replayer) = self.replay.as_mut() {
                replayer.buffer = buffer;
            }
        }
        self.load_waiting(m)?;
        self.load_recent(m)
    }

    /// The situations kept for a one-time reduction: at most `capacity.consolidate.situations`.
    fn load_recent(&mut self, m: &MemoryRepr) -> Result<(), PersistError> {
        if m.recent.is_empty() {
            return Ok(());
        }
        let Some(crate::config::CapacityParams {
            size: crate::config::CapacitySize::Consolidated(c),
            ..
        }) = self.config.params.budget.capacity()
        else {
            return bad(
                "memory.recent: the configuration has no capacity.consolidate section".into(),
            );
        };
        if m.recent.len() > c.situations as usize {
            return bad(format!(
                "memory.recent: {} situations, more than capacity.consolidate.situations = {}",
                m.recent.len(),
                c.situations
            ));
        }
        let mut recent = std::collections::VecDeque::with_capacity(m.recent.len());
        for (k, text) in m.recent.iter().enumerate() {
            let at = format!("memory.recent[{k}]");
            let features = text
                .split(' ')
                .map(|w| w.parse::<u16>())
                .collect::<Result<Vec<u16>, _>>()
                .map_err(|e| PersistError::Inconsistent(format!("{at}: {e}")))?;
            recent.push_back(self.situation_key(&features, &at)?);
        }
        // A `consolidate` section is part of a capacity section: the learner has the capacity's state.
        if let Some(state) = self.capacity.as_mut() {
            state.recent = recent;
        }
        Ok(())
    }

    /// The waiting transitions of n-step targets: at most `target.steps` − 1, with the situation they end in.
    fn load_waiting(&mut self, m: &MemoryRepr) -> Result<(), PersistError> {
        if m.waiting.len() >= self.config.params.target.steps.n() as usize {
            return bad(format!(
                "memory.waiting: {} transitions, target.steps = {} allows at most {}",
                m.waiting.len(),
                self.config.params.target.steps.n(),
                self.config.params.target.steps.n() - 1
            ));
        }
        let mut items = std::collections::VecDeque::with_capacity(m.waiting.len());
        for (k, w) in m.waiting.iter().enumerate() {
            let at = format!("memory.waiting[{k}]");
            items.push_back(Waiting {
                key: self.situation_key(&w.situation, &at)?,
                action: self.checked_action(w.action, &at)?,
                reward: checked_reward(w.reward, &at)?,
            });
        }
        let end = match (&m.waiting_end, m.waiting.is_empty()) {
            (Some(end), false) => self.situation_key(end, "memory.waiting_end")?,
            (None, true) => return Ok(()),
            _ => {
                return bad(
                    "memory.waiting_end: given exactly when memory.waiting is not empty".into(),
                );
            }
        };
        // Not empty, so `target.steps` > 1 (checked above): the n-step state is there.
        if let Some(pending) = self.nstep.as_mut() {
            pending.items = items;
            pending.end = end;
        }
        Ok(())
    }

    /// A replayed transition from its string form, every part checked.
    fn parse_transition(&self, text: &str, at: &str) -> Result<Transition, PersistError> {
        let parts: Vec<&str> = text.split(';').collect();
        let [situation, action, reward, next] = parts[..] else {
            return bad(format!(
                "{at}: {text:?} is not \"situation;action;reward;next\""
            ));
        };
        let features = |words: &str, what: &str| {
            words
                .split(' ')
                .map(|w| w.parse::<u16>())
                .collect::<Result<Vec<u16>, _>>()
                .map_err(|_| PersistError::Inconsistent(format!("{at}: bad {what} {words:?}")))
        };
        let action = action
            .parse::<u16>()
            .map_err(|_| PersistError::Inconsistent(format!("{at}: bad action {action:?}")))?;
        let reward = reward
            .parse::<f64>()
            .map_err(|_| PersistError::Inconsistent(format!("{at}: bad reward {reward:?}")))?;
        Ok(Transition {
            key: self.situation_key(&features(situation, "situation")?, at)?,
            action: self.checked_action(action, at)?,
            reward: checked_reward(reward, at)?,
            next: if next.is_empty() {
                None
            } else {
                Some(self.situation_key(&features(next, "next situation")?, at)?)
            },
        })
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
