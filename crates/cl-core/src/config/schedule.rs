//! The `schedule` section: exploration and the learning rate as functions of the learning step (ours; off in every
//! named configuration).

use serde::{Deserialize, Serialize};

use crate::ConfigError;

/// The longest ramp of a schedule, in learning steps (the learner's step clock saturates at `u32::MAX`).
pub const MAX_SCHEDULE_STEPS: u64 = u32::MAX as u64;

/// A schedule of the exploration and of the learning rate over the learning steps t (the learner's step clock,
/// saved with it).
///
/// - `exploration`: ε(t) falls (or rises) linearly from `selection.exploration` at t = 0 to `exploration.to` at
///   t = `exploration.steps`, and stays there.
/// - `rate_floor`: a floor b(t) on the rate of equation 4, α = max(1/(1 + n), b(t)), b(t) linear from
///   `rate_floor.from` at t = 0 to `rate_floor.to` at t = `rate_floor.steps`, then constant. With b = 0 it is
///   equation 4's running average; a floor b > 0 weighs the targets of a rule geometrically (the last 1/b or so
///   count), the parent algorithm's rule max(b, 1/n) (Venturini's MAM). A floor that falls to 0 forgets the early,
///   biased bootstrapped targets while the values are moving and ends as the running average. It applies to
///   the rate of every real update (with habituation, to α = w / (W + w)); replay keeps its own rate.
///
/// Default: neither (`LearnerConfig::schedule` is `None` in every named configuration: constant ε, equation 4).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Schedule {
    /// ε's ramp (`None`: ε = `selection.exploration` throughout).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exploration: Option<ExplorationRamp>,
    /// The rate's floor (`None`: equation 4's α = 1/(1 + n) throughout).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rate_floor: Option<RateFloor>,
}

/// ε from `selection.exploration` to `to` over `steps` learning steps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExplorationRamp {
    /// ε at the end of the ramp, in [0, 1].
    pub to: f64,
    /// The ramp's length in learning steps, in 1..=2³² − 1.
    pub steps: u64,
}

/// A floor on the rate of equation 4 from `from` to `to` over `steps` learning steps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RateFloor {
    /// The floor at step 0, in [0, 1].
    pub from: f64,
    /// The floor at the end of the ramp and after it, in [0, 1].
    #[serde(default)]
    pub to: f64,
    /// The ramp's length in learning steps, in 1..=2³² − 1.
    pub steps: u64,
}

/// A value linear in the step from `from` at 0 to `to` at `steps`, then constant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Ramp {
    pub from: f64,
    pub to: f64,
    pub steps: u64,
}

impl Ramp {
    /// The value at learning step `t`.
    pub fn at(self, t: u32) -> f64 {
        let t = u64::from(t);
        if t >= self.steps {
            return self.to;
        }
        let s = t as f64 / self.steps as f64;
        self.from + (self.to - self.from) * s
    }
}

/// A checked schedule, as the learner reads it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ScheduleParams {
    /// ε's ramp; `None`: constant.
    pub exploration: Option<Ramp>,
    /// The rate's floor; `None`: none.
    pub rate_floor: Option<Ramp>,
}

fn unit(field: &'static str, x: f64) -> Result<(), ConfigError> {
    if (0.0..=1.0).contains(&x) {
        Ok(())
    } else {
        Err(ConfigError::field(field, x, "in [0, 1]"))
    }
}

fn steps(field: &'static str, n: u64) -> Result<(), ConfigError> {
    if (1..=MAX_SCHEDULE_STEPS).contains(&n) {
        Ok(())
    } else {
        Err(ConfigError::field(field, n, "in 1..=4294967295"))
    }
}

