//! The preference tiers of the capacity's victims ([`crate::Protect`], [`crate::Subsume`], [`crate::Dominated`]):
//! an eviction takes its victim from the highest tier among its candidates, ranked within it by the
//! [`crate::Victim`].

use super::Learner;
use crate::config::Preferences;
use crate::store::{NONE, order};

/// A protected young rule: evicted only when every candidate is protected.
pub(super) const PROTECTED: u8 = 0;
/// A rule that no preference singles out.
pub(super) const ORDINARY: u8 = 1;
/// A preferred victim: subsumed by a generalization, or far below its view's best action.
pub(super) const PREFERRED: u8 = 2;

impl Learner {
    /// The tier of the rule in slot `id` (order ≥ 2) under the preferences `prefs`; [`ORDINARY`] when all are off.
    #[inline]
    pub(super) fn eviction_tier(&self, id: u32, prefs: &Preferences) -> u8 {
        let r = &self.store.rules()[id as usize];
        if let Some((samples, age)) = prefs.protect
            && r.est.n() < samples
            && self.step.wrapping_sub(r.last_used) < age
        {
            return PROTECTED;
        }
        let preferred = prefs
            .dominated
            .is_some_and(|(gap, min)| self.is_dominated(id, gap, min))
            || prefs
                .subsume
                .is_some_and(|(min, tol)| self.is_subsumed(id, min, tol));
        if preferred { PREFERRED } else { ORDINARY }
    }

    /// The totals the share test compares with (`capacity.share`): the decisions of every combination of order ≥ 2
    /// and the rules of order ≥ 2; `None` without the option or before the first decision.
    pub(super) fn share_totals(&self) -> Option<(u64, u64)> {
        let view_wins = &self.capacity.as_ref()?.view_wins;
        if view_wins.is_empty() {
            return None;
        }
        let (mut wins, mut rules) = (0u64, 0u64);
        for &m in self.store.live() {
            if order(m) >= 2 {
                wins += view_wins[usize::from(m)];
                rules += u64::from(self.store.counts()[usize::from(m)]);
            }
        }
        (wins > 0).then_some((wins, rules))
    }

    /// Whether the combination `mask` (order ≥ 2) holds a larger part of the rules of order ≥ 2 than its part of
    /// the decisions: rules_m / `rules` > wins_m / `wins`.
    #[inline]
    pub(super) fn over_share(&self, mask: u16, (wins, rules): (u64, u64)) -> bool {
        let m = usize::from(mask);
        u128::from(self.store.counts()[m]) * u128::from(wins)
            > u128::from(
                self.capacity
                    .as_ref()
                    .and_then(|c| c.view_wins.get(m).copied())
                    .unwrap_or(0),
            ) * u128::from(rules)
    }

    /// Counts one decision for the combination of each of action `a`'s most specific competing rules in the
    /// current situation (the highest order ≥ 2 with at least `selection.min_samples` samples, before the update).
    pub(super) fn count_wins(&mut self, a: u16) {
        self.list_active();
        let min = self.config.params.selection.min_samples;
        let top = self
            .cache
            .active
            .iter()
            .map(|&id| &self.store.hot()[id as usize])
            .filter(|h| h.action == a && h.n >= min)
            .map(|h| order(h.mask))
            .max()
            .unwrap_or(0);
        let Some(state) = self.capacity.as_mut() else {
            return;
        };
        if top < 2 {
            return;
        }
        for &id in &self.cache.active {
            let h = self.store.hot()[id as usize];
            if h.action == a && h.n >= min && order(h.mask) == top {
                state.view_wins[usize::from(h.mask)] += 1;
            }
        }
    }

    /// Whether a generalization of the rule in slot `id` (the same action, a proper sub-view of order ≥ 1) has at
    /// least `min` samples and either a dispersion sqrt(e²) ≤ `tol` or, the rule having a sample, a q within `tol`.
    fn is_subsumed(&self, id: u32, min: u32, tol: f64) -> bool {
        let r = &self.store.rules()[id as usize];
        self.generalizations(id).any(|ge| {
            ge.n() >= min
                && (ge.e2().sqrt() <= tol || r.est.n() >= 1 && (r.est.q() - ge.q()).abs() <= tol)
        })
    }

