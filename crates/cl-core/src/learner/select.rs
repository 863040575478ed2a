//! Action selection in learning mode (equations 1–2, exploration) and the greedy evaluation policy.

use std::hint::select_unpredictable;

use cl_stats::Estimate;
use rand::Rng;

use super::specific::{Specific, winner_value};
use super::winners::{
    ActionWinner, choose, dispersion_upper, heads_classified, search, searches_store, winners,
};
use super::{Learner, index, uniform01};
use crate::config::Compared;
use crate::store::{MaskSet, NONE};
use crate::{LearnError, Situation};

impl Learner {
    /// Learning mode: the action to execute in `situation` (equations 1 and 2, plus the configured exploration).
    ///
    /// With probability ε ([`Selection::exploration`](crate::Selection::exploration)) a uniformly random action.
    /// Otherwise, for every action, its winner among the active rules (by [`Selection::winner`](crate::Selection::winner), from rules
    /// with at least `selection.min_samples` samples), a mean drawn from the winner's posterior (equation 2), and the action with
    /// the highest draw.
    /// An action none of whose active rules has enough samples to compete counts as untried and is preferred
    /// (draw +∞), so every action gets its first samples; ties are broken uniformly at random.
    ///
    /// # Errors
    ///
    /// [`LearnError::ForeignFeature`] (naming the detector and the feature index) or [`LearnError::ForeignSituation`]
    /// when the situation was not made by this learner's problem; the learner and the generator are then untouched.
    /// [`Learner::select_clamped`] clamps such a situation into range instead.
    ///
    /// # References
    ///
    /// Agostini & Celaya (2005), equations 1 and 2.
    pub fn select<R: Rng + ?Sized>(
        &mut self,
        situation: &Situation,
        rng: &mut R,
    ) -> Result<usize, LearnError> {
        let key = self.problem.key_checked(situation, "situation")?;
        Ok(self.select_key(key, rng))
    }

    /// As [`Learner::select`], but a situation from another problem is accepted with every feature clamped into
    /// its detector's range (the action is then that of the clamped situation); it cannot fail.
    pub fn select_clamped<R: Rng + ?Sized>(&mut self, situation: &Situation, rng: &mut R) -> usize {
        let key = self
            .problem
            .key(situation)
            .unwrap_or_else(|| self.problem.key_lenient(situation));
        self.select_key(key, rng)
    }

    pub(super) fn select_key<R: Rng + ?Sized>(&mut self, key: u64, rng: &mut R) -> usize {
        self.counters.selections += 1;
        self.refresh_active(key);
        let na = self.problem.num_actions();
        let eps = self.exploration();
        if eps > 0.0 && uniform01(rng) < eps {
            self.counters.explorations += 1;
            return index(rng, na);
        }
        let mut cands = std::mem::take(&mut self.scratch.cands);
        // The classification of the last target is that of these active rules unless a threshold was crossed.
        let plan = if self.cache.classified {
            for (c, &rule) in cands.iter_mut().zip(&self.cache.class_rules) {
                c.rule = rule;
                c.score = f64::INFINITY;
            }
            self.cache.class_plan
        } else {
            let (plan, listed) = heads_classified(
                &self.store,
                &self.cache.heads,
                &self.config.params.selection,
                self.all_detectors,
                &mut self.cache.active,
                &mut cands,
                &mut self.scratch.comp,
            );
            self.cache.listed |= listed;
            plan
        };
        choose(
            &self.store,
            &self.config.params.selection,
            self.all_detectors,
            &mut cands,
            &self.scratch.comp,
            plan,
            &mut |e: &Estimate| e.sample_dispersion_squared(rng).unwrap_or(0.0),
        );
        // Equation 2 for every action's winner; the highest draw wins, ties uniformly at random.
        let mut best = 0usize;
        let mut best_mu = f64::NEG_INFINITY;
        let mut tied = 0u32;
        for (a, c) in cands.iter().enumerate() {
            let mu = if c.rule == NONE {
                f64::INFINITY
            } else {
                let e = &self.store.rules()[c.rule as usize].est;
                e.sample_mean(rng).unwrap_or(e.q())
            };
            if mu == best_mu {
                // Rare (untried actions, or equal draws): the tie broken uniformly at random.
                tied += 1;
                if index(rng, tied as usize) == 0 {
                    best = a;
                }
            } else {
                // Whether this draw is the highest so far is data, not pattern: selects, not a branch.
                let higher = mu > best_mu;
                best = select_unpredictable(higher, a, best);
                tied = select_unpredictable(higher, 1, tied);
                best_mu = select_unpredictable(higher, mu, best_mu);
            }
        }
        self.scratch.cands = cands;
        best
    }