impl Schedule {
    /// Checks the ranges, naming the dotted field; `exploration` is `selection.exploration` (the ramp's start).
    /// `None` when the section schedules nothing.
    pub(crate) fn check(&self, exploration: f64) -> Result<Option<ScheduleParams>, ConfigError> {
        let exploration = match self.exploration {
            Some(e) => {
                unit("schedule.exploration.to", e.to)?;
                steps("schedule.exploration.steps", e.steps)?;
                Some(Ramp {
                    from: exploration,
                    to: e.to,
                    steps: e.steps,
                })
            }
            None => None,
        };
        let rate_floor = match self.rate_floor {
            Some(f) => {
                unit("schedule.rate_floor.from", f.from)?;
                unit("schedule.rate_floor.to", f.to)?;
                steps("schedule.rate_floor.steps", f.steps)?;
                Some(Ramp {
                    from: f.from,
                    to: f.to,
                    steps: f.steps,
                })
            }
            None => None,
        };
        Ok(
            (exploration.is_some() || rate_floor.is_some()).then_some(ScheduleParams {
                exploration,
                rate_floor,
            }),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::LearnerConfig;

    #[test]
    fn a_ramp_is_linear_to_its_end_and_constant_after() {
        let r = Ramp {
            from: 0.4,
            to: 0.0,
            steps: 100,
        };
        assert_eq!(r.at(0), 0.4);
        assert!((r.at(50) - 0.2).abs() < 1e-15);
        assert_eq!(r.at(100), 0.0);
        assert_eq!(r.at(u32::MAX), 0.0);
        let up = Ramp {
            from: 0.0,
            to: 0.1,
            steps: 10,
        };
        assert!((up.at(5) - 0.05).abs() < 1e-15);
    }

    #[test]
    fn an_empty_schedule_schedules_nothing_and_is_not_written() {
        assert_eq!(Schedule::default().check(0.4).unwrap(), None);
        let mut c = LearnerConfig::recommended();
        let before = serde_json::to_string(&c).unwrap();
        assert!(!before.contains("schedule"));
        c.schedule = Some(Schedule::default());
        assert!(c.check().unwrap().params.schedule.is_none());
    }

    #[test]
    fn out_of_range_fields_are_refused_by_name() {
        let cases = [
            (
                Schedule {
                    exploration: Some(ExplorationRamp { to: 1.5, steps: 10 }),
                    rate_floor: None,
                },
                "schedule.exploration.to",
            ),
            (
                Schedule {
                    exploration: Some(ExplorationRamp { to: 0.1, steps: 0 }),
                    rate_floor: None,
                },
                "schedule.exploration.steps",
            ),
            (
                Schedule {
                    exploration: None,
                    rate_floor: Some(RateFloor {
                        from: f64::NAN,
                        to: 0.0,
                        steps: 10,
                    }),
                },
                "schedule.rate_floor.from",
            ),
            (
                Schedule {
                    exploration: None,
                    rate_floor: Some(RateFloor {
                        from: 0.1,
                        to: -0.1,
                        steps: 10,
                    }),
                },
                "schedule.rate_floor.to",
            ),
            (
                Schedule {
                    exploration: None,
                    rate_floor: Some(RateFloor {
                        from: 0.1,
                        to: 0.0,
                        steps: MAX_SCHEDULE_STEPS + 1,
                    }),
                },
                "schedule.rate_floor.steps",
            ),
        ];
        for (schedule, name) in cases {
            let mut c = LearnerConfig::recommended();
            c.schedule = Some(schedule);
            match c.check() {
                Err(ConfigError::Field { field, .. }) => assert_eq!(field, name),
                other => panic!("{name}: {other:?}"),
            }
        }
    }

    #[test]
    fn a_schedule_round_trips_through_json() {
        let mut c = LearnerConfig::recommended();
        c.schedule = Some(Schedule {
            exploration: Some(ExplorationRamp {
                to: 0.05,
                steps: 250_000,
            }),
            rate_floor: Some(RateFloor {
                from: 0.1,
                to: 0.0,
                steps: 100_000,
            }),
        });
        let json = serde_json::to_string(&c).unwrap();
        assert_eq!(serde_json::from_str::<LearnerConfig>(&json).unwrap(), c);
        let valid = c.check().unwrap();
        let back: crate::ValidConfig =
            serde_json::from_str(&serde_json::to_string(&valid).unwrap()).unwrap();
        assert_eq!(back, valid);
        assert_eq!(back.params, valid.params);
        let unknown = json.replace("\"to\":0.05", "\"to\":0.05,\"shape\":1");
        assert!(serde_json::from_str::<LearnerConfig>(&unknown).is_err());
    }

    proptest::proptest! {
        /// The ramp's value stays between its ends and reaches the end at its length.
        #[test]
        fn a_ramp_stays_between_its_ends(
            from in 0.0f64..=1.0,
            to in 0.0f64..=1.0,
            steps in 1u64..1_000_000,
            t in 0u32..2_000_000,
        ) {
            let r = Ramp { from, to, steps };
            let v = r.at(t);
            proptest::prop_assert!(v >= from.min(to) - 1e-15 && v <= from.max(to) + 1e-15);
            if u64::from(t) >= steps {
                proptest::prop_assert_eq!(v, to);
            }
        }
    }
}
