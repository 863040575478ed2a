//! The configuration's version-1 form: one flat list of fields, as the rule files of format version 1 and the
//! reports written before the sections embed it. It still loads: [`FlatConfig::into_sections`] maps it onto
//! [`LearnerConfig`], with the same decisions.

use serde::{Deserialize, Serialize};

use super::sections::{
    Elimination, EliminationSchedule, Evaluation, Generation, GenerationProbability, Habituation,
    LearnerConfig, LearningRate, Need, NewViewRules, Parents, Pruning, RedundancyTest, Selection,
    Similarity, Target, TargetWinner, WinnerRule,
};
use crate::ConfigError;

/// The flat (version-1) form of the configuration, field by field as it was written.
///
/// Fields whose options were removed (`learning_rate_floor`, `tight_parent_dispersion`, `specific_min_samples`,
/// `greedy_min_samples`, `target_lower_bound`, `materialize_probability`, `materialize_margin`) still parse;
/// [`FlatConfig::into_sections`] accepts them only at their "off" value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FlatConfig {
    /// γ, the discount factor of the Bellman target (equation 3), in [0, 1).
    pub gamma: f64,
    /// Which active rule is an action's winner (equations 1–2).
    pub winner: WinnerRule,
    /// Minimum samples n for a rule to compete for winner, at least 2 (equation 1 needs f = n − 1 ≥ 1).
    pub min_samples_winner: u32,
    /// ε, the probability of a uniformly random action in learning mode (`Learner::select`), in [0, 1].
    /// The paper relies only on the exploration of equations 1–2 (ε = 0).
    pub exploration_epsilon: f64,
    /// How the next situation's winners are chosen for the target of equation 3.
    pub target_winner: TargetWinner,
    /// k ≥ 0: `Learner::greedy` ranks each action's winner by q − k · sqrt(e²/n) (0: by q).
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
    /// As `specific_min_samples`, for `Learner::greedy` only (evaluation mode); 0: the same threshold as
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

impl FlatConfig {
    /// The sectioned configuration with the same decisions.
    ///
    /// `materialize_on_use` without `generate_all_actions`, `materialize_on_need` without `need_factor` and
    /// `need_floor` without `need_factor` had no effect, and are dropped.
    ///
    /// # Errors
    ///
    /// [`ConfigError::Removed`] naming a removed option that is set (not at its "off" value).
    pub(crate) fn into_sections(self) -> Result<LearnerConfig, ConfigError> {
        self.check_removed()?;
        let rules = self.new_view_rules();
        let elimination = self.elimination_section();
        Ok(LearnerConfig {
            selection: Selection {
                winner: self.winner,
                min_samples: self.min_samples_winner,
                exploration: self.exploration_epsilon,
            },
            target: Target {
                gamma: self.gamma,
                winner: self.target_winner,
                steps: 1,
                watkins: false,
            },
            evaluation: Evaluation {
                lower_bound: self.greedy_lower_bound,
                same_order: false,
            },
            learning_rate: LearningRate {
                habituation: self.habituation.then_some(Habituation {
                    time: self.habituation_time,
                }),
            },
            generation: Generation {
                min_samples: self.generation_min_samples,
                rules,
                probability: GenerationProbability {
                    initial: self.generation_probability,
                    decrease: self.generation_probability_decrease,
                    increase: self.generation_probability_increase,
                    min: self.generation_probability_min,
                },
                max_rules: self.max_rules,
                need: self.need_factor.map(|factor| Need {
                    factor,
                    floor: self.need_floor,
                }),
                trigger: None,
                parents: Parents::Uniform,
            },
            capacity: None,
            elimination,
            pruning: (self.prune_min_samples > 0).then_some(Pruning {
                min_samples: self.prune_min_samples,
                age: self.prune_age,
            }),
            replay: None,
            schedule: None,
        })
    }

    /// Refuses a removed option that is set (not at its "off" value), naming it.
    fn check_removed(&self) -> Result<(), ConfigError> {
        let removed = [
            ("learning_rate_floor", self.learning_rate_floor != 0.0),
            (
                "tight_parent_dispersion",
                self.tight_parent_dispersion.is_some(),
            ),
            ("specific_min_samples", self.specific_min_samples != 0),
            ("greedy_min_samples", self.greedy_min_samples != 0),
            ("target_lower_bound", self.target_lower_bound != 0.0),
            (
                "materialize_probability",
                self.materialize_probability != 1.0,
            ),
            ("materialize_margin", self.materialize_margin.is_some()),
        ];
        match removed.into_iter().find(|(_, set)| *set) {
            Some((field, _)) => Err(ConfigError::Removed { field }),
            None => Ok(()),
        }
    }

    /// How a new view's rules are created, from the three flat flags (`materialize_on_need` needs `need_factor`).
    fn new_view_rules(&self) -> NewViewRules {
        match (self.generate_all_actions, self.materialize_on_use) {
            (false, _) => NewViewRules::ExecutedAction,
            (true, false) => NewViewRules::AllActions,
            (true, true) => NewViewRules::OnFirstUse {
                only_on_need: self.materialize_on_need && self.need_factor.is_some(),
            },
        }
    }

    /// The elimination section, from the flat elimination fields.
    fn elimination_section(&self) -> Elimination {
        let test = RedundancyTest {
            similarity: match self.elimination_tolerance {
                Some(tolerance) => Similarity::Equivalence { tolerance },
                None => Similarity::Welch {
                    level: self.elimination_level,
                },
            },
            min_samples: self.elimination_min_samples,
            schedule: self.elimination_schedule,
        };
        if self.elimination {
            Elimination::Remove {
                test,
                untested_siblings: self.eliminate_untested_siblings,
            }
        } else if self.generation_feedback {
            Elimination::FeedbackOnly { test }
        } else {
            Elimination::Off
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_flat_configurations_of_version_1_reports_map_onto_sections() {
        // Version-1 reports were written when `recommended()` explored with ε = 0.15.
        let mut then = LearnerConfig::recommended();
        then.selection.exploration = 0.15;
        let configs: std::collections::BTreeMap<String, FlatConfig> = serde_json::from_str(
            include_str!("../../tests/cl-core/fixtures/report-configs-v1.json"),
        )
        .unwrap();
        assert_eq!(configs["cl"].clone().into_sections().unwrap(), then);
        assert_eq!(
            configs["cl_paper"].clone().into_sections().unwrap(),
            LearnerConfig::paper()
        );
    }
}
