//! A maximum of rules with eviction while generation goes on ([`crate::Capacity`], the parent algorithm's μ), fixed
//! or falling during training ([`crate::CapacitySchedule`]), and the stopping cap of [`crate::Generation::max_rules`].

use super::Learner;
use crate::Victim;
use crate::config::{CapacityParams, CapacitySize, Preferences, RuleBudget};

use crate::store::{NONE, ORDER, order};

/// The capacity's state (`capacity`; the learner holds it only under a capacity).
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct CapacityState {
    /// The next rule slot eviction examines.
    pub(crate) hand: usize,
    /// The rule count when a capacity schedule without `from` began to fall ([`crate::CapacitySchedule`]).
    pub(crate) fall_from: Option<usize>,
    /// The situations of the last steps before a one-time reduction ([`crate::Consolidate`]), oldest first.
    pub(crate) recent: std::collections::VecDeque<u64>,
    /// Per detector combination, the decisions its rules took part in (`capacity.share`; empty without it).
    pub(crate) view_wins: Vec<u64>,
}

impl CapacityState {
    /// The state of a new learner with `subsets` detector combinations, under the capacity `c`.
    pub(crate) fn new(c: &CapacityParams, subsets: usize) -> Self {
        CapacityState {
            view_wins: if c.share {
                vec![0; subsets]
            } else {
                Vec::new()
            },
            ..CapacityState::default()
        }
    }
}

impl Learner {
    /// The rule count a capacity schedule without `from` falls from, once fixed.
    #[inline]
    fn fall_from(&self) -> Option<usize> {
        self.capacity.as_ref().and_then(|c| c.fall_from)
    }

    /// Moves the eviction hand to the slot `hand`.
    #[inline]
    fn set_hand(&mut self, hand: usize) {
        if let Some(c) = self.capacity.as_mut() {
            c.hand = hand;
        }
    }

