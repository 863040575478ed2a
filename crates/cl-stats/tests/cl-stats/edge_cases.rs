//! The edge cases of the posterior draws: too few samples, zero variance, huge counts, bad input.

use cl_stats::{
    Estimate, StatsError, sample_chi_squared, sample_dispersion, sample_mean, sample_student_t,
};
use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;

fn rng() -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(99)
}

#[test]
fn fewer_than_two_samples_give_none() {
    let mut r = rng();
    for n in [0u64, 1] {
        assert_eq!(sample_dispersion(0.5, n, &mut r), Ok(None), "n = {n}");
        assert_eq!(sample_mean(1.0, 0.5, n, &mut r), Ok(None), "n = {n}");
        assert_eq!(sample_dispersion(0.0, n, &mut r), Ok(None), "n = {n}");
    }
    for est in [Estimate::new(), Estimate::from_parts(2.0, 0.0, 1).unwrap()] {
        assert_eq!(est.sample_dispersion(&mut r), None);
        assert_eq!(est.sample_mean(&mut r), None);
    }
}

#[test]
fn zero_variance_gives_zero_dispersion_and_the_exact_mean() {
    let mut r = rng();
    for n in [2u64, 3, 100, u64::MAX] {
        assert_eq!(sample_dispersion(0.0, n, &mut r), Ok(Some(0.0)), "n = {n}");
        assert_eq!(sample_mean(-0.3, 0.0, n, &mut r), Ok(Some(-0.3)), "n = {n}");
    }
    // Repeating one target keeps e² exactly 0.
    let mut est = Estimate::new();
    for _ in 0..50 {
        est.update(-0.3).unwrap();
    }
    assert_eq!(est.e2(), 0.0);
    assert_eq!(est.sample_dispersion(&mut r), Some(0.0));
    assert_eq!(est.sample_mean(&mut r), Some(-0.3));
}

#[test]
fn zero_variance_draws_consume_no_randomness() {
    let (mut a, b) = (rng(), rng());
    sample_dispersion(0.0, 10, &mut a).unwrap();
    sample_mean(1.0, 0.0, 10, &mut a).unwrap();
    sample_dispersion(1.0, 1, &mut a).unwrap();
    assert_eq!(a, b);
}

#[test]
fn huge_counts_give_finite_draws_near_the_estimate() {
    let mut r = rng();
    let est = Estimate::from_parts(-0.5, 0.04, u32::MAX).unwrap();
    for _ in 0..1000 {
        let s = est.sample_dispersion(&mut r).unwrap();
        // σ/√e² − 1 has a standard deviation of 1/√(2f) ≈ 1.1e-5.
        assert!(s.is_finite() && (s / 0.2 - 1.0).abs() < 1e-4, "sigma {s}");
        let m = est.sample_mean(&mut r).unwrap();
        // (μ − q)/se is nearly standard normal, se = 0.2/√n ≈ 3e-6.
        assert!(
            m.is_finite() && (m + 0.5).abs() < 6.0 * 0.2 / f64::from(u32::MAX).sqrt(),
            "mu {m}"
        );
    }
    for n in [u64::from(u32::MAX) + 7, u64::MAX] {
        assert!(
            sample_dispersion(0.04, n, &mut r)
                .unwrap()
                .is_some_and(f64::is_finite)
        );
        assert!(
            sample_mean(-0.5, 0.04, n, &mut r)
                .unwrap()
                .is_some_and(f64::is_finite)
        );
    }
}

#[test]
fn saturated_count_still_updates() {
    let mut est = Estimate::from_parts(0.0, 1.0, u32::MAX).unwrap();
    est.update(1.0).unwrap();
    assert_eq!(est.n(), u32::MAX);
    assert!(est.q() > 0.0 && est.q() < 1e-9);
}

