//! The deterministic winners of one situation under [`WinnerRule::MostSpecific`](crate::WinnerRule::MostSpecific),
//! read straight from the store: the target of a replayed transition and the greedy policy.
//!
//! The winners are those of `classify` and `choose` with `dispersion_upper` on the situation's active rules: per
//! action the competing rule (at least `selection.min_samples` samples) of the highest order, ties at that order to
//! the lowest upper bound, the earlier rule in canonical order on equal bounds; without a competitor, the action's
//! most-sampled active rule (the earlier in canonical order on equal counts) as its fallback.
//! The views are visited from the highest order down (ascending masks within an order), so the search stops below the
//! first order at which every action has a competitor: lower orders cannot change those winners.
//! No active-rule list is built and nothing is drawn.

use super::winners::dispersion_upper;
use crate::store::{NONE, Rule, Store, order};

/// One action's winner as the search finds it.
#[derive(Debug, Clone, Copy)]
pub(super) struct Specific {
    /// The winner so far, or [`NONE`] while no active rule of the action competes.
    pub(super) rule: u32,
    /// The first competing rule at the winner's order (the winner unless a tie-break replaces it).
    first: u32,
    /// The winner's order.
    order: u32,
    /// Competing rules at that order.
    ties: u32,
    /// The lowest upper bound of the dispersion among the ties scored so far.
    score: f64,
    /// The most-sampled active rule, tracked while the action has no competitor.
    pub(super) fallback: u32,
    /// Its sample count.
    pub(super) fallback_n: u32,
    /// Its view's mask (canonical order among equal counts).
    fallback_mask: u16,
}

impl Specific {
    /// No winner and no fallback.
    pub(super) const EMPTY: Specific = Specific {
        rule: NONE,
        first: NONE,
        order: 0,
        ties: 0,
        score: f64::INFINITY,
        fallback: NONE,
        fallback_n: 0,
        fallback_mask: 0,
    };

    /// The tie-break of `choose`: the rule `id` replaces the winner if its upper bound is strictly lower.
    #[inline]
    fn consider(&mut self, rules: &[Rule], id: u32) {
        let s = dispersion_upper(&rules[id as usize].est);
        if s < self.score {
            self.score = s;
            self.rule = id;
        }
    }

    /// Counts the competing rule `id` of order `o` (`o` is never above the orders seen before).
    #[inline]
    fn compete(&mut self, rules: &[Rule], id: u32, o: u32) {
        if self.rule == NONE {
            self.rule = id;
            self.first = id;
            self.order = o;
            self.ties = 1;
        } else if self.order == o {
            if self.ties == 1 {
                self.consider(rules, self.first);
            }
            self.consider(rules, id);
            self.ties += 1;
        }
    }

    /// Keeps the active rule `id` of view mask `mask` as the fallback if it has more samples (or as many, from an
    /// earlier view in canonical order).
    #[inline]
    fn track_fallback(&mut self, id: u32, n: u32, mask: u16) {
        if self.fallback == NONE
            || n > self.fallback_n
            || (n == self.fallback_n && mask < self.fallback_mask)
        {
            self.fallback = id;
            self.fallback_n = n;
            self.fallback_mask = mask;
        }
    }
}

/// Fills `out` (one per action) with each action's most-specific deterministic winner in the situation with packed
/// key `key`; rules compete from `min` samples.
pub(super) fn most_specific(
    store: &Store,
    key: u64,
    key_bits: &[u64],
    min: u32,
    out: &mut [Specific],
) {
    out.fill(Specific::EMPTY);
    let mut missing = out.len();
    let top = store.live().iter().map(|&m| order(m)).max().unwrap_or(0);
    for o in (1..=top).rev() {
        if missing == 0 {
            break;
        }
        for &m in store.live().iter().filter(|&&m| order(m) == o) {
            let mut id = store.head(m, key & key_bits[usize::from(m)]);
            while id != NONE {
                let h = &store.hot()[id as usize];
                let c = &mut out[usize::from(h.action)];
                if c.rule == NONE {
                    c.track_fallback(id, h.n, m);
                    if h.n >= min {
                        missing -= 1;
                        c.compete(store.rules(), id, o);
                    }
                } else if h.n >= min {
                    c.compete(store.rules(), id, o);
                }
                id = h.next;
            }
        }
    }
}

/// An action's value from its winner `rule`: q − k · standard error; without a winner, the q of its `fallback` if
/// that has a sample; −∞ otherwise.
#[inline]
pub(super) fn winner_value(
    rules: &[Rule],
    rule: u32,
    fallback: u32,
    fallback_n: u32,
    k: f64,
) -> f64 {
    if rule != NONE {
        let e = &rules[rule as usize].est;
        e.q() - k * e.standard_error()
    } else if fallback != NONE && fallback_n >= 1 {
        rules[fallback as usize].est.q()
    } else {
        f64::NEG_INFINITY
    }
}

