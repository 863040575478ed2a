//! The CL learner of section 2: the [`Learner`] type, its construction and introspection; one submodule per
//! concern: action selection and evaluation (`select`, equations 1–2), winners (`winners`, and `specific` for the
//! deterministic most-specific winners read straight from the store), learning
//! (`update`, equations 3–4 and habituation), generation (`generate`) and elimination and pruning (`eliminate`).

mod consolidate;
mod eliminate;
mod evict;
mod evict_tiers;
mod generate;
mod nstep;
mod replay;
mod schedule;
mod select;
mod specific;
#[cfg(test)]
mod tests;
mod trigger;
mod update;
mod winners;

use cl_stats::Estimate;
use rand::Rng;

use crate::config::TargetSteps;
use crate::introspect::{Census, Condition, Counters, RuleInfo};
use crate::store::{MaskSet, NONE, Rule, Store};
use crate::{LearnerConfig, Problem, ValidConfig};
pub(crate) use nstep::Waiting;
pub(crate) use replay::{ReplayBuffer, Transition};
pub(crate) use trigger::ErrorTrack;
use winners::{ActionWinner, Competitor, Draws};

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
///     let a = learner.select(&s, &mut rng)?;
///     let reward = if a == 1 { 1.0 } else { 0.0 };
///     learner.learn(&s, a, reward, &s, &mut rng)?;
/// }
/// assert_eq!(learner.greedy(&s)?, 1);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Learner {
    pub(crate) problem: Problem,
    pub(crate) config: ValidConfig,
    pub(crate) store: Store,
    /// Generation probability per detector mask.
    pub(crate) generation_probabilities: Vec<f64>,
    pub(crate) counters: Counters,
    /// Learning steps so far (habituation clock), saturating.
    pub(crate) step: u32,
    /// The active rules of the current and the next situation, valid while the rule set is unchanged.
    cache: ActiveCache,
    /// Buffers reused by every step (no allocation per step in the steady state).
    scratch: Scratch,
    /// The mask of all detectors.
    all_detectors: u16,
    /// The empty rule and the running mean error (error trigger, parents' bias, crowding; `None` when no option
    /// reads them).
    pub(crate) errors: Option<trigger::ErrorTrack>,
    /// The capacity's state: eviction hand, schedule origin, a one-time reduction's situations, the decisions
    /// of `capacity.share` (`capacity`; `None`: no capacity).
    pub(crate) capacity: Option<evict::CapacityState>,
    /// Experience replay (`replay`; `None`: off).
    pub(crate) replay: Option<replay::Replayer>,
    /// The transitions waiting for their n-step targets (`target.steps` > 1; `None`: one-step targets).
    pub(crate) nstep: Option<nstep::Pending>,
}

/// The active rules of a situation, kept while the rule set does not change, and the classification of the last
/// target's winners, which the next [`Learner::select`] reuses.
#[derive(Debug, Clone)]
struct ActiveCache {
    /// Incremented whenever the rule set changes in a way the cached lists do not follow (a rule removed, or
    /// inserted elsewhere than through [`Learner::insert_rule`]): invalidates the cached active rules.
    epoch: u64,
    /// The packed key of the situation whose rules are in `active`.
    key: Option<u64>,
    /// The `epoch` at which `active` was filled.
    key_epoch: u64,
    /// The active rules of the situation `key`, in canonical order, when `listed`.
    active: Vec<u32>,
    /// Whether `active` lists them; otherwise [`Learner::list_active`] lists them from `heads` when a step needs them.
    listed: bool,
    /// The first rule of each of that situation's views that hold rules, (mask, slot), masks ascending
    /// ([`Store::heads`]).
    heads: Vec<(u16, u32)>,
    /// The masks of that situation's views that hold rules.
    views: MaskSet,
    /// The active rules of the last target's next situation, when `next_listed`.
    next_active: Vec<u32>,
    /// Whether `next_active` lists them.
    next_listed: bool,
    /// The first rule of each of that situation's views that hold rules.
    next_heads: Vec<(u16, u32)>,
    /// The packed key of that situation (`None` before the first target).
    next_key: Option<u64>,
    /// The `epoch` at which `next_active` was filled.
    next_epoch: u64,
    /// The masks of that situation's views that hold rules.
    next_views: MaskSet,
    /// Each action's first candidate after [`winners::classify`] in the last target (equation 3).
    class_rules: Vec<u32>,
    /// The plan of draws of that classification.
    class_plan: Draws,
    /// Whether `class_rules` and `class_plan` hold for `active` (the same rules, no threshold crossed since).
    classified: bool,
}

