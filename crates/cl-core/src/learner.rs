//! The CL learner: action selection (equations 1–2), learning (equations 3–4), habituation,
//! rule generation and elimination.

use cl_stats::{Estimate, SimilarityTest};
use rand::Rng;

use crate::config::Params;
use crate::introspect::{Census, Condition, Counters, RuleInfo};
use crate::store::{NONE, Rule, Store, order};
use crate::{
    EliminationSchedule, LearnError, LearnerConfig, Problem, Situation, TargetWinner, ValidConfig,
    WinnerRule,
};

thread_local! {
    /// Scratch buffers of [`Learner::greedy`] (which takes `&self`): no allocation per call in the steady state.
    static SCRATCH: std::cell::RefCell<(Vec<u32>, Vec<Cand>, Vec<Comp>)> = const { std::cell::RefCell::new((Vec::new(), Vec::new(), Vec::new())) };
}

/// The per-action result of winner selection.
#[derive(Debug, Clone, Copy)]
struct Cand {
    /// The winner, or [`NONE`] when no active rule of the action has enough samples to compete.
    rule: u32,
    /// The highest order among the competing rules (most-specific winner).
    order: u32,
    /// Competing rules at that order (or all competing rules, dispersion winner).
    ties: u32,
    /// The lowest dispersion score seen in the tie-break pass.
    score: f64,
    /// The active rule of the action with the most samples (used when no rule competes).
    fallback: u32,
    fallback_n: u32,
    /// Detector masks of the competing rules ([`WinnerRule::Maximal`]), a 256-bit set.
    masks: [u64; 4],
    /// The first tied rules at the highest order ([`WinnerRule::MostSpecific`]).
    tied: [u32; TIED],
}

/// Tied rules remembered per action in the first pass of [`winners`]; more ties trigger a second pass.
const TIED: usize = 4;

impl Cand {
    #[inline]
    fn has_mask(&self, m: u16) -> bool {
        self.masks[usize::from(m >> 6)] & (1u64 << (m & 63)) != 0
    }

    /// Whether a competing rule's mask strictly includes `m` (masks within `full`).
    #[inline]
    fn has_superset(&self, m: u16, full: u16) -> bool {
        let mut s = m;
        loop {
            s = (s + 1) | m;
            if s > full {
                return false;
            }
            if self.has_mask(s) {
                return true;
            }
        }
    }
}

impl Cand {
    const EMPTY: Cand = Cand {
        rule: NONE,
        order: 0,
        ties: 0,
        score: f64::INFINITY,
        fallback: NONE,
        fallback_n: 0,
        masks: [0; 4],
        tied: [NONE; TIED],
    };
}

/// The CL (Categorization and Learning) learner of Agostini & Celaya (2005), section 2.
///
/// It owns a [`Problem`], a checked configuration ([`ValidConfig`]) and the rule set.
/// The caller owns the loop: [`Learner::select`] an action in a situation, execute it, then [`Learner::learn`]
/// from the reward and the next situation; [`Learner::greedy`] is the deterministic evaluation policy.
/// Randomness is injected: both learning-mode methods take the caller's generator, so the same seed gives the
/// same decisions and the same rule set in every process.
///
/// # Examples
///
/// ```
/// use cl_core::{Detector, Learner, LearnerConfig, Problem};
/// use rand::SeedableRng;
/// use rand::rngs::Xoshiro256PlusPlus;
///
/// let problem = Problem::new(
///     vec![Detector::uniform("x", 4, 0.0, 1.0)?],
///     vec!["stay".into(), "go".into()],
///     &[],
/// )?;
/// let mut learner = Learner::new(problem, LearnerConfig::recommended().check()?);
/// let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
/// let s = learner.problem().situation(&[0.3])?;
/// for _ in 0..200 {
///     let a = learner.select(&s, &mut rng);
///     let reward = if a == 1 { 1.0 } else { 0.0 };
///     learner.learn(&s, a, reward, &s, &mut rng)?;
/// }
/// assert_eq!(learner.greedy(&s), 1);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Learner {
    pub(crate) problem: Problem,
    pub(crate) config: ValidConfig,
    pub(crate) store: Store,
    /// Generation probability per detector mask.
    pub(crate) gen_p: Vec<f64>,
    pub(crate) counters: Counters,
    /// Learning steps so far (habituation clock), saturating.
    pub(crate) step: u32,
    /// Incremented whenever the rule set changes: invalidates the cached active rules.
    epoch: u64,
    cache_key: Option<u64>,
    cache_epoch: u64,
    active: Vec<u32>,
    next_active: Vec<u32>,
    cands: Vec<Cand>,
    comp: Vec<Comp>,
    /// Each action's first candidate and the plan of draws after [`classify`] in the last target (equation 3), for
    /// the next situation: `select` reuses them when `classified` (the same active rules, no threshold crossed since).
    class_rules: Vec<u32>,
    class_plan: Plan,
    classified: bool,
    updates: Vec<(u32, Estimate, f32, f32)>,
    removals: Vec<u32>,
    gen_masks: Vec<u16>,
    gen_used: Vec<u32>,
    /// The mask of all detectors.
    full: u16,
}

impl Learner {
    /// A learner with every order-1 rule (every feature of every detector × every action), statistics empty.
    pub fn new(problem: Problem, config: ValidConfig) -> Self {
        let mut l = Self::empty(problem, config);
        let actions = l.problem.num_actions() as u16;
        for i in 0..l.problem.detectors().len() {
            let mask = 1u16 << i;
            for j in 0..l.problem.detectors()[i].features() {
                let mut f = [0u16; crate::MAX_DETECTORS];
                f[i] = j;
                let key = l.problem.pack(mask, &f);
                for a in 0..actions {
                    l.store.insert(mask, key, a, 0);
                }
            }
        }
        l
    }

    /// A learner with no rule at all (persistence fills it).
    pub(crate) fn empty(problem: Problem, config: ValidConfig) -> Self {
        let subsets = problem.subsets();
        let actions = problem.num_actions();
        Learner {
            gen_p: vec![config.p.generation_probability; subsets],
            store: Store::new(subsets),
            problem,
            config,
            counters: Counters::default(),
            step: 0,
            epoch: 0,
            cache_key: None,
            cache_epoch: 0,
            active: Vec::with_capacity(64),
            next_active: Vec::with_capacity(64),
            cands: vec![Cand::EMPTY; actions],
            comp: Vec::with_capacity(64),
            class_rules: vec![NONE; actions],
            class_plan: Plan::None,
            classified: false,
            updates: Vec::with_capacity(16),
            removals: Vec::with_capacity(16),
            gen_masks: Vec::with_capacity(16),
            gen_used: Vec::with_capacity(16),
            full: (subsets - 1) as u16,
        }
    }

    /// The problem.
    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// The configuration, in sections.
    pub fn config(&self) -> &LearnerConfig {
        self.config.sections()
    }

