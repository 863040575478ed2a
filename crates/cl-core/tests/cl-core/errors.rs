//! Bad input to the public API gives an error naming what is wrong; the learner is left unchanged.

mod common;

use cl_core::{ConfigError, Detector, LearnError, Learner, LearnerConfig, Problem, ProblemError};
use common::*;

#[test]
fn learn_errors_leave_the_learner_unchanged() {
    let p = problem(&[3, 2], 3, &[]);
    let other = problem(&[3, 3], 3, &[]);
    let mut l = Learner::new(p.clone(), LearnerConfig::recommended().check().unwrap());
    let mut r = rng(1);
    train_bandit(&mut l, 500, &mut r, |f, a, _| f64::from(f[0]) + a as f64);
    let s = situation(&p, &[1, 1]);
    let foreign = situation(&other, &[1, 1]);
    let before = l.to_json().unwrap();
    let cases: Vec<(LearnError, Result<(), LearnError>)> = vec![
        (
            LearnError::Action {
                action: 3,
                actions: 3,
            },
            l.clone().learn(&s, 3, 0.0, &s, &mut r),
        ),
        (
            LearnError::Action {
                action: usize::MAX,
                actions: 3,
            },
            l.clone().learn(&s, usize::MAX, 0.0, &s, &mut r),
        ),
        (
            LearnError::NonFiniteReward(f64::INFINITY),
            l.clone().learn(&s, 0, f64::INFINITY, &s, &mut r),
        ),
        (
            LearnError::ForeignSituation { which: "situation" },
            l.clone().learn(&foreign, 0, 0.0, &s, &mut r),
        ),
        (
            LearnError::ForeignSituation { which: "next" },
            l.clone().learn(&s, 0, 0.0, &foreign, &mut r),
        ),
    ];
    for (expected, got) in cases {
        assert_eq!(got, Err(expected));
    }
    assert!(
        matches!(l.learn(&s, 0, f64::NAN, &s, &mut r), Err(LearnError::NonFiniteReward(x)) if x.is_nan())
    );
    // A finite reward so large that the variance update overflows.
    assert!(matches!(
        l.learn(&s, 0, 1e300, &s, &mut r),
        Err(LearnError::Overflow { .. })
    ));
    assert!(matches!(
        l.learn(&s, 0, -f64::MAX, &s, &mut r),
        Err(LearnError::Overflow { .. })
    ));
    assert_eq!(
        l.to_json().unwrap(),
        before,
        "a refused step changed the learner"
    );
    // Large but representable rewards are fine and keep every statistic finite.
    for reward in [1e100, -1e100, 1e-300, 0.0] {
        let mut m = l.clone();
        m.learn(&s, 1, reward, &s, &mut r).unwrap();
        assert!(
            m.rules()
                .all(|x| x.estimate.q().is_finite() && x.estimate.e2().is_finite())
        );
    }
    // select refuses a foreign situation and leaves the learner alone; select_clamped and greedy clamp it.
    let before = l.to_json().unwrap();
    assert_eq!(
        l.select(&foreign, &mut r),
        Err(LearnError::ForeignSituation { which: "situation" })
    );
    assert_eq!(
        l.to_json().unwrap(),
        before,
        "a refused select changed the learner"
    );
    assert!(l.select_clamped(&foreign, &mut r) < 3);
    assert!(matches!(
        l.greedy(&foreign),
        Err(LearnError::ForeignFeature { .. } | LearnError::ForeignSituation { .. })
    ));
    assert!(l.greedy_clamped(&foreign) < 3);
}

#[test]
fn a_foreign_situation_out_of_range_names_the_detector_and_feature() {
    let mut l = Learner::new(
        problem(&[3, 2], 3, &[]),
        LearnerConfig::default().check().unwrap(),
    );
    let wide = problem(&[5, 2], 3, &[]);
    let foreign = wide.situation_from_features(&[4, 1]).unwrap();
    let own = l.problem().situation_from_features(&[2, 1]).unwrap();
    let mut r = rng(9);
    let err = l.select(&foreign, &mut r).unwrap_err();
    assert_eq!(
        err,
        LearnError::ForeignFeature {
            which: "situation",
            detector: "d0".into(),
            features: 3,
            feature: 4,
        }
    );
    assert_eq!(
        err.to_string(),
        "the situation situation does not belong to this learner's problem: detector \"d0\" has 3 features, the situation has feature index 4"
    );
    assert_eq!(
        l.learn(&own, 0, 0.0, &foreign, &mut r),
        Err(LearnError::ForeignFeature {
            which: "next",
            detector: "d0".into(),
            features: 3,
            feature: 4,
        })
    );
    // Clamped explicitly, the foreign situation is the own situation at the edge of the range.
    let mut clamped = l.clone();
    let mut r1 = rng(10);
    let mut r2 = r1.clone();
    assert_eq!(
        clamped.select_clamped(&foreign, &mut r1),
        l.select(&own, &mut r2).unwrap()
    );
}