/// An action's value in the target of equation 3: the q of its winner `rule`, or without a winner the q of its
/// `fallback` if that has a sample; −∞ otherwise. It is [`winner_value`] at k = 0 without the standard error, which
/// k = 0 multiplies away exactly (the standard error of a rule is finite, so q − 0 · se = q).
#[inline]
pub(super) fn winner_q(rules: &[Rule], rule: u32, fallback: u32, fallback_n: u32) -> f64 {
    if rule != NONE {
        rules[rule as usize].est.q()
    } else if fallback != NONE && fallback_n >= 1 {
        rules[fallback as usize].est.q()
    } else {
        f64::NEG_INFINITY
    }
}

#[cfg(test)]
mod tests {
    use rand::rngs::Xoshiro256PlusPlus;
    use rand::{RngExt, SeedableRng};

    use super::{Specific, most_specific, winner_value};
    use crate::learner::winners::{ActionWinner, dispersion_upper, winners};
    use crate::{Capacity, Detector, Learner, LearnerConfig, Problem, Victim};

    /// Five detectors of three features (the first two exclusive unless `free`), five actions.
    fn problem(free: bool) -> Problem {
        let d = |n: &str| Detector::uniform(n, 3, 0.0, 3.0).unwrap();
        let exclusive: &[(usize, usize)] = if free { &[] } else { &[(0, 1)] };
        let actions = (0..5).map(|a| format!("a{a}")).collect();
        Problem::new(
            vec![d("u"), d("v"), d("w"), d("x"), d("y")],
            actions,
            exclusive,
        )
        .unwrap()
    }

    /// The search's winners and values against `classify` and `choose` with the upper bound on the active rules, at
    /// every situation of the problem.
    fn assert_same_winners(l: &Learner) {
        let p = l.problem();
        let (bits, min, all_detectors) = (
            p.key_bits_all(),
            l.config.params.selection.min_samples,
            l.all_detectors,
        );
        let actions = p.num_actions();
        let (mut active, mut comp) = (Vec::new(), Vec::new());
        let mut cands = vec![ActionWinner::EMPTY; actions];
        let mut found = vec![Specific::EMPTY; actions];
        for code in 0..3u16.pow(5) {
            let f: Vec<u16> = (0..5).map(|i| code / 3u16.pow(i) % 3).collect();
            let key = p.key(&p.situation_from_features(&f).unwrap()).unwrap();
            l.store.active(key, bits, &mut active);
            let (store, params) = (&l.store, &l.config.params.selection);
            winners(
                store,
                &active,
                params,
                all_detectors,
                &mut cands,
                &mut comp,
                &mut dispersion_upper,
            );
            most_specific(store, key, bits, min, &mut found);
            for (c, s) in cands.iter().zip(&found) {
                assert_eq!(c.rule, s.rule, "situation {f:?}");
                if c.rule == crate::store::NONE {
                    assert_eq!((c.fallback, c.fallback_n), (s.fallback, s.fallback_n));
                }
                for k in [0.0, 1.0] {
                    let want = l.value(c, k);
                    let got = winner_value(store.rules(), s.rule, s.fallback, s.fallback_n, k);
                    assert_eq!(want.to_bits(), got.to_bits());
                }
            }
        }
    }

    /// The search agrees with the general winners at every situation while a learner with replay (and, with
    /// `capacity`, eviction at a cap) learns from a random walk.
    fn check(free: bool, capacity: Option<usize>, min_samples: u32, seed: u64) {
        let p = problem(free);
        let mut c = LearnerConfig::sample_efficient();
        c.generation.min_samples = 2;
        c.selection.min_samples = min_samples;
        if let Some(max_rules) = capacity {
            c.capacity = Some(Capacity {
                max_rules,
                victim: Victim::LeastSamples,
                candidates: 16,
                protect: None,
                subsume: None,
                dominated: None,
                schedule: None,
                consolidate: None,
                evict_order1: false,
                share: false,
            });
        }
        let mut l = Learner::new(p.clone(), c.check().unwrap());
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut f = [1i32; 5];
        let situation = |f: &[i32; 5]| {
            let f: Vec<u16> = f.iter().map(|&x| x as u16).collect();
            p.situation_from_features(&f).unwrap()
        };
        let mut s = situation(&f);
        for step in 0..4_000 {
            for x in &mut f {
                *x = (*x + rng.random_range(-1..=1)).clamp(0, 2);
            }
            let next = situation(&f);
            let a = l.select(&s, &mut rng).unwrap();
            let reward = -f64::from(f[0].abs_diff(1)) - rng.random::<f64>();
            l.learn(&s, a, reward, &next, &mut rng).unwrap();
            s = next;
            if matches!(step, 20 | 60 | 200) || step % 500 == 499 {
                assert_same_winners(&l);
            }
        }
        assert!(l.counters().replayed > 0);
        if capacity.is_some() {
            assert!(l.counters().evictions > 0, "{:?}", l.counters());
        }
    }

    #[test]
    fn the_search_finds_the_winners_of_classify_and_choose() {
        for seed in 0..3 {
            check(false, None, 2, seed);
            check(true, None, 4, seed);
            check(true, Some(300), 2, seed);
            check(false, Some(150), 3, seed);
        }
    }
}
