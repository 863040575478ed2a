//! Point estimates with their confidence intervals.

use crate::bootstrap::Bootstrap;
use crate::error::EvalStatsError;
use crate::scores::Scores;
use crate::statistic::Statistic;

/// A percentile bootstrap confidence interval.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Interval {
    /// The lower end point.
    pub lower: f64,
    /// The upper end point.
    pub upper: f64,
    /// The nominal coverage, e.g. 0.95.
    pub confidence: f64,
}

impl Interval {
    /// Whether `x` lies in `[lower, upper]`.
    pub fn contains(&self, x: f64) -> bool {
        self.lower <= x && x <= self.upper
    }
}

/// A statistic of the scores as given, and its interval over bootstrap resamples.
///
/// A percentile interval need not contain the point estimate: for statistics of few, skewed scores
/// (a median, an IQM of a handful of runs) the resampled distribution can lie to one side of it.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Estimate {
    /// The statistic of the scores as given.
    pub point: f64,
    /// Its confidence interval.
    pub interval: Interval,
}

impl Bootstrap {
    /// One statistic with its interval.
    ///
    /// # Errors
    ///
    /// [`EvalStatsError::Parameter`] for a non-finite [`Statistic::FractionBelow`] threshold.
    ///
    /// # Examples
    ///
    /// ```
    /// use eval_stats::{Bootstrap, Scores, Statistic};
    ///
    /// let scores = Scores::from_runs(&[[0.8, 1.2], [0.9, 1.1], [0.7, 1.4]]).unwrap();
    /// let iqm = Bootstrap::new(7).estimate(&scores, Statistic::Iqm).unwrap();
    /// assert!((iqm.point - 1.0).abs() < 1e-12); // mean of 0.8, 0.9, 1.1, 1.2
    /// assert!(iqm.interval.lower <= iqm.interval.upper);
    /// ```
    pub fn estimate(
        &self,
        scores: &Scores,
        statistic: Statistic,
    ) -> Result<Estimate, EvalStatsError> {
        Ok(self.estimates(scores, &[statistic])?[0])
    }

    /// Several statistics with their intervals, all from the same resamples.
    ///
    /// # Errors
    ///
    /// As [`Bootstrap::estimate`].
    pub fn estimates(
        &self,
        scores: &Scores,
        statistics: &[Statistic],
    ) -> Result<Vec<Estimate>, EvalStatsError> {
        for statistic in statistics {
            statistic.validate()?;
        }
        Ok(self.run_statistics(scores, statistics))
    }

    /// [`Bootstrap::estimates`] of statistics already validated.
    pub(crate) fn run_statistics(
        &self,
        scores: &Scores,
        statistics: &[Statistic],
    ) -> Vec<Estimate> {
        self.run(
            std::slice::from_ref(scores),
            statistics.len(),
            |sample, out| {
                for (slot, statistic) in out.iter_mut().zip(statistics) {
                    *slot = statistic.evaluate(sample);
                }
            },
        )
    }
}
