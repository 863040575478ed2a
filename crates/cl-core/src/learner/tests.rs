//! Unit tests of the learner's internals.

use super::eliminate::equivalent;
use super::winners::dispersion_upper;
use super::*;
use crate::{
    Detector, Elimination, Habituation, Need, NewViewRules, Pruning, RedundancyTest, Similarity,
};
use crate::{LearnerConfig, Problem, Situation, WinnerRule};
use cl_stats::{Estimate, SimilarityTest};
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

/// Whether the rule in slot `id` is redundant by the definition, checked by brute force over every rule: some other
/// rule with the same action, a view strictly included, both with `min` samples, similar estimates.
fn redundant_by_definition(l: &Learner, id: u32, min: u32) -> bool {
    let r = l.store.rules()[id as usize];
    let similar = |a: &Estimate, b: &Estimate| match l
        .config
        .params
        .elimination
        .test()
        .and_then(|t| t.tolerance)
    {
        Some(delta) => equivalent(a, b, delta),
        None => l.config.test.as_ref().unwrap().similar(a, b),
    };
    l.store.canonical_ids().into_iter().any(|g| {
        let gr = &l.store.rules()[g as usize];
        g != id
            && gr.action == r.action
            && gr.mask & r.mask == gr.mask
            && gr.mask != r.mask
            && gr.key == r.key & l.problem.key_bits(gr.mask)
            && r.est.n() >= min
            && gr.est.n() >= min
            && similar(&r.est, &gr.est)
    })
}

/// The (view, action) of every rule, in canonical order.
fn rule_keys(l: &Learner) -> Vec<(u16, u64, u16)> {
    l.store
        .canonical_ids()
        .into_iter()
        .map(|id| {
            let r = &l.store.rules()[id as usize];
            (r.mask, r.key, r.action)
        })
        .collect()
}

/// Trains a 3 × 3 × 3 problem whose reward depends on d0 only (so rules over d1 and d2 are redundant) with the
/// redundancy test `similarity` at `min` samples, removing redundant rules during learning when `remove`.
/// During learning, every step is checked against the definition: no rule updated by the step with its test due
/// that was kept is redundant.
/// Afterwards the sweep is checked: it removes exactly the rules redundant by the definition, no more.
/// Returns the number of redundant rules the sweep found and the number removed during learning.
fn redundancy_case(
    seed: u64,
    min: u32,
    steps: usize,
    similarity: Similarity,
    remove: bool,
) -> (usize, u64) {
    use rand::RngExt;
    let p = three_by_three();
    let test = RedundancyTest {
        similarity,
        min_samples: min,
        ..RedundancyTest::default()
    };
    let mut cfg = LearnerConfig::recommended();
    cfg.target.gamma = 0.0;
    cfg.generation.min_samples = 2;
    cfg.elimination = if remove {
        Elimination::Remove {
            test,
            untested_siblings: false,
        }
    } else {
        Elimination::FeedbackOnly { test }
    };
    cfg.generation.probability.decrease = 0.0;
    let mut l = Learner::new(p.clone(), cfg.check().unwrap());
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let sit = |rng: &mut Xoshiro256PlusPlus| {
        let f: Vec<u16> = (0..3).map(|_| rng.random_range(0..3u16)).collect();
        p.situation_from_features(&f).unwrap()
    };
    let mut s = sit(&mut rng);
    for _ in 0..steps {
        let a = l.select(&s, &mut rng).unwrap();
        let r = f64::from(s.features()[0]) * 0.3 + rng.random::<f64>() * 0.2;
        let next = sit(&mut rng);
        let key = l.problem.key(&s).unwrap();
        let mut used = Vec::new();
        l.store.active(key, l.problem.key_bits_all(), &mut used);
        used.retain(|&id| usize::from(l.store.rules()[id as usize].action) == a);
        let before: Vec<_> = used
            .iter()
            .map(|&id| (id, l.store.rules()[id as usize]))
            .collect();
        l.learn(&s, a, r, &next, &mut rng).unwrap();
        let kept = rule_keys(&l);
        for (id, rule) in before {
            let due = rule.order() >= 2 && l.test_due(rule.est.n() + 1);
            if kept.contains(&(rule.mask, rule.key, rule.action)) {
                assert!(
                    !(remove && due && redundant_by_definition(&l, id, min)),
                    "a redundant rule was kept"
                );
            }
        }
        s = next;
    }
    let before = rule_keys(&l);
    let ids = l.store.canonical_ids();
    let redundant: Vec<_> = ids
        .iter()
        .map(|&id| redundant_by_definition(&l, id, min))
        .collect();
    for (&id, &by_definition) in ids.iter().zip(&redundant) {
        assert_eq!(l.redundant(id), by_definition);
        assert!(!(l.store.rules()[id as usize].order() == 1 && by_definition));
    }
    let removed = l.eliminate_redundant();
    let want: Vec<_> = before
        .iter()
        .zip(&redundant)
        .filter(|(_, r)| !**r)
        .map(|(k, _)| *k)
        .collect();
    assert_eq!(
        rule_keys(&l),
        want,
        "the sweep removed other rules than the redundant ones"
    );
    assert_eq!(removed, before.len() - want.len());
    (removed, l.counters().eliminations)
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 24, ..Default::default() })]

    /// The redundancy test, the sweep and elimination during learning agree with the definition, for Welch's test
    /// and for equivalence.
    #[test]
    fn redundancy_matches_its_definition(
        seed in 0u64..1000,
        min in 2u32..8,
        steps in 200usize..1200,
        equivalence in proptest::bool::ANY,
        remove in proptest::bool::ANY,
    ) {
        let similarity = if equivalence {
            Similarity::Equivalence { tolerance: 0.3 }
        } else {
            Similarity::Welch { level: 0.05 }
        };
        redundancy_case(seed, min, steps, similarity, remove);
    }
}

