//! The rule file: a versioned, human-readable JSON form of a learner that loads back into a learner continuing
//! exactly where it stopped.
//!
//! ```text
//! {
//!   "format": "cl-core/rules",
//!   "version": 2,
//!   "checksum": "fnv1a64:5c1f0e9a7d3b2c41",
//!   "config": { "selection": { ... }, "target": { ... }, ... },
//!   "problem": { "detectors": [...], "actions": [...], "exclusive": [[0, 1]] },
//!   "steps": 50000,
//!   "counters": { "steps": 50000, ... },
//!   "generation_probabilities": [ { "detectors": "e0+de", "p": 0.9 }, ... ],
//!   "rules": [ { "features": [3, null, 10, null], "action": 5, "q": -0.21, "e2": 0.003, "n": 41,
//!                "habit": 0.0, "weight": 0.0, "last_used": 49990 }, ... ],
//!   "slots": { ... }, "errors": { ... }, "memory": { ... }
//! }
//! ```
//!
//! `features` has one entry per detector: the feature index, or `null` when the view does not include that detector.
//! Rules are listed in canonical order (order, combination, features, action).
//! Every number is written so that it reads back bit for bit.
//!
//! Three optional fields hold run-level state, each written only when the configuration uses it, so that other
//! learners' files do not change: with a capacity, each rule's `slot` and `slots` (the slot layout and the eviction
//! hand); with an option reading the average error, `errors` (the empty rule and the mean error; both in
//! `crate::persist_state`); with replay or n-step targets, `memory` (`crate::persist_memory`).
//! A reader of version 2 from before a field existed refuses a file that has it (unknown field), rather than
//! misreading it, so these fields did not change the version.
//!
//! `checksum` is the 64-bit FNV-1a hash of the *canonical payload*: every field after it, written as compact JSON
//! in this order. A loader parses the file, writes the payload again the same way and compares: any change to a
//! value (a flipped bit in a digit, a changed name) is refused, while whitespace and indentation are free.
//! FNV-1a is a bijection of its state for each input byte, so two payloads of the same length that differ in one
//! byte always hash differently; other changes collide with probability about 2⁻⁶⁴. It guards against corruption,
//! not against a deliberate forgery.
//!
//! Version 1 (no checksum, the configuration as one flat list of fields) still loads.

use serde::{Deserialize, Serialize};

use cl_stats::Estimate;

use crate::config::FlatConfig;
use crate::introspect::Counters;
use crate::persist_memory::MemoryRepr;
use crate::persist_state::{ErrorsRepr, SlotsRepr, slot_order};
use crate::store::NONE;
use crate::{Learner, LearnerConfig, PersistError, Problem, ValidConfig};

/// The `format` field of a rule file.
pub const FORMAT: &str = "cl-core/rules";
/// The version written by this build.
pub const VERSION: u64 = 2;
/// The prefix of the `checksum` field.
const CHECKSUM_PREFIX: &str = "fnv1a64:";

/// Everything a rule file holds besides its header, generic over the form of the configuration.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Payload<C> {
    config: C,
    problem: Problem,
    steps: u32,
    counters: Counters,
    generation_probabilities: Vec<ProbRepr>,
    rules: Vec<RuleRepr>,
    /// The slot layout and the eviction hand (`crate::persist_state`), only with a capacity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    slots: Option<SlotsRepr>,
    /// The empty rule and the mean error (`crate::persist_state`), only when an option reads them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    errors: Option<ErrorsRepr>,
    /// Replayed and waiting transitions (`crate::persist_memory`), only when there are any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    memory: Option<MemoryRepr>,
}

/// A version-2 file as written: the header, then the payload's fields.
#[derive(Serialize)]
struct FileOut<'a> {
    format: &'static str,
    version: u64,
    checksum: String,
    #[serde(flatten)]
    payload: &'a Payload<LearnerConfig>,
}

/// A version-2 file as read.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileV2 {
    #[allow(dead_code)]
    format: String,
    #[allow(dead_code)]
    version: u64,
    checksum: String,
    config: LearnerConfig,
    problem: Problem,
    steps: u32,
    counters: Counters,
    generation_probabilities: Vec<ProbRepr>,
    rules: Vec<RuleRepr>,
    #[serde(default)]
    slots: Option<SlotsRepr>,
    #[serde(default)]
    errors: Option<ErrorsRepr>,
    #[serde(default)]
    memory: Option<MemoryRepr>,
}