    /// The checked configuration.
    pub fn valid_config(&self) -> &ValidConfig {
        &self.config
    }

    /// Learning mode: the action to execute in `situation` (equations 1 and 2, plus the configured exploration).
    ///
    /// With probability ε ([`Selection::exploration`](crate::Selection::exploration)) a uniformly random action.
    /// Otherwise, for every action, its winner among the active rules (by [`Selection::winner`](crate::Selection::winner), from rules
    /// with at least `selection.min_samples` samples), a mean drawn from the winner's posterior (equation 2), and the action with
    /// the highest draw.
    /// An action none of whose active rules has enough samples to compete counts as untried and is preferred
    /// (draw +∞), so every action gets its first samples; ties are broken uniformly at random.
    ///
    /// A situation from another problem cannot be refused here: its features are clamped into range.
    /// [`Learner::try_select`] refuses it, and [`Learner::learn`] always does.
    ///
    /// # References
    ///
    /// Agostini & Celaya (2005), equations 1 and 2.
    pub fn select<R: Rng + ?Sized>(&mut self, situation: &Situation, rng: &mut R) -> usize {
        let key = self
            .problem
            .key(situation)
            .unwrap_or_else(|| self.problem.key_lenient(situation));
        self.select_key(key, rng)
    }

    /// As [`Learner::select`], refusing a situation from another problem.
    ///
    /// # Errors
    ///
    /// [`LearnError::ForeignSituation`] when the situation was not made by this learner's problem.
    pub fn try_select<R: Rng + ?Sized>(
        &mut self,
        situation: &Situation,
        rng: &mut R,
    ) -> Result<usize, LearnError> {
        let key = self
            .problem
            .key(situation)
            .ok_or(LearnError::ForeignSituation { which: "situation" })?;
        Ok(self.select_key(key, rng))
    }

