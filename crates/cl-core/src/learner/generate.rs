//! Generation of new views (section 2), with the optional need test, the error trigger and the parents' bias.

use rand::Rng;

use super::trigger::parent_weight;
use super::winners::dispersion_upper;
use super::{Learner, index, uniform01};
use crate::config::{NewViews, Trigger};
use crate::store::NONE;

impl Learner {
    /// Whether this step generates: the need test ([`crate::Need`]: factor k, floor c; the most precise competing
    /// rule p of the executed action `a` missed `target` by |target − q_p| > k · sqrt(e²_p) + c) or the error
    /// trigger ([`crate::ErrorTrigger`]: |target − q_p| > k · scale). p is the competing rule with the lowest upper
    /// confidence bound of the dispersion (the deterministic counterpart of equation 1), before the update.
    /// Always true when both are off or when no rule of the action competes yet.
    /// Records the step in the empty rule and the mean error when an option reads them.
    pub(super) fn need(&mut self, a: u16, target: f64) -> bool {
        let trigger = self.config.params.generation.trigger;
        let tracks_errors = self.errors.is_some();
        if trigger == Trigger::Always && !tracks_errors {
            return true;
        }
        self.list_active();
        let best = self.most_precise(a);
        let error =
            (best != NONE).then(|| (target - self.store.rules()[best as usize].est.q()).abs());
        let fires = match (error, trigger) {
            (None, _) | (Some(_), Trigger::Always) => true,
            (Some(err), Trigger::Error(t)) => err > t.factor * self.error_scale(t.scale),
            (Some(err), Trigger::Need(n)) => {
                err > n.factor * self.store.rules()[best as usize].est.e2().sqrt() + n.floor
            }
        };
        if let Some(track) = self.errors.as_mut() {
            track.record(target, error);
        }
        fires
    }

    /// The competing rule of action `a` in the current situation with the lowest upper confidence bound of the
    /// dispersion, or [`NONE`].
    fn most_precise(&self, a: u16) -> u32 {
        let min = self.config.params.selection.min_samples;
        let (hot, rules) = (self.store.hot(), self.store.rules());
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
        best
    }

    /// Generation: combine two used rules of the situation with packed key `key` and action `a` (whose target was
    /// `target`); with the error trigger, up to its `views` distinct combinations.
    /// With `used_known`, the scratch list `gen_used` holds the used rules in canonical order.
    pub(super) fn generate<R: Rng + ?Sized>(
        &mut self,
        key: u64,
        a: u16,
        target: f64,
        used_known: bool,
        rng: &mut R,
    ) {
        self.refresh_active(key);
        if !self.candidate_masks(a, target, used_known) {
            return;
        }
        let mut masks = std::mem::take(&mut self.scratch.gen_masks);
        let mut weights = std::mem::take(&mut self.scratch.gen_weights);
        let views = match self.config.params.generation.trigger {
            Trigger::Error(t) => t.views,
            Trigger::Always | Trigger::Need(_) => 1,
        };
        for _ in 0..views {
            if masks.is_empty() {
                break;
            }
            let i = if !weights.is_empty() {
                weighted_index(&weights, uniform01(rng))
            } else if masks.len() > 1 {
                index(rng, masks.len())
            } else {
                0
            };
            let m = masks.swap_remove(i);
            if !weights.is_empty() {
                weights.swap_remove(i);
            }
            let p = self.generation_probabilities[usize::from(m)];
            if p < 1.0 && uniform01(rng) >= p {
                self.counters.generation_refused += 1;
            } else {
                self.create_view(m, key & self.problem.key_bits(m), a);
            }
        }
        self.scratch.gen_masks = masks;
        self.scratch.gen_weights = weights;
    }

    /// Fills the scratch list of candidate masks (the new unions of two used rules' views of action `a`) and, with
    /// [`crate::Parents::Closer`], their weights (each mask's best pair); false when some used rule has fewer than
    /// `generation.min_samples` samples (no generation). The used rules are the active rules with action `a`, or
    /// with `used_known` those already in the scratch list `gen_used` (in canonical order).
    fn candidate_masks(&mut self, a: u16, target: f64, used_known: bool) -> bool {
        let min = self.config.params.generation.min_samples;
        let mut used = std::mem::take(&mut self.scratch.gen_used);
        if !used_known {
            self.list_active();
            used.clear();
            used.extend(
                self.cache
                    .active
                    .iter()
                    .filter(|&&id| self.store.hot()[id as usize].action == a),
            );
        }
        // Detector masks of the used rules: the union of two used views already exists iff its mask is here.
        let mut present = [0u64; 4];
        for &id in &used {
            let r = &self.store.hot()[id as usize];
            if r.n < min {
                self.scratch.gen_used = used;
                return false;
            }
            present[usize::from(r.mask >> 6)] |= 1u64 << (r.mask & 63);
        }
        let scale = self
            .config
            .params
            .generation
            .parents
            .map(|s| self.error_scale(s));
        let weight = |id: u32| {
            scale.map_or(1.0, |s| {
                parent_weight((target - self.store.rules()[id as usize].est.q()).abs(), s)
            })
        };
        let mut masks = std::mem::take(&mut self.scratch.gen_masks);
        let mut weights = std::mem::take(&mut self.scratch.gen_weights);
        masks.clear();
        weights.clear();
        let hot = self.store.hot();
        // The masks listed so far (a second union with the same mask only raises its weight).
        let mut listed = [0u64; 4];
        for (i, &id1) in used.iter().enumerate() {
            let m1 = hot[id1 as usize].mask;
            for &id2 in &used[i + 1..] {
                let m = m1 | hot[id2 as usize].mask;
                let (word, bit) = (usize::from(m >> 6), 1u64 << (m & 63));
                // A union equal to one of its two views is that view, whose mask is present.
                if present[word] & bit != 0 || !self.problem.combinable(m) {
                    continue;
                }
                if listed[word] & bit != 0 {
                    if scale.is_some() {
                        let w = weight(id1) * weight(id2);
                        if let Some(j) = masks.iter().position(|&x| x == m) {
                            weights[j] = weights[j].max(w);
                        }
                    }
                    continue;
                }
                listed[word] |= bit;
                masks.push(m);
                if scale.is_some() {
                    weights.push(weight(id1) * weight(id2));
                }
            }
        }
        self.scratch.gen_used = used;
        self.scratch.gen_masks = masks;
        self.scratch.gen_weights = weights;
        true
    }

