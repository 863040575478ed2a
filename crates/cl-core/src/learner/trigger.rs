//! The average error of the parent algorithm (Porta & Celaya 2005): the empty rule and the running mean error, the
//! scales of error-triggered generation, of the parents' bias and of the crowding victim.

use cl_stats::Estimate;

use crate::ErrorScale;

/// The empty rule (no feature, always active, every action) and the running mean of the prediction errors.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ErrorTrack {
    /// The empty rule's statistics, updated towards every target with α = 1/(1 + n) (equation 4).
    empty: Estimate,
    /// The mean of the errors |target − q_p| recorded so far.
    mean: f64,
    /// How many errors `mean` averages.
    count: u64,
}

impl Default for ErrorTrack {
    fn default() -> Self {
        ErrorTrack {
            empty: Estimate::new(),
            mean: 0.0,
            count: 0,
        }
    }
}

impl ErrorTrack {
    /// A track with these parts (as saved): the empty rule, the mean error and how many errors it averages.
    pub(crate) fn from_parts(empty: Estimate, mean: f64, count: u64) -> Self {
        ErrorTrack { empty, mean, count }
    }

    /// The empty rule, the mean error and how many errors it averages (as [`ErrorTrack::from_parts`] takes them).
    pub(crate) fn parts(&self) -> (Estimate, f64, u64) {
        (self.empty, self.mean, self.count)
    }

    /// The scale s: the empty rule's dispersion sqrt(e²), or the mean error; 0 before any sample.
    #[inline]
    pub fn scale(&self, scale: ErrorScale) -> f64 {
        match scale {
            ErrorScale::EmptyRule => self.empty.e2().sqrt(),
            ErrorScale::MeanError => self.mean,
        }
    }

    /// Records a learning step: the empty rule moves towards `target`; `error`, when a rule of the executed action
    /// competed, joins the mean. A target that overflows the empty rule's statistics leaves them as they were.
    #[inline]
    pub fn record(&mut self, target: f64, error: Option<f64>) {
        let mut empty = self.empty;
        if empty.update(target).is_ok() {
            self.empty = empty;
        }
        if let Some(e) = error {
            self.count += 1;
            self.mean += (e - self.mean) / self.count as f64;
        }
    }
}

/// The weight of a parent whose prediction missed the target by `error`, at scale `s` (the parent algorithm's
/// relevance 1 / (1 + ε)): w = 1 / (1 + error / s); 1 for every parent while the scale is 0.
#[inline]
pub(super) fn parent_weight(error: f64, s: f64) -> f64 {
    if s > 0.0 {
        1.0 / (1.0 + error / s)
    } else {
        1.0
    }
}

impl super::Learner {
    /// The error scale `scale` of the error track (0 without the track, which every option that reads a scale
    /// keeps: the learner holds it exactly when `Params::tracks_errors`).
    #[inline]
    pub(super) fn error_scale(&self, scale: ErrorScale) -> f64 {
        self.errors.as_ref().map_or(0.0, |e| e.scale(scale))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_empty_rule_and_the_mean_follow_their_definitions() {
        let mut t = ErrorTrack::default();
        assert_eq!(t.scale(ErrorScale::EmptyRule), 0.0);
        assert_eq!(t.scale(ErrorScale::MeanError), 0.0);
        for (target, err) in [(1.0, Some(0.5)), (3.0, None), (2.0, Some(1.5))] {
            t.record(target, err);
        }
        // The mean of the two errors recorded.
        assert!((t.scale(ErrorScale::MeanError) - 1.0).abs() < 1e-12);
        // The empty rule's estimate is that of an Estimate updated towards every target.
        let mut e = Estimate::new();
        for target in [1.0, 3.0, 2.0] {
            e.update(target).unwrap();
        }
        assert_eq!(t.scale(ErrorScale::EmptyRule), e.e2().sqrt());
        assert!(t.scale(ErrorScale::EmptyRule) > 0.0);
    }

    #[test]
    fn closer_parents_weigh_more() {
        assert_eq!(parent_weight(3.0, 0.0), 1.0);
        assert_eq!(parent_weight(0.0, 1.0), 1.0);
        assert!(parent_weight(0.1, 1.0) > parent_weight(0.2, 1.0));
        assert!((parent_weight(1.0, 1.0) - 0.5).abs() < 1e-15);
    }
}