/// A version-1 file: no checksum, the flat configuration.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileV1 {
    #[allow(dead_code)]
    format: String,
    #[allow(dead_code)]
    version: u64,
    config: FlatConfig,
    problem: Problem,
    steps: u32,
    counters: Counters,
    generation_probabilities: Vec<ProbRepr>,
    rules: Vec<RuleRepr>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProbRepr {
    detectors: String,
    p: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RuleRepr {
    features: Vec<Option<u16>>,
    action: u16,
    q: f64,
    e2: f64,
    n: u32,
    habit: f64,
    weight: f64,
    last_used: u32,
    /// The rule's slot (`crate::persist_state`), only with a capacity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    slot: Option<u32>,
}

#[derive(Deserialize)]
struct Header {
    format: Option<String>,
    version: Option<u64>,
}

/// The 64-bit FNV-1a hash of `bytes`.
fn fnv1a64(bytes: &[u8]) -> u64 {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    bytes
        .iter()
        .fold(OFFSET, |h, &b| (h ^ u64::from(b)).wrapping_mul(PRIME))
}

/// The `checksum` field of a payload.
fn checksum(payload: &Payload<LearnerConfig>) -> Result<String, PersistError> {
    let canonical = serde_json::to_vec(payload)?;
    Ok(format!("{CHECKSUM_PREFIX}{:016x}", fnv1a64(&canonical)))
}

impl Learner {
    /// The learner as a rule file (see the module documentation of the format).
    ///
    /// # Errors
    ///
    /// [`PersistError::Json`] if serialization fails (it does not for a valid learner).
    pub fn to_json(&self) -> Result<String, PersistError> {
        let payload = self.payload();
        let file = FileOut {
            format: FORMAT,
            version: VERSION,
            checksum: checksum(&payload)?,
            payload: &payload,
        };
        Ok(serde_json::to_string_pretty(&file)?)
    }

    /// The same rules, statistics, probabilities and clock under another configuration (for example with a cap at
    /// the current number of rules), as if saved and loaded with `config` in the file.
    ///
    /// # Errors
    ///
    /// [`PersistError::Inconsistent`] when the rule set does not fit `config` (more rules than its cap, a
    /// generation probability below its floor).
    pub fn with_config(&self, config: ValidConfig) -> Result<Self, PersistError> {
        let mut payload = self.payload();
        payload.config = config.sections().clone();
        Self::from_payload(payload)
    }

    /// Everything a rule file holds besides its header.
    fn payload(&self) -> Payload<LearnerConfig> {
        let p = &self.problem;
        let nd = p.detectors().len();
        let generation_probabilities = (1..p.subsets() as u16)
            .filter(|&m| m.count_ones() >= 2 && p.combinable(m))
            .map(|m| ProbRepr {
                detectors: p.combination_name(m),
                p: self.generation_probabilities[usize::from(m)],
            })
            .collect();
        let rules = self
            .store
            .canonical_ids()
            .into_iter()
            .map(|id| {
                let r = &self.store.rules()[id as usize];
                RuleRepr {
                    features: (0..nd)
                        .map(|i| (r.mask & (1 << i) != 0).then(|| p.feature_in_key(r.key, i)))
                        .collect(),
                    action: r.action,
                    q: r.est.q(),
                    e2: r.est.e2(),
                    n: r.est.n(),
                    habit: f64::from(r.habit),
                    weight: f64::from(r.weight),
                    last_used: r.last_used,
                    slot: self.saves_slots().then_some(id),
                }
            })
            .collect();
        Payload {
            config: self.config.sections().clone(),
            problem: self.problem.clone(),
            steps: self.step,
            counters: self.counters,
            generation_probabilities,
            rules,
            slots: self.slots_repr(),
            errors: self.errors_repr(),
            memory: self.memory_repr(),
        }
    }

    /// Loads a rule file written by [`Learner::to_json`]: the learner continues exactly where it stopped
    /// (same decisions given the same generator state).
    ///
    /// # Errors
    ///
    /// [`PersistError::Json`] for text that is not JSON of the expected shape (truncated, corrupt, unknown fields),
    /// [`PersistError::Format`] / [`PersistError::Version`] for another format or version,
    /// [`PersistError::Config`] / [`PersistError::Problem`] for an invalid configuration or problem,
    /// [`PersistError::Inconsistent`] for duplicate rules, out-of-range features or actions, views combining
    /// exclusive detectors, missing order-1 rules, invalid statistics or probabilities, or an inconsistent slot
    /// layout, error track or memory (naming the field).
    pub fn from_json(text: &str) -> Result<Self, PersistError> {
        let header: Header = serde_json::from_str(text)?;
        match header.format.as_deref() {
            Some(FORMAT) => {}
            other => {
                return Err(PersistError::Format(
                    other.unwrap_or("<missing>").to_string(),
                ));
            }
        }
        let payload = match header.version {
            Some(1) => {
                let f: FileV1 = serde_json::from_str(text)?;
                Payload {
                    config: f.config.into_sections()?,
                    problem: f.problem,
                    steps: f.steps,
                    counters: f.counters,
                    generation_probabilities: f.generation_probabilities,
                    rules: f.rules,
                    slots: None,
                    errors: None,
                    memory: None,
                }
            }
            Some(VERSION) => {
                let f: FileV2 = serde_json::from_str(text)?;
                let payload = Payload {
                    config: f.config,
                    problem: f.problem,
                    steps: f.steps,
                    counters: f.counters,
                    generation_probabilities: f.generation_probabilities,
                    rules: f.rules,
                    slots: f.slots,
                    errors: f.errors,
                    memory: f.memory,
                };
                let computed = checksum(&payload)?;
                if computed != f.checksum {
                    return Err(PersistError::Checksum {
                        found: f.checksum,
                        computed,
                    });
                }
                payload
            }
            other => return Err(PersistError::Version(other.unwrap_or(0))),
        };
        Self::from_payload(payload)
    }

    /// A learner from a parsed payload, every field checked.
    fn from_payload(file: Payload<LearnerConfig>) -> Result<Self, PersistError> {
        let mut l = Learner::empty(file.problem, file.config.check()?);
        l.step = file.steps;
        l.counters = file.counters;
        l.load_probabilities(&file.generation_probabilities)?;
        l.load_rules(&file.rules, file.slots.as_ref())?;
        l.load_errors(file.errors.as_ref())?;
        l.load_memory(file.memory.as_ref())?;
        Ok(l)
    }

    /// Sets the generation probabilities: one per combinable detector combination of order ≥ 2.
    fn load_probabilities(&mut self, probabilities: &[ProbRepr]) -> Result<(), PersistError> {
        let l = self;
        let bad = |msg: String| Err(PersistError::Inconsistent(msg));
        let pmin = l.config.params.generation.probability.min;
        let mut seen = vec![false; l.problem.subsets()];
        for g in probabilities {
            let Some(m) = (1..l.problem.subsets() as u16).find(|&m| {
                m.count_ones() >= 2
                    && l.problem.combinable(m)
                    && l.problem.combination_name(m) == g.detectors
            }) else {
                return bad(format!(
                    "generation probability for unknown combination {:?}",
                    g.detectors
                ));
            };
            if seen[usize::from(m)] {
                return bad(format!(
                    "generation probability for {:?} given twice",
                    g.detectors
                ));
            }
            if !(g.p >= pmin && g.p <= 1.0) {
                return bad(format!(
                    "generation probability of {:?} is {}, must be in [{pmin}, 1]",
                    g.detectors, g.p
                ));
            }
            seen[usize::from(m)] = true;
            l.generation_probabilities[usize::from(m)] = g.p;
        }
        for m in 1..l.problem.subsets() as u16 {
            if m.count_ones() >= 2 && l.problem.combinable(m) && !seen[usize::from(m)] {
                return bad(format!(
                    "generation probability for {:?} is missing",
                    l.problem.combination_name(m)
                ));
            }
        }
        Ok(())
    }

    /// Puts the rules in their slots (the saved layout, or the first slots in file order), each checked, then
    /// checks that every order-1 rule is there and the cap is kept.
    fn load_rules(
        &mut self,
        rules: &[RuleRepr],
        slots: Option<&SlotsRepr>,
    ) -> Result<(), PersistError> {
        let rule_slots: Vec<Option<u32>> = rules.iter().map(|r| r.slot).collect();
        for entry in slot_order(&rule_slots, slots)? {
            match entry {
                Some(k) => self.load_rule(k, &rules[k])?,
                None => self.store.push_vacant(),
            }
        }
        self.load_slots(slots)?;
        self.check_rule_set()
    }

    /// Inserts rule `k` of the file, checked, in the next slot.
    fn load_rule(&mut self, k: usize, r: &RuleRepr) -> Result<(), PersistError> {
        let (mask, features) = self.rule_view(k, r)?;
        let est = self.rule_statistics(k, r)?;
        let key = self.problem.pack(mask, &features);
        if self.store.find(mask, key, r.action) != NONE {
            return inconsistent(format!("rule {k}: duplicate of another rule"));
        }
        let id = self.store.insert(mask, key, r.action, r.last_used);
        self.store.set_estimate(id, est);
        self.store
            .set_habituation(id, r.habit as f32, r.weight as f32, r.last_used);
        Ok(())
    }

    /// Rule `k`'s view (detector mask and per-detector features), checked against the problem, and its action.
    fn rule_view(
        &self,
        k: usize,
        r: &RuleRepr,
    ) -> Result<(u16, [u16; crate::MAX_DETECTORS]), PersistError> {
        let nd = self.problem.detectors().len();
        if r.features.len() != nd {
            return inconsistent(format!(
                "rule {k}: {} features, the problem has {nd} detectors",
                r.features.len()
            ));
        }
        let mut mask = 0u16;
        let mut f = [0u16; crate::MAX_DETECTORS];
        for (i, x) in r.features.iter().enumerate() {
            if let Some(j) = *x {
                let d = &self.problem.detectors()[i];
                if j >= d.features() {
                    return inconsistent(format!(
                        "rule {k}: feature {j} of detector {:?} is out of range (it has {})",
                        d.name(),
                        d.features()
                    ));
                }
                mask |= 1 << i;
                f[i] = j;
            }
        }
        if !self.problem.combinable(mask) {
            return inconsistent(format!(
                "rule {k}: its view is empty or combines exclusive detectors"
            ));
        }
        let na = self.problem.num_actions();
        if usize::from(r.action) >= na {
            return inconsistent(format!(
                "rule {k}: action {} is out of range (the problem has {na})",
                r.action
            ));
        }
        Ok((mask, f))
    }

    /// Rule `k`'s statistics and habituation state, checked; the last use must not be after the current step.
    fn rule_statistics(&self, k: usize, r: &RuleRepr) -> Result<Estimate, PersistError> {
        let est = Estimate::from_parts(r.q, r.e2, r.n)
            .map_err(|e| PersistError::Inconsistent(format!("rule {k}: {e}")))?;
        for (field, x) in [("habit", r.habit), ("weight", r.weight)] {
            if !(x >= 0.0 && (x as f32).is_finite()) {
                return inconsistent(format!("rule {k}: {field} {x} must be finite and >= 0"));
            }
        }
        if r.last_used > self.step {
            return inconsistent(format!(
                "rule {k}: last_used {} is after the current step {}",
                r.last_used, self.step
            ));
        }
        Ok(est)
    }

    /// The loaded rule set as a whole: every order-1 rule present, the cap kept.
    fn check_rule_set(&self) -> Result<(), PersistError> {
        let nd = self.problem.detectors().len();
        let order1: usize = self
            .problem
            .detectors()
            .iter()
            .map(|d| usize::from(d.features()))
            .sum::<usize>()
            * self.problem.num_actions();
        let have1: usize = (0..nd).map(|i| self.store.counts()[1 << i] as usize).sum();
        // With evictable order-1 rules (`capacity.evict_order1`) some may be missing, never more than one each.
        let evictable = self.config.params.budget.min_victim_order() < 2;
        if have1 > order1 || (have1 < order1 && !evictable) {
            return inconsistent(format!(
                "{have1} order-1 rules, every feature x action needs one ({order1})"
            ));
        }
        if let crate::config::RuleBudget::Stop { max_rules: cap } = self.config.params.budget
            && self.store.total() > cap.max(order1)
        {
            return inconsistent(format!(
                "{} rules exceed max_rules = {cap}",
                self.store.total()
            ));
        }
        Ok(())
    }
}

/// A [`PersistError::Inconsistent`] with the given message.
fn inconsistent<T>(msg: String) -> Result<T, PersistError> {
    Err(PersistError::Inconsistent(msg))
}

#[cfg(feature = "serde")]
impl Serialize for Learner {
    /// The rule file's content (format, version, checksum and payload), as [`Learner::to_json`] writes it.
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let payload = self.payload();
        let checksum = checksum(&payload).map_err(serde::ser::Error::custom)?;
        FileOut {
            format: FORMAT,
            version: VERSION,
            checksum,
            payload: &payload,
        }
        .serialize(serializer)
    }
}

