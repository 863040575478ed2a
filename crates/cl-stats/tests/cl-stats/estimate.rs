//! Public-API tests of `Estimate`: equation 4, the learning-rate variant, rejection of bad input,
//! and serialization.

use cl_stats::{Estimate, StatsError};
use proptest::prelude::*;

/// Mean and unbiased variance by the direct two-pass computation.
fn two_pass(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let var = if xs.len() < 2 {
        0.0
    } else {
        xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0)
    };
    (mean, var)
}

fn estimate_of(xs: &[f64]) -> Estimate {
    let mut est = Estimate::new();
    for &x in xs {
        est.update(x).unwrap();
    }
    est
}

proptest! {
    /// After n updates with α = 1/(1+n), q is the sample mean and e2 the unbiased sample variance.
    #[test]
    fn update_gives_sample_mean_and_unbiased_variance(
        xs in prop::collection::vec(-1.0e3..1.0e3f64, 1..300),
        offset in prop::sample::select(vec![0.0, 1.0e6, -3.5e8]),
    ) {
        let xs: Vec<f64> = xs.iter().map(|x| x + offset).collect();
        let est = estimate_of(&xs);
        let (mean, var) = two_pass(&xs);
        prop_assert_eq!(est.n() as usize, xs.len());
        let scale = xs.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        prop_assert!((est.q() - mean).abs() <= 1e-12 * scale.max(1.0), "q {} vs {}", est.q(), mean);
        // Welford's recurrence is accurate relative to the spread, plus rounding of the offset.
        let tol = 1e-9 * var + 1e-12 * scale * scale / xs.len() as f64;
        prop_assert!((est.e2() - var).abs() <= tol, "e2 {} vs {} (tol {})", est.e2(), var, tol);
        prop_assert!(est.e2() >= 0.0);
    }

    /// Serialization restores an estimate bit for bit.
    #[test]
    fn serde_round_trip_is_exact(xs in prop::collection::vec(-1.0e3..1.0e3f64, 0..50)) {
        let est = estimate_of(&xs);
        let text = serde_json::to_string(&est).unwrap();
        let back: Estimate = serde_json::from_str(&text).unwrap();
        prop_assert_eq!(back, est);
        let parts = Estimate::from_parts(est.q(), est.e2(), est.n()).unwrap();
        prop_assert_eq!(parts, est);
    }

    /// With any rate the statistics stay finite and non-negative.
    #[test]
    fn update_with_rate_stays_finite(
        steps in prop::collection::vec((-1.0e6..1.0e6f64, 1.0e-6..=1.0f64), 1..100),
    ) {
        let mut est = Estimate::new();
        for (x, a) in steps {
            est.update_with_rate(x, a).unwrap();
            prop_assert!(est.q().is_finite() && est.e2().is_finite() && est.e2() >= 0.0);
        }
    }
}

#[test]
fn paper_example_values() {
    // Table: values, expected (q, e2, n).
    type Case<'a> = (&'a [f64], (f64, f64, u32));
    let cases: [Case<'_>; 5] = [
        (&[], (0.0, 0.0, 0)),
        (&[3.0], (3.0, 0.0, 1)),
        (&[1.0, 3.0], (2.0, 2.0, 2)),
        (&[1.0, 2.0, 3.0, 4.0], (2.5, 5.0 / 3.0, 4)),
        (&[-0.25; 7], (-0.25, 0.0, 7)),
    ];
    for (xs, (q, e2, n)) in cases {
        let est = estimate_of(xs);
        assert_eq!(est.n(), n, "{xs:?}");
        assert!((est.q() - q).abs() < 1e-15, "{xs:?}: q = {}", est.q());
        assert!((est.e2() - e2).abs() < 1e-15, "{xs:?}: e2 = {}", est.e2());
    }
}