    /// Whether the rule in slot `id` has at least `min` samples and a q more than `gap` below the highest q among
    /// its view's rules (every action) with at least `min` samples.
    fn is_dominated(&self, id: u32, gap: f64, min: u32) -> bool {
        let r = &self.store.rules()[id as usize];
        if r.est.n() < min {
            return false;
        }
        let mut best = f64::NEG_INFINITY;
        let mut j = self.store.head(r.mask, r.key);
        while j != NONE {
            if self.store.hot()[j as usize].n >= min {
                best = best.max(self.store.rules()[j as usize].est.q());
            }
            j = self.store.hot()[j as usize].next;
        }
        best - r.est.q() > gap
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Capacity, Detector, Dominated, LearnerConfig, Problem, Protect, Subsume, Victim};
    use cl_stats::Estimate;

    /// A learner over two detectors of 3 features and 2 actions, with the given capacity preferences.
    fn learner(
        protect: Option<Protect>,
        subsume: Option<Subsume>,
        dominated: Option<Dominated>,
    ) -> Learner {
        let detectors = vec![
            Detector::uniform("a", 3, 0.0, 1.0).unwrap(),
            Detector::uniform("b", 3, 0.0, 1.0).unwrap(),
        ];
        let p = Problem::new(detectors, vec!["x".into(), "y".into()], &[]).unwrap();
        let mut c = LearnerConfig::recommended();
        c.capacity = Some(Capacity {
            max_rules: usize::MAX,
            victim: Victim::LeastSamples,
            candidates: 16,
            protect,
            subsume,
            dominated,
            schedule: None,
            consolidate: None,
            evict_order1: false,
            share: false,
        });
        Learner::new(p, c.check().unwrap())
    }

    /// An estimate of `n` samples with mean `q` and dispersion `e2`.
    fn estimate(q: f64, n: u32, e2: f64) -> Estimate {
        Estimate::from_parts(q, e2, n).unwrap()
    }

    /// Inserts the order-2 rule (a = fa, b = fb) for `action` with the estimate `est`; its slot.
    fn insert2(l: &mut Learner, fa: u16, fb: u16, action: u16, est: Estimate) -> u32 {
        let key = l.problem.pack(0b11, &[fa, fb]);
        let id = l.store.insert(0b11, key, action, l.step);
        l.store.set_estimate(id, est);
        id
    }

    /// The order-1 rule of detector `d`'s feature `f` for `action`.
    fn order1(l: &Learner, d: usize, f: u16, action: u16) -> u32 {
        let mut fs = [0u16; 2];
        fs[d] = f;
        let mask = 1u16 << d;
        let key = l.problem.pack(mask, &fs);
        l.store.find(mask, key, action)
    }

    #[test]
    fn without_preferences_every_rule_is_ordinary() {
        let mut l = learner(None, None, None);
        let id = insert2(&mut l, 1, 2, 0, Estimate::new());
        let prefs = l
            .config
            .params
            .budget
            .capacity()
            .map_or_else(Default::default, |c| c.preferences);
        assert_eq!(l.eviction_tier(id, &prefs), ORDINARY);
    }

    #[test]
    fn a_young_rule_is_protected_until_it_has_samples_or_goes_stale() {
        let protect = Protect {
            samples: 3,
            age: 100,
        };
        let mut l = learner(Some(protect), None, None);
        let young = insert2(&mut l, 1, 2, 0, estimate(-1.0, 2, 0.0));
        let sampled = insert2(&mut l, 2, 2, 0, estimate(-1.0, 3, 0.0));
        let prefs = l
            .config
            .params
            .budget
            .capacity()
            .map_or_else(Default::default, |c| c.preferences);
        assert_eq!(l.eviction_tier(young, &prefs), PROTECTED);
        assert_eq!(l.eviction_tier(sampled, &prefs), ORDINARY);
        l.step += 100;
        assert_eq!(
            l.eviction_tier(young, &prefs),
            ORDINARY,
            "no sample for A steps: protection ends"
        );
    }

