//! The capacity's victim preferences (ours; off in every named configuration): protection of young rules,
//! subsumption by a general rule, and rules whose action is far from their view's best.
//!
//! Each sorts the candidates of an eviction into tiers before the [`Victim`](crate::Victim) ranks them within a
//! tier: first the preferred victims (subsumed or dominated), then the ordinary ones, last the protected ones.

use serde::{Deserialize, Serialize};

use crate::ConfigError;

/// Protection of young rules, as in XCS's deletion (its experience threshold θ_del): a rule with fewer than
/// `samples` samples whose last update (or creation) is fewer than `age` steps ago is evicted only when every
/// candidate is protected. The store keeps no creation step, so a young rule's age is counted from its last update:
/// a rule that collects no sample for `age` steps loses its protection.
///
/// Defaults: `samples = 5`, `age = 4 294 967 295` (no limit).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Protect {
    /// The threshold θ (at least 1): rules with fewer samples are protected.
    pub samples: u32,
    /// The age A in steps (at least 1) after its last update beyond which a young rule is no longer protected.
    pub age: u32,
}

impl Default for Protect {
    fn default() -> Self {
        Protect {
            samples: 5,
            age: u32::MAX,
        }
    }
}

/// Subsumption, the analogue of a learning classifier system's: a rule is a preferred victim when one of its
/// generalizations (the same action, a proper sub-view of order ≥ 1) has at least `min_samples` samples and either
/// predicts every cell it covers within `tolerance` (sqrt(e²_g) ≤ δ) or, the rule having a sample, has its q within
/// `tolerance` of the rule's (|q − q_g| ≤ δ). δ is in units of the return.
///
/// Defaults: `min_samples = 20`, `tolerance = 0.05`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Subsume {
    /// The generalization's least sample count N (at least 1).
    pub min_samples: u32,
    /// The tolerance δ (finite, > 0), in units of the return.
    pub tolerance: f64,
}

impl Default for Subsume {
    fn default() -> Self {
        Subsume {
            min_samples: 20,
            tolerance: 0.05,
        }
    }
}

/// A value-aware victim: a rule with at least `min_samples` samples whose q is more than `gap` below the highest q
/// among its view's rules with at least `min_samples` samples is a preferred victim; its action is not its view's
/// greedy choice by a margin, so it rarely decides what the greedy policy does. `gap` is in units of the return.
///
/// Defaults: `gap = 0.5`, `min_samples = 2`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Dominated {
    /// The margin (finite, ≥ 0) below the view's best q, in units of the return.
    pub gap: f64,
    /// The least samples (at least 1) of the rule and of the view's rules it is compared with.
    pub min_samples: u32,
}

impl Default for Dominated {
    fn default() -> Self {
        Dominated {
            gap: 0.5,
            min_samples: 2,
        }
    }
}

/// A capacity that changes during training: the cap is `from` (no cap when `None`) until step `start`, falls
/// linearly to [`Capacity::max_rules`](crate::Capacity) at step `end` and stays there. Without `from` the fall
/// starts from the number of rules at `start`. While the cap falls, each step ends by evicting (with the
/// capacity's victim, candidates and preferences; never an order-1 rule, nor a rule active in the situation the
/// step ended in) until the set fits: as many rules as the cap fell in that step, about
/// (from − max_rules) / (end − start); generation's own evictions keep new rules within the current cap. Steps are learning steps
/// ([`Learner::steps`](crate::Learner::steps)).
///
/// Learning needs room that the learned controller does not: a large set collects its samples, and the final set
/// has the size of `max_rules`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CapacitySchedule {
    /// The cap before `start` (at least `max_rules`); `None` (the default): no cap before `start`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from: Option<usize>,
    /// The step at which the cap starts to fall.
    pub start: u32,
    /// The step (greater than `start`) at which the cap reaches `max_rules`.
    pub end: u32,
}

impl CapacitySchedule {
    /// Checks the schedule against the capacity's `max_rules`, naming the dotted field.
    pub(crate) fn check(&self, max_rules: usize) -> Result<Self, ConfigError> {
        if let Some(from) = self.from
            && from < max_rules
        {
            return Err(field(
                "capacity.schedule.from",
                from,
                "at least capacity.max_rules",
            ));
        }
        if self.end <= self.start {
            return Err(field(
                "capacity.schedule.end",
                self.end,
                "greater than capacity.schedule.start",
            ));
        }
        Ok(*self)
    }

    /// The cap after `step` learning steps: `None` for no cap; `anchor` is the rule count at `start` (the fall's
    /// origin without `from`; `None` before it is known).
    pub(crate) fn cap(&self, max_rules: usize, step: u32, anchor: Option<usize>) -> Option<usize> {
        if step >= self.end {
            return Some(max_rules);
        }
        if step < self.start {
            return self.from;
        }
        let from = self.from.or(anchor)?.max(max_rules);
        // max_rules + (from − max_rules) · (end − step) / (end − start), rounded up: `from` at `start`.
        let span = u128::from(self.end - self.start);
        let left = u128::from(self.end - step);
        let extra = ((from - max_rules) as u128 * left).div_ceil(span);
        Some(max_rules + extra as usize)
    }
}