    fn select_key<R: Rng + ?Sized>(&mut self, key: u64, rng: &mut R) -> usize {
        self.counters.selections += 1;
        self.refresh_active(key);
        let na = self.problem.num_actions();
        let eps = self.config.p.exploration_epsilon;
        if eps > 0.0 && uniform01(rng) < eps {
            self.counters.explorations += 1;
            return index(rng, na);
        }
        let mut cands = std::mem::take(&mut self.cands);
        // The classification of the last target is that of these active rules unless a threshold was crossed.
        let plan = if self.classified {
            for (c, &rule) in cands.iter_mut().zip(&self.class_rules) {
                c.rule = rule;
                c.score = f64::INFINITY;
            }
            self.class_plan
        } else {
            classify(
                &self.store,
                &self.active,
                &self.config.p,
                self.full,
                &mut cands,
                &mut self.comp,
            )
        };
        choose(
            &self.store,
            &self.config.p,
            self.full,
            &mut cands,
            &self.comp,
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
                let e = &self.store.rules[c.rule as usize].est;
                e.sample_mean(rng).unwrap_or(e.q())
            };
            if mu > best_mu {
                best = a;
                best_mu = mu;
                tied = 1;
            } else if mu == best_mu {
                tied += 1;
                if index(rng, tied as usize) == 0 {
                    best = a;
                }
            }
        }
        self.cands = cands;
        best
    }

    /// Evaluation mode: the deterministic greedy action in `situation`.
    ///
    /// For every action, its winner by the deterministic counterpart of [`Selection::winner`](crate::Selection::winner) (the sampled
    /// dispersion replaced by its upper 95 % confidence bound, ties to the more general rule), valued
    /// q − k · sqrt(e²/n) with k = [`Evaluation::lower_bound`](crate::Evaluation::lower_bound); the highest value wins, ties to the lowest index.
    /// An action with no competing rule is valued by the q of its most-sampled active rule if that has a sample,
    /// and is never chosen otherwise (unless no action has any sample: then action 0).
    /// A situation from another problem has its features clamped into range.
    pub fn greedy(&self, situation: &Situation) -> usize {
        let key = self
            .problem
            .key(situation)
            .unwrap_or_else(|| self.problem.key_lenient(situation));
        SCRATCH.with(|cell| {
            let mut guard = cell.borrow_mut();
            let (active, cands, comp) = &mut *guard;
            cands.clear();
            cands.resize(self.problem.num_actions(), Cand::EMPTY);
            self.store.active(key, self.problem.key_bits_all(), active);
            winners(
                &self.store,
                active,
                &self.config.p,
                self.full,
                cands,
                comp,
                &mut dispersion_upper,
            );
            let k = self.config.p.greedy_lower_bound;
            let mut best = 0usize;
            let mut best_v = f64::NEG_INFINITY;
            for (a, c) in cands.iter().enumerate() {
                let v = self.value(c, k);
                if v > best_v {
                    best = a;
                    best_v = v;
                }
            }
            best
        })
    }

    /// An action's value from its winner: q − k · standard error, or the fallback's q; −∞ without any sample.
    #[inline]
    fn value(&self, c: &Cand, k: f64) -> f64 {
        if c.rule != NONE {
            let e = &self.store.rules[c.rule as usize].est;
            e.q() - k * e.standard_error()
        } else if c.fallback != NONE && c.fallback_n >= 1 {
            self.store.rules[c.fallback as usize].est.q()
        } else {
            f64::NEG_INFINITY
        }
    }

    fn refresh_active(&mut self, key: u64) {
        if self.cache_key == Some(key) && self.cache_epoch == self.epoch {
            return;
        }
        self.classified = false;
        let mut active = std::mem::take(&mut self.active);
        self.store
            .active(key, self.problem.key_bits_all(), &mut active);
        self.active = active;
        self.cache_key = Some(key);
        self.cache_epoch = self.epoch;
    }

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
        let key = self
            .problem
            .key(situation)
            .ok_or(LearnError::ForeignSituation { which: "situation" })?;
        let next_key = self
            .problem
            .key(next)
            .ok_or(LearnError::ForeignSituation { which: "next" })?;
        let target = self.target(reward, next_key, rng);
        if !target.is_finite() {
            return Err(LearnError::Overflow { reward, target });
        }
        let target_epoch = self.epoch;
        self.refresh_active(key);
        let a = action as u16;
        let need = self.need(a, target);
        let materialize = self.config.p.generate_all_actions
            && self.config.p.materialize_on_use
            && (need || !self.config.p.materialize_on_need);

        // Equation 4 on every used rule, computed before any change so that an overflow leaves the learner unchanged.
        let mut updates = std::mem::take(&mut self.updates);
        updates.clear();
        for &id in &self.active {
            if self.store.hot[id as usize].action != a {
                continue;
            }
            match self.updated(id, target) {
                Some((est, habit, weight)) => updates.push((id, est, habit, weight)),
                None => {
                    self.updates = updates;
                    return Err(LearnError::Overflow { reward, target });
                }
            }
        }
        if materialize {
            // A rule stored now has no sample: its first update (α = 1) takes the finite target and cannot fail.
            let created = self.materialize(a);
            for &id in &created {
                if let Some((est, habit, weight)) = self.updated(id, target) {
                    updates.push((id, est, habit, weight));
                }
            }
            self.gen_used = created;
        }
        let step = self.step;
        let min = self.config.p.min_samples_winner;
        let mut crossed = false;
        for &(id, est, habit, weight) in &updates {
            crossed |= est.n() == min;
            self.store.set_estimate(id, est);
            let r = &mut self.store.rules[id as usize];
            r.habit = habit;
            r.weight = weight;
            r.last_used = step;
        }
        self.counters.steps += 1;
        self.counters.updates += updates.len() as u64;
        self.step = self.step.saturating_add(1);

        if self.config.p.redundancy_test {
            self.eliminate_updated(&updates);
        }
        self.updates = updates;
        if need {
            self.generate(key, a, rng);
        }
        if let Some((min, age)) = self.config.p.pruning
            && self.step.is_multiple_of((age / 8).max(1))
        {
            self.prune(min, age);
        }
        // The next situation's active rules are still valid if the rule set did not change: the next `select` reuses them.
        if self.epoch == target_epoch {
            std::mem::swap(&mut self.active, &mut self.next_active);
            self.cache_key = Some(next_key);
            self.cache_epoch = self.epoch;
            // The target classified these rules; an update that crossed a threshold may have changed which compete.
            self.classified = !crossed;
        }
        Ok(())
    }

    /// Creates the rule for action `a` of every active generated view (order ≥ 2) that lacks one.
    ///
    /// The active list is sorted by (mask, action), so each view's rules are consecutive.
    /// Returns the ids of the rules created (the scratch buffer of generation, to be handed back).
    fn materialize(&mut self, a: u16) -> Vec<u32> {
        let mut created = std::mem::take(&mut self.gen_used);
        created.clear();
        let mut i = 0;
        while i < self.active.len() {
            let r = &self.store.rules[self.active[i] as usize];
            let (mask, vkey) = (r.mask, r.key);
            let mut has = false;
            while i < self.active.len() && self.store.rules[self.active[i] as usize].mask == mask {
                has |= self.store.rules[self.active[i] as usize].action == a;
                i += 1;
            }
            if has || crate::store::order(mask) < 2 {
                continue;
            }
            if let Some(cap) = self.config.p.max_rules
                && self.store.total() >= cap
            {
                self.counters.generation_capped += 1;
                continue;
            }
            created.push(self.store.insert(mask, vkey, a, self.step));
            self.counters.rules_materialized += 1;
        }
        if !created.is_empty() {
            self.epoch += 1;
            let key = self.cache_key.unwrap_or(0);
            self.cache_key = None;
            self.refresh_active(key);
        }
        created
    }

    /// Equation 4 on the rule in slot `id` towards `target`, not yet stored: its estimate, habituation level and
    /// total weight after the update; `None` when the statistics overflow.
    ///
    /// Habituation: the sample weighs w = 1/h; α = w / (W + w) keeps q a weighted mean of the targets
    /// (α = 1/(1 + n) of equation 4 when every weight is 1).
    fn updated(&self, id: u32, target: f64) -> Option<(Estimate, f32, f32)> {
        let r = &self.store.rules[id as usize];
        let mut est = r.est;
        let (alpha, habit, weight) = if let Some(tau) = self.config.p.habituation_time {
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
            alpha.clamp(f64::MIN_POSITIVE, 1.0)
        };
        est.update_with_rate(target, alpha).ok()?;
        Some((est, habit, weight))
    }

    /// Equation 3: r + γ · max over actions of the next situation's winners' q.
    fn target<R: Rng + ?Sized>(&mut self, reward: f64, next_key: u64, rng: &mut R) -> f64 {
        let mut next_active = std::mem::take(&mut self.next_active);
        self.store
            .active(next_key, self.problem.key_bits_all(), &mut next_active);
        let mut cands = std::mem::take(&mut self.cands);
        self.classified = false;
        let plan = classify(
            &self.store,
            &next_active,
            &self.config.p,
            self.full,
            &mut cands,
            &mut self.comp,
        );
        self.class_rules.clear();
        self.class_rules.extend(cands.iter().map(|c| c.rule));
        self.class_plan = plan;
        match self.config.p.target_winner {
            TargetWinner::Sampled => choose(
                &self.store,
                &self.config.p,
                self.full,
                &mut cands,
                &self.comp,
                plan,
                &mut |e: &Estimate| e.sample_dispersion_squared(rng).unwrap_or(0.0),
            ),
            TargetWinner::Deterministic => choose(
                &self.store,
                &self.config.p,
                self.full,
                &mut cands,
                &self.comp,
                plan,
                &mut dispersion_upper,
            ),
        }
        let mut best = f64::NEG_INFINITY;
        for c in &cands {
            best = best.max(self.value(c, 0.0));
        }
        self.cands = cands;
        self.next_active = next_active;
        if best == f64::NEG_INFINITY {
            reward
        } else {
            reward + self.config.p.gamma * best
        }
    }

    /// Whether the redundancy test of a rule with `n` samples is due.
    fn test_due(&self, n: u32) -> bool {
        let m = self.config.p.elimination_min_samples;
        match self.config.p.elimination_schedule {
            EliminationSchedule::EveryUpdate => n >= m,
            EliminationSchedule::Doubling => {
                n >= m && n.is_multiple_of(m) && (n / m).is_power_of_two()
            }
        }
    }

    /// Whether the rule in slot `id` is redundant with one of its existing generalizations (same action, proper
    /// sub-view), both with at least the test's `min_samples` samples, by the similarity test.
    fn redundant(&self, id: u32) -> bool {
        let r = &self.store.rules[id as usize];
        let m = self.config.p.elimination_min_samples;
        if r.order() < 2 || r.est.n() < m {
            return false;
        }
        let mut s = (r.mask - 1) & r.mask;
        while s != 0 {
            let g = self
                .store
                .find(s, r.key & self.problem.key_bits(s), r.action);
            if g != NONE {
                let ge = &self.store.rules[g as usize].est;
                if ge.n() >= m && self.similar(&r.est, ge) {
                    return true;
                }
            }
            s = (s - 1) & r.mask;
        }
        false
    }

    /// The similarity criterion of elimination: Welch's test, or equivalence within `elimination_tolerance`.
    fn similar(&self, a: &Estimate, b: &Estimate) -> bool {
        match self.config.p.elimination_tolerance {
            None => self.config.test.as_ref().is_some_and(|t| t.similar(a, b)),
            Some(delta) => equivalent(a, b, delta),
        }
    }

    /// Pruning: removes every rule of order ≥ 2 with fewer than `min` samples that has not been used for `age`
    /// steps (the decision is made for every rule on the set as it is, then the rules are removed).
    fn prune(&mut self, min: u32, age: u32) {
        let now = self.step;
        let mut removals = std::mem::take(&mut self.removals);
        removals.clear();
        for (id, r) in self.store.rules.iter().enumerate() {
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
            self.epoch += 1;
            self.counters.pruned += removals.len() as u64;
        }
        self.removals = removals;
    }

    fn eliminate_updated(&mut self, updates: &[(u32, Estimate, f32, f32)]) {
        let mut removals = std::mem::take(&mut self.removals);
        removals.clear();
        for &(id, est, _, _) in updates {
            let r = &self.store.rules[id as usize];
            if r.order() < 2 || !self.test_due(est.n()) {
                continue;
            }
            self.counters.elimination_tests += 1;
            if self.redundant(id) {
                if self.config.p.elimination {
                    removals.push(id);
                } else {
                    // `generation_feedback`: the verdict only lowers the combination's probability.
                    let mask = usize::from(r.mask);
                    let p =
                        self.gen_p[mask] * (1.0 - self.config.p.generation_probability_decrease);
                    self.gen_p[mask] = p.max(self.config.p.generation_probability_min);
                }
            } else {
                let mask = usize::from(r.mask);
                let inc = self.config.p.generation_probability_increase;
                self.gen_p[mask] += inc * (1.0 - self.gen_p[mask]);
            }
        }
        for &id in &removals {
            self.eliminate(id);
        }
        self.removals = removals;
    }

    fn eliminate(&mut self, id: u32) {
        let r = self.store.rules[id as usize];
        if r.mask == 0 {
            return; // already removed with a sibling
        }
        let mask = usize::from(r.mask);
        self.store.remove(id);
        if self.config.p.eliminate_untested_siblings {
            let min = self.config.p.elimination_min_samples;
            let mut s = self.store.head(r.mask, r.key);
            while s != NONE {
                let next = self.store.hot[s as usize].next;
                if self.store.rules[s as usize].est.n() < min {
                    self.store.remove(s);
                    self.counters.eliminations += 1;
                }
                s = next;
            }
        }
        self.epoch += 1;
        self.counters.eliminations += 1;
        let p = self.gen_p[mask] * (1.0 - self.config.p.generation_probability_decrease);
        self.gen_p[mask] = p.max(self.config.p.generation_probability_min);
    }

    /// Removes every rule redundant with one of its generalizations, deciding on the rule set as it is
    /// (one pass: removing a rule changes no other rule's statistics); returns the number removed.
    ///
    /// Learning runs the same test on each updated rule when it is due; this sweep applies it to the whole rule set,
    /// for example before saving. Afterwards no remaining pair of rules is redundant by the same test.
    ///
    /// With elimination off, the test is the paper's ([`crate::RedundancyTest::default`]).
    pub fn eliminate_redundant(&mut self) -> usize {
        if self.config.test.is_none() && self.config.p.elimination_tolerance.is_none() {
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

    /// Need-driven generation ([`crate::Need`]: factor k, floor c): whether the most precise competing rule of the
    /// executed action `a` (the lowest upper confidence bound of the dispersion, the deterministic counterpart of
    /// equation 1; before the update) mispredicted `target`: |target − q_p| > k · sqrt(e²_p) + c.
    /// Always true when the option is off or when no rule of the action competes yet.
    fn need(&self, a: u16, target: f64) -> bool {
        let Some((k, floor)) = self.config.p.need else {
            return true;
        };
        let min = self.config.p.min_samples_winner;
        let (hot, rules) = (&self.store.hot, &self.store.rules);
        let mut best = NONE;
        let mut best_s = f64::INFINITY;
        for &id in &self.active {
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
    fn generate<R: Rng + ?Sized>(&mut self, key: u64, a: u16, rng: &mut R) {
        self.refresh_active(key);
        let min = self.config.p.generation_min_samples;
        let mut used = std::mem::take(&mut self.gen_used);
        used.clear();
        // Detector masks of the used rules: the union of two used views already exists iff its mask is here.
        let mut present = [0u64; 4];
        for &id in &self.active {
            let r = &self.store.hot[id as usize];
            if r.action == a {
                if r.n < min {
                    self.gen_used = used;
                    return;
                }
                used.push(id);
                present[usize::from(r.mask >> 6)] |= 1u64 << (r.mask & 63);
            }
        }
        let mut masks = std::mem::take(&mut self.gen_masks);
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
        self.gen_used = used;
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
        self.gen_masks = masks;
    }

    fn create_view(&mut self, mask: u16, vkey: u64, a: u16) {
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
        self.epoch += 1;
        self.counters.generation_events += 1;
        self.counters.rules_generated += missing as u64;
    }

    /// The number of rules by detector combination and by order (the paper's Table 2).
    pub fn census(&self) -> Census {
        let mut c = Census {
            total: self.store.total(),
            ..Census::default()
        };
        for &m in &self.store.live {
            let n = self.store.counts[usize::from(m)] as usize;
            c.by_detectors.insert(self.problem.combination_name(m), n);
            *c.by_order.entry(m.count_ones()).or_insert(0) += n;
        }
        c
    }

    /// The total number of rules.
    pub fn rules_total(&self) -> usize {
        self.store.total()
    }

    /// The event counters.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// The rules with readable labels and statistics, in canonical order (order, detector combination, features,
    /// action), the same in every process and after save and load.
    pub fn rules(&self) -> impl Iterator<Item = RuleInfo<'_>> {
        // Each detector combination is named once, not once per rule.
        let mut names = vec![String::new(); self.problem.subsets()];
        for &m in &self.store.live {
            names[usize::from(m)] = self.problem.combination_name(m);
        }
        self.store.canonical_ids().into_iter().map(move |id| {
            let r = &self.store.rules[id as usize];
            self.rule_info(r, names[usize::from(r.mask)].clone())
        })
    }

    fn rule_info<'a>(&'a self, r: &Rule, detectors: String) -> RuleInfo<'a> {
        let dets = self.problem.detectors();
        let conditions = (0..dets.len())
            .filter(|&i| r.mask & (1 << i) != 0)
            .map(|i| {
                let feature = self.problem.feature_in_key(r.key, i);
                Condition {
                    detector: i,
                    detector_name: dets[i].name(),
                    feature,
                    label: dets[i].feature_label(feature),
                }
            })
            .collect();
        RuleInfo {
            conditions,
            detectors,
            order: r.order(),
            action: usize::from(r.action),
            action_label: &self.problem.actions()[usize::from(r.action)],
            estimate: r.est,
            habituation: f64::from(r.habit),
        }
    }

    /// The current probability of generating a rule over the detector combination `detectors` (bit mask,
    /// bit i = detector i); `None` for a combination that rules cannot have.
    pub fn generation_probability(&self, detectors: u16) -> Option<f64> {
        if self.problem.combinable(detectors) && detectors.count_ones() >= 2 {
            Some(self.gen_p[usize::from(detectors)])
        } else {
            None
        }
    }

    /// Bytes held by the rule store (slab, index and bookkeeping, by container capacity).
    pub fn memory_bytes(&self) -> usize {
        self.store.heap_bytes()
    }

    /// The number of learning steps taken (the habituation clock; saturates at `u32::MAX`).
    pub fn steps(&self) -> u32 {
        self.step
    }
}