impl ActiveCache {
    /// Keeps the cached lists whole after the rule `id` was inserted into `store` ([`Learner::insert_rule`]): the
    /// rule joins, at its place in canonical order ((mask, action) ascending, as [`Store::active`] lists them),
    /// each valid list of a situation in which it is active. The lists then hold what [`Store::active`] would
    /// return, without walking the views again.
    /// The views' first rules follow as well: the store links a rule at the front of its view's list when its action
    /// is below the first rule's, and a view new to the situation has the one rule.
    fn follow_insert(&mut self, store: &Store, key_bits: &[u64], id: u32) {
        let r = &store.rules()[id as usize];
        let (mask, action, vkey) = (r.mask, r.action, r.key);
        let bits = key_bits[usize::from(mask)];
        let hot = store.hot();
        let place = |list: &mut Vec<u32>| {
            let at = list.partition_point(|&x| {
                let h = &hot[x as usize];
                (h.mask, h.action) < (mask, action)
            });
            list.insert(at, id);
        };
        let head =
            |heads: &mut Vec<(u16, u32)>| match heads.binary_search_by_key(&mask, |&(m, _)| m) {
                Ok(i) => {
                    if hot[heads[i].1 as usize].action > action {
                        heads[i].1 = id;
                    }
                }
                Err(i) => heads.insert(i, (mask, id)),
            };
        if self.key_epoch == self.epoch && self.key.is_some_and(|k| k & bits == vkey) {
            if self.listed {
                place(&mut self.active);
            }
            head(&mut self.heads);
            self.views.insert(mask);
        }
        if self.next_epoch == self.epoch && self.next_key.is_some_and(|k| k & bits == vkey) {
            if self.next_listed {
                place(&mut self.next_active);
            }
            head(&mut self.next_heads);
            self.next_views.insert(mask);
        }
    }
}

/// Buffers reused by every step.
/// Equation 4's result for one used rule, computed before any rule is changed.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RuleUpdate {
    /// The rule's slot.
    pub(crate) id: u32,
    /// Its estimate after the update.
    pub(crate) estimate: Estimate,
    /// Its habituation level after the update (0 without habituation).
    pub(crate) habituation: f32,
    /// Its total sample weight after the update (0 without habituation).
    pub(crate) weight: f32,
}

