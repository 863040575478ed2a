//! Unit tests of `config`.

use super::*;

#[test]
fn default_is_valid_and_round_trips_through_toml() {
    let cfg = BenchConfig::paper();
    cfg.validate().unwrap();
    let text = cfg.to_toml().unwrap();
    let back = BenchConfig::from_toml(&text).unwrap();
    assert_eq!(back, cfg);
}

#[test]
fn action_voltages_are_6_volts_apart() {
    let v = TaskConfig::paper().action_voltages();
    assert_eq!(v.len(), 17);
    assert_eq!(v[0], -48.0);
    assert_eq!(v[16], 48.0);
    assert!((v[9] - v[8] - 6.0).abs() < 1e-12);
    assert_eq!(TaskConfig::paper().substeps(), 50);
}

type Edit = fn(&mut BenchConfig);

/// Applies each edit to the paper's configuration and checks that validation names the edited field.
fn assert_each_names_its_field(cases: &[(Edit, &str)]) {
    for (edit, field) in cases {
        let mut cfg = BenchConfig::paper();
        edit(&mut cfg);
        match cfg.validate() {
            Err(BenchError::Config { field: got, .. }) => assert_eq!(&got, field),
            other => panic!("expected an error naming {field}, got {other:?}"),
        }
    }
}

/// Bad values of the protocol: (edit, field named in the error).
#[test]
fn bad_protocol_values_name_their_field() {
    assert_each_names_its_field(&[
        (|c| c.protocol.runs = 0, "protocol.runs"),
        (|c| c.protocol.iterations = 0, "protocol.iterations"),
        (
            |c| c.protocol.checkpoint_every = 0,
            "protocol.checkpoint_every",
        ),
        (|c| c.protocol.reward_window = 0, "protocol.reward_window"),
        (
            |c| c.protocol.reward_window = c.protocol.iterations + 1,
            "protocol.reward_window",
        ),
        (
            |c| c.protocol.acceptable_factor = 0.5,
            "protocol.acceptable_factor",
        ),
        (
            |c| c.protocol.acceptable_factor = f64::NAN,
            "protocol.acceptable_factor",
        ),
        (
            |c| c.protocol.iterations = 1_000_000_000_000,
            "protocol.iterations",
        ),
        (|c| c.protocol.iterations = u64::MAX, "protocol.iterations"),
        (|c| c.protocol.runs = 1_000_000, "protocol.runs"),
        (
            |c| {
                c.protocol.iterations = 1_000_000_000;
                c.protocol.reward_window = 1;
            },
            "protocol.reward_window",
        ),
        (
            |c| {
                c.protocol.iterations = 1_000_000_000;
                c.protocol.reward_window = 1_000_000;
                c.protocol.checkpoint_every = 1;
            },
            "protocol.checkpoint_every",
        ),
        (
            |c| c.protocol.acceptable_factor = 1e300,
            "protocol.acceptable_factor",
        ),
    ]);
}

/// Bad values of the rest of the task: (edit, field named in the error).
#[test]
fn bad_task_values_name_their_field() {
    assert_each_names_its_field(&[
        (|c| c.task.control_period = 0.0, "task.control_period"),
        (|c| c.task.control_period = -0.05, "task.control_period"),
        (
            |c| c.task.control_period = f64::INFINITY,
            "task.control_period",
        ),
        (|c| c.task.integration_step = 0.0, "task.integration_step"),
        (
            |c| c.task.integration_step = f64::NAN,
            "task.integration_step",
        ),
        (|c| c.task.integration_step = 0.003, "task.integration_step"),
        (|c| c.task.integration_step = 0.1, "task.integration_step"),
        (|c| c.task.voltage_limit = 0.0, "task.voltage_limit"),
        (|c| c.task.voltage_limit = f64::NAN, "task.voltage_limit"),
        (|c| c.task.actions = 1, "task.actions"),
        (|c| c.task.actions = 300, "task.actions"),
        (|c| c.task.integral.clamp = Some(0.0), "task.integral.clamp"),
        (
            |c| c.task.integral.clamp = Some(f64::NAN),
            "task.integral.clamp",
        ),
        (|c| c.task.integral.leak = -1.0, "task.integral.leak"),
        (
            |c| c.task.integral.leak = f64::INFINITY,
            "task.integral.leak",
        ),
        (
            |c| c.task.exclusive[0][1] = "nope".into(),
            "task.exclusive[0]",
        ),
        (
            |c| c.task.exclusive[0][1] = "e_theta0".into(),
            "task.exclusive[0]",
        ),
        (|c| c.task.voltage_limit = 1e308, "task.voltage_limit"),
        (|c| c.task.control_period = 1e9, "task.control_period"),
        (
            |c| c.task.integral.clamp = Some(1e300),
            "task.integral.clamp",
        ),
    ]);
}