/// Equivalence of two estimates within δ: |q_a − q_b| + z · sqrt(e_a²/n_a + e_b²/n_b) ≤ δ, z = 1.645
/// (the two one-sided tests of a TOST at 5 %, normal approximation). Fewer than 2 samples: never equivalent.
#[inline]
fn equivalent(a: &Estimate, b: &Estimate, delta: f64) -> bool {
    const Z: f64 = 1.644_853_626_951_472_2;
    if a.n() < 2 || b.n() < 2 {
        return false;
    }
    let se = (a.e2() / f64::from(a.n()) + b.e2() / f64::from(b.n())).sqrt();
    (a.q() - b.q()).abs() + Z * se <= delta
}

/// The habituation level after a use Δ steps after the previous one: h ← h · exp(−Δ/τ) + 1.
#[inline]
fn habituation_level(h: f32, delta: u32, tau: f64) -> f64 {
    f64::from(h) * (-f64::from(delta) / tau).exp() + 1.0
}

/// A competing rule, as collected by the first pass of [`winners`] for the passes that draw.
#[derive(Debug, Clone, Copy)]
struct Comp {
    id: u32,
    action: u16,
    mask: u16,
}

/// Fills `cands` (one per action) with each action's winner among `active`: [`classify`], then [`choose`].
///
/// `draw` gives a rule's dispersion: a draw of equation 1, or [`dispersion_upper`] (deterministic).
/// `comp` is scratch space (the competing rules in canonical order, so that the passes that draw do not walk
/// the non-competing rules again).
/// Rules compete from `selection.min_samples` samples;
/// among competitors, [`WinnerRule::Dispersion`] takes the lowest
/// dispersion, [`WinnerRule::MostSpecific`] the highest order with the lowest dispersion breaking ties,
/// [`WinnerRule::Maximal`] the rules whose view no other competing view includes, lowest dispersion among them.
/// A draw is made only where there is a choice; ties keep the earlier rule in canonical order (the more general).
#[allow(clippy::too_many_arguments)]
#[inline]
fn winners<D: FnMut(&Estimate) -> f64>(
    store: &Store,
    active: &[u32],
    config: &Params,
    full: u16,
    cands: &mut [Cand],
    comp: &mut Vec<Comp>,
    draw: &mut D,
) {
    let plan = classify(store, active, config, full, cands, comp);
    choose(store, config, full, cands, comp, plan, draw);
}

