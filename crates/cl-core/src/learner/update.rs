//! Learning: the target of equation 3, the update of equation 4 with habituation, and the storing of a generated
//! view's rules at their first use.

use cl_stats::Estimate;
use rand::Rng;

use super::specific::winner_q;
use super::winners::{ActionWinner, Draws, choose, classify, dispersion_upper, heads_classified};
use super::{Learner, RuleUpdate};
use crate::config::{CapacitySize, EliminationParams};
use crate::store::MaskSet;
use crate::{LearnError, Situation, TargetWinner};

impl Learner {
    /// Learning mode: learns from executing `action` in `situation`, receiving `reward` and reaching `next`.
    ///
    /// 1. The target q = r + γ · max over actions of the q of the next situation's winners (equation 3);
    ///    actions whose winners have no sample are left out of the max, and without any, q = r.
    /// 2. Every used rule (active in `situation`, with `action`) moves towards the target with
    ///    α = 1/(1 + n) (equation 4); with habituation, each sample weighs 1/h and α = w / (W + w).
    /// 3. Elimination: each updated rule of order ≥ 2 whose test is due is compared with its existing
    ///    generalizations (same action); if similar to one of them, it is removed.
    /// 4. Generation: when every used rule has `generation.min_samples`, a new view is made by combining two used
    ///    rules and created with its combination's probability.
    ///
    /// 5. With [`LearnerConfig::replay`](crate::LearnerConfig::replay): the transition is stored in the replay buffer
    ///    and `replay.per_step` transitions drawn from it move the q of their used rules (not n, not e²).
    ///
    /// With `target.steps` = n > 1 the transition waits, and steps 1–4 apply to the transition of n − 1 calls ago
    /// with its n-step target (`docs/algorithm.md`); with `target.watkins` an exploratory `action` first cuts the
    /// waiting transitions' returns.
    /// The active rules found by the last [`Learner::select`] are reused when `situation` is the same one.
    ///
    /// # Errors
    ///
    /// [`LearnError::Action`], [`LearnError::NonFiniteReward`], [`LearnError::ForeignSituation`], or
    /// [`LearnError::Overflow`] when a finite but huge reward overflows the statistics.
    /// On error the learner is unchanged: every check comes before the first change to the rule set.
    /// Only the target's own draws (with [`TargetWinner::Sampled`]) may have advanced the generator.
    ///
    /// # References
    ///
    /// Agostini & Celaya (2005), equations 3 and 4, and section 2 (habituation, generation, elimination).
    pub fn learn<R: Rng + ?Sized>(
        &mut self,
        situation: &Situation,
        action: usize,
        reward: f64,
        next: &Situation,
        rng: &mut R,
    ) -> Result<(), LearnError> {
        self.step(situation, action, reward, Some(next), rng)
    }