    /// Every action's deterministic winner in the situation with packed key `key` under a winner rule other than
    /// one that searches the store (whose winners `greedy_searched` reads straight from it): the
    /// sampled dispersion replaced by its upper confidence bound. Own scratch, since the callers take `&self`.
    pub(super) fn deterministic_winners(&self, key: u64) -> Vec<ActionWinner> {
        let mut active = Vec::with_capacity(256);
        let mut cands = vec![ActionWinner::EMPTY; self.problem.num_actions()];
        let mut comp = Vec::with_capacity(256);
        self.store
            .active(key, self.problem.key_bits_all(), &mut active);
        winners(
            &self.store,
            &active,
            &self.config.params.selection,
            self.all_detectors,
            &mut cands,
            &mut comp,
            &mut dispersion_upper,
        );
        cands
    }

    /// Evaluation mode: the deterministic greedy action in `situation`.
    ///
    /// For every action, its winner by the deterministic counterpart of [`Selection::winner`](crate::Selection::winner) (the sampled
    /// dispersion replaced by its upper 95 % confidence bound, ties to the more general rule), valued
    /// q − k · sqrt(e²/n) with k = [`Evaluation::lower_bound`](crate::Evaluation::lower_bound); the highest value wins, ties to the lowest index.
    /// An action with no competing rule is valued by the q of its most-sampled active rule if that has a sample,
    /// and is never chosen otherwise (unless no action has any sample: then action 0).
    /// With [`Evaluation::same_order`](crate::Evaluation::same_order) only the actions whose winners are of the
    /// highest order among the actions' winners are compared.
    ///
    /// # Errors
    ///
    /// [`LearnError::ForeignFeature`] or [`LearnError::ForeignSituation`] when the situation was not made by this
    /// learner's problem, as [`Learner::select`]; [`Learner::greedy_clamped`] clamps it into range instead.
    pub fn greedy(&self, situation: &Situation) -> Result<usize, LearnError> {
        let key = self.problem.key_checked(situation, "situation")?;
        Ok(self.greedy_key(key))
    }

    /// As [`Learner::greedy`], but a situation from another problem is accepted with every feature clamped into
    /// its detector's range (the action is then that of the clamped situation); it cannot fail.
    pub fn greedy_clamped(&self, situation: &Situation) -> usize {
        let key = self
            .problem
            .key(situation)
            .unwrap_or_else(|| self.problem.key_lenient(situation));
        self.greedy_key(key)
    }

    /// [`Learner::greedy`] in the situation with packed key `key`.
    fn greedy_key(&self, key: u64) -> usize {
        let k = self.config.params.greedy.lower_bound;
        if searches_store(self.config.params.selection.winner) {
            return self.greedy_searched(key, k);
        }
        let cands = self.deterministic_winners(key);
        let top = self.top_order(cands.iter().map(|c| c.rule));
        let mut best = 0usize;
        let mut best_v = f64::NEG_INFINITY;
        for (a, c) in cands.iter().enumerate() {
            if !self.at_order(c.rule, top) {
                continue;
            }
            let v = self.value(c, k);
            if v > best_v {
                best = a;
                best_v = v;
            }
        }
        best
    }

    /// Under `evaluation.same_order`, the highest order among the winners `rules` ([`NONE`](crate::store::NONE):
    /// an action without one); 0 without the option or without any winner (every action is then compared).
    fn top_order(&self, rules: impl Iterator<Item = u32>) -> u32 {
        if self.config.params.greedy.compared == Compared::EveryAction {
            return 0;
        }
        rules
            .filter(|&id| id != crate::store::NONE)
            .map(|id| self.store.rules()[id as usize].order())
            .max()
            .unwrap_or(0)
    }

    /// Whether an action whose winner is `rule` is compared when the highest order is `top` (0: every action).
    #[inline]
    fn at_order(&self, rule: u32, top: u32) -> bool {
        top == 0 || rule != crate::store::NONE && self.store.rules()[rule as usize].order() == top
    }