/// The draws that [`choose`] has to make after [`classify`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Plan {
    /// No action has a choice: every winner is known.
    None,
    /// Draw among the tied rules remembered per action ([`WinnerRule::MostSpecific`]), action by action.
    Tied,
    /// Draw for every competing rule of an action with a choice, in canonical order.
    Pass,
}

/// The part of [`winners`] that makes no draw: which rules compete (into `comp`, unless the draws are among the
/// remembered ties), and per action the first candidate, the number of candidates and what they are; all of this
/// depends on the rules' sample counts only through the threshold `selection.min_samples`.
/// Also each action's fallback (its most-sampled active rule), read only by the target and `greedy`.
#[inline]
fn classify(
    store: &Store,
    active: &[u32],
    config: &Params,
    full: u16,
    cands: &mut [Cand],
    comp: &mut Vec<Comp>,
) -> Plan {
    let hot = &store.hot[..];
    cands.fill(Cand::EMPTY);
    comp.clear();
    let min = config.min_samples_winner;
    let competes = |n: u32| n >= min;
    let specific = config.winner == WinnerRule::MostSpecific;
    let maximal = config.winner == WinnerRule::Maximal;
    let mut any_ties = false;
    if !specific && !maximal {
        // Lowest dispersion among all competitors: the first one wins unless a draw beats it.
        for &id in active {
            let r = &hot[id as usize];
            let c = &mut cands[usize::from(r.action)];
            if !competes(r.n) {
                continue;
            }
            if c.rule == NONE {
                c.rule = id;
            }
            c.ties += 1;
            comp.push(Comp {
                id,
                action: r.action,
                mask: r.mask,
            });
        }
        // The fallbacks only where there is no competitor (rare once every action has been tried).
        if cands.iter().any(|c| c.rule == NONE) {
            for &id in active {
                let r = &hot[id as usize];
                let c = &mut cands[usize::from(r.action)];
                if c.rule == NONE && (c.fallback == NONE || r.n > c.fallback_n) {
                    c.fallback = id;
                    c.fallback_n = r.n;
                }
            }
        }
        return Plan::Pass;
    }
    for &id in active {
        let r = &hot[id as usize];
        let c = &mut cands[usize::from(r.action)];
        if c.fallback == NONE || r.n > c.fallback_n {
            c.fallback = id;
            c.fallback_n = r.n;
        }
        if !competes(r.n) {
            continue;
        }
        if maximal {
            comp.push(Comp {
                id,
                action: r.action,
                mask: r.mask,
            });
            c.masks[usize::from(r.mask >> 6)] |= 1u64 << (r.mask & 63);
            continue;
        }
        let o = r.order();
        if c.rule == NONE || o > c.order {
            c.rule = id;
            c.order = o;
            c.ties = 1;
            c.tied[0] = id;
        } else if o == c.order {
            if (c.ties as usize) < TIED {
                c.tied[c.ties as usize] = id;
            }
            c.ties += 1;
            any_ties = true;
        }
    }
    if specific {
        if cands.iter().all(|c| c.ties as usize <= TIED) {
            // Every tie is remembered: draw among the tied rules only.
            return if any_ties { Plan::Tied } else { Plan::None };
        }
        // More ties than remembered: the draws walk the competing rules.
        for &id in active {
            let r = &hot[id as usize];
            if competes(r.n) {
                comp.push(Comp {
                    id,
                    action: r.action,
                    mask: r.mask,
                });
            }
        }
    }
    if maximal {
        for &Comp { id, action, mask } in comp.iter() {
            let c = &mut cands[usize::from(action)];
            if c.has_superset(mask, full) {
                continue;
            }
            if c.rule == NONE {
                c.rule = id;
            }
            c.ties += 1;
            any_ties |= c.ties > 1;
        }
    }
    if any_ties { Plan::Pass } else { Plan::None }
}

