//! Elimination of redundant rules (section 2) and pruning of stale ones.

use cl_stats::{Estimate, SimilarityTest};

use super::{Learner, RuleUpdate};
use crate::EliminationSchedule;
use crate::config::{EliminationParams, TestParams};
use crate::store::NONE;

impl Learner {
    /// The redundancy test: the configured one, or the paper's with elimination off (for
    /// [`Learner::eliminate_redundant`]).
    #[inline]
    fn test_params(&self) -> TestParams {
        self.config
            .params
            .elimination
            .test()
            .copied()
            .unwrap_or(TestParams::PAPER)
    }

    /// Whether the redundancy test of a rule with `n` samples is due.
    pub(super) fn test_due(&self, n: u32) -> bool {
        let test = self.test_params();
        let m = test.min_samples;
        match test.schedule {
            EliminationSchedule::EveryUpdate => n >= m,
            EliminationSchedule::Doubling => {
                n >= m && n.is_multiple_of(m) && (n / m).is_power_of_two()
            }
        }
    }

    /// Whether the rule in slot `id` is redundant with one of its existing generalizations (same action, proper
    /// sub-view), both with at least the test's `min_samples` samples, by the similarity test.
    pub(super) fn redundant(&self, id: u32) -> bool {
        let r = &self.store.rules()[id as usize];
        let m = self.test_params().min_samples;
        if r.order() < 2 || r.est.n() < m {
            return false;
        }
        self.generalizations(id)
            .any(|ge| ge.n() >= m && self.similar(&r.est, ge))
    }

    /// The statistics of the existing generalizations of the rule in slot `id`: the rules of the same action in
    /// its proper sub-views of order ≥ 1 that match its condition, from the largest sub-view mask down.
    pub(super) fn generalizations(&self, id: u32) -> impl Iterator<Item = &Estimate> + '_ {
        let r = &self.store.rules()[id as usize];
        let mut s = (r.mask - 1) & r.mask;
        std::iter::from_fn(move || {
            while s != 0 {
                let sub = s;
                s = (s - 1) & r.mask;
                let g = self
                    .store
                    .find(sub, r.key & self.problem.key_bits(sub), r.action);
                if g != NONE {
                    return Some(&self.store.rules()[g as usize].est);
                }
            }
            None
        })
    }

    /// The similarity criterion of elimination: Welch's test, or equivalence within `elimination_tolerance`.
    pub(super) fn similar(&self, a: &Estimate, b: &Estimate) -> bool {
        match self.test_params().tolerance {
            None => self.config.test.as_ref().is_some_and(|t| t.similar(a, b)),
            Some(delta) => equivalent(a, b, delta),
        }
    }

    /// Pruning: removes every rule of order ≥ 2 with fewer than `min` samples that has not been used for `age`
    /// steps (the decision is made for every rule on the set as it is, then the rules are removed).
    pub(super) fn prune(&mut self, min: u32, age: u32) {
        let now = self.step;
        let mut removals = std::mem::take(&mut self.scratch.removals);
        removals.clear();
        for (id, r) in self.store.rules().iter().enumerate() {
            if r.mask != 0
                && r.order() >= 2
                && r.est.n() < min
                && now.wrapping_sub(r.last_used) >= age
            {
                removals.push(id as u32);
            }
        }
        for &id in &removals {
            self.store.remove(id);
        }
        if !removals.is_empty() {
            self.cache.epoch += 1;
            self.counters.pruned += removals.len() as u64;
        }
        self.scratch.removals = removals;
    }

    pub(super) fn eliminate_updated(&mut self, updates: &[RuleUpdate]) {
        let mut removals = std::mem::take(&mut self.scratch.removals);
        removals.clear();
        for &RuleUpdate {
            id, estimate: est, ..
        } in updates
        {
            let r = &self.store.rules()[id as usize];
            if r.order() < 2 || !self.test_due(est.n()) {
                continue;
            }
            self.counters.elimination_tests += 1;
            if self.redundant(id) {
                if matches!(
                    self.config.params.elimination,
                    EliminationParams::Remove { .. }
                ) {
                    removals.push(id);
                } else {
                    // `generation_feedback`: the verdict only lowers the combination's probability.
                    let mask = usize::from(r.mask);
                    let p = self.generation_probabilities[mask]
                        * (1.0 - self.config.params.generation.probability.decrease);
                    self.generation_probabilities[mask] =
                        p.max(self.config.params.generation.probability.min);
                }
            } else {
                let mask = usize::from(r.mask);
                let inc = self.config.params.generation.probability.increase;
                self.generation_probabilities[mask] +=
                    inc * (1.0 - self.generation_probabilities[mask]);
            }
        }
        for &id in &removals {
            self.eliminate(id);
        }
        self.scratch.removals = removals;
    }

    pub(super) fn eliminate(&mut self, id: u32) {
        let r = self.store.rules()[id as usize];
        if r.mask == 0 {
            return; // already removed with a sibling
        }
        let mask = usize::from(r.mask);
        self.store.remove(id);
        if let EliminationParams::Remove {
            test,
            untested_siblings: true,
        } = self.config.params.elimination
        {
            let min = test.min_samples;
            let mut s = self.store.head(r.mask, r.key);
            while s != NONE {
                let next = self.store.hot()[s as usize].next;
                if self.store.rules()[s as usize].est.n() < min {
                    self.store.remove(s);
                    self.counters.eliminations += 1;
                }
                s = next;
            }
        }
        self.cache.epoch += 1;
        self.counters.eliminations += 1;
        let p = self.generation_probabilities[mask]
            * (1.0 - self.config.params.generation.probability.decrease);
        self.generation_probabilities[mask] = p.max(self.config.params.generation.probability.min);
    }

    /// Removes every rule redundant with one of its generalizations, deciding on the rule set as it is
    /// (one pass: removing a rule changes no other rule's statistics); returns the number removed.
    ///
    /// Learning runs the same test on each updated rule when it is due; this sweep applies it to the whole rule set,
    /// for example before saving. Afterwards no remaining pair of rules is redundant by the same test.
    ///
    /// With elimination off, the test is the paper's ([`crate::RedundancyTest::default`]).
    pub fn eliminate_redundant(&mut self) -> usize {
        if self.config.test.is_none() && self.test_params().tolerance.is_none() {
            // Elimination off: the paper's Welch test at 0.05, built for this sweep.
            self.config.test = SimilarityTest::new(0.05).ok().map(std::sync::Arc::new);
        }
        let ids: Vec<u32> = self
            .store
            .canonical_ids()
            .into_iter()
            .filter(|&id| self.redundant(id))
            .collect();
        let before = self.store.total();
        for &id in &ids {
            self.eliminate(id);
        }
        before - self.store.total()
    }
}

/// Equivalence of two estimates within δ: |q_a − q_b| + z · sqrt(e_a²/n_a + e_b²/n_b) ≤ δ, z = 1.645
/// (the two one-sided tests of a TOST at 5 %, normal approximation). Fewer than 2 samples: never equivalent.
#[inline]
pub(super) fn equivalent(a: &Estimate, b: &Estimate, delta: f64) -> bool {
    const Z: f64 = 1.644_853_626_951_472_2;
    if a.n() < 2 || b.n() < 2 {
        return false;
    }
    let se = (a.e2() / f64::from(a.n()) + b.e2() / f64::from(b.n())).sqrt();
    (a.q() - b.q()).abs() + Z * se <= delta
}