#[derive(Debug, Clone)]
struct Scratch {
    /// One winner candidate per action.
    cands: Vec<ActionWinner>,
    /// The competing rules of a classification.
    comp: Vec<Competitor>,
    /// The updates of a learning step, computed before any is applied.
    updates: Vec<RuleUpdate>,
    /// Rules to remove (elimination, pruning).
    removals: Vec<u32>,
    /// Candidate detector masks of generation.
    gen_masks: Vec<u16>,
    /// The used rules of generation, or the rules just stored at first use.
    gen_used: Vec<u32>,
    /// The weights of the candidate masks of generation ([`crate::Parents::Closer`]).
    gen_weights: Vec<f64>,
    /// One bit per slot, set for the rules active in the situation of an eviction while its candidates are scanned
    /// (all clear between evictions).
    evict_marks: Vec<u64>,
    /// The rules whose bits are set in `evict_marks`.
    evict_marked: Vec<u32>,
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
        let replay = config
            .params
            .replay
            .map(|p| replay::Replayer::new(p, actions));
        let nstep =
            (config.params.target.steps != TargetSteps::OneStep).then(nstep::Pending::default);
        let errors = config
            .params
            .tracks_errors()
            .then(trigger::ErrorTrack::default);
        let capacity = config
            .params
            .budget
            .capacity()
            .map(|c| evict::CapacityState::new(c, subsets));
        Learner {
            generation_probabilities: vec![config.params.generation.probability.initial; subsets],
            store: Store::new(subsets),
            problem,
            config,
            counters: Counters::default(),
            step: 0,
            cache: ActiveCache {
                epoch: 0,
                key: None,
                key_epoch: 0,
                active: Vec::with_capacity(64),
                listed: true,
                heads: Vec::with_capacity(16),
                views: MaskSet::default(),
                next_active: Vec::with_capacity(64),
                next_listed: true,
                next_heads: Vec::with_capacity(16),
                next_key: None,
                next_epoch: 0,
                next_views: MaskSet::default(),
                class_rules: vec![NONE; actions],
                class_plan: Draws::Nothing,
                classified: false,
            },
            scratch: Scratch {
                cands: vec![ActionWinner::EMPTY; actions],
                comp: Vec::with_capacity(64),
                updates: Vec::with_capacity(16),
                removals: Vec::with_capacity(16),
                gen_masks: Vec::with_capacity(16),
                gen_used: Vec::with_capacity(16),
                gen_weights: Vec::new(),
                evict_marks: Vec::new(),
                evict_marked: Vec::new(),
            },
            all_detectors: (subsets - 1) as u16,
            errors,
            capacity,
            replay,
            nstep,
        }
    }

    /// Inserts the rule of view (`mask`, `vkey`) with action `a`, which must not exist, with no sample, and keeps
    /// the cached active rules of the current and the next situation whole instead of invalidating them.
    ///
    /// The classification the last target handed over stays valid as well: a rule competes from
    /// `selection.min_samples` ≥ 2 samples, and a rule stored in a learning step has at most the one sample of
    /// that step's update when the next `select` reads the classification.
    pub(super) fn insert_rule(&mut self, mask: u16, vkey: u64, a: u16) -> u32 {
        debug_assert!(self.config.params.selection.min_samples >= 2);
        let id = self.store.insert(mask, vkey, a, self.step);
        self.cache
            .follow_insert(&self.store, self.problem.key_bits_all(), id);
        id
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

    /// The number of rules by detector combination and by order (the paper's Table 2).
    pub fn census(&self) -> Census {
        let mut c = Census {
            total: self.store.total(),
            ..Census::default()
        };
        for &m in self.store.live() {
            let n = self.store.counts()[usize::from(m)] as usize;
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
        for &m in self.store.live() {
            names[usize::from(m)] = self.problem.combination_name(m);
        }
        self.store.canonical_ids().into_iter().map(move |id| {
            let r = &self.store.rules()[id as usize];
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

    /// The current probability of generating a rule over the detector combination `detectors` (a
    /// [`crate::DetectorSet`] or its bit mask); `None` for a combination that rules cannot have.
    pub fn generation_probability(&self, detectors: impl Into<crate::DetectorSet>) -> Option<f64> {
        let detectors = detectors.into().bits();
        if self.problem.combinable(detectors) && detectors.count_ones() >= 2 {
            Some(self.generation_probabilities[usize::from(detectors)])
        } else {
            None
        }
    }

    /// Bytes held by the rule store (slab, index and bookkeeping, by container capacity) and the replay buffer.
    pub fn memory_bytes(&self) -> usize {
        self.store.heap_bytes() + self.replay.as_ref().map_or(0, |r| r.buffer.heap_bytes())
    }

    /// The number of transitions held by the replay buffer (0 when replay is off).
    pub fn replay_len(&self) -> usize {
        self.replay.as_ref().map_or(0, |r| r.buffer.len())
    }

    /// The number of learning steps taken (the habituation clock; saturates at `u32::MAX`).
    pub fn steps(&self) -> u32 {
        self.step
    }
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
