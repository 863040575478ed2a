//! The checks of the rule-economy options: the rule budget (the capacity section or `generation.max_rules`) and
//! error-triggered generation.

use super::eviction::Preferences;
use super::params::{CapacityParams, CapacitySize, ErrorTriggerParams, RuleBudget};
use super::sections::{Capacity, LearnerConfig};
use crate::ConfigError;

fn field(field: &'static str, v: impl std::fmt::Display, allowed: &'static str) -> ConfigError {
    ConfigError::field(field, v, allowed)
}

impl LearnerConfig {
    /// The rule budget: the capacity section, or `generation.max_rules`, checked.
    pub(super) fn budget(&self) -> Result<RuleBudget, ConfigError> {
        let Some(Capacity {
            max_rules,
            victim,
            candidates,
            protect,
            subsume,
            dominated,
            schedule,
            consolidate,
            evict_order1,
            share,
        }) = &self.capacity
        else {
            return Ok(match self.generation.max_rules {
                Some(max_rules) => RuleBudget::Stop { max_rules },
                None => RuleBudget::Unbounded,
            });
        };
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
        let preferences =
            Preferences::check(protect.as_ref(), subsume.as_ref(), dominated.as_ref())?;
        let schedule = schedule.map(|s| s.check(*max_rules)).transpose()?;
        let consolidate = consolidate.map(|c| c.check(*max_rules)).transpose()?;
        let size = match (schedule, consolidate) {
            (Some(_), Some(c)) => {
                return Err(field(
                    "capacity.consolidate.step",
                    c.step,
                    "unset with capacity.schedule (both decide the cap)",
                ));
            }
            (Some(s), None) => CapacitySize::Scheduled(s),
            (None, Some(c)) => CapacitySize::Consolidated(c),
            (None, None) => CapacitySize::Fixed,
        };
        Ok(RuleBudget::Evict(CapacityParams {
            max_rules: *max_rules,
            victim: *victim,
            candidates: *candidates,
            preferences,
            size,
            min_victim_order: if *evict_order1 { 1 } else { 2 },
            share: *share,
        }))
    }

    /// The generation section's error trigger, checked.
    pub(super) fn error_trigger(&self) -> Result<Option<ErrorTriggerParams>, ConfigError> {
        let Some(t) = &self.generation.trigger else {
            return Ok(None);
        };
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
        Ok(Some(ErrorTriggerParams {
            factor: t.factor,
            views: t.views,
            scale: t.scale,
        }))
    }
}