    /// [`Learner::greedy`] under a winner rule that searches the store ([`crate::WinnerRule::MostSpecific`]): the same
    /// winners, found by its search.
    fn greedy_searched(&self, key: u64, k: f64) -> usize {
        let mut winners = vec![Specific::EMPTY; self.problem.num_actions()];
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
            &mut winners,
        );
        let top = self.top_order(winners.iter().map(|c| c.rule));
        let mut best = 0usize;
        let mut best_v = f64::NEG_INFINITY;
        for (a, c) in winners.iter().enumerate() {
            if !self.at_order(c.rule, top) {
                continue;
            }
            let v = winner_value(self.store.rules(), c.rule, c.fallback, c.fallback_n, k);
            if v > best_v {
                best = a;
                best_v = v;
            }
        }
        best
    }

    /// An action's value from its winner: q − k · standard error, or the fallback's q; −∞ without any sample.
    #[inline]
    pub(super) fn value(&self, c: &ActionWinner, k: f64) -> f64 {
        winner_value(self.store.rules(), c.rule, c.fallback, c.fallback_n, k)
    }

    /// Makes the cache hold the situation `key`: its views' first rules and its active rules (kept as they are when
    /// the cache holds that situation already, listed or not).
    pub(super) fn refresh_active(&mut self, key: u64) {
        if self.cache.key == Some(key) && self.cache.key_epoch == self.cache.epoch {
            return;
        }
        self.cache.classified = false;
        let mut heads = std::mem::take(&mut self.cache.heads);
        self.store
            .heads(key, self.problem.key_bits_all(), &mut heads);
        self.cache.views = MaskSet::of_heads(&heads);
        self.cache.heads = heads;
        self.cache.listed = false;
        self.list_active();
        self.cache.key = Some(key);
        self.cache.key_epoch = self.cache.epoch;
    }

    /// Lists the active rules of the cached situation (after [`Learner::refresh_active`]) from its views' first rules,
    /// unless they are listed already.
    pub(super) fn list_active(&mut self) {
        if self.cache.listed {
            return;
        }
        let mut active = std::mem::take(&mut self.cache.active);
        self.store
            .list(&self.cache.heads, &mut active, |_, _, _| {});
        self.cache.active = active;
        self.cache.listed = true;
    }
}

#[cfg(test)]
mod tests {
    use crate::{Detector, Learner, LearnerConfig, Problem};
    use cl_stats::Estimate;

    /// Two detectors of 2 features, 2 actions: in the situation (0, 0) action 0's winner is an order-1 rule with
    /// q = −0.2, action 1's the order-2 rule with q = −0.5.
    fn learner(same_order: bool) -> Learner {
        let detectors = vec![
            Detector::uniform("a", 2, 0.0, 1.0).unwrap(),
            Detector::uniform("b", 2, 0.0, 1.0).unwrap(),
        ];
        let p = Problem::new(detectors, vec!["x".into(), "y".into()], &[]).unwrap();
        let mut c = LearnerConfig::recommended();
        c.evaluation.lower_bound = 0.0;
        c.evaluation.same_order = same_order;
        let mut l = Learner::new(p, c.check().unwrap());
        let est = |q| Estimate::from_parts(q, 0.01, 10).unwrap();
        for d in 0..2u16 {
            let mask = 1 << d;
            let key = l.problem.pack(mask, &[0, 0]);
            let x = l.store.find(mask, key, 0);
            l.store.set_estimate(x, est(-0.2));
            let y = l.store.find(mask, key, 1);
            l.store.set_estimate(y, est(-0.9));
        }
        let key = l.problem.pack(0b11, &[0, 0]);
        let id = l.store.insert(0b11, key, 1, 0);
        l.store.set_estimate(id, est(-0.5));
        l
    }

    #[test]
    fn the_same_order_greedy_compares_only_the_most_specific_winners() {
        let s = |l: &Learner| l.problem().situation_from_features(&[0, 0]).unwrap();
        let paper = learner(false);
        assert_eq!(
            paper.greedy(&s(&paper)).unwrap(),
            0,
            "every action's winner compared"
        );
        let same = learner(true);
        assert_eq!(
            same.greedy(&s(&same)).unwrap(),
            1,
            "only action 1's winner is of the highest order"
        );
        // Elsewhere every winner is of order 1: the same choice as the paper's.
        let t = same.problem().situation_from_features(&[1, 1]).unwrap();
        assert_eq!(same.greedy(&t).unwrap(), paper.greedy(&t).unwrap());
    }
}
