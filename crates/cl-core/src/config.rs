//! The learner's configuration: every parameter the paper leaves open and every completion, validated once.
//!
//! Two named configurations: [`LearnerConfig::paper`], the literal reading of section 2, and
//! [`LearnerConfig::recommended`], which completes the paper where the literal reading fails
//! (see `docs/algorithm.md` for each field's reason).

use serde::{Deserialize, Serialize};

use crate::ConfigError;

/// Which active rule predicts the q value of an action (the *winner* of equations 1 and 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum WinnerRule {
    /// The paper (section 2): the rule with the lowest dispersion drawn from equation 1, among the rules with at least
    /// `min_samples_winner` samples.
    Dispersion,
    /// The most specific (highest-order) rule with at least `min_samples_winner` samples; the dispersion drawn from
    /// equation 1 breaks ties between rules of that order.
    MostSpecific,
    /// Specificity by inclusion: among the competing rules (at least `min_samples_winner` samples), those whose view
    /// is not strictly included in another competing rule's view; the lowest dispersion drawn from equation 1
    /// among them. Unlike [`WinnerRule::MostSpecific`], a rule over two irrelevant detectors does not outrank a rule
    /// over one relevant detector just by having more features.
    Maximal,
}

/// How the winners of the next situation are chosen for the Bellman target (equation 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum TargetWinner {
    /// Drawn as in action selection (equation 1 sampled): the literal reading, at the cost of one more draw per rule.
    Sampled,
    /// The deterministic counterpart: the sampled dispersion replaced by its upper 95 % confidence bound.
    Deterministic,
}

/// When the redundancy test of elimination runs on a rule that has just been updated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum EliminationSchedule {
    /// After every update once the rule has `elimination_min_samples` samples.
    EveryUpdate,
    /// When the rule's sample count reaches `elimination_min_samples` · 2^k, k = 0, 1, 2, …
    /// (few tests, each with more power than the last).
    Doubling,
}