/// Bad values of the reference distributions: (edit, field named in the error).
#[test]
fn bad_reference_values_name_their_field() {
    assert_each_names_its_field(&[
        (
            |c| c.task.reference.steepness = 0.0,
            "task.reference.steepness",
        ),
        (
            |c| c.task.reference.steepness = f64::INFINITY,
            "task.reference.steepness",
        ),
        (
            |c| c.task.reference.duration_min = -1.0,
            "task.reference.duration_min",
        ),
        (
            |c| c.task.reference.duration_min = 0.01,
            "task.reference.duration_min",
        ),
        (
            |c| c.task.reference.duration_max = 1.0,
            "task.reference.duration_max",
        ),
        (
            |c| c.task.reference.duration_max = f64::NAN,
            "task.reference.duration_max",
        ),
        (
            |c| c.task.reference.target_max = -1.0,
            "task.reference.target_max",
        ),
        (
            |c| c.task.reference.target_min = f64::NEG_INFINITY,
            "task.reference.target_min",
        ),
        (
            |c| c.task.reference.eval_segments = 0,
            "task.reference.eval_segments",
        ),
        (
            |c| c.task.reference.start_angle = f64::NAN,
            "task.reference.start_angle",
        ),
        (
            |c| {
                let mut t = ReferenceConfig::paper();
                t.duration_max = 0.5;
                c.task.training_reference = Some(t);
            },
            "task.training_reference.duration_max",
        ),
        (
            |c| c.task.reference.duration_max = 1e7,
            "task.reference.duration_max",
        ),
        (
            |c| c.task.reference.duration_max = 1e308,
            "task.reference.duration_max",
        ),
        (
            |c| {
                c.task.reference.duration_max = 5000.0;
                c.task.reference.eval_segments = 100_000;
            },
            "task.reference.eval_segments",
        ),
        (
            |c| c.task.reference.target_max = 1e308,
            "task.reference.target_max",
        ),
        (
            |c| c.task.reference.start_angle = 1e308,
            "task.reference.start_angle",
        ),
        (
            |c| c.task.reference.start_angle = -1e308,
            "task.reference.start_angle",
        ),
        (
            |c| c.task.reference.steepness = 1e-300,
            "task.reference.steepness",
        ),
    ]);
}

/// Bad values of the detectors: (edit, field named in the error).
#[test]
fn bad_detectors_values_name_their_field() {
    assert_each_names_its_field(&[
        (|c| c.task.detectors.clear(), "task.detectors"),
        (
            |c| c.task.detectors[0].name = String::new(),
            "task.detectors[0].name",
        ),
        (
            |c| c.task.detectors[1].name = "e_theta0".into(),
            "task.detectors[1].name",
        ),
        (
            |c| c.task.detectors[2].name = "a+b".into(),
            "task.detectors[2].name",
        ),
        (
            |c| c.task.detectors[2].features = 0,
            "task.detectors[2].features",
        ),
        (
            |c| c.task.detectors[3].max = c.task.detectors[3].min,
            "task.detectors[3].max",
        ),
        (
            |c| c.task.detectors[3].min = f64::NAN,
            "task.detectors[3].min",
        ),
        (
            |c| {
                c.task.detectors[0].min = -1.7e308;
                c.task.detectors[0].max = 1.7e308;
            },
            "task.detectors[0].min",
        ),
        (
            |c| c.task.detectors[1].max = c.task.detectors[1].min + 1e-300,
            "task.detectors[1].max",
        ),
    ]);
}

/// Bad values of the learner: (edit, field named in the error).
#[test]
fn bad_learner_values_name_their_field() {
    assert_each_names_its_field(&[
        (|c| c.learner.target.gamma = 1.0, "learner.target.gamma"),
        (|c| c.learner.target.gamma = -0.1, "learner.target.gamma"),
        (
            |c| c.learner.target.gamma = f64::NAN,
            "learner.target.gamma",
        ),
        (
            |c| c.learner.selection.exploration = 1.5,
            "learner.selection.exploration",
        ),
        (
            |c| c.learner.selection.min_samples = 1,
            "learner.selection.min_samples",
        ),
        (
            |c| {
                c.learner.elimination = cl_core::Elimination::Remove {
                    test: cl_core::RedundancyTest {
                        similarity: cl_core::Similarity::Welch { level: 0.0 },
                        ..cl_core::RedundancyTest::default()
                    },
                    untested_siblings: false,
                }
            },
            "learner.elimination.test.similarity.level",
        ),
    ]);
}

#[test]
fn messages_print_numbers_compactly() {
    let mut cfg = BenchConfig::paper();
    cfg.task.reference.target_max = 1e308;
    let text = cfg.validate().unwrap_err().to_string();
    assert!(text.contains("= 1e308") && text.len() < 200, "{text}");
    assert!(text.contains("[-1000, 1000] rad"), "{text}");
}

#[test]
fn an_exclusive_list_of_three_names_is_refused() {
    let good = BenchConfig::paper().to_toml().unwrap();
    let bad = good.replace(
        "exclusive = [[\"e_theta0\", \"e_theta\"]]",
        "exclusive = [[\"e_theta0\", \"e_theta\", \"nope\"]]",
    );
    assert_ne!(bad, good);
    match BenchConfig::from_toml(&bad) {
        Err(BenchError::ConfigParse(e)) => {
            let m = e.to_string();
            assert!(m.contains("task.exclusive[0] names 3 detectors"), "{m}")
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn parse_errors_are_errors() {
    let good = BenchConfig::paper().to_toml().unwrap();
    let cases = [
        String::from("not toml at all ["),
        good.replace("runs = 10", "runs = \"ten\""),
        good.replace("runs = 10", "runs = 10\nrunz = 3"),
        good.replace("steepness = 23.0", "steepness = 23.0\nshape = \"logistic\""),
        good.replace("runs = 10", "runs = -1"),
    ];
    for (i, text) in cases.iter().enumerate() {
        assert_ne!(text, &good, "case {i} did not change the text");
        assert!(
            matches!(
                BenchConfig::from_toml(text),
                Err(BenchError::ConfigParse(_))
            ),
            "case {i}"
        );
    }
}

#[test]
fn the_committed_sample_efficient_configuration_is_the_named_one() {
    let text = include_str!("../../../../docs/results/sample-efficient/train.toml");
    let cfg = BenchConfig::from_toml(text).unwrap();
    assert_eq!(cfg.task, TaskConfig::sample_efficient());
    assert_eq!(cfg.learner, LearnerConfig::sample_efficient());
    assert_eq!(cfg.protocol, ProtocolConfig::paper());
}
