//! Property tests of the rule set's invariants and of rule redundancy, on random small problems and random training.

mod common;

use std::collections::HashSet;

use cl_core::{
    Capacity, CapacitySchedule, Consolidate, Dominated, Elimination, EliminationSchedule,
    ErrorScale, ErrorTrigger, Habituation, Learner, LearnerConfig, Parents, Protect,
    RedundancyTest, Replay, RuleInfo, Similarity, Subsume, Victim, WinnerRule,
};
use cl_stats::SimilarityTest;
use common::*;
use proptest::prelude::*;
use rand::RngExt;

/// The view of a rule as (detector, feature) pairs.
fn view(r: &RuleInfo<'_>) -> Vec<(usize, u16)> {
    r.conditions
        .iter()
        .map(|c| (c.detector, c.feature))
        .collect()
}

/// Whether view `g` is a proper subset of view `r`.
fn includes(r: &[(usize, u16)], g: &[(usize, u16)]) -> bool {
    g.len() < r.len() && g.iter().all(|x| r.contains(x))
}

/// The redundancy criterion, written from its definition: `r` redundant with `g` when `g`'s view is properly
/// included in `r`'s, same action, both tested (enough samples), and similar q estimates.
fn redundant(test: &SimilarityTest, min: u32, r: &RuleInfo<'_>, g: &RuleInfo<'_>) -> bool {
    r.action == g.action
        && includes(&view(r), &view(g))
        && r.estimate.n() >= min
        && g.estimate.n() >= min
        && test.similar(&r.estimate, &g.estimate)
}

fn config(kind: u8, min_gen: u32, min_elim: u32, every: bool) -> LearnerConfig {
    let mut c = match kind {
        0 | 5 => LearnerConfig::paper(),
        1 | 4 | 6 | 7 => LearnerConfig::recommended(),
        _ => LearnerConfig::compact(),
    };
    c.generation.min_samples = min_gen;
    let test = RedundancyTest {
        similarity: Similarity::Welch { level: 0.05 },
        min_samples: min_elim,
        schedule: if every {
            EliminationSchedule::EveryUpdate
        } else {
            EliminationSchedule::Doubling
        },
    };
    c.elimination = match c.elimination {
        Elimination::Off => Elimination::Off,
        _ => Elimination::Remove {
            test,
            untested_siblings: false,
        },
    };
    if kind == 3 {
        c.selection.winner = WinnerRule::Dispersion;
        c.learning_rate.habituation = Some(Habituation { time: 20.0 });
    }
    if kind >= 4 {
        // The rule-economy options: a capacity (its size set by the caller), and for the paper's learner the error
        // trigger and the parents' bias.
        let victims = [
            Victim::LeastSamples,
            Victim::LeastRecent,
            Victim::Redundant,
            Victim::Crowded,
        ];
        c.capacity = Some(Capacity {
            max_rules: usize::MAX,
            victim: victims[(min_gen + min_elim) as usize % victims.len()],
            candidates: 1 + min_elim % 5,
            // The victim preferences, in every combination over the cases.
            protect: min_gen.is_multiple_of(2).then_some(Protect {
                samples: min_gen,
                age: 50 * min_elim,
            }),
            subsume: min_elim.is_multiple_of(3).then_some(Subsume {
                min_samples: min_elim,
                tolerance: 0.1,
            }),
            dominated: (!min_elim.is_multiple_of(2)).then_some(Dominated {
                gap: 0.2,
                min_samples: 2,
            }),
            schedule: None,
            consolidate: None,
            evict_order1: (min_gen + min_elim).is_multiple_of(3),
            share: (min_gen * min_elim).is_multiple_of(2),
        });
        if kind == 5 {
            let scale = if every {
                ErrorScale::MeanError
            } else {
                ErrorScale::EmptyRule
            };
            c.generation.trigger = Some(ErrorTrigger {
                factor: 0.5,
                views: min_gen,
                scale,
            });
            c.generation.parents = Parents::Closer { scale };
        }
    }
    if kind >= 6 {
        // Replay on a small buffer (after every second step for kind 6 half the time); with n-step targets for kind 7, Watkins-corrected for kind 8.
        c.replay = Some(Replay {
            capacity: 64,
            per_step: 4,
            rate: 1.0,
            every: if kind == 6 && every { 2 } else { 1 },
        });
        c.target.steps = if kind >= 7 { 3 } else { 1 };
        c.target.watkins = kind == 8;
    }
    c
}