/// Every open parameter and completion of the CL algorithm (section 2), validated by [`LearnerConfig::validate`].
///
/// Serializes with `deny_unknown_fields`, so it can be embedded in a TOML or JSON configuration.
/// `Option` fields may be omitted (meaning "off").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearnerConfig {
    /// γ, the discount factor of the Bellman target (equation 3), in [0, 1).
    pub gamma: f64,
    /// Which active rule is an action's winner (equations 1–2).
    pub winner: WinnerRule,
    /// Minimum samples n for a rule to compete for winner, at least 2 (equation 1 needs f = n − 1 ≥ 1).
    pub min_samples_winner: u32,
    /// ε, the probability of a uniformly random action in learning mode ([`crate::Learner::select`]), in [0, 1].
    /// The paper relies only on the exploration of equations 1–2 (ε = 0).
    pub exploration_epsilon: f64,
    /// How the next situation's winners are chosen for the target of equation 3.
    pub target_winner: TargetWinner,
    /// k ≥ 0: [`crate::Learner::greedy`] ranks each action's winner by q − k · sqrt(e²/n) (0: by q).
    pub greedy_lower_bound: f64,
    /// A floor on the learning rate of equation 4, in [0, 1): α = max(α, floor). 0 is the paper's α = 1/(1 + n),
    /// whose error on bootstrapped targets decays only like n^−(1−γ); a floor forgets early targets geometrically.
    pub learning_rate_floor: f64,
    /// Habituation on: a rule used repeatedly in close succession is updated at a lower rate.
    pub habituation: bool,
    /// τ > 0, habituation's memory in learning steps: the habituation level h ← h · exp(−Δ/τ) + 1 at each use,
    /// Δ the steps since the rule's last use; the sample weighs w = 1/h and the update rate is α = w / (W + w),
    /// W the total weight of the rule's earlier samples (so q stays a weighted mean of its targets).
    pub habituation_time: f64,
    /// Minimum samples of every used rule before a new rule is generated (at least 1).
    pub generation_min_samples: u32,
    /// Generate a new view's rules for every action, not only the executed one.
    pub generate_all_actions: bool,
    /// With `generate_all_actions`: a generated view's rule for an action is created at that action's first use in
    /// the view rather than with the view. A rule with no sample never competes (it needs `min_samples_winner`),
    /// so decisions are the same; only rules that are used are stored.
    pub materialize_on_use: bool,
    /// Initial probability of generating a rule of each detector combination, in (0, 1].
    pub generation_probability: f64,
    /// On an elimination, the probability of the eliminated rule's detector combination is multiplied by
    /// (1 − this), in [0, 1).
    pub generation_probability_decrease: f64,
    /// When a rule passes the redundancy test (it is not redundant), its combination's probability p moves
    /// towards 1: p ← p + this · (1 − p), in [0, 1].
    pub generation_probability_increase: f64,
    /// Floor of the generation probabilities, in (0, `generation_probability`].
    pub generation_probability_min: f64,
    /// A parent rule whose dispersion sqrt(e²) is at most this value is not combined (its prediction is
    /// already tight); `None`: every parent is combined.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tight_parent_dispersion: Option<f64>,
    /// Cap on the total number of rules: generation stops at the cap; `None`: no cap.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_rules: Option<usize>,
    /// Elimination of redundant rules on.
    pub elimination: bool,
    /// When a rule is eliminated, the rules of the same view with fewer than `elimination_min_samples` samples
    /// (never tested) are eliminated with it.
    pub eliminate_untested_siblings: bool,
    /// Two-sided level of the similarity test of q estimates (Welch's t-test of `cl-stats`), in (0, 1).
    /// A *higher* level rejects similarity more easily, so eliminates less.
    pub elimination_level: f64,
    /// Minimum samples of both rules before their similarity is tested (at least 2).
    pub elimination_min_samples: u32,
    /// When the redundancy test runs.
    pub elimination_schedule: EliminationSchedule,
    /// Elimination by *equivalence* instead of Welch's failure to reject: a rule is redundant with a generalization
    /// when |q − q_g| + 1.645 · sqrt(e²/n + e_g²/n_g) ≤ δ (both one-sided tests of a TOST at 5 %, normal
    /// approximation), δ this tolerance, finite and > 0; `None`: Welch's test of `elimination_level`.
    /// Well-sampled rules whose values agree within δ are merged; poorly sampled ones are kept.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elimination_tolerance: Option<f64>,
    /// Rules of order ≥ 2 compete for winner only from this many samples (order-1 rules from
    /// `min_samples_winner`), in every mode; 0: from `min_samples_winner` like the others.
    #[serde(default)]
    pub specific_min_samples: u32,
    /// As `specific_min_samples`, for [`crate::Learner::greedy`] only (evaluation mode); 0: the same threshold as
    /// in learning mode.
    #[serde(default)]
    pub greedy_min_samples: u32,
    /// k ≥ 0: the Bellman target (equation 3) values each next action by its winner's q − k · sqrt(e²/n)
    /// (0: by q, the paper).
    #[serde(default)]
    pub target_lower_bound: f64,
    /// Pruning of stale rules: a rule of order ≥ 2 with fewer samples than this that has not been used (updated)
    /// for `prune_age` learning steps is removed; 0: off. The sweep runs every `prune_age` / 8 steps.
    /// Unlike elimination it does not change the generation probabilities.
    #[serde(default)]
    pub prune_min_samples: u32,
    /// The age in learning steps (since creation or the last update) after which a rule with fewer than
    /// `prune_min_samples` samples is pruned; at least 8 when pruning is on.
    #[serde(default)]
    pub prune_age: u32,
    /// Need-driven generation: k ≥ 0, finite. A new view is generated only at a step where the executed action's
    /// winner (the deterministic winner among its active rules, before the update) mispredicted the target by more
    /// than its own dispersion explains: |target − q_w| > k · sqrt(e²_w) + `need_floor`; with no winner (no rule of
    /// the action competes yet) the need is always there. `None`: generation whenever the sample condition holds
    /// (the paper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub need_factor: Option<f64>,
    /// The absolute part of the need test of `need_factor`, ≥ 0 and finite, in units of the return
    /// (0: the test is relative to the winner's dispersion only).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub need_floor: f64,
    /// With `need_factor` and `materialize_on_use`: a generated view's rule for the executed action is also
    /// materialized only at a step with a need (otherwise at the action's first use in the view).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub materialize_on_need: bool,
    /// With `materialize_on_use`: the probability p in (0, 1] that a generated view's missing rule for the executed
    /// action is created at a use (1: at the first use). A rule that would be used once and never again is then
    /// stored with probability p only; the others start about (1 − p) / p uses later.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub materialize_probability: f64,
    /// With `materialize_on_use`: M ≥ 0, finite. A generated view's missing rule for the executed action is
    /// materialized only when the action is competitive in the situation (its winner's q at most M below the best
    /// action's winner's q) or, with `need_factor`, its prediction missed the target; an action that is clearly
    /// worse and predicted well does not need specific rules. `None`: off.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub materialize_margin: Option<f64>,
    /// With `elimination` off: the redundancy test still runs on its schedule, and its verdict moves the generation
    /// probability of the tested rule's detector combination (down by `generation_probability_decrease` when
    /// redundant, up by `generation_probability_increase` when not), but no rule is removed.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub generation_feedback: bool,
}

