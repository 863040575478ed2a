//! Public-API tests of `SimilarityTest`: critical values, the test's properties, its Type-I error rate.

use std::sync::LazyLock;

use cl_stats::{Estimate, SimilarityTest, StatsError};
use proptest::prelude::*;
use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;
use rand_distr::{Distribution, Normal};

#[test]
fn critical_values_match_t_tables() {
    // Two-sided t quantiles t_{1 − level/2}(df), from printed tables
    // (cross-checked with SciPy's scipy.stats.t.ppf to the digits given).
    let cases = [
        (0.05, 1.0, 12.706),
        (0.05, 2.0, 4.303),
        (0.05, 5.0, 2.571),
        (0.05, 10.0, 2.228),
        (0.05, 30.0, 2.042),
        (0.05, 100.0, 1.984),
        (0.05, 1000.0, 1.962),
        (0.05, f64::INFINITY, 1.960),
        (0.01, 1.0, 63.657),
        (0.01, 10.0, 3.169),
        (0.01, f64::INFINITY, 2.576),
        (0.2, 4.0, 1.533),
    ];
    for (level, df, expect) in cases {
        let test = SimilarityTest::new(level).unwrap();
        let got = test.critical_value(df);
        assert!(
            (got - expect).abs() < 5e-4,
            "level {level}, df {df}: {got} vs {expect}"
        );
    }
}

#[test]
fn critical_value_rounds_down_and_handles_odd_df() {
    let test = SimilarityTest::new(0.05).unwrap();
    assert_eq!(test.critical_value(10.9), test.critical_value(10.0));
    // Below one degree of freedom, and NaN, use one degree of freedom (the widest band).
    for df in [0.5, 0.0, -3.0, f64::NAN, f64::NEG_INFINITY] {
        assert_eq!(test.critical_value(df), test.critical_value(1.0), "df {df}");
    }
    assert_eq!(test.critical_value(1e9), test.critical_value(f64::INFINITY));
}

#[test]
fn bad_levels_are_rejected() {
    for level in [0.0, 1.0, -0.05, 1.5, f64::NAN, f64::INFINITY] {
        let err = SimilarityTest::new(level).expect_err("must be rejected");
        assert_eq!(
            format!("{err:?}"),
            format!("{:?}", StatsError::Level(level))
        );
    }
    assert_eq!(SimilarityTest::new(0.05).unwrap().level(), 0.05);
}

fn est(q: f64, e2: f64, n: u32) -> Estimate {
    Estimate::from_parts(q, e2, n).unwrap()
}

#[test]
fn fewer_than_two_samples_are_never_similar() {
    let test = SimilarityTest::new(0.05).unwrap();
    let good = est(0.0, 1.0, 10);
    for few in [Estimate::new(), est(0.0, 0.0, 1)] {
        assert!(!test.similar(&few, &good));
        assert!(!test.similar(&good, &few));
        assert!(!test.similar(&few, &few));
    }
}

#[test]
fn zero_variances() {
    let test = SimilarityTest::new(0.05).unwrap();
    assert!(test.similar(&est(1.5, 0.0, 3), &est(1.5, 0.0, 9)));
    assert!(!test.similar(&est(1.5, 0.0, 3), &est(1.5 + 1e-12, 0.0, 9)));
    // One zero variance: the other carries the whole standard error.
    assert!(test.similar(&est(1.5, 0.0, 3), &est(1.6, 0.1, 10)));
}

#[test]
fn clearly_different_means_are_rejected() {
    let test = SimilarityTest::new(0.05).unwrap();
    // Table: a, b, similar?
    let cases = [
        (est(-0.5, 0.04, 1000), est(-0.6, 0.04, 1000), false),
        (est(-0.5, 0.04, 1000), est(-0.505, 0.04, 1000), true),
        (est(-0.5, 1.0, u32::MAX), est(-0.5001, 1.0, u32::MAX), false),
        (est(-0.5, 0.04, 3), est(-0.6, 0.04, 3), true),
        (est(0.0, 1.0, 20), est(3.0, 1.0, 20), false),
    ];
    for (a, b, expect) in cases {
        assert_eq!(test.similar(&a, &b), expect, "{a:?} vs {b:?}");
    }
}