/// A one-time reduction of the rule set to [`Capacity::max_rules`](crate::Capacity) at the end of learning step
/// `step`, by the greedy decisions the rules make: the cap is `from` (no cap when `None`) before `step` and
/// `max_rules` from it on. The learner keeps the situations of the last `situations` steps up to `step`; at `step`
/// it removes first the rules (of order ≥ 2) that decide no greedy choice in those situations, then, in up to three
/// rounds with the decisions counted again, those that decide the fewest (the winner of the greedy action counting
/// a decision, the winner of another action a fraction of one); ties go to the fewest samples, then the least recently
/// updated. After `step`, eviction is the capacity's victim.
///
/// Defaults: `from = None`, `situations = 5 000`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Consolidate {
    /// The cap before `step` (at least `max_rules`); `None` (the default): no cap before `step`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from: Option<usize>,
    /// The learning step (at least 1) at whose end the set is reduced.
    pub step: u32,
    /// How many of the last steps' situations (1 to 1 000 000) the decisions are counted in.
    #[serde(default = "default_situations")]
    pub situations: u32,
}

fn default_situations() -> u32 {
    5_000
}

impl Consolidate {
    /// Checks the section against the capacity's `max_rules`, naming the dotted field.
    pub(crate) fn check(&self, max_rules: usize) -> Result<Self, ConfigError> {
        if let Some(from) = self.from
            && from < max_rules
        {
            return Err(field(
                "capacity.consolidate.from",
                from,
                "at least capacity.max_rules",
            ));
        }
        if self.step < 1 {
            return Err(field("capacity.consolidate.step", self.step, "at least 1"));
        }
        if !(1..=1_000_000).contains(&self.situations) {
            return Err(field(
                "capacity.consolidate.situations",
                self.situations,
                "in 1..=1000000",
            ));
        }
        Ok(*self)
    }

    /// The cap after `step` learning steps: `None` for no cap.
    pub(crate) fn cap(&self, max_rules: usize, step: u32) -> Option<usize> {
        if step >= self.step {
            Some(max_rules)
        } else {
            self.from
        }
    }

    /// Whether the situation of learning step `step` (counted after the step) is kept for the reduction.
    pub(crate) fn records(&self, step: u32) -> bool {
        step <= self.step && step > self.step.saturating_sub(self.situations)
    }
}

/// The victim preferences, checked, as the eviction reads them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Preferences {
    /// Protection of young rules: (θ, A).
    pub protect: Option<(u32, u32)>,
    /// Subsumption: (N, δ).
    pub subsume: Option<(u32, f64)>,
    /// The value-aware victim: (gap, least samples).
    pub dominated: Option<(f64, u32)>,
}

impl Preferences {
    /// Checks the three optional sections of `capacity`, naming the dotted field.
    pub(crate) fn check(
        protect: Option<&Protect>,
        subsume: Option<&Subsume>,
        dominated: Option<&Dominated>,
    ) -> Result<Self, ConfigError> {
        let protect = match protect {
            Some(p) => {
                if p.samples < 1 {
                    return Err(field("capacity.protect.samples", p.samples, "at least 1"));
                }
                if p.age < 1 {
                    return Err(field("capacity.protect.age", p.age, "at least 1"));
                }
                Some((p.samples, p.age))
            }
            None => None,
        };
        let subsume = match subsume {
            Some(s) => {
                if s.min_samples < 1 {
                    return Err(field(
                        "capacity.subsume.min_samples",
                        s.min_samples,
                        "at least 1",
                    ));
                }
                if !(s.tolerance > 0.0 && s.tolerance.is_finite()) {
                    return Err(field(
                        "capacity.subsume.tolerance",
                        s.tolerance,
                        "finite and > 0",
                    ));
                }
                Some((s.min_samples, s.tolerance))
            }
            None => None,
        };
        let dominated = match dominated {
            Some(d) => {
                if !(d.gap >= 0.0 && d.gap.is_finite()) {
                    return Err(field("capacity.dominated.gap", d.gap, "finite and >= 0"));
                }
                if d.min_samples < 1 {
                    return Err(field(
                        "capacity.dominated.min_samples",
                        d.min_samples,
                        "at least 1",
                    ));
                }
                Some((d.gap, d.min_samples))
            }
            None => None,
        };
        Ok(Preferences {
            protect,
            subsume,
            dominated,
        })
    }
}

fn field(field: &'static str, v: impl std::fmt::Display, allowed: &'static str) -> ConfigError {
    ConfigError::field(field, v, allowed)
}
