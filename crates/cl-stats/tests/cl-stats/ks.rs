//! Kolmogorov–Smirnov tests of the χ² and t draws and of the posterior draws of equations 1 and 2,
//! against the analytic CDFs of `statrs`.
//!
//! Each case draws 10⁵ values from its own fixed seed and compares D = sup |F_n − F| with the
//! asymptotic critical value at α = 0.001, sqrt(ln(2/α)/2)/√n = 0.00616.
//! The posterior draws are checked through their pivots:
//! e² · f / σ² ~ χ²(f) for equation 1 and (μ − q) / sqrt(e²/n) ~ t(f) for equation 2, f = n − 1.
//! These tests take about a second in release; in debug builds they are ignored
//! (run them with `cargo test --release`, as CI does).

use crate::common;

use crate::common::{KS_SAMPLES, assert_ks};
use cl_stats::{sample_chi_squared, sample_dispersion, sample_mean, sample_student_t};
use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;
use statrs::distribution::{ChiSquared, ContinuousCDF, Normal, StudentsT};

/// Degrees of freedom of the χ² and t cases: the boost branch (0.5, 1.5), χ²(1) = Z², and integers.
const DF_REAL: [f64; 7] = [0.5, 1.0, 1.5, 2.0, 5.0, 30.0, 500.0];
/// Sample counts of the posterior cases: f = n − 1 = 1, 2, 5, 30, 500.
const COUNTS: [u64; 5] = [2, 3, 6, 31, 501];

fn rng(case: u64) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(0xC1_5747 + case)
}

#[test]
#[cfg_attr(debug_assertions, ignore = "run with --release")]
fn chi_squared_follows_its_law() {
    for (i, &f) in DF_REAL.iter().enumerate() {
        let mut r = rng(i as u64);
        let xs = (0..KS_SAMPLES)
            .map(|_| sample_chi_squared(f, &mut r).unwrap())
            .collect();
        let law = ChiSquared::new(f).unwrap();
        assert_ks(&format!("chi-squared f = {f}"), xs, |x| law.cdf(x));
    }
}

#[test]
#[cfg_attr(debug_assertions, ignore = "run with --release")]
fn student_t_follows_its_law() {
    for (i, &f) in DF_REAL.iter().enumerate() {
        let mut r = rng(100 + i as u64);
        let xs = (0..KS_SAMPLES)
            .map(|_| sample_student_t(f, &mut r).unwrap())
            .collect();
        let law = StudentsT::new(0.0, 1.0, f).unwrap();
        assert_ks(&format!("Student-t f = {f}"), xs, |x| law.cdf(x));
    }
}

#[test]
#[cfg_attr(debug_assertions, ignore = "run with --release")]
fn dispersion_pivot_is_chi_squared() {
    let e2 = 2.5;
    for (i, &n) in COUNTS.iter().enumerate() {
        let mut r = rng(200 + i as u64);
        let f = (n - 1) as f64;
        let xs = (0..KS_SAMPLES)
            .map(|_| {
                let s = sample_dispersion(e2, n, &mut r).unwrap().unwrap();
                e2 * f / (s * s)
            })
            .collect();
        let law = ChiSquared::new(f).unwrap();
        assert_ks(&format!("equation 1, n = {n}"), xs, |x| law.cdf(x));
    }
}

#[test]
#[cfg_attr(debug_assertions, ignore = "run with --release")]
fn mean_pivot_is_student_t() {
    let (q, e2) = (-0.7, 2.5);
    for (i, &n) in COUNTS.iter().enumerate() {
        let mut r = rng(300 + i as u64);
        let se = (e2 / n as f64).sqrt();
        let xs = (0..KS_SAMPLES)
            .map(|_| (sample_mean(q, e2, n, &mut r).unwrap().unwrap() - q) / se)
            .collect();
        let law = StudentsT::new(0.0, 1.0, (n - 1) as f64).unwrap();
        assert_ks(&format!("equation 2, n = {n}"), xs, |x| law.cdf(x));
    }
}

/// At f = u32::MAX − 1 the standardized χ² and the t draw are normal to within 10⁻⁴ in CDF,
/// far below the KS critical value: this checks the Marsaglia–Tsang acceptance test at huge shapes.
#[test]
#[cfg_attr(debug_assertions, ignore = "run with --release")]
fn huge_degrees_of_freedom_are_normal() {
    let f = f64::from(u32::MAX - 1);
    let normal = Normal::standard();
    let mut r = rng(400);
    let xs = (0..KS_SAMPLES)
        .map(|_| (sample_chi_squared(f, &mut r).unwrap() - f) / (2.0 * f).sqrt())
        .collect();
    assert_ks("standardized chi-squared, f = 2^32 - 2", xs, |x| {
        normal.cdf(x)
    });
    let mut r = rng(401);
    let xs = (0..KS_SAMPLES)
        .map(|_| sample_student_t(f, &mut r).unwrap())
        .collect();
    assert_ks("Student-t, f = 2^32 - 2", xs, |x| normal.cdf(x));
}

/// The test has power: draws of χ²(30) are rejected against χ²(31), and t(2) against the normal.
#[test]
#[cfg_attr(debug_assertions, ignore = "run with --release")]
fn ks_detects_a_wrong_law() {
    use common::{KS_ALPHA, ks_critical, ks_statistic};
    let crit = ks_critical(KS_SAMPLES, KS_ALPHA);
    let mut r = rng(500);
    let mut xs: Vec<f64> = (0..KS_SAMPLES)
        .map(|_| sample_chi_squared(30.0, &mut r).unwrap())
        .collect();
    let wrong = ChiSquared::new(31.0).unwrap();
    assert!(ks_statistic(&mut xs, |x| wrong.cdf(x)) > crit);
    let mut xs: Vec<f64> = (0..KS_SAMPLES)
        .map(|_| sample_student_t(2.0, &mut r).unwrap())
        .collect();
    let normal = Normal::standard();
    assert!(ks_statistic(&mut xs, |x| normal.cdf(x)) > crit);
}