#[test]
fn alpha_and_standard_error() {
    let est = estimate_of(&[1.0, 2.0, 3.0, 4.0]);
    assert_eq!(est.alpha(), 0.2);
    assert!((est.standard_error() - (5.0f64 / 12.0).sqrt()).abs() < 1e-15);
    assert_eq!(Estimate::new().alpha(), 1.0);
    assert_eq!(Estimate::new().standard_error(), 0.0);
    assert_eq!(estimate_of(&[5.0]).standard_error(), 0.0);
}

#[test]
fn update_with_rate_is_exponentially_weighted() {
    // With a constant rate a, after the first sample: q ← q + a (x − q),
    // v ← (1 − a)(v + a d²), e2 = v · n/(n − 1).
    let a = 0.25;
    let xs = [2.0, -1.0, 4.0, 0.5, 3.0];
    let mut est = Estimate::new();
    let (mut q, mut v) = (0.0, 0.0);
    for (i, &x) in xs.iter().enumerate() {
        est.update_with_rate(x, a).unwrap();
        if i == 0 {
            q = x;
        } else {
            let d = x - q;
            q += a * d;
            v = (1.0 - a) * (v + a * d * d);
        }
        let n = (i + 1) as f64;
        let e2 = if i == 0 { 0.0 } else { v * n / (n - 1.0) };
        assert!((est.q() - q).abs() < 1e-14, "step {i}");
        assert!(
            (est.e2() - e2).abs() < 1e-14,
            "step {i}: {} vs {e2}",
            est.e2()
        );
        assert_eq!(est.n() as usize, i + 1);
    }
}

#[test]
fn update_with_paper_rate_equals_update() {
    let xs = [0.3, -0.7, 1.9, 0.0, -2.2, 0.4];
    let mut a = Estimate::new();
    let mut b = Estimate::new();
    for x in xs {
        a.update(x).unwrap();
        let alpha = b.alpha();
        b.update_with_rate(x, alpha).unwrap();
    }
    assert_eq!(a, b);
}

#[test]
fn first_update_takes_the_target_whole() {
    for alpha in [1.0, 0.5, 1e-9] {
        let mut est = Estimate::new();
        est.update_with_rate(-4.0, alpha).unwrap();
        assert_eq!(
            est,
            Estimate::from_parts(-4.0, 0.0, 1).unwrap(),
            "alpha = {alpha}"
        );
        let mut est = Estimate::from_parts(10.0, 0.0, 0).unwrap();
        est.update_with_rate(-4.0, alpha).unwrap();
        assert_eq!(est.q(), -4.0);
    }
}

#[test]
fn bad_updates_are_rejected_and_leave_the_estimate_unchanged() {
    let start = estimate_of(&[1.0, 2.0, 4.0]);
    // Table: target, alpha (None = equation 4), expected error.
    let cases: [(f64, Option<f64>, StatsError); 12] = [
        (
            f64::NAN,
            None,
            StatsError::NonFinite {
                name: "target",
                value: f64::NAN,
            },
        ),
        (
            f64::INFINITY,
            None,
            StatsError::NonFinite {
                name: "target",
                value: f64::INFINITY,
            },
        ),
        (
            f64::NEG_INFINITY,
            None,
            StatsError::NonFinite {
                name: "target",
                value: f64::NEG_INFINITY,
            },
        ),
        (
            f64::NAN,
            Some(0.5),
            StatsError::NonFinite {
                name: "target",
                value: f64::NAN,
            },
        ),
        (1.0, Some(0.0), StatsError::Rate(0.0)),
        (1.0, Some(-0.1), StatsError::Rate(-0.1)),
        (1.0, Some(1.5), StatsError::Rate(1.5)),
        (1.0, Some(f64::NAN), StatsError::Rate(f64::NAN)),
        (1.0, Some(f64::INFINITY), StatsError::Rate(f64::INFINITY)),
        (1.0, Some(-0.0), StatsError::Rate(-0.0)),
        // Finite, but the squared deviation overflows.
        (
            1e300,
            None,
            StatsError::NonFinite {
                name: "updated estimate",
                value: f64::INFINITY,
            },
        ),
        (
            -1e300,
            Some(0.5),
            StatsError::NonFinite {
                name: "updated estimate",
                value: f64::INFINITY,
            },
        ),
    ];
    for (target, alpha, expect) in cases {
        let mut est = start;
        let got = match alpha {
            None => est.update(target),
            Some(a) => est.update_with_rate(target, a),
        };
        let err = got.expect_err("must be rejected");
        // NaN != NaN: compare the Debug forms, which name the field and the value.
        assert_eq!(
            format!("{err:?}"),
            format!("{expect:?}"),
            "target {target}, alpha {alpha:?}"
        );
        assert_eq!(
            est, start,
            "target {target}, alpha {alpha:?}: estimate changed"
        );
    }
}