    pub(super) fn create_view(&mut self, mask: u16, vkey: u64, a: u16) {
        let na = self.problem.num_actions() as u16;
        // Only with `AllActions` are the other actions' rules created with the view; on first use, at their first use
        // (`materialize`).
        let actions = if self.config.params.generation.new_views == NewViews::AllActions {
            0..na
        } else {
            a..a + 1
        };
        let missing = actions
            .clone()
            .filter(|&b| self.store.find(mask, vkey, b) == NONE)
            .count();
        let situation = self.cache.key.unwrap_or(vkey);
        if !self.room_for(missing, situation) {
            return;
        }
        for b in actions {
            if self.store.find(mask, vkey, b) == NONE {
                self.insert_rule(mask, vkey, b);
            }
        }
        self.counters.generation_events += 1;
        self.counters.rules_generated += missing as u64;
    }
}

/// The index i drawn with probability weights[i] / Σ weights from the uniform `u` in [0, 1) (the first index when
/// every weight is 0).
fn weighted_index(weights: &[f64], u: f64) -> usize {
    let total: f64 = weights.iter().sum();
    if total.is_nan() || total <= 0.0 {
        return 0;
    }
    let mut left = u * total;
    for (i, &w) in weights.iter().enumerate() {
        if left < w {
            return i;
        }
        left -= w;
    }
    weights.len() - 1
}

#[cfg(test)]
mod tests {
    use super::weighted_index;
    use crate::{Detector, ErrorScale, Learner, LearnerConfig, Parents, Problem};
    use cl_stats::Estimate;

    #[test]
    fn parents_closer_to_the_target_weigh_more() {
        // Three detectors of 2 features, 1 action: the three order-1 rules of a situation predict 0, 1 and 3.
        let p = Problem::new(
            ["x", "y", "z"]
                .iter()
                .map(|n| Detector::uniform(*n, 2, 0.0, 1.0).unwrap())
                .collect(),
            vec!["a".into()],
            &[],
        )
        .unwrap();
        let mut c = LearnerConfig::recommended();
        c.generation.parents = Parents::Closer {
            scale: ErrorScale::MeanError,
        };
        let mut l = Learner::new(p, c.check().unwrap());
        let s = l.problem.situation_from_features(&[0, 0, 0]).unwrap();
        let key = l.problem.key(&s).unwrap();
        for id in l.store.canonical_ids() {
            let r = l.store.rules()[id as usize];
            let q = match r.mask {
                0b001 => 0.0,
                0b010 => 1.0,
                _ => 3.0,
            };
            l.store
                .set_estimate(id, Estimate::from_parts(q, 0.1, 10).unwrap());
        }
        l.errors.as_mut().unwrap().record(0.0, Some(1.0));
        l.cache.epoch += 1;
        l.refresh_active(key);
        assert!(l.candidate_masks(0, 0.0, false));
        // Target 0, scale 1: w = 1, 1/2, 1/4 for the rules of x, y and z; a pair weighs the product.
        let mut got: Vec<(u16, f64)> = l
            .scratch
            .gen_masks
            .iter()
            .copied()
            .zip(l.scratch.gen_weights.iter().copied())
            .collect();
        got.sort_by_key(|&(m, _)| m);
        assert_eq!(got, vec![(0b011, 0.5), (0b101, 0.25), (0b110, 0.125)]);
        // Uniform parents: no weights.
        l.config = LearnerConfig::recommended().check().unwrap();
        assert!(l.candidate_masks(0, 0.0, false));
        assert!(l.scratch.gen_weights.is_empty());
        assert_eq!(l.scratch.gen_masks.len(), 3);
    }

    #[test]
    fn weighted_draws_follow_the_weights() {
        let w = [1.0, 0.0, 3.0];
        assert_eq!(weighted_index(&w, 0.0), 0);
        assert_eq!(weighted_index(&w, 0.2499), 0);
        assert_eq!(weighted_index(&w, 0.25), 2);
        assert_eq!(weighted_index(&w, 0.999_999), 2);
        assert_eq!(weighted_index(&[0.0, 0.0], 0.5), 0);
        // Frequencies on a fine grid of u match the weights.
        let hits = (0..4000)
            .filter(|k| weighted_index(&w, (*k as f64 + 0.5) / 4000.0) == 2)
            .count();
        assert_eq!(hits, 3000);
    }
}