    /// Learning mode, at the end of an episode: as [`Learner::learn`] for a transition into a terminal state, whose
    /// value is 0, so the target is the reward alone (equation 3 without its second term).
    ///
    /// # Errors
    ///
    /// As [`Learner::learn`]; on error the learner is unchanged.
    ///
    /// # Examples
    ///
    /// ```
    /// use cl_core::{Detector, Learner, LearnerConfig, Problem};
    /// use rand::SeedableRng;
    /// use rand::rngs::Xoshiro256PlusPlus;
    ///
    /// let problem = Problem::new(vec![Detector::uniform("x", 2, 0.0, 1.0)?], vec!["stop".into()], &[])?;
    /// let mut learner = Learner::new(problem, LearnerConfig::recommended().check()?);
    /// let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    /// let s = learner.problem().situation(&[0.2])?;
    /// learner.learn_terminal(&s, 0, 1.0, &mut rng)?;
    /// assert!(learner.rules().all(|r| r.estimate.n() == 0 || r.estimate.q() == 1.0));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn learn_terminal<R: Rng + ?Sized>(
        &mut self,
        situation: &Situation,
        action: usize,
        reward: f64,
        rng: &mut R,
    ) -> Result<(), LearnError> {
        self.step(situation, action, reward, None, rng)
    }

    /// One learning step; `next` is `None` at a terminal transition.
    fn step<R: Rng + ?Sized>(
        &mut self,
        situation: &Situation,
        action: usize,
        reward: f64,
        next: Option<&Situation>,
        rng: &mut R,
    ) -> Result<(), LearnError> {
        let (key, next_key) = self.checked_keys(situation, action, reward, next)?;
        let a = action as u16;
        if let Some(mut pending) = self.nstep.take() {
            let learned = self.step_n(&mut pending, key, a, reward, next_key, rng);
            self.nstep = Some(pending);
            if !learned? {
                self.tick();
            }
        } else {
            let target = self.one_step_target(reward, next_key, rng);
            if !target.is_finite() {
                return Err(LearnError::Overflow { reward, target });
            }
            self.learn_at(key, a, reward, target, next_key, true, rng)?;
        }
        if let Some(mut replayer) = self.replay.take() {
            self.remember_and_replay(&mut replayer, key, a, reward, next_key, rng);
            self.replay = Some(replayer);
        }
        if let Some(c) = self.config.params.budget.capacity() {
            match c.size {
                CapacitySize::Fixed => {}
                CapacitySize::Scheduled(_) => self.shrink(next_key.unwrap_or(key)),
                CapacitySize::Consolidated(_) => {
                    self.record_or_consolidate(key, next_key.unwrap_or(key))
                }
            }
        }
        Ok(())
    }

    /// Equation 3 for a transition with `reward` into `next_key` (`None`: terminal, the target is the reward).
    pub(super) fn one_step_target<R: Rng + ?Sized>(
        &mut self,
        reward: f64,
        next_key: Option<u64>,
        rng: &mut R,
    ) -> f64 {
        match next_key {
            Some(next_key) => self.target(reward, next_key, rng),
            None => {
                // No target classification to hand over to the next `select`.
                self.cache.classified = false;
                reward
            }
        }
    }

    /// Advances the learning clock and the step counter by one.
    pub(super) fn tick(&mut self) {
        self.counters.steps += 1;
        self.step = self.step.saturating_add(1);
    }

    /// Equation 4 towards `target` on the rules used by action `a` in the situation `key`, then elimination,
    /// generation and pruning; `tick` advances the learning clock after the update. When `handoff` names the
    /// situation whose winners the last [`Learner::target`] classified and the rule set did not change, its active
    /// rules are kept for the next [`Learner::select`].
    ///
    /// # Errors
    ///
    /// [`LearnError::Overflow`] (`reward` is the transition's, for the message); the learner is then unchanged.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn learn_at<R: Rng + ?Sized>(
        &mut self,
        key: u64,
        a: u16,
        reward: f64,
        target: f64,
        handoff: Option<u64>,
        tick: bool,
        rng: &mut R,
    ) -> Result<(), LearnError> {
        self.refresh_active(key);
        let need = self.need(a, target);
        let materialize = self.config.params.generation.new_views.stores_at_use(need);

        // Equation 4 on every used rule, computed before any change so that an overflow leaves the learner unchanged.
        let mut updates = std::mem::take(&mut self.scratch.updates);
        updates.clear();
        let mut overflow = false;
        self.each_used(a, |id| match self.updated(id, target) {
            Some(update) => {
                updates.push(update);
                true
            }
            None => {
                overflow = true;
                false
            }
        });
        if overflow {
            self.scratch.updates = updates;
            return Err(LearnError::Overflow { reward, target });
        }
        if self.config.params.budget.share() {
            self.count_wins(a);
        }
        // Whether `updates` holds every used rule: a rule stored below has no sample, so its first update (α = 1)
        // takes the finite target and does not fail.
        let mut all_used = true;
        if materialize || self.config.params.budget.min_victim_order() < 2 {
            let created = self.materialize(a, materialize, &updates);
            for &id in &created {
                match self.updated(id, target) {
                    Some(update) => updates.push(update),
                    None => all_used = false,
                }
            }
            self.scratch.gen_used = created;
        }
        let crossed = self.apply(&updates);
        self.counters.updates += updates.len() as u64;
        if tick {
            self.tick();
        }

        let epoch = self.cache.epoch;
        if self.config.params.elimination != EliminationParams::Off {
            self.eliminate_updated(&updates);
        }
        // Generation's used rules are the rules just updated, unless elimination removed one (an eviction by
        // `materialize` removes no rule active here): handed over in canonical order, which for the rules of one
        // action, one per view, is by mask.
        let used_known = all_used && self.cache.epoch == epoch;
        if need && used_known {
            let mut used = std::mem::take(&mut self.scratch.gen_used);
            used.clear();
            used.extend(updates.iter().map(|u| u.id));
            // The used rules come by mask already; only the rules `materialize` appended after them can break the
            // order (each view has one rule of `a`, so the masks differ and the sorted order is unique).
            let hot = self.store.hot();
            if !used.is_sorted_by_key(|&id| hot[id as usize].mask) {
                used.sort_unstable_by_key(|&id| hot[id as usize].mask);
            }
            self.scratch.gen_used = used;
        }
        self.scratch.updates = updates;
        if need {
            self.generate(key, a, target, used_known, rng);
        }
        if let Some(pruning) = self.config.params.pruning
            && self.step.is_multiple_of((pruning.age / 8).max(1))
        {
            self.prune(pruning.min_samples, pruning.age);
        }
        // The next situation's active rules are still valid if the rule set did not change: the next `select` reuses them.
        if let Some(next_key) = handoff
            && self.cache.next_key == Some(next_key)
            && self.cache.next_epoch == self.cache.epoch
        {
            std::mem::swap(&mut self.cache.active, &mut self.cache.next_active);
            std::mem::swap(&mut self.cache.heads, &mut self.cache.next_heads);
            self.cache.listed = self.cache.next_listed;
            self.cache.views = self.cache.next_views;
            self.cache.key = Some(next_key);
            self.cache.key_epoch = self.cache.epoch;
            // The target classified these rules; an update that crossed a threshold may have changed which compete.
            self.cache.classified = !crossed;
        }
        Ok(())
    }

    /// Calls `f` with each used rule of action `a` in the cached situation (its active rules with that action, one
    /// per view, in canonical order) while `f` returns true: from the list of active rules when it is listed,
    /// otherwise each view's list walked from its first rule up to `a` (it is sorted by action).
    #[inline]
    fn each_used(&self, a: u16, mut f: impl FnMut(u32) -> bool) {
        let hot = self.store.hot();
        if self.cache.listed {
            for &id in &self.cache.active {
                if hot[id as usize].action == a && !f(id) {
                    return;
                }
            }
        } else {
            // An order-1 view holds a rule for every action, stored together in action order when the learner was
            // made: its rule with `a` is looked for at its place first ([`Store::in_view`]) instead of following
            // the list up to it, one dependent read per rule before it.
            let key = self.cache.key.unwrap_or(0);
            for &(m, head) in &self.cache.heads {
                let id = if crate::store::order(m) == 1 {
                    self.store
                        .in_view(head, m, key & self.problem.key_bits(m), a)
                } else {
                    self.store.in_list(head, a)
                };
                if id != crate::store::NONE && !f(id) {
                    return;
                }
            }
        }
    }

    /// The checks of [`Learner::learn`] on its arguments: the packed keys of `situation` and `next`.
    fn checked_keys(
        &self,
        situation: &Situation,
        action: usize,
        reward: f64,
        next: Option<&Situation>,
    ) -> Result<(u64, Option<u64>), LearnError> {
        let na = self.problem.num_actions();
        if action >= na {
            return Err(LearnError::Action {
                action,
                actions: na,
            });
        }
        if !reward.is_finite() {
            return Err(LearnError::NonFiniteReward(reward));
        }
        let key = self.problem.key_checked(situation, "situation")?;
        let next_key = match next {
            Some(next) => Some(self.problem.key_checked(next, "next")?),
            None => None,
        };
        Ok((key, next_key))
    }

    /// Stores the computed updates (equation 4) and stamps the rules' last use; whether a rule's sample count reached
    /// the competition threshold (which invalidates the cached classification).
    fn apply(&mut self, updates: &[RuleUpdate]) -> bool {
        let step = self.step;
        let min = self.config.params.selection.min_samples;
        let mut crossed = false;
        for u in updates {
            crossed |= u.estimate.n() == min;
            self.store.set_estimate(u.id, u.estimate);
            self.store
                .set_habituation(u.id, u.habituation, u.weight, step);
        }
        crossed
    }

    /// Creates the rule for action `a` of every active generated view (order ≥ 2) that lacks one (with `views`),
    /// and, under `capacity.evict_order1`, of every order-1 view of the situation that lacks one (an evicted
    /// order-1 rule is stored again at its action's next use).
    ///
    /// `used` are the updates of the used rules (the active rules with action `a`), one per view that has one.
    /// Returns the ids of the rules created (the scratch buffer of generation, to be handed back).
    pub(super) fn materialize(&mut self, a: u16, views: bool, used: &[RuleUpdate]) -> Vec<u32> {
        let mut created = std::mem::take(&mut self.scratch.gen_used);
        created.clear();
        let situation = self.cache.key.unwrap_or(0);
        if self.config.params.budget.min_victim_order() < 2 {
            for d in 0..self.problem.detectors().len() {
                let mask = 1u16 << d;
                let vkey = situation & self.problem.key_bits(mask);
                if self.store.find(mask, vkey, a) != crate::store::NONE
                    || !self.room_for(1, situation)
                {
                    continue;
                }
                created.push(self.insert_rule(mask, vkey, a));
                self.counters.rules_materialized += 1;
            }
        }
        if views {
            // The active views of order ≥ 2 without a rule for `a`: those of the situation less those of its used
            // rules (`used`, one rule per view), created in ascending mask order as the active list has them.
            let mut with_a = MaskSet::default();
            for u in used {
                with_a.insert(self.store.hot()[u.id as usize].mask);
            }
            for mask in self.cache.views.difference(with_a) {
                if crate::store::order(mask) < 2 || !self.room_for(1, situation) {
                    continue;
                }
                let vkey = situation & self.problem.key_bits(mask);
                created.push(self.insert_rule(mask, vkey, a));
                self.counters.rules_materialized += 1;
            }
        }
        // `insert_rule` kept the active list whole; an eviction to make room (`room_for`) invalidated it.
        if !created.is_empty() {
            self.refresh_active(situation);
        }
        created
    }

    /// Equation 4 on the rule in slot `id` towards `target`, not yet stored; `None` when the statistics overflow.
    ///
    /// Habituation: the sample weighs w = 1/h; α = w / (W + w) keeps q a weighted mean of the targets
    /// (α = 1/(1 + n) of equation 4 when every weight is 1).
    pub(super) fn updated(&self, id: u32, target: f64) -> Option<RuleUpdate> {
        let r = &self.store.rules()[id as usize];
        let mut est = r.est;
        let (alpha, habit, weight) = if let Some(tau) = self.config.params.habituation_time {
            let h = habituation_level(r.habit, self.step.wrapping_sub(r.last_used), tau);
            let w = 1.0 / h;
            let total = f64::from(r.weight) + w;
            (w / total, h as f32, total as f32)
        } else {
            (est.alpha(), 0.0, 0.0)
        };
        let alpha = if est.n() == 0 {
            1.0
        } else {
            self.scheduled_rate(alpha).clamp(f64::MIN_POSITIVE, 1.0)
        };
        est.update_with_rate(target, alpha).ok()?;
        Some(RuleUpdate {
            id,
            estimate: est,
            habituation: habit,
            weight,
        })
    }

    /// Equation 3: r + γ · max over actions of the next situation's winners' q.
    ///
    /// Leaves the next situation's active rules and their classification in the cache for the next `select`.
    pub(super) fn target<R: Rng + ?Sized>(
        &mut self,
        reward: f64,
        next_key: u64,
        rng: &mut R,
    ) -> f64 {
        let mut next_active = std::mem::take(&mut self.cache.next_active);
        let mut next_heads = std::mem::take(&mut self.cache.next_heads);
        let mut cands = std::mem::take(&mut self.scratch.cands);
        self.store
            .heads(next_key, self.problem.key_bits_all(), &mut next_heads);
        let (plan, listed) = heads_classified(
            &self.store,
            &next_heads,
            &self.config.params.selection,
            self.all_detectors,
            &mut next_active,
            &mut cands,
            &mut self.scratch.comp,
        );
        self.cache.next_active = next_active;
        self.cache.next_views = MaskSet::of_heads(&next_heads);
        self.cache.next_heads = next_heads;
        self.cache.next_listed = listed;
        self.cache.next_key = Some(next_key);
        self.cache.next_epoch = self.cache.epoch;
        self.cache.classified = false;
        self.cache.class_rules.clear();
        self.cache.class_rules.extend(cands.iter().map(|c| c.rule));
        self.cache.class_plan = plan;
        let best = self.best_classified_value(&mut cands, plan, rng);
        self.scratch.cands = cands;
        self.discounted(reward, best)
    }

    /// r + γ · `best`, or r when no winner has a sample (`best` = −∞).
    #[inline]
    pub(super) fn discounted(&self, reward: f64, best: f64) -> f64 {
        if best == f64::NEG_INFINITY {
            reward
        } else {
            reward + self.config.params.target.gamma * best
        }
    }

    /// The max over actions of the q of each action's winner among `active` (the rules of one situation), −∞ when
    /// no winner has a sample.
    pub(super) fn best_winner_value<R: Rng + ?Sized>(
        &mut self,
        active: &[u32],
        rng: &mut R,
    ) -> f64 {
        let mut cands = std::mem::take(&mut self.scratch.cands);
        let plan = classify(
            &self.store,
            active,
            &self.config.params.selection,
            self.all_detectors,
            &mut cands,
            &mut self.scratch.comp,
        );
        let best = self.best_classified_value(&mut cands, plan, rng);
        self.scratch.cands = cands;
        best
    }

    /// The max over actions of the q of each action's winner, from the classification `cands` and `plan` (with
    /// the competitors in the scratch list): the target's draws of equation 1 or their deterministic counterpart
    /// (`target.winner`), then the values; −∞ when no winner has a sample.
    fn best_classified_value<R: Rng + ?Sized>(
        &self,
        cands: &mut [ActionWinner],
        plan: Draws,
        rng: &mut R,
    ) -> f64 {
        let (store, selection, comp) = (
            &self.store,
            &self.config.params.selection,
            &self.scratch.comp,
        );
        match self.config.params.target.winner {
            TargetWinner::Sampled => choose(
                store,
                selection,
                self.all_detectors,
                cands,
                comp,
                plan,
                &mut |e: &Estimate| e.sample_dispersion_squared(rng).unwrap_or(0.0),
            ),
            TargetWinner::Deterministic => choose(
                store,
                selection,
                self.all_detectors,
                cands,
                comp,
                plan,
                &mut dispersion_upper,
            ),
        }
        let rules = self.store.rules();
        let mut best = f64::NEG_INFINITY;
        for c in cands.iter() {
            best = best.max(winner_q(rules, c.rule, c.fallback, c.fallback_n));
        }
        best
    }
}

/// The habituation level after a use Δ steps after the previous one: h ← h · exp(−Δ/τ) + 1.
#[inline]
pub(super) fn habituation_level(h: f32, delta: u32, tau: f64) -> f64 {
    f64::from(h) * (-f64::from(delta) / tau).exp() + 1.0
}
