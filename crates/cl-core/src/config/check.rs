//! [`LearnerConfig::check`]: every range and every combination checked once, into the [`ValidConfig`] that the
//! learner runs on.

use std::sync::Arc;

use cl_stats::SimilarityTest;
use serde::{Deserialize, Serialize};

use super::params::{
    Compared, EliminationParams, GenerationParams, GreedyParams, NeedTest, NewViews, Params,
    Probabilities, PruningParams, SelectionParams, TargetParams, TargetSteps, TestParams, Trigger,
};
use super::sections::{Elimination, LearnerConfig, NewViewRules, Parents, Similarity};
use crate::ConfigError;

/// A configuration that passed [`LearnerConfig::check`]: the only kind [`crate::Learner::new`] takes.
///
/// It keeps the sections it was made from ([`ValidConfig::sections`]) and serializes as them; deserializing checks
/// again. The similarity test's critical values are computed once here and shared by every clone.
///
/// # Examples
///
/// ```
/// use cl_core::{ConfigError, LearnerConfig};
///
/// let mut config = LearnerConfig::paper();
/// config.target.gamma = 1.0;
/// match config.check() {
///     Err(ConfigError::Field { field, .. }) => assert_eq!(field, "target.gamma"),
///     other => panic!("{other:?}"),
/// }
/// # Ok::<(), ConfigError>(())
/// ```
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(into = "LearnerConfig", try_from = "LearnerConfig")]
pub struct ValidConfig {
    sections: LearnerConfig,
    pub(crate) params: Params,
    pub(crate) test: Option<Arc<SimilarityTest>>,
}

impl PartialEq for ValidConfig {
    fn eq(&self, other: &Self) -> bool {
        self.sections == other.sections
    }
}

impl ValidConfig {
    /// The sections this configuration was checked from.
    pub fn sections(&self) -> &LearnerConfig {
        &self.sections
    }
}

impl From<ValidConfig> for LearnerConfig {
    fn from(v: ValidConfig) -> Self {
        v.sections
    }
}

impl TryFrom<LearnerConfig> for ValidConfig {
    type Error = ConfigError;
    fn try_from(c: LearnerConfig) -> Result<Self, ConfigError> {
        c.check()
    }
}

/// The longest n-step target (`target.steps`).
pub const MAX_TARGET_STEPS: u32 = 16;

fn e(field: &'static str, v: impl std::fmt::Display, allowed: &'static str) -> ConfigError {
    ConfigError::field(field, v, allowed)
}

fn unit(field: &'static str, x: f64, lo_open: bool, hi_open: bool) -> Result<(), ConfigError> {
    let lo = if lo_open { x > 0.0 } else { x >= 0.0 };
    let hi = if hi_open { x < 1.0 } else { x <= 1.0 };
    if lo && hi {
        return Ok(());
    }
    let allowed = match (lo_open, hi_open) {
        (false, false) => "in [0, 1]",
        (false, true) => "in [0, 1)",
        (true, false) => "in (0, 1]",
        (true, true) => "in (0, 1)",
    };
    Err(e(field, x, allowed))
}

fn non_negative(field: &'static str, x: f64) -> Result<(), ConfigError> {
    if x >= 0.0 && x.is_finite() {
        Ok(())
    } else {
        Err(e(field, x, "finite and >= 0"))
    }
}

impl LearnerConfig {
    /// Checks every field's range and every combination, and builds the similarity test once.
    ///
    /// # Errors
    ///
    /// [`ConfigError::Field`] naming the first field out of range (dotted, as in the TOML / JSON form), its value
    /// and the allowed range; [`ConfigError::Conflict`] naming a field that needs another one.
    pub fn check(&self) -> Result<ValidConfig, ConfigError> {
        let params = self.params()?;
        let test = match self.elimination {
            Elimination::Remove { ref test, .. } | Elimination::FeedbackOnly { ref test } => {
                match test.similarity {
                    Similarity::Welch { level } => {
                        Some(Arc::new(SimilarityTest::new(level).map_err(|_| {
                            e("elimination.test.similarity.level", level, "in (0, 1)")
                        })?))
                    }
                    Similarity::Equivalence { .. } => None,
                }
            }
            Elimination::Off => None,
        };
        Ok(ValidConfig {
            sections: self.clone(),
            params,
            test,
        })
    }

