//! The schedule's hooks ([`crate::Schedule`]): ε and the floor of equation 4's rate at the learner's step clock.
//! Without a schedule both return the configuration's constant ε and equation 4's α unchanged.

use super::Learner;

impl Learner {
    /// ε at the current learning step: `selection.exploration`, or its ramp's value.
    pub(super) fn exploration(&self) -> f64 {
        let eps = self.config.params.selection.exploration;
        match self.config.params.schedule {
            Some(s) => s.exploration.map_or(eps, |r| r.at(self.step)),
            None => eps,
        }
    }

    /// The rate of a rule's update at the current learning step: `alpha` (equation 4's, or habituation's), raised
    /// to the scheduled floor if there is one.
    pub(super) fn scheduled_rate(&self, alpha: f64) -> f64 {
        match self.config.params.schedule.and_then(|s| s.rate_floor) {
            Some(floor) => alpha.max(floor.at(self.step)),
            None => alpha,
        }
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;
    use rand::rngs::Xoshiro256PlusPlus;
    use rand::{RngExt, SeedableRng};

    use crate::{
        Detector, ExplorationRamp, Learner, LearnerConfig, Problem, RateFloor, Schedule, Situation,
    };

    fn one_rule(config: LearnerConfig) -> (Learner, Situation) {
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

    fn q_after(floor: Option<RateFloor>, targets: &[f64]) -> f64 {
        let mut config = LearnerConfig::recommended();
        config.schedule = Some(Schedule {
            exploration: None,
            rate_floor: floor,
        });
        let (mut l, s) = one_rule(config);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(0);
        for &t in targets {
            l.learn(&s, 0, t, &s, &mut rng).unwrap();
        }
        l.rules().next().unwrap().estimate.q()
    }

    #[test]
    fn a_rate_floor_weighs_recent_targets_and_a_fallen_one_is_equation_4() {
        let targets = [0.0, 0.0, 4.0];
        assert!((q_after(None, &targets) - 4.0 / 3.0).abs() < 1e-12);
        let half = RateFloor {
            from: 0.5,
            to: 0.5,
            steps: 1,
        };
        // α = max(1/(1 + n), 0.5): 1, 0.5, 0.5.
        assert_eq!(q_after(Some(half), &targets), 2.0);
        let last = RateFloor {
            from: 1.0,
            to: 1.0,
            steps: 1,
        };
        assert_eq!(q_after(Some(last), &targets), 4.0);
        // A floor that is 0 from step 1 on: the first sample sets q (α = 1 always), then equation 4.
        let fallen = RateFloor {
            from: 0.9,
            to: 0.0,
            steps: 1,
        };
        assert_eq!(q_after(Some(fallen), &[0.0, 3.0, 6.0]), 3.0);
    }

    /// Two detectors of 3 features and 3 actions on a random walk whose reward depends on both; the learner after
    /// `steps` steps and the actions it selected.
    fn walk(config: &LearnerConfig, steps: usize, seed: u64) -> (Learner, Vec<usize>) {
        let p = Problem::new(
            (0..2)
                .map(|i| Detector::uniform(format!("d{i}"), 3, 0.0, 3.0).unwrap())
                .collect(),
            vec!["a".into(), "b".into(), "c".into()],
            &[],
        )
        .unwrap();
        let mut l = Learner::new(p.clone(), config.check().unwrap());
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut f = [1u16, 1];
        let mut s = p.situation_from_features(&f).unwrap();
        let mut actions = Vec::with_capacity(steps);
        for _ in 0..steps {
            let a = l.select(&s, &mut rng).unwrap();
            actions.push(a);
            let good = usize::from((f[0] + f[1]) % 3);
            let r = if a == good { 0.0 } else { -1.0 } + rng.random::<f64>() * 0.1;
            let d = rng.random_range(0..2usize);
            f[d] = (f[d] + rng.random_range(1..3u16)) % 3;
            let next = p.situation_from_features(&f).unwrap();
            l.learn(&s, a, r, &next, &mut rng).unwrap();
            s = next;
        }
        (l, actions)
    }

    #[test]
    fn an_exploration_ramp_to_zero_stops_the_random_actions_at_its_end() {
        let mut config = LearnerConfig::recommended();
        config.selection.exploration = 1.0;
        config.schedule = Some(Schedule {
            exploration: Some(ExplorationRamp {
                to: 0.0,
                steps: 200,
            }),
            rate_floor: None,
        });
        let (l, _) = walk(&config, 200, 3);
        let at_end = l.counters().explorations;
        // ε falls from 1 to 0: about half of the first 200 selections explore.
        assert!((60..=140).contains(&at_end), "{at_end}");
        let (l, _) = walk(&config, 600, 3);
        assert_eq!(l.counters().explorations, at_end);
    }

    #[test]
    fn a_schedule_round_trips_through_the_rule_file() {
        let mut config = LearnerConfig::recommended();
        config.schedule = Some(Schedule {
            exploration: Some(ExplorationRamp {
                to: 0.05,
                steps: 400,
            }),
            rate_floor: Some(RateFloor {
                from: 0.2,
                to: 0.0,
                steps: 300,
            }),
        });
        let (l, _) = walk(&config, 150, 9);
        let text = l.to_json().unwrap();
        assert!(text.contains("rate_floor"));
        let loaded = Learner::from_json(&text).unwrap();
        assert_eq!(loaded.config(), l.config());
        assert_eq!(loaded.to_json().unwrap(), text);
        let rules = |l: &Learner| {
            l.rules()
                .map(|r| (r.action, r.estimate.q().to_bits(), r.estimate.n()))
                .collect::<Vec<_>>()
        };
        assert_eq!(rules(&loaded), rules(&l));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(16))]

        /// A schedule that keeps ε at `selection.exploration` and a floor of 0 makes the decisions and the rules of
        /// no schedule, bit for bit.
        #[test]
        fn a_schedule_that_schedules_no_change_is_no_schedule(
            seed in 0u64..1_000,
            eps in 0.0f64..=1.0,
            steps in 1u64..5_000,
        ) {
            let mut plain = LearnerConfig::recommended();
            plain.selection.exploration = eps;
            let mut same = plain.clone();
            same.schedule = Some(Schedule {
                exploration: Some(ExplorationRamp { to: eps, steps }),
                rate_floor: Some(RateFloor { from: 0.0, to: 0.0, steps }),
            });
            let (a, acts_a) = walk(&plain, 300, seed);
            let (b, acts_b) = walk(&same, 300, seed);
            prop_assert_eq!(acts_a, acts_b);
            let listing = |l: &Learner| l
                .rules()
                .map(|r| (r.action, r.estimate.q().to_bits(), r.estimate.e2().to_bits()))
                .collect::<Vec<_>>();
            prop_assert_eq!(listing(&a), listing(&b));
        }
    }
}
