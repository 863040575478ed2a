//! The checks of the rule-economy options: the capacity section, error-triggered generation and the parents' bias.

use super::eviction::{CapacitySchedule, Consolidate, Preferences};
use super::sections::{Capacity, ErrorScale, LearnerConfig, Parents, Victim};
use crate::ConfigError;

/// The rule-economy options, checked and flattened for the learner's steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Economy {
    /// The capacity: (most rules, victim choice, candidates examined per eviction); `None`: off.
    pub capacity: Option<(usize, Victim, u32)>,
    /// The capacity's victim preferences (all off without a capacity).
    pub preferences: Preferences,
    /// The capacity's schedule; `None`: `max_rules` throughout (or no capacity).
    pub schedule: Option<CapacitySchedule>,
    /// The capacity's one-time reduction by decisions; `None`: off.
    pub consolidate: Option<Consolidate>,
    /// The lowest order an eviction may remove: 1 with `capacity.evict_order1`, else 2 (also without a capacity).
    pub min_victim_order: u32,
    /// Shares of the budget learned from use (`capacity.share`; off without a capacity).
    pub share: bool,
    /// Error-triggered generation: (factor, views per trigger, scale); `None`: off.
    pub trigger: Option<(f64, u32, ErrorScale)>,
    /// The scale of the parents' bias; `None`: uniform parents.
    pub parents: Option<ErrorScale>,
    /// Whether the empty rule and the running mean error are kept (some option reads them).
    pub track_errors: bool,
}

fn field(field: &'static str, v: impl std::fmt::Display, allowed: &'static str) -> ConfigError {
    ConfigError::field(field, v, allowed)
}

impl LearnerConfig {
    /// The capacity section and the generation section's trigger and parents, checked.
    pub(super) fn economy(&self) -> Result<Economy, ConfigError> {
        let mut preferences = Preferences::default();
        let mut schedule = None;
        let mut consolidate = None;
        let mut min_victim_order = 2;
        let mut share = false;
        let capacity = match &self.capacity {
            Some(Capacity {
                max_rules,
                victim,
                candidates,
                protect,
                subsume,
                dominated,
                schedule: sched,
                consolidate: cons,
                evict_order1,
                share: by_use,
            }) => {
                if *max_rules < 1 {
                    return Err(field("capacity.max_rules", max_rules, "at least 1"));
                }
                if !(1..=1024).contains(candidates) {
                    return Err(field("capacity.candidates", candidates, "in 1..=1024"));
                }
                if let Some(m) = self.generation.max_rules {
                    return Err(field(
                        "generation.max_rules",
                        m,
                        "unset with a capacity section (capacity.max_rules evicts instead of stopping)",
                    ));
                }
                preferences =
                    Preferences::check(protect.as_ref(), subsume.as_ref(), dominated.as_ref())?;
                schedule = sched.map(|s| s.check(*max_rules)).transpose()?;
                consolidate = cons.map(|c| c.check(*max_rules)).transpose()?;
                if let (Some(_), Some(c)) = (schedule, consolidate) {
                    return Err(field(
                        "capacity.consolidate.step",
                        c.step,
                        "unset with capacity.schedule (both decide the cap)",
                    ));
                }
                if *evict_order1 {
                    min_victim_order = 1;
                }
                share = *by_use;
                Some((*max_rules, *victim, *candidates))
            }
            None => None,
        };
        let trigger = match &self.generation.trigger {
            Some(t) => {
                if !(t.factor > 0.0 && t.factor.is_finite()) {
                    return Err(field(
                        "generation.trigger.factor",
                        t.factor,
                        "finite and > 0",
                    ));
                }
                if t.views < 1 {
                    return Err(field("generation.trigger.views", t.views, "at least 1"));
                }
                if let Some(n) = &self.generation.need {
                    return Err(field(
                        "generation.need.factor",
                        n.factor,
                        "unset with generation.trigger (both decide when to generate)",
                    ));
                }
                Some((t.factor, t.views, t.scale))
            }
            None => None,
        };
        let parents = match self.generation.parents {
            Parents::Uniform => None,
            Parents::Closer { scale } => Some(scale),
        };
        let crowded = matches!(capacity, Some((_, Victim::Crowded, _)));
        Ok(Economy {
            capacity,
            preferences,
            schedule,
            consolidate,
            min_victim_order,
            share,
            trigger,
            parents,
            track_errors: trigger.is_some() || parents.is_some() || crowded,
        })
    }
}