    #[test]
    fn a_rule_covered_by_an_accurate_or_close_generalization_is_subsumed() {
        let subsume = Subsume {
            min_samples: 20,
            tolerance: 0.05,
        };
        let mut l = learner(None, Some(subsume), None);
        // The order-1 rule of a = 1, action 0: well sampled, q = −1, dispersion 0.3.
        let g = order1(&l, 0, 1, 0);
        l.store.set_estimate(g, estimate(-1.0, 30, 0.09));
        assert!(l.store.rules()[g as usize].est.e2().sqrt() > 0.05);
        let close = insert2(&mut l, 1, 2, 0, estimate(-1.03, 4, 0.0));
        let far = insert2(&mut l, 1, 1, 0, estimate(-1.5, 4, 0.0));
        let unsampled = insert2(&mut l, 1, 0, 0, Estimate::new());
        let prefs = l
            .config
            .params
            .budget
            .capacity()
            .map_or_else(Default::default, |c| c.preferences);
        assert_eq!(l.eviction_tier(close, &prefs), PREFERRED);
        assert_eq!(l.eviction_tier(far, &prefs), ORDINARY);
        assert_eq!(
            l.eviction_tier(unsampled, &prefs),
            ORDINARY,
            "a rule without samples is judged only against an accurate generalization"
        );
        // An accurate generalization (no dispersion) subsumes every rule it covers, sampled or not.
        l.store.set_estimate(g, estimate(-1.0, 30, 0.0));
        assert_eq!(l.eviction_tier(far, &prefs), PREFERRED);
        assert_eq!(l.eviction_tier(unsampled, &prefs), PREFERRED);
        // Too few samples in the generalization: no subsumption.
        l.store.set_estimate(g, estimate(-1.0, 19, 0.0));
        assert_eq!(l.eviction_tier(far, &prefs), ORDINARY);
    }

    #[test]
    fn a_rule_far_below_its_views_best_action_is_dominated() {
        let dominated = Dominated {
            gap: 0.5,
            min_samples: 2,
        };
        let mut l = learner(None, None, Some(dominated));
        let best = insert2(&mut l, 1, 2, 1, estimate(-1.0, 5, 0.0));
        let bad = insert2(&mut l, 1, 2, 0, estimate(-1.6, 5, 0.0));
        let prefs = l
            .config
            .params
            .budget
            .capacity()
            .map_or_else(Default::default, |c| c.preferences);
        assert_eq!(l.eviction_tier(bad, &prefs), PREFERRED);
        assert_eq!(l.eviction_tier(best, &prefs), ORDINARY);
        // Within the gap: not dominated.
        l.store.set_estimate(bad, estimate(-1.4, 5, 0.0));
        assert_eq!(l.eviction_tier(bad, &prefs), ORDINARY);
        // The better rule too young to count: not dominated.
        l.store.set_estimate(bad, estimate(-1.6, 5, 0.0));
        l.store.set_estimate(best, estimate(-1.0, 1, 0.0));
        assert_eq!(l.eviction_tier(bad, &prefs), ORDINARY);
    }

    #[test]
    fn the_victim_comes_from_the_highest_tier() {
        let protect = Protect {
            samples: 3,
            age: u32::MAX,
        };
        let dominated = Dominated {
            gap: 0.5,
            min_samples: 2,
        };
        let mut l = learner(Some(protect), None, Some(dominated));
        let young = insert2(&mut l, 0, 0, 0, Estimate::new());
        let sampled = insert2(&mut l, 1, 1, 0, estimate(-1.0, 10, 0.0));
        let best = insert2(&mut l, 2, 2, 1, estimate(-1.0, 40, 0.0));
        let bad = insert2(&mut l, 2, 2, 0, estimate(-2.0, 40, 0.0));
        // The situation a = 0, b = 1 activates none of the four order-2 rules.
        let key = l.problem.pack(0b11, &[0, 1]);
        assert_eq!(l.victim(key, Victim::LeastSamples, 16), Some(bad));
        l.store.remove(bad);
        assert_eq!(l.victim(key, Victim::LeastSamples, 16), Some(sampled));
        l.store.remove(sampled);
        assert_eq!(l.victim(key, Victim::LeastSamples, 16), Some(best));
        l.store.remove(best);
        assert_eq!(
            l.victim(key, Victim::LeastSamples, 16),
            Some(young),
            "a protected rule goes when no other candidate is left"
        );
    }

