//! The headline figures of an evaluation in one call.

use crate::bootstrap::Bootstrap;
use crate::estimate::Estimate;
use crate::scores::{Scores, WorstRun};
use crate::statistic::Statistic;

/// IQM, mean, median and probability of improvement with their intervals, and the worst run,
/// of scores that are ratios to a baseline (lower is better, 1 is a tie).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Summary {
    /// [`Statistic::Iqm`].
    pub iqm: Estimate,
    /// [`Statistic::Mean`].
    pub mean: Estimate,
    /// [`Statistic::Median`], the median of all scores pooled.
    pub median: Estimate,
    /// [`Statistic::ProbabilityOfImprovement`], the fraction of run–reference pairs below 1.
    pub probability_of_improvement: Estimate,
    /// The largest score and where it is.
    pub worst: WorstRun,
}

impl Bootstrap {
    /// The [`Summary`] of `ratios`, all intervals from the same resamples.
    pub fn summary(&self, ratios: &Scores) -> Summary {
        let statistics = [
            Statistic::Iqm,
            Statistic::Mean,
            Statistic::Median,
            Statistic::ProbabilityOfImprovement,
        ];
        // The thresholds are finite constants: nothing to validate.
        let e = self.run_statistics(ratios, &statistics);
        Summary {
            iqm: e[0],
            mean: e[1],
            median: e[2],
            probability_of_improvement: e[3],
            worst: ratios.worst(),
        }
    }
}
