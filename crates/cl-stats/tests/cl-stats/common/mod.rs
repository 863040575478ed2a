//! Shared helpers of the distribution tests: the one-sample Kolmogorov–Smirnov test.

#![allow(dead_code)]

/// Significance level of every Kolmogorov–Smirnov test in this crate.
pub const KS_ALPHA: f64 = 0.001;

/// Number of draws in every Kolmogorov–Smirnov test.
pub const KS_SAMPLES: usize = 100_000;

/// The Kolmogorov–Smirnov statistic D = sup |F_n(x) − F(x)| of `samples` against the CDF `cdf`.
///
/// Sorts `samples` in place. Panics on a NaN sample, which is itself a test failure.
pub fn ks_statistic(samples: &mut [f64], cdf: impl Fn(f64) -> f64) -> f64 {
    assert!(samples.iter().all(|x| !x.is_nan()), "a draw is NaN");
    samples.sort_by(f64::total_cmp);
    let n = samples.len() as f64;
    samples
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            let f = cdf(x);
            let below = f - i as f64 / n;
            let above = (i + 1) as f64 / n - f;
            below.max(above)
        })
        .fold(0.0, f64::max)
}

/// The asymptotic critical value of D at level `alpha` for `n` samples:
/// sqrt(ln(2/α) / 2) / sqrt(n), from P(√n D > x) ≈ 2 exp(−2x²) (Kolmogorov's limit law).
///
/// At α = 0.001 the factor is 1.9495, so D must stay below 0.00616 with 10⁵ samples.
pub fn ks_critical(n: usize, alpha: f64) -> f64 {
    ((2.0 / alpha).ln() / 2.0).sqrt() / (n as f64).sqrt()
}

/// Asserts that `samples` pass the Kolmogorov–Smirnov test against `cdf` at [`KS_ALPHA`].
pub fn assert_ks(what: &str, mut samples: Vec<f64>, cdf: impl Fn(f64) -> f64) {
    let n = samples.len();
    let d = ks_statistic(&mut samples, cdf);
    let crit = ks_critical(n, KS_ALPHA);
    println!("{what}: D = {d:.5}, critical value {crit:.5}");
    assert!(
        d < crit,
        "{what}: KS statistic {d:.5} ≥ critical value {crit:.5} (n = {n}, α = {KS_ALPHA})"
    );
}