#[test]
fn extreme_finite_inputs_give_no_nan() {
    let mut r = rng();
    // Table: q, e2, n.
    let cases = [
        (0.0, f64::MAX, 2u64),
        (0.0, f64::MAX, 1000),
        (1e300, 1e300, 5),
        (0.0, f64::MIN_POSITIVE, 2),
        (0.0, 5e-324, 30),
    ];
    for (q, e2, n) in cases {
        for _ in 0..200 {
            let s = sample_dispersion(e2, n, &mut r).unwrap().unwrap();
            assert!(s.is_finite() && s >= 0.0, "({q}, {e2}, {n}): sigma {s}");
            let m = sample_mean(q, e2, n, &mut r).unwrap().unwrap();
            assert!(m.is_finite(), "({q}, {e2}, {n}): mu {m}");
        }
    }
}

#[test]
fn non_finite_or_negative_inputs_are_errors() {
    let mut r = rng();
    // Table: q, e2, the error of sample_mean (sample_dispersion gets the same e2 and gives the
    // same error unless only q is bad).
    let cases: [(f64, f64, StatsError); 8] = [
        (
            f64::NAN,
            1.0,
            StatsError::NonFinite {
                name: "q",
                value: f64::NAN,
            },
        ),
        (
            f64::INFINITY,
            1.0,
            StatsError::NonFinite {
                name: "q",
                value: f64::INFINITY,
            },
        ),
        (
            f64::NEG_INFINITY,
            1.0,
            StatsError::NonFinite {
                name: "q",
                value: f64::NEG_INFINITY,
            },
        ),
        (
            0.0,
            f64::NAN,
            StatsError::NonFinite {
                name: "e2",
                value: f64::NAN,
            },
        ),
        (
            0.0,
            f64::INFINITY,
            StatsError::NonFinite {
                name: "e2",
                value: f64::INFINITY,
            },
        ),
        (
            0.0,
            f64::NEG_INFINITY,
            StatsError::NonFinite {
                name: "e2",
                value: f64::NEG_INFINITY,
            },
        ),
        (
            0.0,
            -1.0,
            StatsError::Negative {
                name: "e2",
                value: -1.0,
            },
        ),
        (
            0.0,
            -5e-324,
            StatsError::Negative {
                name: "e2",
                value: -5e-324,
            },
        ),
    ];
    for (q, e2, expect) in cases {
        for n in [0u64, 1, 2, 50] {
            let err = sample_mean(q, e2, n, &mut r).expect_err("must be rejected");
            assert_eq!(
                format!("{err:?}"),
                format!("{expect:?}"),
                "mean ({q}, {e2}, {n})"
            );
            let disp = sample_dispersion(e2, n, &mut r);
            if q.is_finite() {
                let err = disp.expect_err("must be rejected");
                assert_eq!(
                    format!("{err:?}"),
                    format!("{expect:?}"),
                    "dispersion ({e2}, {n})"
                );
            } else {
                assert!(disp.is_ok());
            }
        }
    }
}

#[test]
fn invalid_degrees_of_freedom_give_none() {
    let mut r = rng();
    for f in [0.0, -0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(sample_chi_squared(f, &mut r), None, "f = {f}");
        assert_eq!(sample_student_t(f, &mut r), None, "f = {f}");
    }
    for f in [1e-3, 0.5, 1.0, 1e300] {
        assert!(
            sample_chi_squared(f, &mut r).is_some_and(|x| x >= 0.0 && x.is_finite()),
            "f = {f}"
        );
        assert!(
            sample_student_t(f, &mut r).is_some_and(f64::is_finite),
            "f = {f}"
        );
    }
}

#[test]
fn error_messages_name_the_field() {
    let mut r = rng();
    let cases = [
        (
            sample_mean(f64::NAN, 1.0, 5, &mut r).unwrap_err(),
            "q must be finite, got NaN",
        ),
        (
            sample_dispersion(-2.0, 5, &mut r).unwrap_err(),
            "e2 must be non-negative, got -2",
        ),
        (
            Estimate::new().update(f64::INFINITY).unwrap_err(),
            "target must be finite, got inf",
        ),
        (
            Estimate::new().update_with_rate(1.0, 2.0).unwrap_err(),
            "learning rate must be in (0, 1], got 2",
        ),
    ];
    for (err, text) in cases {
        assert_eq!(err.to_string(), text);
    }
}