    /// A learner over three detectors of 3 features and 2 actions with `capacity.share`.
    fn sharing() -> Learner {
        let detectors = ["a", "b", "c"]
            .iter()
            .map(|n| Detector::uniform(*n, 3, 0.0, 1.0).unwrap())
            .collect();
        let p = Problem::new(detectors, vec!["x".into(), "y".into()], &[]).unwrap();
        let mut c = LearnerConfig::recommended();
        c.capacity = Some(Capacity {
            max_rules: usize::MAX,
            victim: Victim::LeastSamples,
            candidates: 64,
            protect: None,
            subsume: None,
            dominated: None,
            evict_order1: false,
            share: true,
            schedule: None,
            consolidate: None,
        });
        Learner::new(p, c.check().unwrap())
    }

    /// Inserts the rule of the view `mask` with features `fs` for `action` with the estimate `est`; its slot.
    fn insert(l: &mut Learner, mask: u16, fs: [u16; 3], action: u16, est: Estimate) -> u32 {
        let key = l.problem.pack(mask, &fs);
        let id = l.store.insert(mask, key, action, l.step);
        l.store.set_estimate(id, est);
        id
    }

    #[test]
    fn a_decision_counts_for_the_executed_actions_most_specific_competing_rules() {
        let mut l = sharing();
        // In the situation (0, 0, 0): for action 0, a competing a+b rule and a+b+c rule with one sample only; an
        // a+c rule of action 1.
        insert(&mut l, 0b011, [0, 0, 0], 0, estimate(-1.0, 3, 0.0));
        insert(&mut l, 0b111, [0, 0, 0], 0, estimate(-1.0, 1, 0.0));
        insert(&mut l, 0b101, [0, 0, 0], 1, estimate(-1.0, 9, 0.0));
        let s = l.problem.situation_from_features(&[0, 0, 0]).unwrap();
        let mut r = <rand::rngs::Xoshiro256PlusPlus as rand::SeedableRng>::seed_from_u64(1);
        l.learn_terminal(&s, 0, -1.0, &mut r).unwrap();
        assert_eq!(
            wins(&l)[0b011],
            1,
            "the most specific competing rule of action 0"
        );
        assert_eq!(
            wins(&l)[0b111],
            0,
            "one sample before the update: not competing"
        );
        assert_eq!(wins(&l)[0b101], 0, "another action's rule");
        // Now the a+b+c rule competes and is the most specific: the decision is its combination's.
        l.learn_terminal(&s, 0, -1.0, &mut r).unwrap();
        assert_eq!((wins(&l)[0b011], wins(&l)[0b111]), (1, 1));
    }

    #[test]
    fn a_rule_of_a_combination_above_its_share_is_evicted_before_a_less_sampled_one() {
        let mut l = sharing();
        insert(&mut l, 0b101, [1, 0, 1], 0, estimate(-1.0, 50, 0.0));
        insert(&mut l, 0b101, [2, 0, 2], 0, estimate(-1.0, 50, 0.0));
        let young = insert(&mut l, 0b011, [1, 1, 0], 0, Estimate::new());
        // The situation (0, 0, 0) activates none of the three.
        let key = l.problem.pack(0b111, &[0, 0, 0]);
        assert_eq!(
            share_victim(&mut l, key),
            Some(young),
            "before any decision: least samples"
        );
        // a+c holds two thirds of the rules and took a tenth of the decisions; a+b the rest.
        l.capacity.as_mut().unwrap().view_wins[0b101] = 1;
        l.capacity.as_mut().unwrap().view_wins[0b011] = 9;
        let v = share_victim(&mut l, key).unwrap();
        assert_eq!(
            l.store.rules()[v as usize].mask,
            0b101,
            "a+c is above its share"
        );
        // Without the option the same counts change nothing.
        l.capacity.as_mut().unwrap().view_wins.clear();
        assert_eq!(share_victim(&mut l, key), Some(young));
    }

    /// The decisions per detector combination of `capacity.share`.
    fn wins(l: &Learner) -> &[u64] {
        &l.capacity.as_ref().unwrap().view_wins
    }

    /// The victim under `least_samples` with the hand reset to the first slot.
    fn share_victim(l: &mut Learner, key: u64) -> Option<u32> {
        l.capacity.as_mut().unwrap().hand = 0;
        l.victim(key, Victim::LeastSamples, 64)
    }
}
