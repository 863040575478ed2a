//! Read-only views of a learner: the rule census (the paper's Table 2), counters, and a readable rule listing.

use std::collections::BTreeMap;
use std::fmt;

use cl_stats::Estimate;
use serde::{Deserialize, Serialize};

/// The number of rules by detector combination and by order (the paper's Table 2).
///
/// # Examples
///
/// ```
/// use cl_core::{Detector, Learner, LearnerConfig, Problem};
/// use rand::SeedableRng;
///
/// let problem = Problem::new(
///     vec![Detector::uniform("x", 2, 0.0, 1.0)?, Detector::uniform("y", 2, 0.0, 1.0)?],
///     vec!["a".into(), "b".into()],
///     &[],
/// )?;
/// let mut learner = Learner::new(problem, LearnerConfig::recommended().check()?);
/// let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(3);
/// let s = learner.problem().situation(&[0.2, 0.8])?;
/// for _ in 0..100 {
///     let a = learner.select(&s, &mut rng)?;
///     learner.learn(&s, a, 1.0, &s, &mut rng)?;
/// }
/// let census = learner.census();
/// assert_eq!(census.total, learner.rules_total());
/// assert_eq!(census.by_order.values().sum::<usize>(), census.total);
/// assert_eq!(census.by_detectors.values().sum::<usize>(), census.total);
/// assert!(census.by_detectors["x+y"] > 0); // the order-2 view x & y was generated
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Census {
    /// Rules per detector combination, keyed by the detector names joined with `+` in declaration order
    /// (order-1 combinations are single names).
    pub by_detectors: BTreeMap<String, usize>,
    /// Rules per order (number of features of the view).
    pub by_order: BTreeMap<u32, usize>,
    /// All rules.
    pub total: usize,
}

/// Event counters of a learner since its creation (they survive save and load).
///
/// # Examples
///
/// ```
/// use cl_core::{Detector, Learner, LearnerConfig, Problem};
/// use rand::SeedableRng;
///
/// let problem = Problem::new(vec![Detector::uniform("x", 2, 0.0, 1.0)?], vec!["a".into(), "b".into()], &[])?;
/// let mut learner = Learner::new(problem, LearnerConfig::recommended().check()?);
/// let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(3);
/// let s = learner.problem().situation(&[0.2])?;
/// for _ in 0..10 {
///     let a = learner.select(&s, &mut rng)?;
///     learner.learn(&s, a, 1.0, &s, &mut rng)?;
/// }
/// let counters = learner.counters();
/// assert_eq!((counters.steps, counters.selections), (10, 10));
/// assert!(counters.explorations <= counters.selections);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Counters {
    /// Calls of `learn` that updated the rules (learning steps).
    pub steps: u64,
    /// Calls of `select`.
    pub selections: u64,
    /// Selections that took the ε-exploration branch.
    pub explorations: u64,
    /// Rule updates (equation 4), summed over steps.
    pub updates: u64,
    /// Steps at which a new view was generated.
    pub generation_events: u64,
    /// Rules created by generation (more than the events when a view gets rules for every action).
    pub rules_generated: u64,
    /// Rules of generated views created at their action's first use ([`crate::NewViewRules::OnFirstUse`]), and
    /// evicted order-1 rules stored again at their next use ([`crate::Capacity::evict_order1`]).
    pub rules_materialized: u64,
    /// Generation candidates refused by their combination's probability.
    pub generation_refused: u64,
    /// Generation candidates refused because of the rule cap.
    pub generation_capped: u64,
    /// Redundancy tests run (one per rule tested, against all of its existing generalizations).
    pub elimination_tests: u64,
    /// Rules eliminated as redundant.
    pub eliminations: u64,
    /// Stale rules removed by pruning ([`crate::Pruning`]).
    #[serde(default)]
    pub pruned: u64,
    /// Rules evicted to make room at the capacity ([`crate::Capacity`]); left out of the serialized form when 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub evictions: u64,
    /// Transitions learned again by experience replay ([`crate::Replay`]).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub replayed: u64,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

/// One condition of a rule's view: a detector and its feature.
#[derive(Debug, Clone, PartialEq)]
pub struct Condition<'a> {
    /// The detector's index.
    pub detector: usize,
    /// The detector's name.
    pub detector_name: &'a str,
    /// The feature index.
    pub feature: u16,
    /// The feature's readable label.
    pub label: String,
}

/// One rule with its statistics, as listed by [`crate::Learner::rules`].
#[derive(Debug, Clone, PartialEq)]
pub struct RuleInfo<'a> {
    /// The view's conditions, in detector order.
    pub conditions: Vec<Condition<'a>>,
    /// The view's detector names joined with `+` (the census key).
    pub detectors: String,
    /// The view's order.
    pub order: u32,
    /// The action index.
    pub action: usize,
    /// The action's label.
    pub action_label: &'a str,
    /// q, e², n.
    pub estimate: Estimate,
    /// The habituation level h at the rule's last use (0 when never used or habituation is off).
    pub habituation: f64,
}

impl fmt::Display for RuleInfo<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, c) in self.conditions.iter().enumerate() {
            if i > 0 {
                f.write_str(" & ")?;
            }
            f.write_str(&c.label)?;
        }
        write!(
            f,
            " -> {}: q = {:.6}, e2 = {:.6}, n = {}",
            self.action_label,
            self.estimate.q(),
            self.estimate.e2(),
            self.estimate.n()
        )
    }
}
