//! Performance profiles: the fraction of scores at or below each threshold.

use crate::bootstrap::Bootstrap;
use crate::error::{EvalStatsError, finite_parameter};
use crate::estimate::Estimate;
use crate::scores::Scores;

/// A performance profile: for each threshold τ, the fraction of run–reference pairs with score ≤ τ,
/// and its interval band.
///
/// For scores that are costs this is the complement of rliable's score distribution (the fraction above τ).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Profile {
    /// The thresholds τ.
    pub taus: Vec<f64>,
    /// The fraction of scores ≤ τ, with its interval, for each τ.
    pub fractions: Vec<Estimate>,
}

/// `points` thresholds from `low` to `high`, evenly spaced in log scale (like NumPy's `geomspace`).
///
/// # Errors
///
/// [`EvalStatsError::Parameter`] unless `0 < low < high` are finite and `points >= 2`.
///
/// # Examples
///
/// ```
/// let taus = eval_stats::log_grid(0.25, 4.0, 5).unwrap();
/// assert_eq!(taus, [0.25, 0.5, 1.0, 2.0, 4.0]);
/// ```
pub fn log_grid(low: f64, high: f64, points: usize) -> Result<Vec<f64>, EvalStatsError> {
    let bad = |name: &str, value: f64, allowed| EvalStatsError::Parameter {
        name: name.into(),
        value,
        allowed,
    };
    if !(low.is_finite() && low > 0.0) {
        return Err(bad("low", low, "finite and > 0"));
    }
    if !(high.is_finite() && high > low) {
        return Err(bad("high", high, "finite and > low"));
    }
    if points < 2 {
        return Err(bad("points", points as f64, "at least 2"));
    }
    let ratio = high / low;
    let last = (points - 1) as f64;
    let mut grid: Vec<f64> = (0..points)
        .map(|i| low * ratio.powf(i as f64 / last))
        .collect();
    grid[points - 1] = high;
    Ok(grid)
}

impl Bootstrap {
    /// The performance profile of `scores` at each of `taus`, with its interval band.
    ///
    /// The profile and both ends of its band are non-decreasing in τ when `taus` ascend.
    ///
    /// # Errors
    ///
    /// [`EvalStatsError::Empty`] without thresholds, [`EvalStatsError::Parameter`] for a non-finite one.
    pub fn profile(&self, scores: &Scores, taus: &[f64]) -> Result<Profile, EvalStatsError> {
        if taus.is_empty() {
            return Err(EvalStatsError::Empty {
                what: "taus",
                item: "threshold",
            });
        }
        for (i, &tau) in taus.iter().enumerate() {
            finite_parameter(format!("taus[{i}]"), tau)?;
        }
        let fractions = self.run(std::slice::from_ref(scores), taus.len(), |sample, out| {
            for (slot, &tau) in out.iter_mut().zip(taus) {
                *slot = sample.fraction_at_most(tau);
            }
        });
        Ok(Profile {
            taus: taus.to_vec(),
            fractions,
        })
    }
}