#[test]
fn problem_errors_name_the_detector() {
    let p = problem(&[3, 2], 2, &[]);
    assert_eq!(
        p.situation(&[0.0, f64::NAN]).unwrap_err().to_string(),
        "detector \"d1\" observed a non-finite value NaN"
    );
    assert_eq!(
        p.situation(&[0.0]),
        Err(ProblemError::ObservationLength {
            expected: 2,
            got: 1
        })
    );
    assert!(matches!(
        p.situation_from_features(&[3, 0]),
        Err(ProblemError::FeatureRange { feature: 3, .. })
    ));
    let d = |n: &str| Detector::uniform(n, 4, 0.0, 1.0).unwrap();
    let a = || vec!["x".to_string(), "y".to_string()];
    let cases: Vec<Result<Problem, ProblemError>> = vec![
        Problem::new(vec![], a(), &[]),
        Problem::new((0..9).map(|i| d(&format!("d{i}"))).collect(), a(), &[]),
        Problem::new(vec![d("a"), d("a")], a(), &[]),
        Problem::new(vec![d("a")], vec![], &[]),
        Problem::new(vec![d("a")], vec!["x".into(), "x".into()], &[]),
        Problem::new(vec![d("a")], vec!["".into()], &[]),
        Problem::new(vec![d("a"), d("b")], a(), &[(0, 2)]),
        Problem::new(vec![d("a"), d("b")], a(), &[(1, 1)]),
        Problem::new(
            (0..5)
                .map(|i| Detector::uniform(format!("w{i}"), u16::MAX, 0.0, 1.0).unwrap())
                .collect(),
            a(),
            &[],
        ),
    ];
    for (k, c) in cases.into_iter().enumerate() {
        assert!(c.is_err(), "case {k} accepted");
    }
}

#[test]
fn bad_config_is_refused_by_new() {
    let p = problem(&[2], 2, &[]);
    let _ = p;
    let mut cfg = LearnerConfig::paper();
    cfg.target.gamma = 1.0;
    match cfg.check() {
        Err(ConfigError::Field { field, .. }) => assert_eq!(field, "target.gamma"),
        other => panic!("expected a gamma error, got {:?}", other.map(|_| ())),
    }
}

#[test]
fn problem_spec_round_trips_through_json_and_toml_config() {
    let p = problem(&[3, 2], 2, &[(0, 1)]);
    let text = serde_json::to_string(&p).unwrap();
    let back: Problem = serde_json::from_str(&text).unwrap();
    assert_eq!(back, p);
    assert_eq!(back.fingerprint(), p.fingerprint());
    // A spec that does not validate is refused while deserializing.
    let bad = text.replace("\"features\":3", "\"features\":0");
    assert!(serde_json::from_str::<Problem>(&bad).is_err());
}

/// A step refused for an overflowing reward stores no rule, even where the step would have stored the executed
/// action's rule of a generated view (with `recommended()`, on first use), and draws nothing from the generator.
#[test]
fn overflow_stores_no_rule_and_draws_nothing() {
    let p = problem(&[3, 3, 3], 3, &[]);
    let mut l = Learner::new(p.clone(), LearnerConfig::recommended().check().unwrap());
    let mut r = rng(7);
    train_bandit(&mut l, 300, &mut r, |f, a, _| {
        if usize::from((f[0] + f[1]) % 3) == a {
            0.0
        } else {
            -1.0
        }
    });
    let before = l.to_json().unwrap();
    let mut would_store = 0;
    for f in 0..27u16 {
        let s = situation(&p, &[f % 3, f / 3 % 3, f / 9]);
        for a in 0..3 {
            let mut ok = l.clone();
            ok.learn(&s, a, 0.0, &s, &mut r.clone()).unwrap();
            would_store += ok.counters().rules_materialized - l.counters().rules_materialized;
            let mut refused = l.clone();
            let mut draws = r.clone();
            assert!(matches!(
                refused.learn(&s, a, 1e300, &s, &mut draws),
                Err(LearnError::Overflow { .. })
            ));
            assert_eq!(
                refused.to_json().unwrap(),
                before,
                "situation {f}, action {a}"
            );
            assert_eq!(
                draws, r,
                "situation {f}, action {a}: the generator advanced"
            );
        }
    }
    assert!(
        would_store > 0,
        "no step of the sweep stores a rule: the test is vacuous"
    );
}
