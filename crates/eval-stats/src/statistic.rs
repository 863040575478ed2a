//! The aggregates over a score matrix, and the percentile they share.

use crate::error::{EvalStatsError, finite_parameter};

/// An aggregate of all scores of a matrix.
///
/// The point estimate and every bootstrap replicate are computed by the same function.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Statistic {
    /// The mean of all scores (equal to rliable's `aggregate_mean`, the mean of the references' means,
    /// since every reference has the same number of runs).
    Mean,
    /// The median of all scores pooled.
    Median,
    /// The median over references of each reference's mean over runs (rliable's `aggregate_median`).
    MedianOfReferenceMeans,
    /// The interquartile mean: the mean of the middle 50 % of all scores pooled, after dropping the
    /// `⌊n/4⌋` lowest and `⌊n/4⌋` highest of the `n` scores (rliable's `aggregate_iqm`, SciPy's `trim_mean(·, 0.25)`).
    Iqm,
    /// The fraction of scores strictly below the threshold.
    FractionBelow(f64),
    /// The probability of improvement over a baseline, for scores that are ratios to it:
    /// the fraction of run–reference pairs with a ratio below 1, a ratio of exactly 1 counting one half.
    ///
    /// With one baseline score per reference this is rliable's `probability_of_improvement`
    /// (the Mann–Whitney statistic averaged over references, ties counting one half).
    ProbabilityOfImprovement,
}

impl Statistic {
    /// A short name for tables.
    pub fn name(&self) -> String {
        match self {
            Self::Mean => "mean".into(),
            Self::Median => "median".into(),
            Self::MedianOfReferenceMeans => "median of reference means".into(),
            Self::Iqm => "IQM".into(),
            Self::FractionBelow(t) => format!("fraction below {t}"),
            Self::ProbabilityOfImprovement => "probability of improvement".into(),
        }
    }

    pub(crate) fn validate(&self) -> Result<(), EvalStatsError> {
        if let Self::FractionBelow(t) = self {
            finite_parameter("FractionBelow threshold", *t)?;
        }
        Ok(())
    }

    /// Evaluates the statistic on one (possibly resampled) matrix.
    pub(crate) fn evaluate(&self, sample: &Sample<'_>) -> f64 {
        match *self {
            Self::Mean => mean(sample.sorted),
            Self::Median => median(sample.sorted),
            Self::MedianOfReferenceMeans => median_of_reference_means(sample),
            Self::Iqm => interquartile_mean(sample.sorted),
            Self::FractionBelow(t) => fraction(sample.sorted.partition_point(|&x| x < t), sample),
            Self::ProbabilityOfImprovement => {
                let below = sample.sorted.partition_point(|&x| x < 1.0);
                let ties = sample.sorted[below..].partition_point(|&x| x <= 1.0);
                (below as f64 + ties as f64 / 2.0) / sample.sorted.len() as f64
            }
        }
    }
}

/// One score matrix as the statistics see it: the scores reference-major, and the same scores sorted.
pub(crate) struct Sample<'a> {
    /// Reference-major scores, `runs` per reference.
    pub by_reference: &'a [f64],
    /// Runs per reference.
    pub runs: usize,
    /// The same scores, ascending.
    pub sorted: &'a [f64],
}

impl Sample<'_> {
    /// The fraction of scores at most `tau`: one point of a performance profile.
    pub(crate) fn fraction_at_most(&self, tau: f64) -> f64 {
        fraction(self.sorted.partition_point(|&x| x <= tau), self)
    }
}

fn fraction(count: usize, sample: &Sample<'_>) -> f64 {
    count as f64 / sample.sorted.len() as f64
}

fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

/// The median of ascending values: the middle one, or the mean of the two middle ones.
fn median(sorted: &[f64]) -> f64 {
    let n = sorted.len();
    if n % 2 == 1 {
        sorted[n / 2]
    } else {
        (sorted[n / 2 - 1] + sorted[n / 2]) / 2.0
    }
}

fn interquartile_mean(sorted: &[f64]) -> f64 {
    let cut = sorted.len() / 4;
    mean(&sorted[cut..sorted.len() - cut])
}

fn median_of_reference_means(sample: &Sample<'_>) -> f64 {
    let mut means: Vec<f64> = sample.by_reference.chunks(sample.runs).map(mean).collect();
    means.sort_unstable_by(f64::total_cmp);
    median(&means)
}

/// The `q`-quantile of ascending values with linear interpolation between order statistics
/// (NumPy's default `percentile` method, which rliable's percentile intervals use).
pub(crate) fn quantile(sorted: &[f64], q: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * q;
    let below = h.floor();
    let i = below as usize;
    match sorted.get(i + 1) {
        Some(&next) => sorted[i] + (h - below) * (next - sorted[i]),
        None => sorted[i],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantile_interpolates_like_numpy() {
        let x = [1.0, 2.0, 4.0, 8.0];
        // numpy.percentile([1, 2, 4, 8], [0, 2.5, 50, 97.5, 100])
        let expect = [1.0, 1.075, 3.0, 7.7, 8.0];
        for (q, e) in [0.0, 0.025, 0.5, 0.975, 1.0].into_iter().zip(expect) {
            assert!((quantile(&x, q) - e).abs() < 1e-12, "q = {q}");
        }
    }

    #[test]
    fn iqm_drops_a_quarter_rounded_down_at_each_end() {
        let check = |n: usize, expect: f64| {
            let x: Vec<f64> = (1..=n).map(|i| i as f64).collect();
            assert_eq!(interquartile_mean(&x), expect, "n = {n}");
        };
        check(1, 1.0);
        check(3, 2.0); // nothing dropped
        check(4, 2.5); // 2, 3
        check(7, 4.0); // 2..=6
        check(8, 4.5); // 3..=6
    }
}