#[test]
fn extreme_variances_do_not_panic() {
    let test = SimilarityTest::new(0.05).unwrap();
    // Squared standard errors that underflow (Welch–Satterthwaite was 0/0 here) or are huge.
    let cases = [
        (est(0.0, 1e-300, 2), est(0.0, 1e-300, 2), true),
        (est(0.0, 5e-324, 2), est(1e-300, 0.0, 2), false),
        (est(0.0, f64::MAX, 2), est(1e154, f64::MAX, 2), true),
        (est(0.0, f64::MAX, 2), est(1e300, f64::MAX, 2), false),
        (est(-f64::MAX, 1.0, 5), est(f64::MAX, 1.0, 5), false),
    ];
    for (a, b, expect) in cases {
        assert_eq!(test.similar(&a, &b), expect, "{a:?} vs {b:?}");
    }
}

fn any_estimate() -> impl Strategy<Value = Estimate> {
    (-10.0..10.0f64, 0.0..5.0f64, 0u32..200)
        .prop_map(|(q, e2, n)| Estimate::from_parts(q, if n < 2 { 0.0 } else { e2 }, n).unwrap())
}

/// Tests at a few levels, built once (construction computes 1000 t quantiles).
static TESTS: LazyLock<Vec<SimilarityTest>> = LazyLock::new(|| {
    [0.001, 0.01, 0.05, 0.2, 0.5]
        .iter()
        .map(|&l| SimilarityTest::new(l).unwrap())
        .collect()
});

proptest! {
    #[test]
    fn similar_is_symmetric(a in any_estimate(), b in any_estimate(), k in 0usize..5) {
        let test = &TESTS[k];
        prop_assert_eq!(test.similar(&a, &b), test.similar(&b, &a));
    }

    #[test]
    fn similar_is_reflexive_from_two_samples(a in any_estimate(), k in 0usize..5) {
        let test = &TESTS[k];
        prop_assert_eq!(test.similar(&a, &a), a.n() >= 2);
    }

    /// A lower level (fewer rejections) never turns a similar pair into a dissimilar one.
    #[test]
    fn lower_level_is_more_tolerant(a in any_estimate(), b in any_estimate()) {
        let (tolerant, strict) = (&TESTS[1], &TESTS[3]);
        prop_assert!(!strict.similar(&a, &b) || tolerant.similar(&a, &b));
    }
}

/// On independent normal samples with equal means, the rejection rate is the level.
///
/// 20 000 pairs per case, fixed seed; the band is 4 binomial standard deviations above the level
/// and, below it, allows for the conservative rounding of the degrees of freedom.
#[test]
#[cfg_attr(debug_assertions, ignore = "run with --release")]
fn type_one_error_rate_is_near_the_level() {
    const TRIALS: u32 = 20_000;
    // Table: level, (n, σ) of each sample.
    let cases = [
        (0.05, (5, 1.0), (5, 1.0)),
        (0.05, (10, 1.0), (40, 3.0)),
        (0.05, (40, 0.5), (200, 0.5)),
        (0.01, (20, 1.0), (20, 2.0)),
        (0.2, (8, 2.0), (30, 1.0)),
    ];
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(0x7E57);
    for (level, (na, sa), (nb, sb)) in cases {
        let test = SimilarityTest::new(level).unwrap();
        let (da, db) = (
            Normal::new(-0.4, sa).unwrap(),
            Normal::new(-0.4, sb).unwrap(),
        );
        let mut rejected = 0u32;
        for _ in 0..TRIALS {
            let (mut a, mut b) = (Estimate::new(), Estimate::new());
            for _ in 0..na {
                a.update(da.sample(&mut rng)).unwrap();
            }
            for _ in 0..nb {
                b.update(db.sample(&mut rng)).unwrap();
            }
            rejected += u32::from(!test.similar(&a, &b));
        }
        let rate = f64::from(rejected) / f64::from(TRIALS);
        let sd = (level * (1.0 - level) / f64::from(TRIALS)).sqrt();
        println!("level {level}, n = ({na}, {nb}), sigma = ({sa}, {sb}): rejection rate {rate:.4}");
        assert!(
            rate <= level + 4.0 * sd && rate >= 0.75 * level - 4.0 * sd,
            "level {level}, n = ({na}, {nb}): rejection rate {rate}"
        );
    }
}
