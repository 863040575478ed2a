//! [`Discretizer`]: how a detector maps a measured value to one of its features.

use serde::{Deserialize, Serialize};

/// How a detector maps a measured value to one of its features.
///
/// Users with another discretization can express any monotone binning with [`Discretizer::Breakpoints`],
/// or compute feature indices themselves and call [`Problem::situation_from_features`](crate::Problem::situation_from_features).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
#[non_exhaustive]
pub enum Discretizer {
    /// `features` equal bins over `[min, max]`; values below `min` fall into the first bin and values above `max`
    /// into the last (the paper's Table 1).
    Uniform {
        /// Lower end of the range.
        min: f64,
        /// Upper end of the range.
        max: f64,
    },
    /// Bins separated by strictly increasing cut points: feature `j` holds the values `x` with
    /// `b[j-1] <= x < b[j]`; `k` cut points give `k + 1` features.
    Breakpoints(Vec<f64>),
}

impl Discretizer {
    /// The feature of a finite value, for a detector of `features` features.
    #[inline]
    pub(super) fn feature(&self, features: u16, x: f64) -> u16 {
        match self {
            Discretizer::Uniform { min, max } => {
                // floor(t) of the scaled value, clamped to 0 … features − 1, without `floor` (a libm call on the
                // baseline x86-64 target): floor(t) ≤ 0 iff t < 1, floor(t) ≥ k − 1 iff t ≥ k − 1 (an integer), and
                // in between the conversion truncates a positive t, which is its floor (NaN converts to 0 either way).
                let k = f64::from(features);
                let t = (x - min) / (max - min) * k;
                if t < 1.0 {
                    0
                } else if t >= k - 1.0 {
                    features - 1
                } else {
                    t as u16
                }
            }
            Discretizer::Breakpoints(b) => b.partition_point(|&c| c <= x) as u16,
        }
    }

    /// The bounds of feature `j`: `(lower, upper)`, infinite at the open edges.
    pub(super) fn bounds(&self, features: u16, j: u16) -> (f64, f64) {
        match self {
            Discretizer::Uniform { min, max } => {
                let w = (max - min) / f64::from(features);
                let lo = if j == 0 {
                    f64::NEG_INFINITY
                } else {
                    min + w * f64::from(j)
                };
                let hi = if j + 1 >= features {
                    f64::INFINITY
                } else {
                    min + w * f64::from(j + 1)
                };
                (lo, hi)
            }
            Discretizer::Breakpoints(b) => {
                let j = usize::from(j);
                let lo = if j == 0 { f64::NEG_INFINITY } else { b[j - 1] };
                let hi = b.get(j).copied().unwrap_or(f64::INFINITY);
                (lo, hi)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Discretizer;

    /// The feature of the uniform discretizer is floor((x − min) / (max − min) · k) clamped to 0 … k − 1, its
    /// first form, for values on, beside and between the bin edges, far outside the range, infinite and NaN.
    #[test]
    fn uniform_feature_is_the_clamped_floor() {
        let floor_form = |min: f64, max: f64, features: u16, x: f64| {
            let k = f64::from(features);
            let j = ((x - min) / (max - min) * k).floor();
            if j <= 0.0 {
                0
            } else if j >= k - 1.0 {
                features - 1
            } else {
                j as u16
            }
        };
        for (min, max) in [(0.0, 1.0), (-0.35, 0.35), (-3.0, 7.5), (1e-3, 2e-3)] {
            let d = Discretizer::Uniform { min, max };
            for features in [1u16, 2, 3, 7, 20, 255] {
                let w = (max - min) / f64::from(features);
                let mut xs = vec![f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -1e300, 1e300];
                for j in -2..=i32::from(features) + 2 {
                    let edge = min + w * f64::from(j);
                    for x in [edge, edge + 0.5 * w, edge.next_up(), edge.next_down()] {
                        xs.push(x);
                    }
                }
                for x in xs {
                    assert_eq!(
                        d.feature(features, x),
                        floor_form(min, max, features, x),
                        "min {min} max {max} features {features} x {x}"
                    );
                }
            }
        }
    }
}