/// The level and minimum samples of the redundancy test that `eliminate_redundant` applies under `c`
/// (the paper's test when elimination is off).
fn test_of(c: &LearnerConfig) -> (f64, u32) {
    match &c.elimination {
        Elimination::Remove { test, .. } | Elimination::FeedbackOnly { test } => {
            match test.similarity {
                Similarity::Welch { level } => (level, test.min_samples),
                _ => unreachable!("the tests use Welch's test"),
            }
        }
        _ => (0.05, RedundancyTest::default().min_samples),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: proptest_cases(48), ..ProptestConfig::default() })]

    #[test]
    fn rule_set_invariants(
        features in proptest::collection::vec(1u16..5, 2..5),
        actions in 1usize..4,
        exclusive in any::<bool>(),
        kind in 0u8..9,
        min_gen in 1u32..6,
        min_elim in 2u32..12,
        every in any::<bool>(),
        steps in 200usize..2500,
        seed in any::<u64>(),
    ) {
        let ex: Vec<(usize, usize)> = if exclusive { vec![(0, 1)] } else { vec![] };
        let p = problem(&features, actions, &ex);
        let mut cfg = config(kind, min_gen, min_elim, every);
        let order1 = features.iter().map(|&f| usize::from(f)).sum::<usize>() * actions;
        let cap = order1 + usize::from(features[0]) * 7;
        if let Some(c) = cfg.capacity.as_mut() {
            c.max_rules = cap;
            // A cap that falls to `cap` during the run (from no cap, from a larger one), a one-time reduction by
            // decisions, or neither (fixed).
            c.schedule = match min_gen % 4 {
                0 => Some(CapacitySchedule { from: None, start: 100, end: 600 }),
                1 => Some(CapacitySchedule { from: Some(cap + 40), start: 50, end: 300 }),
                _ => None,
            };
            c.consolidate = (min_gen % 4 == 2).then_some(Consolidate { from: None, step: 400, situations: 150 });
        }
        let mut l = Learner::new(p.clone(), cfg.clone().check().unwrap());
        let mut r = rng(seed);
        // A random reward table over the first two detectors, plus noise.
        let table: Vec<f64> = (0..64 * 4).map(|_| r.random::<f64>()).collect();
        let reward = |f: &[u16], a: usize, r: &mut rand::rngs::Xoshiro256PlusPlus| {
            table[(usize::from(f[0]) * 8 + usize::from(f[1])) * 4 + a] + (r.random::<f64>() - 0.5) * 0.3
        };
        // The bandit of `train_bandit`, with the capacity checked after every step.
        let mut s = random_situation(&p, &mut r);
        for _ in 0..steps {
            let a = l.select(&s, &mut r).unwrap();
            let x = reward(s.features(), a, &mut r);
            let next = random_situation(&p, &mut r);
            l.learn(&s, a, x, &next, &mut r).unwrap();
            // A falling cap or a reduction evicts only rules inactive in the situation the step ended in.
            let stuck = || l.rules().filter(|r| r.order >= 2).all(|r| {
                r.conditions.iter().all(|c| next.features()[c.detector] == c.feature)
            });
            if cfg.capacity.is_some() && !stuck() {
                let now = l.capacity_now().unwrap_or(usize::MAX);
                prop_assert!(l.rules_total() <= now, "{} rules, cap {} now", l.rules_total(), now);
                if l.steps() >= 600 {
                    prop_assert!(l.rules_total() <= cap, "{} rules, capacity {}", l.rules_total(), cap);
                }
            }
            // Evictable order-1 rules: the executed action's order-1 rules of the situation exist after the step
            // (with one-step targets, which learn the step at once), unless a falling cap evicted at the step's end
            // (which may take any rule inactive in the next situation; the rule is stored again at its next use).
            if cfg.target.steps == 1
                && cfg.capacity.as_ref().is_some_and(|c| c.evict_order1 && c.schedule.is_none())
            {
                for (d, &f) in s.features().iter().enumerate() {
                    prop_assert!(
                        l.rules().any(|q| q.order == 1
                            && q.action == a
                            && q.conditions[0].detector == d
                            && q.conditions[0].feature == f),
                        "order-1 rule of detector {} feature {} action {} missing after its use", d, f, a
                    );
                }
            }
            s = next;
        }
        check_invariants(&l, &ex)?;

        // After a full sweep, no remaining pair is redundant by the same test, and no order-1 rule was removed.
        let order1 = l.census().by_order[&1];
        l.eliminate_redundant();
        prop_assert_eq!(l.census().by_order[&1], order1);
        let (level, min) = test_of(&cfg);
        let test = SimilarityTest::new(level).unwrap();
        let rules: Vec<RuleInfo<'_>> = l.rules().collect();
        for a in &rules {
            // Redundancy is never reflexive.
            prop_assert!(!redundant(&test, min, a, a));
            for b in &rules {
                prop_assert!(!redundant(&test, min, a, b), "{} redundant with {}", a, b);
            }
        }
        drop(rules);
        check_invariants(&l, &ex)?;
    }
}

fn check_invariants(l: &Learner, ex: &[(usize, usize)]) -> Result<(), TestCaseError> {
    let p = l.problem();
    let na = p.num_actions();
    let mut seen = HashSet::new();
    let mut order1 = 0usize;
    for r in l.rules() {
        // No duplicate (view, action).
        prop_assert!(seen.insert((view(&r), r.action)), "duplicate rule {}", r);
        // One feature per detector, detectors in order, features in range, no exclusive pair.
        let dets: Vec<usize> = r.conditions.iter().map(|c| c.detector).collect();
        prop_assert!(dets.windows(2).all(|w| w[0] < w[1]));
        for c in &r.conditions {
            prop_assert!(c.feature < p.detectors()[c.detector].features());
        }
        for &(i, j) in ex {
            prop_assert!(
                !(dets.contains(&i) && dets.contains(&j)),
                "rule combines exclusive detectors: {}",
                r
            );
        }
        prop_assert!(r.action < na);
        // Statistics stay finite.
        prop_assert!(
            r.estimate.q().is_finite() && r.estimate.e2().is_finite() && r.estimate.e2() >= 0.0
        );
        order1 += usize::from(r.order == 1);
    }
    // Every order-1 rule exists, so every situation has an active rule for every action; with evictable order-1
    // rules, at most every one.
    let expected: usize = p
        .detectors()
        .iter()
        .map(|d| usize::from(d.features()))
        .sum::<usize>()
        * na;
    if l.config().capacity.as_ref().is_some_and(|c| c.evict_order1) {
        prop_assert!(order1 <= expected);
    } else {
        prop_assert_eq!(order1, expected);
    }
    prop_assert_eq!(seen.len(), l.rules_total());
    prop_assert_eq!(l.census().total, l.rules_total());
    prop_assert_eq!(
        l.census().by_detectors.values().sum::<usize>(),
        l.rules_total()
    );
    Ok(())
}