#[cfg(feature = "serde")]
impl<'de> Deserialize<'de> for Learner {
    /// A rule file's content, checked as [`Learner::from_json`] checks it (any version it reads).
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let value = serde_json::Value::deserialize(deserializer)?;
        Learner::from_json(&value.to_string()).map_err(serde::de::Error::custom)
    }
}

#[cfg(all(test, feature = "serde"))]
mod serde_tests {
    use crate::{Detector, Learner, LearnerConfig, Problem};

    #[test]
    fn a_learner_round_trips_through_serde_and_a_changed_one_is_refused() {
        let p = Problem::new(
            vec![Detector::uniform("x", 3, 0.0, 1.0).unwrap()],
            vec!["a".into(), "b".into()],
            &[],
        )
        .unwrap();
        let mut l = Learner::new(p, LearnerConfig::recommended().check().unwrap());
        let mut rng = <rand::rngs::Xoshiro256PlusPlus as rand::SeedableRng>::seed_from_u64(1);
        let s = l.problem().situation(&[0.4]).unwrap();
        for _ in 0..50 {
            let a = l.select(&s, &mut rng).unwrap();
            l.learn(&s, a, a as f64, &s, &mut rng).unwrap();
        }
        let value = serde_json::to_value(&l).unwrap();
        let back: Learner = serde_json::from_value(value.clone()).unwrap();
        assert_eq!(back.to_json().unwrap(), l.to_json().unwrap());
        let mut changed = value;
        changed["steps"] = 49.into();
        assert!(serde_json::from_value::<Learner>(changed).is_err());
    }
}
