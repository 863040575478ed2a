//! A one-time reduction of the rule set by the greedy decisions its rules make ([`crate::Consolidate`]).

use super::Learner;
use super::specific::{Specific, winner_value};
use super::winners::{search, searches_store};
use crate::Situation;
use crate::config::{CapacityParams, CapacitySize};
use crate::store::{NONE, order};

/// A decision of the greedy action outweighs any count of other actions' winners in the situations kept.
const DECIDES: u64 = 1 << 32;

impl Learner {
    /// The end of a learning step under a [`crate::Consolidate`]: keeps the situation `key` of the steps before the
    /// reduction, and at its step reduces the set, never evicting a rule active in the situation `now`.
    pub(super) fn record_or_consolidate(&mut self, key: u64, now: u64) {
        let Some(&CapacityParams {
            max_rules,
            size: CapacitySize::Consolidated(c),
            ..
        }) = self.config.params.budget.capacity()
        else {
            return;
        };
        let (step, total) = (self.step, self.store.total());
        let Some(state) = self.capacity.as_mut() else {
            return;
        };
        if c.records(step) {
            if state.recent.len() == c.situations as usize {
                state.recent.pop_front();
            }
            state.recent.push_back(key);
        }
        if step >= c.step && total > max_rules {
            let keys: Vec<u64> = state.recent.drain(..).collect();
            self.reduce(max_rules, &keys, Some(now));
        } else if step >= c.step {
            state.recent.clear();
        }
    }

    /// Reduces the rule set to at most `max_rules` rules by the greedy decisions of its rules in `situations`
    /// (order-1 rules are never removed); the number of rules removed.
    ///
    /// First the rules of order ≥ 2 that are no action's deterministic winner (nor its fallback) in any of the
    /// situations go, which leaves every greedy choice in them as it was; then, in up to three rounds with the
    /// decisions counted again after each, the rules that decide the fewest: a situation in which a rule is the
    /// winner of the greedy action counts as a decision, one in which it is another action's winner as a fraction
    /// of one. Ties go to the fewest samples, then the least recently updated rule.
    ///
    /// # Errors
    ///
    /// [`LearnError::ForeignFeature`](crate::LearnError::ForeignFeature) or
    /// [`LearnError::ForeignSituation`](crate::LearnError::ForeignSituation) when a situation was not made by this
    /// learner's problem; the learner is then unchanged.
    pub fn consolidate(
        &mut self,
        max_rules: usize,
        situations: &[Situation],
    ) -> Result<usize, crate::LearnError> {
        let keys = situations
            .iter()
            .map(|s| self.problem.key_checked(s, "situations"))
            .collect::<Result<Vec<u64>, _>>()?;
        Ok(self.reduce(max_rules, &keys, None))
    }

    fn reduce(&mut self, max_rules: usize, keys: &[u64], keep: Option<u64>) -> usize {
        let mut keys = keys.to_vec();
        keys.sort_unstable();
        keys.dedup();
        let mut weight = Vec::new();
        let mut removed = 0;
        const ROUNDS: usize = 4;
        for round in 0..ROUNDS {
            let excess = self.store.total().saturating_sub(max_rules);
            if excess == 0 {
                break;
            }
            weight.clear();
            weight.resize(self.store.rules().len(), 0u64);
            for &k in &keys {
                self.count_decisions(k, &mut weight);
            }
            // (decisions, samples, last update, slot), the first removed first.
            let mut ranked: Vec<(u64, u32, u32, u32)> = self
                .store
                .rules()
                .iter()
                .enumerate()
                .filter(|(_, r)| {
                    r.mask != 0
                        && order(r.mask) >= 2
                        && keep.is_none_or(|k| k & self.problem.key_bits(r.mask) != r.key)
                })
                .map(|(id, r)| (weight[id], r.est.n(), r.last_used, id as u32))
                .collect();
            if ranked.is_empty() {
                break;
            }
            ranked.sort_unstable();
            let unused = ranked.iter().take_while(|c| c.0 == 0).count();
            let take = if unused > 0 {
                unused.min(excess)
            } else if round == ROUNDS - 1 {
                excess.min(ranked.len())
            } else {
                excess.div_ceil(2).min(ranked.len())
            };
            for &(.., id) in &ranked[..take] {
                self.store.remove(id);
                self.counters.evictions += 1;
            }
            self.cache.epoch += 1;
            removed += take;
        }
        removed
    }

    /// Adds to `weight` (per slot) the decisions of the rules in the situation `key`: [`DECIDES`] for the greedy
    /// action's winner (or fallback), 1 for every other action's.
    fn count_decisions(&self, key: u64, weight: &mut [u64]) {
        let k = self.config.params.greedy.lower_bound;
        let na = self.problem.num_actions();
        let mut picks: Vec<(u32, f64)> = Vec::with_capacity(na);
        if searches_store(self.config.params.selection.winner) {
            let mut w = vec![Specific::EMPTY; na];
            let (bits, min) = (
                self.problem.key_bits_all(),
                self.config.params.selection.min_samples,
            );
            search(
                self.config.params.selection.winner,
                &self.store,
                key,
                bits,
                min,
                &mut w,
            );
            for c in &w {
                let v = winner_value(self.store.rules(), c.rule, c.fallback, c.fallback_n, k);
                picks.push((if c.rule != NONE { c.rule } else { c.fallback }, v));
            }
        } else {
            for c in &self.deterministic_winners(key) {
                let v = self.value(c, k);
                picks.push((if c.rule != NONE { c.rule } else { c.fallback }, v));
            }
        }
        // The greedy action: the highest value, ties to the lowest index (as `Learner::greedy`).
        let mut best = 0usize;
        let mut best_v = f64::NEG_INFINITY;
        for (a, &(_, v)) in picks.iter().enumerate() {
            if v > best_v {
                best = a;
                best_v = v;
            }
        }
        for (a, &(rule, _)) in picks.iter().enumerate() {
            if rule != NONE {
                weight[rule as usize] += if a == best { DECIDES } else { 1 };
            }
        }
    }
}
