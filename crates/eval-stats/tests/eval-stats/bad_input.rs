//! Bad input gives a typed error naming what and where, never a panic.

use eval_stats::{Bootstrap, Cell, EvalStatsError, Scores, Statistic, log_grid};

const NO_ROWS: [[f64; 2]; 0] = [];

#[test]
fn empty_and_ragged_matrices_are_rejected() {
    let empty = |item| EvalStatsError::Empty {
        what: "scores",
        item,
    };
    assert_eq!(Scores::from_runs(&NO_ROWS), Err(empty("run")));
    assert_eq!(Scores::from_runs(&[[0.0; 0]]), Err(empty("reference")));
    let no_seeds: [Vec<Vec<f64>>; 0] = [];
    assert_eq!(Scores::from_seeds(&no_seeds), Err(empty("master seed")));
    assert_eq!(
        Scores::from_runs(&[vec![1.0, 2.0], vec![3.0, 4.0], vec![5.0]]),
        Err(EvalStatsError::Ragged {
            what: "scores",
            item: "run",
            index: 2,
            found: 1,
            expected: 2,
        })
    );
    let seeds = vec![vec![vec![1.0], vec![2.0]], vec![vec![3.0]]];
    assert_eq!(
        Scores::from_seeds(&seeds),
        Err(EvalStatsError::Ragged {
            what: "scores",
            item: "master seed",
            index: 1,
            found: 1,
            expected: 2,
        })
    );
}

#[test]
fn non_finite_scores_are_rejected_with_their_cell() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let seeds = vec![vec![vec![1.0, 2.0]], vec![vec![3.0, bad]]];
        let err = Scores::from_seeds(&seeds).unwrap_err();
        let cell = Cell {
            seed: 1,
            run: 0,
            reference: 1,
        };
        match err {
            EvalStatsError::NonFinite { cell: c, value } => {
                assert_eq!(c, cell);
                assert_eq!(value.to_bits(), bad.to_bits());
            }
            other => panic!("unexpected {other:?}"),
        }
    }
    let message = Scores::from_runs(&[[1.0, f64::NAN]])
        .unwrap_err()
        .to_string();
    assert_eq!(
        message,
        "the score at seed 0, run 0, reference 1 is NaN: scores must be finite"
    );
}

#[test]
fn bad_baselines_are_rejected() {
    let scores = Scores::from_runs(&[[1.0, 2.0]]).unwrap();
    for (baseline, expect) in [
        (
            vec![1.0],
            "baseline: scores per reference: expected 2, found 1",
        ),
        (
            vec![1.0, 0.0],
            "baseline[1] is 0: a baseline score must be finite and > 0",
        ),
        (
            vec![-1.0, 1.0],
            "baseline[0] is -1: a baseline score must be finite and > 0",
        ),
        (
            vec![f64::NAN, 1.0],
            "baseline[0] is NaN: a baseline score must be finite and > 0",
        ),
    ] {
        assert_eq!(scores.ratios_to(&baseline).unwrap_err().to_string(), expect);
    }
    let overflow = Scores::from_runs(&[[f64::MAX]])
        .unwrap()
        .ratios_to(&[1e-300]);
    assert!(matches!(overflow, Err(EvalStatsError::NonFinite { .. })));
}

fn message<T: std::fmt::Debug>(result: Result<T, EvalStatsError>) -> String {
    result.unwrap_err().to_string()
}

#[test]
fn bad_parameters_are_rejected() {
    let bootstrap = Bootstrap::new(0);
    let scores = Scores::from_runs(&[[1.0, 2.0]]).unwrap();
    assert_eq!(
        message(bootstrap.with_resamples(0)),
        "resamples is 0, allowed: at least 1"
    );
    for c in [0.0, 1.0, f64::NAN, -0.5] {
        assert!(bootstrap.with_confidence(c).is_err(), "confidence {c}");
    }
    assert_eq!(
        message(bootstrap.estimate(&scores, Statistic::FractionBelow(f64::NAN))),
        "FractionBelow threshold is NaN, allowed: a finite number"
    );
    assert_eq!(
        message(bootstrap.profile(&scores, &[1.0, f64::INFINITY])),
        "taus[1] is inf, allowed: a finite number"
    );
    assert_eq!(
        message(bootstrap.profile(&scores, &[])),
        "taus is empty: at least one threshold is needed"
    );
    assert_eq!(
        message(log_grid(0.0, 1.0, 3)),
        "low is 0, allowed: finite and > 0"
    );
    assert_eq!(
        message(log_grid(1.0, 1.0, 3)),
        "high is 1, allowed: finite and > low"
    );
    assert_eq!(
        message(log_grid(1.0, 2.0, 1)),
        "points is 1, allowed: at least 2"
    );
}

#[test]
fn checkpoints_of_another_shape_are_rejected() {
    let bootstrap = Bootstrap::new(0);
    let a = Scores::from_runs(&[[1.0, 2.0], [3.0, 4.0]]).unwrap();
    let b = Scores::from_runs(&[[1.0, 2.0, 3.0], [3.0, 4.0, 5.0]]).unwrap();
    assert_eq!(
        bootstrap
            .curve(&[a.clone(), b], Statistic::Iqm)
            .unwrap_err()
            .to_string(),
        "checkpoints[1]: references: expected 2, found 3"
    );
    let c = Scores::from_runs(&[[1.0, 2.0]]).unwrap();
    assert_eq!(
        bootstrap
            .curve(&[a, c], Statistic::Iqm)
            .unwrap_err()
            .to_string(),
        "checkpoints[1]: runs per seed: expected 2, found 1"
    );
    assert_eq!(
        bootstrap
            .curve(&[], Statistic::Iqm)
            .unwrap_err()
            .to_string(),
        "checkpoints is empty: at least one checkpoint is needed"
    );
}

#[test]
fn normalisation_refuses_a_reference_no_better_than_the_simple_baseline() {
    let costs = Scores::from_runs(&[[1.0, 2.0]]).unwrap();
    let err = |simple: &[f64], reference: &[f64]| {
        eval_stats::normalise(&costs, simple, reference).unwrap_err()
    };
    assert!(matches!(
        err(&[3.0], &[1.0, 1.0]),
        EvalStatsError::Shape { .. }
    ));
    assert!(matches!(
        err(&[3.0, 3.0], &[1.0]),
        EvalStatsError::Shape { .. }
    ));
    // Equal, or the reference costing more: 1 would not be better than 0.
    for (simple, reference) in [([3.0, 2.0], [1.0, 2.0]), ([3.0, 2.0], [1.0, 2.5])] {
        assert!(matches!(
            err(&simple, &reference),
            EvalStatsError::Baseline { reference: 1, .. }
        ));
    }
    assert!(matches!(
        err(&[3.0, f64::INFINITY], &[1.0, 1.0]),
        EvalStatsError::Baseline { reference: 1, .. }
    ));
}

#[test]
fn improvement_refuses_methods_of_different_tasks() {
    let x = Scores::from_runs(&[[1.0, 2.0]]).unwrap();
    let y = Scores::from_runs(&[[1.0]]).unwrap();
    assert!(matches!(
        eval_stats::Bootstrap::new(0).improvement(&x, &y),
        Err(EvalStatsError::Shape { .. })
    ));
    assert!(matches!(
        eval_stats::Bootstrap::new(0).score_distribution(&x, &[]),
        Err(EvalStatsError::Empty { .. })
    ));
}
