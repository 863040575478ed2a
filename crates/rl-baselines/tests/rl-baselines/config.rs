//! Configurations: every bad field is named with its value and range; serde round trips and rejects
//! unknown fields.

use rl_baselines::{
    ConfigError, Dimension, LearningRate, QLearningConfig, SarsaLambda, SarsaLambdaConfig,
    StepError, Successor, TilingConfig, TraceKind,
};

fn sarsa() -> SarsaLambdaConfig {
    SarsaLambdaConfig {
        tiling: TilingConfig {
            dimensions: vec![Dimension {
                low: 0.0,
                high: 1.0,
                tiles: 4,
            }],
            tilings: 4,
            slots: 256,
        },
        alpha: 0.5,
        lambda: 0.9,
        discount: 0.95,
        epsilon: 0.1,
        trace: TraceKind::Replacing,
        trace_cutoff: 1e-4,
        initial_value: 0.0,
    }
}

/// An edit of the good configuration and a phrase its error must contain.
type Case = (fn(&mut SarsaLambdaConfig), &'static str);

#[test]
fn bad_sarsa_configurations_name_the_field_value_and_range() {
    let cases: &[Case] = &[
        (
            |c| c.alpha = 0.0,
            "alpha = 0 is outside its allowed range (0, 2]",
        ),
        (|c| c.alpha = 3.0, "alpha = 3 is outside"),
        (
            |c| c.lambda = -0.1,
            "lambda = -0.1 is outside its allowed range [0, 1]",
        ),
        (|c| c.discount = f64::NAN, "discount = NaN"),
        (|c| c.epsilon = 2.0, "epsilon = 2"),
        (
            |c| c.trace_cutoff = 0.0,
            "trace_cutoff = 0 is outside its allowed range (0, 1)",
        ),
        (|c| c.trace_cutoff = 1.0, "trace_cutoff = 1"),
        (
            |c| c.initial_value = f64::NEG_INFINITY,
            "initial_value = -inf",
        ),
        (
            |c| c.tiling.tilings = 2000,
            "tiling.tilings = 2000 is outside its allowed range [1, 1024]",
        ),
        (|c| c.tiling.slots = 1 << 31 | 1, "tiling.slots"),
        (
            |c| c.tiling.dimensions[0].tiles = 0,
            "tiling.dimensions[0].tiles = 0",
        ),
        (
            |c| c.tiling.dimensions[0].high = 0.0,
            "tiling.dimensions[0]: low = 0 must be below high = 0",
        ),
    ];
    for (edit, expect) in cases {
        let mut c = sarsa();
        edit(&mut c);
        let err = SarsaLambda::new(2, c).unwrap_err().to_string();
        assert!(err.contains(expect), "{err:?} lacks {expect:?}");
    }
    assert!(matches!(
        SarsaLambda::new(0, sarsa()),
        Err(ConfigError::CountOutOfRange { .. })
    ));
    let mut big = sarsa();
    big.tiling.slots = rl_baselines::MAX_WEIGHTS / 8 + 1;
    let err = SarsaLambda::new(8, big).unwrap_err();
    assert!(
        matches!(err, ConfigError::TooLarge { ref field, .. } if field == "tiling.slots"),
        "{err}"
    );
}

#[test]
fn bad_sarsa_steps_are_errors_and_change_nothing() {
    let mut l = SarsaLambda::new(2, sarsa()).unwrap();
    let before = l.weight_values().to_vec();
    assert!(matches!(
        l.learn(&[0.5], 2, 0.0, Successor::Terminal),
        Err(StepError::ActionOutOfRange {
            action: 2,
            actions: 2
        })
    ));
    assert!(matches!(
        l.learn(&[0.5], 0, f64::INFINITY, Successor::Terminal),
        Err(StepError::NonFinite { .. })
    ));
    assert!(matches!(
        l.learn(&[0.5, 0.1], 0, 0.0, Successor::Terminal),
        Err(StepError::WrongLength { what: "input", .. })
    ));
    let next = rl_baselines::NextStep {
        input: &[f64::NAN],
        action: 0,
    };
    assert!(matches!(
        l.learn(&[0.5], 0, 0.0, Successor::Continue(next)),
        Err(StepError::NonFinite { .. })
    ));
    assert_eq!(l.weight_values(), &before[..]);
    assert_eq!(l.active_traces(), 0);
}

#[test]
fn a_diverging_sarsa_update_is_an_error_that_changes_nothing() {
    let mut config = sarsa();
    config.alpha = 2.0;
    config.tiling.tilings = 1;
    let mut l = SarsaLambda::new(1, config).unwrap();
    let here = [0.1];
    let next = rl_baselines::NextStep {
        input: &[0.9],
        action: 0,
    };
    l.learn(&here, 0, 1.0, Successor::Continue(next)).unwrap();
    let (weights, traces) = (
        l.weight_values().to_vec(),
        l.trace_values().collect::<Vec<_>>(),
    );
    assert_eq!(traces.len(), 1);
    // δ = MAX is finite, but α δ is not: the weight would overflow.
    let err = l
        .learn(&[0.9], 0, f64::MAX, Successor::Continue(next))
        .unwrap_err();
    assert!(
        matches!(err, StepError::Diverged { what: "weight", .. }),
        "{err}"
    );
    assert_eq!(l.weight_values(), &weights[..]);
    assert_eq!(l.trace_values().collect::<Vec<_>>(), traces);
    // A terminal step that would overflow a weight is refused in the same way.
    let err = l
        .learn(&[0.9], 0, f64::MAX, Successor::Terminal)
        .unwrap_err();
    assert!(matches!(err, StepError::Diverged { .. }), "{err}");
    assert_eq!(l.weight_values(), &weights[..]);
}

#[test]
fn configurations_round_trip_through_json() {
    let s = sarsa();
    let text = serde_json::to_string(&s).unwrap();
    assert_eq!(serde_json::from_str::<SarsaLambdaConfig>(&text).unwrap(), s);
    for rate in [LearningRate::Constant(0.25), LearningRate::Visits] {
        let q = QLearningConfig {
            discount: 0.9,
            epsilon: 0.05,
            rate,
            initial_value: 2.0,
        };
        let text = serde_json::to_string(&q).unwrap();
        assert_eq!(serde_json::from_str::<QLearningConfig>(&text).unwrap(), q);
    }
    let q: QLearningConfig = serde_json::from_str(
        r#"{"discount": 0.9, "epsilon": 0.1, "rate": {"constant": 0.5}, "initial_value": 0.0}"#,
    )
    .unwrap();
    assert_eq!(q.rate, LearningRate::Constant(0.5));
    let unknown =
        r#"{"discount": 0.9, "epsilon": 0.1, "rate": "visits", "initial_value": 0.0, "gamma": 1}"#;
    let err = serde_json::from_str::<QLearningConfig>(unknown)
        .unwrap_err()
        .to_string();
    assert!(err.contains("unknown field `gamma`"), "{err}");
}

#[test]
fn a_state_space_deserializes_only_when_valid() {
    let s: rl_baselines::StateSpace = serde_json::from_str("[44, 22, 22]").unwrap();
    assert_eq!(s.states(), 21_296);
    let err = serde_json::from_str::<rl_baselines::StateSpace>("[4, 0]")
        .unwrap_err()
        .to_string();
    assert!(err.contains("sizes[1] = 0"), "{err}");
}