    /// Makes room for `n` new rules while the situation with packed key `key` is current; whether they fit.
    ///
    /// Under `generation.max_rules` the rules fit below the cap, and a refusal is counted. Under a capacity, rules
    /// are evicted (never a rule active in `key`, nor an order-1 rule unless `capacity.evict_order1`) until the `n`
    /// fit; a refusal is counted only when no rule can be evicted.
    pub(super) fn room_for(&mut self, n: usize, key: u64) -> bool {
        let (victim, candidates) = match self.config.params.budget {
            RuleBudget::Unbounded => return true,
            RuleBudget::Stop { max_rules } => {
                if self.store.total() + n > max_rules {
                    self.counters.generation_capped += 1;
                    return false;
                }
                return true;
            }
            RuleBudget::Evict(c) => (c.victim, c.candidates),
        };
        let Some(cap) = self.capacity_now() else {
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

    /// The capacity's cap after the steps taken so far: `max_rules`, or under a [`crate::CapacitySchedule`] the
    /// scheduled cap, or under a [`crate::Consolidate`] `from` before its step; `None` when no cap holds now (no
    /// capacity, or a schedule or a reduction without `from` before its `start` or `step`).
    pub fn capacity_now(&self) -> Option<usize> {
        let c = self.config.params.budget.capacity()?;
        match c.size {
            CapacitySize::Scheduled(s) => s.cap(c.max_rules, self.step, self.fall_from()),
            CapacitySize::Consolidated(r) => r.cap(c.max_rules, self.step),
            CapacitySize::Fixed => Some(c.max_rules),
        }
    }

    /// The end of a learning step under a [`crate::CapacitySchedule`]: from `start` on, fixes the fall's origin
    /// (without `from`, the rule count at the first step at or after `start`), then evicts (never an order-1 rule,
    /// nor a rule active in the situation `key`) until the set fits the cap: as many rules as the cap fell in this
    /// step, unless an earlier step found no rule to evict (every rule of order ≥ 2 active in its situation).
    pub(super) fn shrink(&mut self, key: u64) {
        let Some(&CapacityParams {
            max_rules,
            victim,
            candidates,
            size: CapacitySize::Scheduled(s),
            ..
        }) = self.config.params.budget.capacity()
        else {
            return;
        };
        if self.step < s.start {
            return;
        }
        let total = self.store.total();
        if s.from.is_none()
            && let Some(state) = self.capacity.as_mut()
            && state.fall_from.is_none()
        {
            state.fall_from = Some(total);
        }
        let Some(cap) = s.cap(max_rules, self.step, self.fall_from()) else {
            return;
        };
        while self.store.total() > cap {
            let Some(id) = self.victim(key, victim, candidates) else {
                return;
            };
            self.store.remove(id);
            self.cache.epoch += 1;
            self.counters.evictions += 1;
        }
    }

    /// The rule to evict: of the next `candidates` evictable rules (order ≥ 2, or ≥ 1 with `capacity.evict_order1`;
    /// not active in the situation `key`)
    /// met by the rotating hand over the slots, the one of the highest preference tier (`evict_tiers.rs`) that
    /// `victim` ranks first within it; `None` when no rule is evictable.
    ///
    /// The scan reads each slot's hot record (its order and n) and a bit that marks the situation's active rules,
    /// set before it from the situation's views and cleared after it, instead of testing each slot's key.
    pub(super) fn victim(&mut self, key: u64, victim: Victim, candidates: u32) -> Option<u32> {
        let prefs = self
            .config
            .params
            .budget
            .capacity()
            .map_or_else(Default::default, |c| c.preferences);
        let mut marks = std::mem::take(&mut self.scratch.evict_marks);
        let mut marked = std::mem::take(&mut self.scratch.evict_marked);
        let min_order = self.config.params.budget.min_victim_order();
        self.mark_active(key, min_order, &mut marks, &mut marked);
        let share = self.share_totals();
        let plain = prefs.protect.is_none()
            && prefs.subsume.is_none()
            && prefs.dominated.is_none()
            && share.is_none();
        let best = if plain && victim == Victim::LeastSamples {
            self.scan_least_samples(&marks, min_order, candidates)
        } else {
            self.scan(&marks, min_order, candidates, victim, &prefs, share)
        };
        for &id in &marked {
            marks[id as usize >> 6] = 0;
        }
        self.scratch.evict_marks = marks;
        self.scratch.evict_marked = marked;
        (best != NONE).then_some(best)
    }

    /// Sets in `marks` (one bit per slot) the bit of every rule of order ≥ `min_order` active in the situation `key`,
    /// and lists those rules in `marked`; `marks` is all clear on entry and grows to cover every slot.
    fn mark_active(&self, key: u64, min_order: u32, marks: &mut Vec<u64>, marked: &mut Vec<u32>) {
        let words = self.store.rules().len().div_ceil(64);
        if marks.len() < words {
            marks.resize(words, 0);
        }
        marked.clear();
        let bits = self.problem.key_bits_all();
        for &m in self.store.live() {
            if order(m) < min_order {
                continue;
            }
            let mut id = self.store.head(m, key & bits[usize::from(m)]);
            while id != NONE {
                marks[id as usize >> 6] |= 1 << (id & 63);
                marked.push(id);
                id = self.store.hot()[id as usize].next;
            }
        }
    }

    /// Walks the slots from the rotating hand on (wrapping once), calling `visit` on each evictable rule (order ≥
    /// `min_order`, which is at least 1, a free slot having order 0, and not marked active) until `candidates` are met
    /// or every slot was seen; the hand's new position (the slot after the last one seen).
    ///
    /// The walk is two contiguous runs of slots (from the hand to the end, then from the start), so the loop reads
    /// each slot's hot record and its mark with no test of the wrap.
    #[inline(always)]
    fn walk(
        &self,
        marks: &[u64],
        min_order: u32,
        candidates: u32,
        mut visit: impl FnMut(usize),
    ) -> usize {
        let hot = self.store.hot();
        let min_order = u8::try_from(min_order).unwrap_or(u8::MAX);
        let len = hot.len();
        let hand = self.capacity.as_ref().map_or(0, |c| c.hand);
        if len == 0 {
            return hand;
        }
        // The hand is at most `len` after every step, so the remainder is needed only after a load.
        let start = if hand < len { hand } else { hand % len };
        let mut seen = 0;
        for (from, to) in [(start, len), (0, start)] {
            for (id, h) in hot[from..to].iter().enumerate().map(|(i, h)| (from + i, h)) {
                if ORDER[usize::from(h.mask & 0xFF)] < min_order
                    || marks[id >> 6] >> (id & 63) & 1 != 0
                {
                    continue;
                }
                visit(id);
                seen += 1;
                if seen == candidates {
                    return id + 1;
                }
            }
        }
        // Every slot seen: the hand is back where it started (or at the end, from the first slot).
        if start == 0 { len } else { start }
    }

    /// The victim of [`Victim::LeastSamples`] without preferences: the candidate of the fewest samples, the
    /// longest unused among those, the first met on ties; [`NONE`] without a candidate.
    ///
    /// The same rule as [`Learner::scan`] with the score of [`Learner::eviction_score`]: a candidate with more
    /// samples than the best so far has a lower score (its age is below 2³²), so its last use is not read.
    fn scan_least_samples(&mut self, marks: &[u64], min_order: u32, candidates: u32) -> u32 {
        let (mut best, mut best_n, mut best_score) = (NONE, u32::MAX, f64::NEG_INFINITY);
        let hand = self.walk(marks, min_order, candidates, |id| {
            let n = self.store.hot()[id].n;
            if n <= best_n {
                let score = self.eviction_score(id as u32, Victim::LeastSamples);
                if score > best_score {
                    (best, best_n, best_score) = (id as u32, n, score);
                }
            }
        });
        self.set_hand(hand);
        best
    }

    /// The victim under any `victim`, preferences `prefs` and budget shares `share` (`capacity.share`'s totals):
    /// lexicographic (tier, score) among the next `candidates` evictable rules; [`NONE`] without one.
    fn scan(
        &mut self,
        marks: &[u64],
        min_order: u32,
        candidates: u32,
        victim: Victim,
        prefs: &Preferences,
        share: Option<(u64, u64)>,
    ) -> u32 {
        let (mut best, mut best_tier, mut best_score) = (NONE, 0, f64::NEG_INFINITY);
        let hand = self.walk(marks, min_order, candidates, |id| {
            let mut tier = self.eviction_tier(id as u32, prefs);
            let mask = self.store.rules()[id].mask;
            if let Some(totals) = share
                && tier == super::evict_tiers::ORDINARY
                && order(mask) >= 2
                && self.over_share(mask, totals)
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
        });
        self.set_hand(hand);
        best
    }

    /// How strongly `victim` wants the rule in slot `id` evicted (higher: sooner).
    fn eviction_score(&self, id: u32, victim: Victim) -> f64 {
        let r = &self.store.rules()[id as usize];
        let age = f64::from(self.step.wrapping_sub(r.last_used));
        match victim {
            Victim::LeastSamples => age - f64::from(r.est.n()) * 4_294_967_296.0,
            Victim::LeastRecent => age,
            // An order-1 rule (a candidate only under `capacity.evict_order1`) has no generalization to be
            // redundant with: the last choice, but a choice, so that the victim is found.
            Victim::Redundant if order(r.mask) < 2 => f64::MIN,
            // A rule with no generalization left (or one it differs from with no spread) is the least redundant
            // rule of order ≥ 2, still a choice before an order-1 rule.
            Victim::Redundant => -self.least_distinction(id).min(f64::MAX / 2.0),
            Victim::Crowded => {
                let s = self.error_scale(crate::ErrorScale::EmptyRule);
                let poor = if s > 0.0 {
                    1.0 + r.est.e2().sqrt() / s
                } else {
                    1.0
                };
                f64::from(self.store.counts()[usize::from(r.mask)]) * poor
            }
        }
    }

    /// The lowest Welch statistic |q − q_g| / sqrt(e²/n + e_g²/n_g) of the rule in slot `id` against its existing
    /// generalizations (same action, proper sub-view); a statistic with fewer than 2 samples on either side is 2.
    fn least_distinction(&self, id: u32) -> f64 {
        const UNTESTED: f64 = 2.0;
        let r = &self.store.rules()[id as usize];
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