/// The part of [`winners`] that draws: the dispersion of every candidate of an action with a choice, lowest wins
/// (the first candidate on equal draws). `draw` may return any increasing function of the dispersion: the learner
/// draws its square (`Estimate::sample_dispersion_squared`, the same draw of equation 1 without square roots).
#[inline]
fn choose<D: FnMut(&Estimate) -> f64>(
    store: &Store,
    config: &Params,
    full: u16,
    cands: &mut [Cand],
    comp: &[Comp],
    plan: Plan,
    draw: &mut D,
) {
    let rules = &store.rules[..];
    match plan {
        Plan::None => {}
        Plan::Tied => {
            for c in cands.iter_mut().filter(|c| c.ties >= 2) {
                for &id in &c.tied[..c.ties as usize] {
                    let s = draw(&rules[id as usize].est);
                    if s < c.score {
                        c.score = s;
                        c.rule = id;
                    }
                }
            }
        }
        // One loop per winner rule, so that the lowest-dispersion loop tests nothing but the number of candidates.
        Plan::Pass => match config.winner {
            WinnerRule::Dispersion => draw_pass(rules, comp, cands, draw, |_, _| true),
            WinnerRule::MostSpecific => {
                draw_pass(rules, comp, cands, draw, |c, m| order(m) == c.order)
            }
            WinnerRule::Maximal => {
                draw_pass(rules, comp, cands, draw, |c, m| !c.has_superset(m, full))
            }
        },
    }
}

/// The draws of [`Plan::Pass`]: every competing rule of an action with a choice that `candidate` (given the action's
/// [`Cand`] and the rule's mask) accepts, in canonical order.
#[inline(always)]
fn draw_pass<D: FnMut(&Estimate) -> f64>(
    rules: &[Rule],
    comp: &[Comp],
    cands: &mut [Cand],
    draw: &mut D,
    candidate: impl Fn(&Cand, u16) -> bool,
) {
    for &Comp { id, action, mask } in comp {
        let c = &mut cands[usize::from(action)];
        if c.ties < 2 || !candidate(c, mask) {
            continue;
        }
        let s = draw(&rules[id as usize].est);
        if s < c.score {
            c.score = s;
            c.rule = id;
        }
    }
}

/// The deterministic counterpart of equation 1's draw: the upper 95 % confidence bound of the variance,
/// e² · f / χ²₀.₀₅(f), f = n − 1, with the Wilson–Hilferty approximation of the χ² quantile.
///
/// A rule with few samples is not trusted to be precise: two samples that happen to agree do not make a winner.
#[inline]
fn dispersion_upper(e: &Estimate) -> f64 {
    let f = f64::from(e.n().saturating_sub(1).max(1));
    let h = 2.0 / (9.0 * f);
    let c = (1.0 - h - 1.644_853_626_951_472_2 * h.sqrt()).max(1e-4);
    e.e2() / (c * c * c)
}