/// The cases of the property above are not vacuous: they contain redundant rules for the sweep and for elimination
/// during learning, under both criteria.
#[test]
fn redundancy_cases_contain_redundant_rules() {
    for similarity in [
        Similarity::Welch { level: 0.05 },
        Similarity::Equivalence { tolerance: 0.3 },
    ] {
        let (swept, _) = redundancy_case(1, 3, 1200, similarity, false);
        let (_, during) = redundancy_case(1, 3, 1200, similarity, true);
        assert!(
            swept > 0 && during > 0,
            "{similarity:?}: {swept} swept, {during} during learning"
        );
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
        let a = l.select(&s, &mut rng).unwrap();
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
            fresh.cache.classified = false;
            let mut fresh_rng = rng.clone();
            reused += usize::from(l.cache.classified);
            let a = l.select(&s, &mut rng).unwrap();
            assert_eq!(
                a,
                fresh.select(&s, &mut fresh_rng).unwrap(),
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
    // ε = 0.15: with 3 actions, `recommended()`'s 0.4 tries every action of almost every view within the walk,
    // which leaves no never-used rule for the comparison to count.
    let mut on_use = LearnerConfig::recommended();
    on_use.selection.exploration = 0.15;
    let mut all = on_use.clone();
    all.generation.rules = NewViewRules::AllActions;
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
    // ε = 0.15: with 3 actions, `recommended()`'s 0.4 gives almost every rule its samples before it goes stale.
    let mut unpruned_cfg = LearnerConfig::recommended();
    unpruned_cfg.selection.exploration = 0.15;
    let mut cfg = unpruned_cfg.clone();
    cfg.pruning = Some(Pruning {
        min_samples: 3,
        age: 400,
    });
    let (l, _) = walk(cfg.clone(), 4000, 7); // 4000 is a multiple of the sweep period 400 / 8
    assert!(l.counters().pruned > 0);
    let order1 = 3 * 3 * 3;
    let mut order1_seen = 0;
    for r in l.store.rules().iter().filter(|r| r.mask != 0) {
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
    let (unpruned, _) = walk(unpruned_cfg, 4000, 7);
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
        let r = l.store.rules()[id as usize];
        let est = Estimate::from_parts(q[usize::from(r.action)], 0.01, 10).unwrap();
        l.store.set_estimate(id, est);
    }
    l.cache.epoch += 1;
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
