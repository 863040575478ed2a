//! Generation of new views (section 2), with the optional need test.

use rand::Rng;

use super::winners::dispersion_upper;
use super::{Learner, index, uniform01};
use crate::store::NONE;

impl Learner {
    /// Need-driven generation ([`crate::Need`]: factor k, floor c): whether the most precise competing rule of the
    /// executed action `a` (the lowest upper confidence bound of the dispersion, the deterministic counterpart of
    /// equation 1; before the update) mispredicted `target`: |target − q_p| > k · sqrt(e²_p) + c.
    /// Always true when the option is off or when no rule of the action competes yet.
    pub(super) fn need(&self, a: u16, target: f64) -> bool {
        let Some((k, floor)) = self.config.p.need else {
            return true;
        };
        let min = self.config.p.min_samples_winner;
        let (hot, rules) = (&self.store.hot, &self.store.rules);
        let mut best = NONE;
        let mut best_s = f64::INFINITY;
        for &id in &self.cache.active {
            let r = &hot[id as usize];
            if r.action != a || r.n < min {
                continue;
            }
            let s = dispersion_upper(&rules[id as usize].est);
            if s < best_s {
                best_s = s;
                best = id;
            }
        }
        if best == NONE {
            return true;
        }
        let e = &rules[best as usize].est;
        (target - e.q()).abs() > k * e.e2().sqrt() + floor
    }

    /// Generation: combine two used rules of the situation with packed key `key` and action `a`.
    pub(super) fn generate<R: Rng + ?Sized>(&mut self, key: u64, a: u16, rng: &mut R) {
        self.refresh_active(key);
        let min = self.config.p.generation_min_samples;
        let mut used = std::mem::take(&mut self.scratch.gen_used);
        used.clear();
        // Detector masks of the used rules: the union of two used views already exists iff its mask is here.
        let mut present = [0u64; 4];
        for &id in &self.cache.active {
            let r = &self.store.hot[id as usize];
            if r.action == a {
                if r.n < min {
                    self.scratch.gen_used = used;
                    return;
                }
                used.push(id);
                present[usize::from(r.mask >> 6)] |= 1u64 << (r.mask & 63);
            }
        }
        let mut masks = std::mem::take(&mut self.scratch.gen_masks);
        masks.clear();
        let hot = &self.store.hot;
        for (i, &id1) in used.iter().enumerate() {
            let m1 = hot[id1 as usize].mask;
            for &id2 in &used[i + 1..] {
                let m2 = hot[id2 as usize].mask;
                let m = m1 | m2;
                if m == m1
                    || m == m2
                    || present[usize::from(m >> 6)] & (1u64 << (m & 63)) != 0
                    || !self.problem.combinable(m)
                    || masks.contains(&m)
                {
                    continue;
                }
                masks.push(m);
            }
        }
        self.scratch.gen_used = used;
        if !masks.is_empty() {
            let m = masks[if masks.len() > 1 {
                index(rng, masks.len())
            } else {
                0
            }];
            let p = self.gen_p[usize::from(m)];
            if p < 1.0 && uniform01(rng) >= p {
                self.counters.generation_refused += 1;
            } else {
                self.create_view(m, key & self.problem.key_bits(m), a);
            }
        }
        self.scratch.gen_masks = masks;
    }

    pub(super) fn create_view(&mut self, mask: u16, vkey: u64, a: u16) {
        let na = self.problem.num_actions() as u16;
        // With `materialize_on_use` the other actions' rules are created at their first use (`materialize`).
        let actions = if self.config.p.generate_all_actions && !self.config.p.materialize_on_use {
            0..na
        } else {
            a..a + 1
        };
        let missing = actions
            .clone()
            .filter(|&b| self.store.find(mask, vkey, b) == NONE)
            .count();
        if let Some(cap) = self.config.p.max_rules
            && self.store.total() + missing > cap
        {
            self.counters.generation_capped += 1;
            return;
        }
        for b in actions {
            if self.store.find(mask, vkey, b) == NONE {
                self.store.insert(mask, vkey, b, self.step);
            }
        }
        self.cache.epoch += 1;
        self.counters.generation_events += 1;
        self.counters.rules_generated += missing as u64;
    }
}
