//! Checkpoint curves: one statistic at each checkpoint of training, with its interval band.

use crate::bootstrap::Bootstrap;
use crate::error::EvalStatsError;
use crate::estimate::Estimate;
use crate::scores::Scores;
use crate::statistic::Statistic;

/// A statistic at each checkpoint, with its interval band.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Curve {
    /// The statistic.
    pub statistic: Statistic,
    /// Its estimate at each checkpoint, in the order given.
    pub points: Vec<Estimate>,
}

impl Bootstrap {
    /// `statistic` at each checkpoint, `checkpoints[c]` holding the scores of the same runs and references
    /// at checkpoint `c`.
    ///
    /// A resample draws runs once and uses them at every checkpoint, so each resampled run keeps its whole
    /// learning curve; the band at one checkpoint is distributed as that checkpoint's own interval.
    ///
    /// # Errors
    ///
    /// [`EvalStatsError::Empty`] without checkpoints, [`EvalStatsError::Shape`] when a checkpoint's
    /// seeds, runs or references differ from checkpoint 0's, and as [`Bootstrap::estimate`].
    pub fn curve(
        &self,
        checkpoints: &[Scores],
        statistic: Statistic,
    ) -> Result<Curve, EvalStatsError> {
        let first = checkpoints.first().ok_or(EvalStatsError::Empty {
            what: "checkpoints",
            item: "checkpoint",
        })?;
        statistic.validate()?;
        for (c, scores) in checkpoints.iter().enumerate() {
            for (dimension, expected, found) in [
                ("master seeds", first.seeds(), scores.seeds()),
                (
                    "runs per seed",
                    first.runs_per_seed(),
                    scores.runs_per_seed(),
                ),
                ("references", first.references(), scores.references()),
            ] {
                if expected != found {
                    return Err(EvalStatsError::Shape {
                        what: format!("checkpoints[{c}]: {dimension}"),
                        expected,
                        found,
                    });
                }
            }
        }
        let points = self.run(checkpoints, 1, |sample, out| {
            out[0] = statistic.evaluate(sample);
        });
        Ok(Curve { statistic, points })
    }
}