/// A uniform draw in [0, 1) from the top 53 bits of one `u64` (portable).
#[inline]
pub(crate) fn uniform01<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A uniform index in 0..n (n ≥ 1) by the multiply-shift method on one `u64` (portable; bias below n / 2⁶⁴).
#[inline]
pub(crate) fn index<R: Rng + ?Sized>(rng: &mut R, n: usize) -> usize {
    ((u128::from(rng.next_u64()) * n as u128) >> 64) as usize
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Detector, Elimination, Habituation, Need, NewViewRules, Pruning, RedundancyTest};
    use rand::SeedableRng;
    use rand::rngs::Xoshiro256PlusPlus;

    fn one_rule_learner(config: LearnerConfig) -> (Learner, Situation) {
        let p = Problem::new(
            vec![Detector::uniform("x", 1, 0.0, 1.0).unwrap()],
            vec!["a".into()],
            &[],
        )
        .unwrap();
        let s = p.situation(&[0.5]).unwrap();
        let mut config = config;
        config.target.gamma = 0.0;
        (Learner::new(p, config.check().unwrap()), s)
    }

    fn q_after(config: LearnerConfig, targets: &[f64]) -> f64 {
        let (mut l, s) = one_rule_learner(config);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(0);
        for &t in targets {
            l.learn(&s, 0, t, &s, &mut rng).unwrap();
        }
        l.rules().next().unwrap().estimate.q()
    }

    #[test]
    fn learning_rate_of_equation_4_and_habituation() {
        let mut paper = LearnerConfig::paper();
        paper.learning_rate.habituation = None;
        // α = 1/(1+n): the mean of the targets.
        assert_eq!(q_after(paper.clone(), &[0.0, 3.0, 6.0]), 3.0);
        // Habituation with consecutive uses: a weighted mean, each sample weighing 1/h.
        let tau = 20.0;
        let mut habituated = paper;
        habituated.learning_rate.habituation = Some(Habituation { time: tau });
        let h1 = 1.0;
        let h2 = h1 * (-1.0f64 / tau).exp() + 1.0;
        let (w1, w2) = (1.0 / h1, 1.0 / h2);
        let expected = (w1 * 0.0 + w2 * 3.0) / (w1 + w2);
        assert!((q_after(habituated, &[0.0, 3.0]) - expected).abs() < 1e-6);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig { cases: 32, ..Default::default() })]

        /// The internal redundancy test agrees with its definition: some existing rule with the same action, a view
        /// strictly included, both tested, similar q. Hence never reflexive and never on an order-1 rule.
        #[test]
        fn redundancy_matches_its_definition(seed in 0u64..1000, min in 2u32..8, steps in 200usize..1500) {
            use rand::RngExt;
            let p = Problem::new(
                (0..3).map(|i| Detector::uniform(format!("d{i}"), 3, 0.0, 3.0).unwrap()).collect(),
                vec!["a".into(), "b".into()],
                &[],
            )
            .unwrap();
            let mut cfg = LearnerConfig::recommended();
            cfg.target.gamma = 0.0;
            cfg.elimination = Elimination::FeedbackOnly { test: RedundancyTest { min_samples: min, ..RedundancyTest::default() } };
            cfg.generation.probability.decrease = 0.0;
            let mut l = Learner::new(p.clone(), cfg.check().unwrap());
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let sit = |rng: &mut Xoshiro256PlusPlus| {
                let f: Vec<u16> = (0..3).map(|_| rng.random_range(0..3u16)).collect();
                p.situation_from_features(&f).unwrap()
            };
            let mut s = sit(&mut rng);
            for _ in 0..steps {
                let a = l.select(&s, &mut rng);
                let r = f64::from(s.features()[0]) * 0.3 + a as f64 * 0.1 + rng.random::<f64>() * 0.2;
                let next = sit(&mut rng);
                l.learn(&s, a, r, &next, &mut rng).unwrap();
                s = next;
            }
            let ids = l.store.canonical_ids();
            let mut redundant_seen = 0;
            for &id in &ids {
                let r = l.store.rules[id as usize];
                let by_definition = ids.iter().any(|&g| {
                    let gr = &l.store.rules[g as usize];
                    g != id
                        && gr.action == r.action
                        && gr.mask & r.mask == gr.mask
                        && gr.mask != r.mask
                        && gr.key == r.key & l.problem.key_bits(gr.mask)
                        && r.est.n() >= min
                        && gr.est.n() >= min
                        && l.config.test.as_ref().unwrap().similar(&r.est, &gr.est)
                });
                proptest::prop_assert_eq!(l.redundant(id), by_definition);
                if r.order() == 1 {
                    proptest::prop_assert!(!l.redundant(id));
                }
                redundant_seen += usize::from(by_definition);
            }
            // The sweep removes exactly the redundant rules.
            proptest::prop_assert_eq!(l.eliminate_redundant(), redundant_seen);
        }
    }

    /// Three detectors × 3 features, 3 actions.
    fn three_by_three() -> Problem {
        Problem::new(
            (0..3)
                .map(|i| Detector::uniform(format!("d{i}"), 3, 0.0, 3.0).unwrap())
                .collect(),
            vec!["a".into(), "b".into(), "c".into()],
            &[],
        )
        .unwrap()
    }

    /// A problem of 3 detectors × 3 features and 3 actions, trained on a random walk with a reward that depends on
    /// a conjunction; returns the learner and the actions it selected.
    fn walk(config: LearnerConfig, steps: usize, seed: u64) -> (Learner, Vec<usize>) {
        use rand::RngExt;
        let p = three_by_three();
        let mut l = Learner::new(p.clone(), config.check().unwrap());
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut f = [1u16, 1, 1];
        let mut s = p.situation_from_features(&f).unwrap();
        let mut actions = Vec::with_capacity(steps);
        for _ in 0..steps {
            let a = l.select(&s, &mut rng);
            actions.push(a);
            let good = usize::from((f[0] + f[1]) % 3);
            let r = if a == good { 0.0 } else { -1.0 } + rng.random::<f64>() * 0.1;
            let d = rng.random_range(0..3usize);
            f[d] = (f[d] + rng.random_range(1..3u16)) % 3;
            let next = p.situation_from_features(&f).unwrap();
            l.learn(&s, a, r, &next, &mut rng).unwrap();
            s = next;
        }
        (l, actions)
    }

    /// `select` reusing the target's classification of the same rules draws exactly as classifying them afresh.
    #[test]
    fn reused_classification_draws_the_same() {
        use rand::RngExt;
        let configs = [
            LearnerConfig::paper(),
            LearnerConfig::recommended(),
            LearnerConfig::compact(),
            {
                let mut c = LearnerConfig::recommended();
                c.selection.winner = WinnerRule::Maximal;
                c.selection.min_samples = 3;
                c
            },
        ];
        let p = three_by_three();
        for (k, config) in configs.into_iter().enumerate() {
            let mut config = config;
            config.generation.min_samples = config.generation.min_samples.min(3);
            let mut l = Learner::new(p.clone(), config.check().unwrap());
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(k as u64);
            let mut f = [1u16, 1, 1];
            let mut s = p.situation_from_features(&f).unwrap();
            let mut reused = 0;
            for step in 0..1500 {
                let mut fresh = l.clone();
                fresh.classified = false;
                let mut fresh_rng = rng.clone();
                reused += usize::from(l.classified);
                let a = l.select(&s, &mut rng);
                assert_eq!(
                    a,
                    fresh.select(&s, &mut fresh_rng),
                    "config {k}, step {step}"
                );
                assert_eq!(rng, fresh_rng, "config {k}, step {step}");
                let good = usize::from((f[0] + f[1]) % 3);
                let r = if a == good { 0.0 } else { -1.0 } + rng.random::<f64>() * 0.1;
                let d = rng.random_range(0..3usize);
                f[d] = (f[d] + rng.random_range(0..3u16)) % 3;
                let next = p.situation_from_features(&f).unwrap();
                l.learn(&s, a, r, &next, &mut rng).unwrap();
                s = next;
            }
            assert!(reused > 500, "config {k}: reused {reused} times");
        }
    }

    fn listing(l: &Learner) -> Vec<(Vec<u16>, usize, f64, u32)> {
        let mut v: Vec<_> = l
            .rules()
            .map(|r| {
                (
                    r.conditions
                        .iter()
                        .map(|c| c.feature + 10 * c.detector as u16)
                        .collect(),
                    r.action,
                    r.estimate.q(),
                    r.estimate.n(),
                )
            })
            .collect();
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        v
    }

    #[test]
    fn materialize_on_use_stores_only_used_rules_and_decides_the_same() {
        let mut all = LearnerConfig::recommended();
        all.generation.rules = NewViewRules::AllActions;
        let on_use = LearnerConfig::recommended();
        for seed in 0..3 {
            let (la, aa) = walk(all.clone(), 1000, seed);
            let (lb, ab) = walk(on_use.clone(), 1000, seed);
            assert_eq!(aa, ab, "seed {seed}: the same decisions");
            // The materialized rule set is the full one without its never-used rules.
            // Rules without a sample: in both, the executed action's rule of each generated view (at most one per
            // generation event); with all actions, also the other actions' rules.
            let used =
                |l: &Learner| -> Vec<_> { listing(l).into_iter().filter(|r| r.3 >= 1).collect() };
            assert_eq!(used(&lb), used(&la), "seed {seed}");
            let unused = lb.rules().filter(|r| r.estimate.n() == 0).count();
            assert!(
                unused as u64 <= lb.counters().generation_events,
                "seed {seed}"
            );
            let unused_all = la.rules().filter(|r| r.estimate.n() == 0).count();
            assert!(unused_all > unused, "seed {seed}");
            assert_eq!(la.rules_total() - lb.rules_total(), unused_all - unused);
            assert!(lb.counters().rules_materialized > 0);
        }
    }

    #[test]
    fn pruning_removes_exactly_the_stale_rules() {
        let mut cfg = LearnerConfig::recommended();
        cfg.pruning = Some(Pruning {
            min_samples: 3,
            age: 400,
        });
        let (l, _) = walk(cfg.clone(), 4000, 7); // 4000 is a multiple of the sweep period 400 / 8
        assert!(l.counters().pruned > 0);
        let order1 = 3 * 3 * 3;
        let mut order1_seen = 0;
        for r in l.store.rules.iter().filter(|r| r.mask != 0) {
            if r.order() == 1 {
                order1_seen += 1;
            } else {
                assert!(
                    r.est.n() >= 3 || l.step - r.last_used < 400,
                    "stale rule kept: n = {}, age {}",
                    r.est.n(),
                    l.step - r.last_used
                );
            }
        }
        assert_eq!(order1_seen, order1, "order-1 rules are never pruned");
        let (unpruned, _) = walk(LearnerConfig::recommended(), 4000, 7);
        assert_eq!(unpruned.counters().pruned, 0);
        assert!(l.rules_total() < unpruned.rules_total());
    }

    #[test]
    fn equivalence_within_a_tolerance() {
        let est = |q: f64, e2: f64, n: u32| Estimate::from_parts(q, e2, n).unwrap();
        // (a, b, δ, equivalent): se = sqrt(1/100 + 1/100) ≈ 0.141, so 0.05 + 1.645 · 0.141 ≈ 0.283.
        let cases = [
            (est(0.0, 1.0, 100), est(0.05, 1.0, 100), 0.3, true),
            (est(0.0, 1.0, 100), est(0.05, 1.0, 100), 0.25, false),
            (est(0.0, 1.0, 100), est(0.2, 1.0, 100), 0.3, false),
            // Poorly sampled rules are never equivalent within a small tolerance (unlike Welch's failure to reject).
            (est(0.0, 1.0, 3), est(0.0, 1.0, 3), 0.5, false),
            (est(0.0, 0.0, 1), est(0.0, 0.0, 5), 1.0, false),
            (est(-1.0, 0.0, 10), est(-1.0, 0.0, 10), 1e-9, true),
        ];
        for (i, (a, b, delta, want)) in cases.iter().enumerate() {
            assert_eq!(equivalent(a, b, *delta), *want, "case {i}");
            assert_eq!(equivalent(b, a, *delta), *want, "case {i} swapped");
        }
        let welch = SimilarityTest::new(0.05).unwrap();
        assert!(welch.similar(&cases[3].0, &cases[3].1));
    }

    /// Two detectors × 2 features, 2 actions, and the situation (0, 0).
    fn two_by_two() -> (Problem, Situation) {
        let p = Problem::new(
            vec![
                Detector::uniform("x", 2, 0.0, 2.0).unwrap(),
                Detector::uniform("y", 2, 0.0, 2.0).unwrap(),
            ],
            vec!["a".into(), "b".into()],
            &[],
        )
        .unwrap();
        let s = p.situation_from_features(&[0, 0]).unwrap();
        (p, s)
    }

    /// Two detectors × 2 features, 2 actions, γ = 0; every order-1 rule of action a has q = `q[a]`, e² = 0.01
    /// (dispersion 0.1) and 10 samples; with `view`, the view over both detectors exists for action 0.
    fn primed(config: LearnerConfig, q: [f64; 2], view: bool) -> (Learner, Situation) {
        let (p, s) = two_by_two();
        let mut config = config;
        config.target.gamma = 0.0;
        config.selection.exploration = 0.0;
        let mut l = Learner::new(p, config.check().unwrap());
        let key = l.problem.key(&s).unwrap();
        if view {
            l.create_view(0b11, key & l.problem.key_bits(0b11), 0);
        }
        for id in l.store.canonical_ids() {
            let r = l.store.rules[id as usize];
            let est = Estimate::from_parts(q[usize::from(r.action)], 0.01, 10).unwrap();
            l.store.set_estimate(id, est);
        }
        l.epoch += 1;
        (l, s)
    }

    #[test]
    fn need_driven_generation() {
        // Threshold k · 0.1 + c = 0.15 around q = 0 (γ = 0: the target is the reward).
        let mut need = LearnerConfig::recommended();
        need.generation.need = Some(Need {
            factor: 1.0,
            floor: 0.05,
        });
        // (config, reward, views generated)
        let cases = [
            (need.clone(), 0.1, 0),
            (need.clone(), -0.14, 0),
            (need.clone(), 0.2, 1),
            (need.clone(), -0.5, 1),
            (LearnerConfig::recommended(), 0.0, 1),
        ];
        for (i, (cfg, reward, want)) in cases.into_iter().enumerate() {
            let (mut l, s) = primed(cfg, [0.0, 0.0], false);
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(0);
            l.learn(&s, 0, reward, &s, &mut rng).unwrap();
            assert_eq!(l.counters().generation_events, want, "case {i}");
            assert_eq!(l.rules_total(), 8 + want as usize, "case {i}");
        }
    }

    #[test]
    fn need_gates_materialization() {
        let rec = LearnerConfig::recommended;
        let with_need = |only_on_need: bool| {
            let mut c = rec();
            c.generation.need = Some(Need {
                factor: 1.0,
                floor: 0.05,
            });
            c.generation.rules = NewViewRules::OnFirstUse { only_on_need };
            c
        };
        // Action 1 (executed) has q = −1 everywhere, action 0 has q = 0: (config, reward, rules materialized).
        let cases = [
            (rec(), -1.0, 1),
            (with_need(true), -1.1, 0),
            (with_need(true), -0.5, 1),
            (with_need(false), -1.0, 1),
        ];
        for (i, (cfg, reward, want)) in cases.into_iter().enumerate() {
            let (mut l, s) = primed(cfg, [0.0, -1.0], true);
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(0);
            l.learn(&s, 1, reward, &s, &mut rng).unwrap();
            assert_eq!(l.counters().rules_materialized, want, "case {i}");
        }
    }

    #[test]
    fn generation_feedback_moves_probabilities_and_removes_nothing() {
        let mut cfg = LearnerConfig::recommended();
        cfg.elimination = Elimination::FeedbackOnly {
            test: RedundancyTest {
                min_samples: 5,
                ..RedundancyTest::default()
            },
        };
        cfg.generation.probability.increase = 0.1;
        let (l, _) = walk(cfg, 4000, 5);
        let c = l.counters();
        assert!(c.elimination_tests > 0);
        assert_eq!(c.eliminations, 0);
        let p: Vec<f64> = (1u16..8)
            .filter_map(|m| l.generation_probability(m))
            .collect();
        assert!(p.iter().any(|&p| p < 1.0), "{p:?}");
        let (off, _) = walk(LearnerConfig::recommended(), 4000, 5);
        assert_eq!(off.counters().elimination_tests, 0);
        assert!((1u16..8).all(|m| off.generation_probability(m).is_none_or(|p| p == 1.0)));
    }

    #[test]
    fn doubling_schedule() {
        let (l, _) = one_rule_learner(LearnerConfig::paper());
        let due: Vec<u32> = (1..200).filter(|&n| l.test_due(n)).collect();
        assert_eq!(due, vec![20, 40, 80, 160]);
    }

    #[test]
    fn deterministic_dispersion_bound_distrusts_few_samples() {
        let few = Estimate::from_parts(0.0, 1.0, 3).unwrap();
        let many = Estimate::from_parts(0.0, 1.0, 300).unwrap();
        assert!(dispersion_upper(&few) > 5.0 * dispersion_upper(&many));
        assert!(dispersion_upper(&many) > 1.0 && dispersion_upper(&many) < 1.3);
    }
}