/// Serde default of `materialize_probability`.
fn one() -> f64 {
    1.0
}

/// Serde helper: a field at its default 1 is left out of the serialized configuration.
fn is_one(x: &f64) -> bool {
    *x == 1.0
}

/// Serde helper: a zero `f64` field is left out of the serialized configuration (it is the default).
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl LearnerConfig {
    /// The literal reading of the paper's section 2, with our choices where it gives no value.
    ///
    /// Winner by lowest sampled dispersion (eq. 1), its sampled mean (eq. 2), highest wins; target winners sampled
    /// as in selection; rules generated for the executed action only, after 20 samples of every used rule;
    /// no exploration beyond equations 1–2; α = 1/(1+n) with habituation (τ = 20 steps); elimination by Welch's
    /// test at level 0.05 once both rules have 20 samples, on the doubling schedule;
    /// each elimination multiplies the combination's generation probability by 0.9 (floor 0.01).
    /// γ = 0.9 (the paper gives none).
    pub fn paper() -> Self {
        LearnerConfig {
            gamma: 0.9,
            winner: WinnerRule::Dispersion,
            min_samples_winner: 2,
            exploration_epsilon: 0.0,
            target_winner: TargetWinner::Sampled,
            greedy_lower_bound: 0.0,
            learning_rate_floor: 0.0,
            habituation: true,
            habituation_time: 20.0,
            generation_min_samples: 20,
            generate_all_actions: false,
            materialize_on_use: false,
            generation_probability: 1.0,
            generation_probability_decrease: 0.1,
            generation_probability_increase: 0.0,
            generation_probability_min: 0.01,
            tight_parent_dispersion: None,
            max_rules: None,
            elimination: true,
            eliminate_untested_siblings: false,
            elimination_level: 0.05,
            elimination_min_samples: 20,
            elimination_schedule: EliminationSchedule::Doubling,
            elimination_tolerance: None,
            specific_min_samples: 0,
            greedy_min_samples: 0,
            target_lower_bound: 0.0,
            prune_min_samples: 0,
            prune_age: 0,
            need_factor: None,
            need_floor: 0.0,
            materialize_on_need: false,
            materialize_probability: 1.0,
            materialize_margin: None,
            generation_feedback: false,
        }
    }

    /// The project's recommended configuration: the paper completed where its literal reading fails.
    ///
    /// The best configuration of the independent prototype (READING.md): a new view's rules for every action;
    /// the most specific rule with at least 2 samples wins (sampled dispersion breaking ties); generation after 5
    /// samples; ε = 0.15 (the prototype's 0.1, raised after measuring on the paper's task); γ = 0.7; greedy
    /// evaluation on q − sqrt(e²/n); no habituation.
    /// A generated view's rule for an action is stored only from that action's first use in the view
    /// (`materialize_on_use`): the same decisions as creating all of them at once, with about half the rules.
    /// Elimination is off: on a tracking task shaped like the paper's it cost about 1.5× the tracking error for
    /// 2.8× fewer rules (`docs/algorithm.md`); [`LearnerConfig::compact`] turns it on.
    pub fn recommended() -> Self {
        // The completions of the literal reading, field by field; everything else is `paper()`'s.
        LearnerConfig {
            gamma: 0.7,
            winner: WinnerRule::MostSpecific,
            exploration_epsilon: 0.15,
            target_winner: TargetWinner::Deterministic,
            greedy_lower_bound: 1.0,
            habituation: false,
            generation_min_samples: 5,
            generate_all_actions: true,
            materialize_on_use: true,
            elimination: false,
            ..Self::paper()
        }
    }

    /// [`LearnerConfig::recommended`] with the paper's elimination on (Welch's test at level 0.05 once both rules
    /// have 20 samples, on the doubling schedule): about 2.8× fewer rules for about 1.5× the tracking error on a
    /// task shaped like the paper's (`docs/algorithm.md`).
    pub fn compact() -> Self {
        LearnerConfig {
            elimination: true,
            ..Self::recommended()
        }
    }

    /// Checks every field's range.
    ///
    /// # Errors
    ///
    /// [`ConfigError::Field`] naming the first field out of range, its value and the allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        fn e(field: &'static str, v: impl std::fmt::Display, allowed: &'static str) -> ConfigError {
            ConfigError::field(field, v, allowed)
        }
        if !(self.gamma >= 0.0 && self.gamma < 1.0) {
            return Err(e("gamma", self.gamma, "in [0, 1)"));
        }
        if self.min_samples_winner < 2 {
            return Err(e(
                "min_samples_winner",
                self.min_samples_winner,
                "at least 2",
            ));
        }
        if !(0.0..=1.0).contains(&self.exploration_epsilon) {
            return Err(e(
                "exploration_epsilon",
                self.exploration_epsilon,
                "in [0, 1]",
            ));
        }
        if !(self.greedy_lower_bound >= 0.0 && self.greedy_lower_bound.is_finite()) {
            return Err(e(
                "greedy_lower_bound",
                self.greedy_lower_bound,
                "finite and >= 0",
            ));
        }
        if !(self.learning_rate_floor >= 0.0 && self.learning_rate_floor < 1.0) {
            return Err(e(
                "learning_rate_floor",
                self.learning_rate_floor,
                "in [0, 1)",
            ));
        }
        if !(self.habituation_time > 0.0 && self.habituation_time.is_finite()) {
            return Err(e(
                "habituation_time",
                self.habituation_time,
                "finite and > 0",
            ));
        }
        if self.generation_min_samples < 1 {
            return Err(e(
                "generation_min_samples",
                self.generation_min_samples,
                "at least 1",
            ));
        }
        if !(self.generation_probability > 0.0 && self.generation_probability <= 1.0) {
            return Err(e(
                "generation_probability",
                self.generation_probability,
                "in (0, 1]",
            ));
        }
        if !(self.generation_probability_decrease >= 0.0
            && self.generation_probability_decrease < 1.0)
        {
            return Err(e(
                "generation_probability_decrease",
                self.generation_probability_decrease,
                "in [0, 1)",
            ));
        }
        if !(0.0..=1.0).contains(&self.generation_probability_increase) {
            return Err(e(
                "generation_probability_increase",
                self.generation_probability_increase,
                "in [0, 1]",
            ));
        }
        if !(self.generation_probability_min > 0.0
            && self.generation_probability_min <= self.generation_probability)
        {
            return Err(e(
                "generation_probability_min",
                self.generation_probability_min,
                "in (0, generation_probability]",
            ));
        }
        if let Some(t) = self.tight_parent_dispersion
            && !(t >= 0.0 && t.is_finite())
        {
            return Err(e("tight_parent_dispersion", t, "finite and >= 0"));
        }
        if let Some(c) = self.max_rules
            && c == 0
        {
            return Err(e("max_rules", c, "at least 1 (omit it for no cap)"));
        }
        if !(self.elimination_level > 0.0 && self.elimination_level < 1.0) {
            return Err(e("elimination_level", self.elimination_level, "in (0, 1)"));
        }
        if let Some(t) = self.elimination_tolerance
            && !(t > 0.0 && t.is_finite())
        {
            return Err(e("elimination_tolerance", t, "finite and > 0"));
        }
        if !(self.target_lower_bound >= 0.0 && self.target_lower_bound.is_finite()) {
            return Err(e(
                "target_lower_bound",
                self.target_lower_bound,
                "finite and >= 0",
            ));
        }
        if self.prune_min_samples > 0 && self.prune_age < 8 {
            return Err(e(
                "prune_age",
                self.prune_age,
                "at least 8 when prune_min_samples > 0",
            ));
        }
        if let Some(k) = self.need_factor
            && !(k >= 0.0 && k.is_finite())
        {
            return Err(e("need_factor", k, "finite and >= 0"));
        }
        if !(self.need_floor >= 0.0 && self.need_floor.is_finite()) {
            return Err(e("need_floor", self.need_floor, "finite and >= 0"));
        }
        if !(self.materialize_probability > 0.0 && self.materialize_probability <= 1.0) {
            return Err(e(
                "materialize_probability",
                self.materialize_probability,
                "in (0, 1]",
            ));
        }
        if let Some(m) = self.materialize_margin
            && !(m >= 0.0 && m.is_finite())
        {
            return Err(e("materialize_margin", m, "finite and >= 0"));
        }
        if self.elimination_min_samples < 2 {
            return Err(e(
                "elimination_min_samples",
                self.elimination_min_samples,
                "at least 2",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn named_configs_are_valid() {
        LearnerConfig::paper().validate().unwrap();
        LearnerConfig::recommended().validate().unwrap();
        LearnerConfig::compact().validate().unwrap();
    }

    #[test]
    fn bad_fields_are_named() {
        type Edit = fn(&mut LearnerConfig);
        let cases: &[(&str, Edit)] = &[
            ("gamma", |c| c.gamma = 1.0),
            ("gamma", |c| c.gamma = -0.1),
            ("gamma", |c| c.gamma = f64::NAN),
            ("min_samples_winner", |c| c.min_samples_winner = 1),
            ("exploration_epsilon", |c| c.exploration_epsilon = 1.5),
            ("exploration_epsilon", |c| c.exploration_epsilon = f64::NAN),
            ("greedy_lower_bound", |c| c.greedy_lower_bound = -1.0),
            ("greedy_lower_bound", |c| {
                c.greedy_lower_bound = f64::INFINITY
            }),
            ("habituation_time", |c| c.habituation_time = 0.0),
            ("learning_rate_floor", |c| c.learning_rate_floor = 1.0),
            ("learning_rate_floor", |c| c.learning_rate_floor = f64::NAN),
            ("generation_min_samples", |c| c.generation_min_samples = 0),
            ("generation_probability", |c| c.generation_probability = 0.0),
            ("generation_probability", |c| c.generation_probability = 1.1),
            ("generation_probability_decrease", |c| {
                c.generation_probability_decrease = 1.0
            }),
            ("generation_probability_increase", |c| {
                c.generation_probability_increase = -0.5
            }),
            ("generation_probability_min", |c| {
                c.generation_probability_min = 0.0
            }),
            ("generation_probability_min", |c| {
                c.generation_probability = 0.5;
                c.generation_probability_min = 0.6
            }),
            ("tight_parent_dispersion", |c| {
                c.tight_parent_dispersion = Some(f64::NAN)
            }),
            ("max_rules", |c| c.max_rules = Some(0)),
            ("elimination_level", |c| c.elimination_level = 0.0),
            ("elimination_level", |c| c.elimination_level = 1.0),
            ("elimination_min_samples", |c| c.elimination_min_samples = 1),
            ("elimination_tolerance", |c| {
                c.elimination_tolerance = Some(0.0)
            }),
            ("elimination_tolerance", |c| {
                c.elimination_tolerance = Some(f64::NAN)
            }),
            ("target_lower_bound", |c| c.target_lower_bound = -0.5),
            ("target_lower_bound", |c| c.target_lower_bound = f64::NAN),
            ("prune_age", |c| {
                c.prune_min_samples = 2;
                c.prune_age = 7
            }),
            ("need_factor", |c| c.need_factor = Some(-1.0)),
            ("need_factor", |c| c.need_factor = Some(f64::NAN)),
            ("need_floor", |c| c.need_floor = -0.1),
            ("need_floor", |c| c.need_floor = f64::INFINITY),
            ("materialize_probability", |c| {
                c.materialize_probability = 0.0
            }),
            ("materialize_margin", |c| c.materialize_margin = Some(-1.0)),
            ("materialize_margin", |c| {
                c.materialize_margin = Some(f64::NAN)
            }),
            ("materialize_probability", |c| {
                c.materialize_probability = 1.5
            }),
            ("materialize_probability", |c| {
                c.materialize_probability = f64::NAN
            }),
        ];
        for (field, edit) in cases {
            let mut c = LearnerConfig::recommended();
            edit(&mut c);
            match c.validate() {
                Err(ConfigError::Field { field: f, .. }) => assert_eq!(f, *field),
                other => panic!("expected an error on {field}, got {other:?}"),
            }
        }
    }

    #[test]
    fn json_round_trip_and_unknown_fields() {
        let c = LearnerConfig::recommended();
        let text = serde_json::to_string(&c).unwrap();
        let back: LearnerConfig = serde_json::from_str(&text).unwrap();
        assert_eq!(back, c);
        // Files written before the optional fields existed still load, with the options off.
        let mut old: serde_json::Value = serde_json::from_str(&text).unwrap();
        for f in [
            "elimination_tolerance",
            "specific_min_samples",
            "greedy_min_samples",
            "target_lower_bound",
            "prune_min_samples",
            "prune_age",
            "need_factor",
            "need_floor",
            "materialize_on_need",
            "materialize_probability",
            "materialize_margin",
            "generation_feedback",
        ] {
            old.as_object_mut().unwrap().remove(f);
        }
        let old_config: LearnerConfig = serde_json::from_value(old).unwrap();
        assert_eq!(old_config.prune_min_samples, 0);
        assert_eq!(old_config.elimination_tolerance, None);
        // The options that are left out when off round-trip when on.
        let on = LearnerConfig {
            need_factor: Some(0.5),
            need_floor: 0.02,
            materialize_on_need: true,
            materialize_probability: 0.5,
            materialize_margin: Some(0.2),
            generation_feedback: true,
            ..LearnerConfig::recommended()
        };
        let on_text = serde_json::to_string(&on).unwrap();
        assert_eq!(serde_json::from_str::<LearnerConfig>(&on_text).unwrap(), on);
        assert!(!text.contains("need_factor") && on_text.contains("need_factor"));
        let bad = text.replacen('{', "{\"bogus\":1,", 1);
        assert!(serde_json::from_str::<LearnerConfig>(&bad).is_err());
    }
}