#[test]
fn from_parts_rejects_bad_parts() {
    // Table: q, e2, n, expected error.
    let cases: [(f64, f64, u32, StatsError); 7] = [
        (
            f64::NAN,
            1.0,
            5,
            StatsError::NonFinite {
                name: "q",
                value: f64::NAN,
            },
        ),
        (
            f64::INFINITY,
            1.0,
            5,
            StatsError::NonFinite {
                name: "q",
                value: f64::INFINITY,
            },
        ),
        (
            0.0,
            f64::NAN,
            5,
            StatsError::NonFinite {
                name: "e2",
                value: f64::NAN,
            },
        ),
        (
            0.0,
            f64::INFINITY,
            5,
            StatsError::NonFinite {
                name: "e2",
                value: f64::INFINITY,
            },
        ),
        (
            0.0,
            -1e-300,
            5,
            StatsError::Negative {
                name: "e2",
                value: -1e-300,
            },
        ),
        (
            0.0,
            1.0,
            1,
            StatsError::VarianceWithoutSamples { e2: 1.0, n: 1 },
        ),
        (
            0.0,
            1.0,
            0,
            StatsError::VarianceWithoutSamples { e2: 1.0, n: 0 },
        ),
    ];
    for (q, e2, n, expect) in cases {
        let err = Estimate::from_parts(q, e2, n).expect_err("must be rejected");
        assert_eq!(
            format!("{err:?}"),
            format!("{expect:?}"),
            "({q}, {e2}, {n})"
        );
    }
    assert!(Estimate::from_parts(0.0, 0.0, 0).is_ok());
    assert!(Estimate::from_parts(0.0, -0.0, 1).is_ok());
}

#[test]
fn serialized_form_is_the_papers_statistics() {
    let est = estimate_of(&[1.0, 3.0]);
    assert_eq!(
        serde_json::to_string(&est).unwrap(),
        r#"{"q":2.0,"e2":2.0,"n":2}"#
    );
}

#[test]
fn bad_serialized_estimates_are_rejected() {
    // Table: JSON text, a fragment the error message must contain.
    let cases = [
        (r#"{"q":1e999,"e2":0.0,"n":3}"#, "number out of range"),
        (r#"{"q":0.0,"e2":-1.0,"n":3}"#, "e2 must be non-negative"),
        (r#"{"q":0.0,"e2":1e999,"n":3}"#, "number out of range"),
        (r#"{"q":0.0,"e2":0.5,"n":1}"#, "e2 must be 0 while n < 2"),
        (r#"{"q":0.0,"e2":0.0,"n":-1}"#, "invalid value"),
        (r#"{"q":0.0,"e2":0.0,"n":4294967296}"#, "invalid value"),
        (r#"{"q":0.0,"e2":0.0,"n":2.5}"#, "invalid type"),
        (r#"{"q":null,"e2":0.0,"n":2}"#, "invalid type"),
        (r#"{"q":0.0,"n":2}"#, "missing field `e2`"),
        (r#"{"q":0.0,"e2":0.0,"n":2,"v":1.0}"#, "unknown field `v`"),
        (r#"{"q":0.0,"e2":0.0"#, "EOF"),
    ];
    for (text, fragment) in cases {
        let err = serde_json::from_str::<Estimate>(text)
            .expect_err(text)
            .to_string();
        assert!(
            err.contains(fragment),
            "{text}: error {err:?} lacks {fragment:?}"
        );
    }
}