    /// The checks in the order that decides which error a configuration with several is refused with.
    fn params(&self) -> Result<Params, ConfigError> {
        let habituation_time = self.check_selection_and_learning()?;
        let (new_views, need) = self.check_generation()?;
        let pruning = self.pruning()?;
        let budget = self.budget()?;
        let error_trigger = self.error_trigger()?;
        let replay = self.replay.as_ref().map(|r| r.check()).transpose()?;
        let schedule = match &self.schedule {
            Some(s) => s.check(self.selection.exploration)?,
            None => None,
        };
        let elimination = self.check_elimination()?;
        let (sel, tgt, prob) = (&self.selection, &self.target, &self.generation.probability);
        Ok(Params {
            selection: SelectionParams {
                winner: sel.winner,
                min_samples: sel.min_samples,
                exploration: sel.exploration,
            },
            target: TargetParams {
                gamma: tgt.gamma,
                winner: tgt.winner,
                steps: match (tgt.steps, tgt.watkins) {
                    (1, _) => TargetSteps::OneStep,
                    (steps, false) => TargetSteps::NStep { steps },
                    (steps, true) => TargetSteps::Watkins { steps },
                },
            },
            greedy: GreedyParams {
                lower_bound: self.evaluation.lower_bound,
                compared: if self.evaluation.same_order {
                    Compared::HighestOrder
                } else {
                    Compared::EveryAction
                },
            },
            habituation_time,
            generation: GenerationParams {
                min_samples: self.generation.min_samples,
                new_views,
                trigger: match (error_trigger, need) {
                    (Some(t), _) => Trigger::Error(t),
                    (None, Some(n)) => Trigger::Need(n),
                    (None, None) => Trigger::Always,
                },
                probability: Probabilities {
                    initial: prob.initial,
                    decrease: prob.decrease,
                    increase: prob.increase,
                    min: prob.min,
                },
                parents: match self.generation.parents {
                    Parents::Uniform => None,
                    Parents::Closer { scale } => Some(scale),
                },
            },
            budget,
            elimination,
            pruning,
            replay,
            schedule,
        })
    }

    /// The selection, target, evaluation and learning-rate sections; returns habituation's time, if on.
    fn check_selection_and_learning(&self) -> Result<Option<f64>, ConfigError> {
        let (sel, tgt) = (&self.selection, &self.target);
        if !(tgt.gamma >= 0.0 && tgt.gamma < 1.0) {
            return Err(e("target.gamma", tgt.gamma, "in [0, 1)"));
        }
        if !(1..=MAX_TARGET_STEPS).contains(&tgt.steps) {
            return Err(e("target.steps", tgt.steps, "in 1..=16"));
        }
        if tgt.watkins && tgt.steps == 1 {
            return Err(e("target.watkins", true, "true only with target.steps > 1"));
        }
        if sel.min_samples < 2 {
            return Err(e("selection.min_samples", sel.min_samples, "at least 2"));
        }
        unit("selection.exploration", sel.exploration, false, false)?;
        non_negative("evaluation.lower_bound", self.evaluation.lower_bound)?;
        let habituation_time = self.learning_rate.habituation.as_ref().map(|h| h.time);
        if let Some(t) = habituation_time
            && !(t > 0.0 && t.is_finite())
        {
            return Err(e("learning_rate.habituation.time", t, "finite and > 0"));
        }
        Ok(habituation_time)
    }

    /// The generation section: its ranges, how a new view's rules are created, and the need test.
    fn check_generation(&self) -> Result<(NewViews, Option<NeedTest>), ConfigError> {
        let generation = &self.generation;
        if generation.min_samples < 1 {
            return Err(e(
                "generation.min_samples",
                generation.min_samples,
                "at least 1",
            ));
        }
        let prob = &generation.probability;
        unit("generation.probability.initial", prob.initial, true, false)?;
        unit(
            "generation.probability.decrease",
            prob.decrease,
            false,
            true,
        )?;
        unit(
            "generation.probability.increase",
            prob.increase,
            false,
            false,
        )?;
        if !(prob.min > 0.0 && prob.min <= prob.initial) {
            return Err(e(
                "generation.probability.min",
                prob.min,
                "in (0, generation.probability.initial]",
            ));
        }
        if generation.max_rules == Some(0) {
            return Err(e(
                "generation.max_rules",
                0,
                "at least 1 (omit it for no cap)",
            ));
        }
        let need = match &generation.need {
            Some(n) => {
                non_negative("generation.need.factor", n.factor)?;
                non_negative("generation.need.floor", n.floor)?;
                Some(NeedTest {
                    factor: n.factor,
                    floor: n.floor,
                })
            }
            None => None,
        };
        let new_views = match generation.rules {
            NewViewRules::ExecutedAction => NewViews::ExecutedAction,
            NewViewRules::AllActions => NewViews::AllActions,
            NewViewRules::OnFirstUse {
                only_on_need: false,
            } => NewViews::OnFirstUse,
            NewViewRules::OnFirstUse { only_on_need: true } => NewViews::OnFirstUseAtNeed,
        };
        if new_views == NewViews::OnFirstUseAtNeed && need.is_none() && generation.trigger.is_none()
        {
            return Err(ConfigError::Conflict {
                field: "generation.rules.on_first_use.only_on_need",
                needs: "generation.need",
            });
        }
        Ok((new_views, need))
    }

