//! [`Detector`]: a named detector with its features, its discretizer and optional feature labels.

use serde::{Deserialize, Serialize};

use super::Discretizer;
use crate::ProblemError;

/// One detector `d_i`: a name, a number of features `|d_i|` and a discretizer (paper, section 2).
///
/// # Examples
///
/// ```
/// use cl_core::Detector;
/// let d = Detector::uniform("e_theta0", 22, -std::f64::consts::FRAC_PI_8, std::f64::consts::FRAC_PI_8)?;
/// assert_eq!(d.features(), 22);
/// assert_eq!(d.feature(0.0)?, 11);
/// assert_eq!(d.feature(10.0)?, 21); // outside the range: the edge feature
/// # Ok::<(), cl_core::ProblemError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "DetectorSpec", into = "DetectorSpec")]
pub struct Detector {
    pub(super) name: String,
    pub(super) features: u16,
    pub(super) discretizer: Discretizer,
    pub(super) labels: Option<Vec<String>>,
}

/// The declarative (serialized) form of a [`Detector`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct DetectorSpec {
    name: String,
    features: u16,
    discretizer: Discretizer,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    labels: Option<Vec<String>>,
}

impl TryFrom<DetectorSpec> for Detector {
    type Error = ProblemError;
    fn try_from(s: DetectorSpec) -> Result<Self, ProblemError> {
        let d = Detector::new(s.name, s.features, s.discretizer)?;
        match s.labels {
            Some(l) => d.with_labels(l),
            None => Ok(d),
        }
    }
}

impl From<Detector> for DetectorSpec {
    fn from(d: Detector) -> Self {
        DetectorSpec {
            name: d.name,
            features: d.features,
            discretizer: d.discretizer,
            labels: d.labels,
        }
    }
}

impl Detector {
    /// A detector of `features` uniform bins over `[min, max]`, the edge bins open (Table 1).
    ///
    /// # Errors
    ///
    /// [`ProblemError::DetectorName`] for an empty name or one containing `+`;
    /// [`ProblemError::Discretizer`] for `features == 0` or a range whose `min` is not a finite number below a finite `max`.
    pub fn uniform(
        name: impl Into<String>,
        features: u16,
        min: f64,
        max: f64,
    ) -> Result<Self, ProblemError> {
        Self::new(name, features, Discretizer::Uniform { min, max })
    }

    /// A detector with the given discretizer.
    ///
    /// # Errors
    ///
    /// As [`Detector::uniform`]; for [`Discretizer::Breakpoints`], the cut points must be finite and strictly
    /// increasing and `features` must be their number plus one.
    pub fn new(
        name: impl Into<String>,
        features: u16,
        discretizer: Discretizer,
    ) -> Result<Self, ProblemError> {
        let name = name.into();
        check_name(&name)?;
        let bad = |field: &'static str, reason: String| ProblemError::Discretizer {
            detector: name.clone(),
            field,
            reason,
        };
        if features == 0 {
            return Err(bad("features", "must be at least 1".into()));
        }
        match &discretizer {
            Discretizer::Uniform { min, max } => {
                if !min.is_finite() {
                    return Err(bad("min", format!("must be finite, got {min}")));
                }
                if !max.is_finite() {
                    return Err(bad("max", format!("must be finite, got {max}")));
                }
                if min >= max || !(max - min).is_finite() {
                    return Err(bad("max", format!("must be above min = {min}, got {max}")));
                }
            }
            Discretizer::Breakpoints(b) => {
                if b.iter().any(|x| !x.is_finite()) {
                    return Err(bad("breakpoints", "must be finite".into()));
                }
                if b.windows(2).any(|w| w[0] >= w[1]) {
                    return Err(bad("breakpoints", "must be strictly increasing".into()));
                }
                if b.len() + 1 != usize::from(features) {
                    return Err(bad(
                        "features",
                        format!(
                            "must be the number of breakpoints plus one ({}), got {features}",
                            b.len() + 1
                        ),
                    ));
                }
            }
        }
        Ok(Detector {
            name,
            features,
            discretizer,
            labels: None,
        })
    }

    /// Replaces the generated feature labels by the given ones (one per feature).
    ///
    /// # Errors
    ///
    /// [`ProblemError::Discretizer`] (field `labels`) when the number of labels is not the number of features.
    pub fn with_labels(mut self, labels: Vec<String>) -> Result<Self, ProblemError> {
        if labels.len() != usize::from(self.features) {
            return Err(ProblemError::Discretizer {
                detector: self.name.clone(),
                field: "labels",
                reason: format!("needs {} labels, got {}", self.features, labels.len()),
            });
        }
        self.labels = Some(labels);
        Ok(self)
    }

    /// The detector's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The number of features `|d_i|`.
    pub fn features(&self) -> u16 {
        self.features
    }

    /// The discretizer.
    pub fn discretizer(&self) -> &Discretizer {
        &self.discretizer
    }

    /// The feature active for the measured value `x`.
    ///
    /// # Errors
    ///
    /// [`ProblemError::NonFiniteObservation`] when `x` is NaN or infinite.
    pub fn feature(&self, x: f64) -> Result<u16, ProblemError> {
        if !x.is_finite() {
            return Err(ProblemError::NonFiniteObservation {
                detector: self.name.clone(),
                value: x,
            });
        }
        Ok(self.discretizer.feature(self.features, x))
    }

    /// A readable label of feature `j`: the user's label, or `name∈[lo, hi)` from the discretizer.
    ///
    /// Returns `name#j` for an index out of range.
    pub fn feature_label(&self, j: u16) -> String {
        if j >= self.features {
            return format!("{}#{j}", self.name);
        }
        if let Some(l) = &self.labels {
            return l[usize::from(j)].clone();
        }
        let (lo, hi) = self.discretizer.bounds(self.features, j);
        format!("{}∈[{}, {})", self.name, fmt_bound(lo), fmt_bound(hi))
    }
}

fn fmt_bound(x: f64) -> String {
    if x == f64::NEG_INFINITY {
        "-inf".into()
    } else if x == f64::INFINITY {
        "+inf".into()
    } else {
        format!("{x:.4}")
    }
}

pub(super) fn check_name(name: &str) -> Result<(), ProblemError> {
    let reason = if name.is_empty() {
        "must not be empty"
    } else if name.contains('+') {
        "must not contain '+' (it joins detector names in the census)"
    } else {
        return Ok(());
    };
    Err(ProblemError::DetectorName {
        name: name.to_string(),
        reason,
    })
}
