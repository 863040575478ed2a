//! [`Situation`]: one discretized observation.

use super::MAX_DETECTORS;

/// One discretized observation: the active feature of every detector.
///
/// Small and `Copy`; it remembers which problem made it (a fingerprint of the problem's spec), so a learner refuses
/// a situation of another problem.
///
/// # Examples
///
/// ```
/// use cl_core::{Detector, Problem};
///
/// let problem = Problem::new(vec![Detector::uniform("x", 4, 0.0, 1.0)?], vec!["a".into()], &[])?;
/// let from_value = problem.situation(&[0.6])?;
/// let from_feature = problem.situation_from_features(&[2])?;
/// assert_eq!(from_value, from_feature);
/// assert_eq!(from_value.features(), &[2]);
/// let other = Problem::new(vec![Detector::uniform("x", 4, 0.0, 2.0)?], vec!["a".into()], &[])?;
/// assert_ne!(other.situation(&[1.2])?, from_value); // same feature, another problem
/// # Ok::<(), cl_core::ProblemError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Situation {
    pub(super) features: [u16; MAX_DETECTORS],
    pub(super) len: u8,
    pub(super) fingerprint: u64,
}

impl Situation {
    /// The active feature index of every detector, in declaration order.
    pub fn features(&self) -> &[u16] {
        &self.features[..usize::from(self.len).min(MAX_DETECTORS)]
    }
}