    /// The elimination section.
    fn check_elimination(&self) -> Result<EliminationParams, ConfigError> {
        let test = match &self.elimination {
            Elimination::Off => return Ok(EliminationParams::Off),
            Elimination::Remove { test, .. } | Elimination::FeedbackOnly { test } => test,
        };
        if test.min_samples < 2 {
            return Err(e(
                "elimination.test.min_samples",
                test.min_samples,
                "at least 2",
            ));
        }
        let tolerance = match test.similarity {
            Similarity::Welch { level } => {
                unit("elimination.test.similarity.level", level, true, true)?;
                None
            }
            Similarity::Equivalence { tolerance } => {
                if !(tolerance > 0.0 && tolerance.is_finite()) {
                    return Err(e(
                        "elimination.test.similarity.tolerance",
                        tolerance,
                        "finite and > 0",
                    ));
                }
                Some(tolerance)
            }
        };
        let test = TestParams {
            min_samples: test.min_samples,
            schedule: test.schedule,
            tolerance,
        };
        Ok(match self.elimination {
            Elimination::Remove {
                untested_siblings, ..
            } => EliminationParams::Remove {
                test,
                untested_siblings,
            },
            _ => EliminationParams::FeedbackOnly { test },
        })
    }

    /// The pruning section, checked.
    fn pruning(&self) -> Result<Option<PruningParams>, ConfigError> {
        Ok(match &self.pruning {
            Some(pr) => {
                if pr.min_samples < 1 {
                    return Err(e("pruning.min_samples", pr.min_samples, "at least 1"));
                }
                if pr.age < 8 {
                    return Err(e("pruning.age", pr.age, "at least 8"));
                }
                Some(PruningParams {
                    min_samples: pr.min_samples,
                    age: pr.age,
                })
            }
            None => None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::sections::{Habituation, Need, Pruning, RedundancyTest, Selection};
    use super::*;
    use crate::config::FlatConfig;

    #[test]
    fn named_configs_check() {
        for c in [
            LearnerConfig::paper(),
            LearnerConfig::recommended(),
            LearnerConfig::compact(),
        ] {
            assert_eq!(c.check().unwrap().sections(), &c);
        }
        assert_eq!(LearnerConfig::default(), LearnerConfig::recommended());
    }

    #[test]
    fn bad_fields_are_named() {
        type Edit = fn(&mut LearnerConfig);
        fn welch(c: &mut LearnerConfig, level: f64) {
            c.elimination = Elimination::Remove {
                test: RedundancyTest {
                    similarity: Similarity::Welch { level },
                    ..RedundancyTest::default()
                },
                untested_siblings: false,
            }
        }
        let cases: &[(&str, Edit)] = &[
            ("target.gamma", |c| c.target.gamma = 1.0),
            ("target.gamma", |c| c.target.gamma = f64::NAN),
            ("target.watkins", |c| c.target.watkins = true),
            ("selection.min_samples", |c| c.selection.min_samples = 1),
            ("selection.exploration", |c| c.selection.exploration = 1.5),
            ("evaluation.lower_bound", |c| {
                c.evaluation.lower_bound = f64::INFINITY
            }),
            ("learning_rate.habituation.time", |c| {
                c.learning_rate.habituation = Some(Habituation { time: 0.0 })
            }),
            ("generation.min_samples", |c| c.generation.min_samples = 0),
            ("generation.probability.initial", |c| {
                c.generation.probability.initial = 0.0
            }),
            ("generation.probability.decrease", |c| {
                c.generation.probability.decrease = 1.0
            }),
            ("generation.probability.increase", |c| {
                c.generation.probability.increase = -0.5
            }),
            ("generation.probability.min", |c| {
                c.generation.probability.initial = 0.5;
                c.generation.probability.min = 0.6
            }),
            ("generation.max_rules", |c| c.generation.max_rules = Some(0)),
            ("generation.need.factor", |c| {
                c.generation.need = Some(Need {
                    factor: f64::NAN,
                    floor: 0.0,
                })
            }),
            ("generation.need.floor", |c| {
                c.generation.need = Some(Need {
                    factor: 1.0,
                    floor: -0.1,
                })
            }),
            ("elimination.test.similarity.level", |c| welch(c, 0.0)),
            ("elimination.test.similarity.level", |c| welch(c, 1.0)),
            ("elimination.test.min_samples", |c| {
                c.elimination = Elimination::FeedbackOnly {
                    test: RedundancyTest {
                        min_samples: 1,
                        ..RedundancyTest::default()
                    },
                }
            }),
            ("elimination.test.similarity.tolerance", |c| {
                c.elimination = Elimination::FeedbackOnly {
                    test: RedundancyTest {
                        similarity: Similarity::Equivalence { tolerance: 0.0 },
                        ..RedundancyTest::default()
                    },
                }
            }),
            ("pruning.age", |c| {
                c.pruning = Some(Pruning {
                    min_samples: 2,
                    age: 7,
                })
            }),
            ("pruning.min_samples", |c| {
                c.pruning = Some(Pruning {
                    min_samples: 0,
                    age: 100,
                })
            }),
        ];
        for (field, edit) in cases {
            let mut c = LearnerConfig::recommended();
            edit(&mut c);
            match c.check() {
                Err(ConfigError::Field { field: f, .. }) => assert_eq!(f, *field),
                other => panic!("expected an error on {field}, got {other:?}"),
            }
        }
    }

    #[test]
    fn a_field_without_the_field_it_needs_is_refused() {
        let mut c = LearnerConfig::recommended();
        c.generation.rules = NewViewRules::OnFirstUse { only_on_need: true };
        assert_eq!(
            c.check().unwrap_err(),
            ConfigError::Conflict {
                field: "generation.rules.on_first_use.only_on_need",
                needs: "generation.need",
            }
        );
        c.generation.need = Some(Need {
            factor: 1.0,
            floor: 0.0,
        });
        assert_eq!(
            c.check().unwrap().params.generation.new_views,
            NewViews::OnFirstUseAtNeed
        );
    }

    #[test]
    fn json_round_trip_defaults_and_unknown_fields() {
        for c in [LearnerConfig::paper(), LearnerConfig::compact()] {
            let text = serde_json::to_string(&c).unwrap();
            assert_eq!(serde_json::from_str::<LearnerConfig>(&text).unwrap(), c);
            let valid: ValidConfig = serde_json::from_str(&text).unwrap();
            assert_eq!(valid.sections(), &c);
        }
        // Sections and fields left out take recommended()'s values.
        let partial: LearnerConfig =
            serde_json::from_str(r#"{"selection": {"exploration": 0.1}}"#).unwrap();
        let mut want = LearnerConfig::recommended();
        want.selection.exploration = 0.1;
        assert_eq!(partial, want);
        let err = serde_json::from_str::<LearnerConfig>(r#"{"selection": {"bogus": 1}}"#)
            .unwrap_err()
            .to_string();
        assert!(err.contains("bogus"), "{err}");
        // A configuration that does not check is refused while deserializing a ValidConfig.
        assert!(serde_json::from_str::<ValidConfig>(r#"{"target": {"gamma": 2.0}}"#).is_err());
    }

    #[test]
    fn flat_configs_map_onto_sections_and_refuse_removed_options() {
        let flat = |extra: &str| -> FlatConfig {
            let base = r#""eliminate_untested_siblings": false, "elimination": true, "elimination_level": 0.05,
                "elimination_min_samples": 20, "elimination_schedule": "doubling", "exploration_epsilon": 0.15,
                "gamma": 0.7, "generate_all_actions": true, "generation_min_samples": 5,
                "generation_probability": 1.0, "generation_probability_decrease": 0.1,
                "generation_probability_increase": 0.0, "generation_probability_min": 0.01,
                "greedy_lower_bound": 1.0, "habituation": false, "habituation_time": 20.0,
                "learning_rate_floor": 0.0, "materialize_on_use": true, "min_samples_winner": 2,
                "target_winner": "deterministic", "winner": "most_specific""#;
            serde_json::from_str(&format!("{{{base}{extra}}}")).unwrap()
        };
        // A flat file of recommended() as it was then (ε = 0.15) with the paper's elimination (compact() before its
        // capacity).
        let recommended = LearnerConfig::recommended();
        let welch = LearnerConfig {
            selection: Selection {
                exploration: 0.15,
                ..recommended.selection.clone()
            },
            elimination: LearnerConfig::paper().elimination,
            ..recommended
        };
        assert_eq!(flat("").into_sections().unwrap(), welch);
        assert_eq!(
            flat(r#", "target_lower_bound": 0.5"#).into_sections(),
            Err(ConfigError::Removed {
                field: "target_lower_bound"
            })
        );
        let on_need =
            flat(r#", "need_factor": 1.0, "need_floor": 0.05, "materialize_on_need": true"#)
                .into_sections()
                .unwrap();
        assert_eq!(
            on_need.generation.rules,
            NewViewRules::OnFirstUse { only_on_need: true }
        );
    }
}
