//! A fixed maximum of rules with eviction while generation goes on ([`crate::Capacity`], the parent algorithm's μ),
//! and the stopping cap of [`crate::Generation::max_rules`].

use super::Learner;
use crate::Victim;
use crate::store::{NONE, order};

impl Learner {
    /// Makes room for `n` new rules while the situation with packed key `key` is current; whether they fit.
    ///
    /// Under `generation.max_rules` the rules fit below the cap, and a refusal is counted. Under a capacity, rules
    /// are evicted (never a rule active in `key`, nor an order-1 rule unless `capacity.evict_order1`) until the `n`
    /// fit; a refusal is counted only when no rule can be evicted.
    pub(super) fn room_for(&mut self, n: usize, key: u64) -> bool {
        if let Some(cap) = self.config.p.max_rules {
            if self.store.total() + n > cap {
                self.counters.generation_capped += 1;
                return false;
            }
            return true;
        }
        let Some((cap, victim, candidates)) = self.config.p.economy.capacity else {
            return true;
        };
        while self.store.total() + n > cap {
            let Some(id) = self.victim(key, victim, candidates) else {
                self.counters.generation_capped += 1;
                return false;
            };
            self.store.remove(id);
            self.cache.epoch += 1;
            self.counters.evictions += 1;
        }
        true
    }

    /// The rule to evict: of the next `candidates` evictable rules (order ≥ 2, or ≥ 1 with `capacity.evict_order1`;
    /// not active in the situation `key`)
    /// met by the rotating hand over the slots, the one of the highest preference tier (`evict_tiers.rs`) that
    /// `victim` ranks first within it; `None` when no rule is evictable.
    pub(super) fn victim(&mut self, key: u64, victim: Victim, candidates: u32) -> Option<u32> {
        let len = self.store.rules.len();
        let prefs = self.config.p.economy.preferences;
        let min_order = self.config.p.economy.min_victim_order;
        let share = self.share_totals();
        let (mut best, mut best_tier, mut best_score) = (NONE, 0, f64::NEG_INFINITY);
        let mut seen = 0;
        for _ in 0..len {
            // The hand is at most `len` after every step, so the remainder is needed only after a load.
            let id = if self.evict_hand < len {
                self.evict_hand
            } else {
                self.evict_hand % len
            };
            self.evict_hand = id + 1;
            let r = &self.store.rules[id];
            if r.mask == 0
                || order(r.mask) < min_order
                || key & self.problem.key_bits(r.mask) == r.key
            {
                continue;
            }
            seen += 1;
            let mut tier = self.eviction_tier(id as u32, &prefs);
            if let Some(totals) = share
                && tier == super::evict_tiers::ORDINARY
                && order(r.mask) >= 2
                && self.over_share(r.mask, totals)
            {
                tier = super::evict_tiers::PREFERRED;
            }
            if tier >= best_tier {
                // Lexicographic (tier, score); a candidate whose score is −∞ (or NaN) is never chosen.
                let score = self.eviction_score(id as u32, victim);
                if score > f64::NEG_INFINITY && (tier > best_tier || score > best_score) {
                    (best, best_tier, best_score) = (id as u32, tier, score);
                }
            }
            if seen == candidates {
                break;
            }
        }
        (best != NONE).then_some(best)
    }

    /// How strongly `victim` wants the rule in slot `id` evicted (higher: sooner).
    fn eviction_score(&self, id: u32, victim: Victim) -> f64 {
        let r = &self.store.rules[id as usize];
        let age = f64::from(self.step.wrapping_sub(r.last_used));
        match victim {
            Victim::LeastSamples => age - f64::from(r.est.n()) * 4_294_967_296.0,
            Victim::LeastRecent => age,
            Victim::Redundant => -self.least_distinction(id),
            Victim::Crowded => {
                let s = self.errors.scale(crate::ErrorScale::EmptyRule);
                let poor = if s > 0.0 {
                    1.0 + r.est.e2().sqrt() / s
                } else {
                    1.0
                };
                f64::from(self.store.counts[usize::from(r.mask)]) * poor
            }
        }
    }

    /// The lowest Welch statistic |q − q_g| / sqrt(e²/n + e_g²/n_g) of the rule in slot `id` against its existing
    /// generalizations (same action, proper sub-view); a statistic with fewer than 2 samples on either side is 2.
    fn least_distinction(&self, id: u32) -> f64 {
        const UNTESTED: f64 = 2.0;
        let r = &self.store.rules[id as usize];
        self.generalizations(id)
            .map(|ge| {
                if r.est.n() < 2 || ge.n() < 2 {
                    return UNTESTED;
                }
                let se = (r.est.e2() / f64::from(r.est.n()) + ge.e2() / f64::from(ge.n())).sqrt();
                let diff = (r.est.q() - ge.q()).abs();
                if se > 0.0 {
                    diff / se
                } else if diff == 0.0 {
                    0.0
                } else {
                    f64::INFINITY
                }
            })
            .fold(f64::INFINITY, f64::min)
    }
}
