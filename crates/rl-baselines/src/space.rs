//! A complete discrete state space: the product of a few features, each with a finite number of values.

use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, StepError};

/// The product of discrete features, each with its own number of values, numbered row-major.
///
/// A situation `(f₀, f₁, …, f_{k−1})` with `fᵢ < sizes[i]` has the index
/// `((f₀ · sizes[1] + f₁) · sizes[2] + f₂) …`, so the last feature varies fastest.
///
/// # Examples
///
/// ```
/// use rl_baselines::StateSpace;
///
/// // One position feature of 44 values, one velocity and one integral feature of 22.
/// let space = StateSpace::new(vec![44, 22, 22]).unwrap();
/// assert_eq!(space.states(), 21_296);
/// let s = space.index(&[3, 0, 5]).unwrap();
/// assert_eq!(s, 3 * 22 * 22 + 5);
/// assert_eq!(space.features(s), vec![3, 0, 5]);
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "Vec<usize>", into = "Vec<usize>")]
pub struct StateSpace {
    sizes: Vec<usize>,
    states: usize,
}

impl StateSpace {
    /// The space of the given feature sizes.
    ///
    /// # Errors
    ///
    /// [`ConfigError::CountOutOfRange`] when there is no feature or a feature has no value,
    /// [`ConfigError::TooLarge`] when the product does not fit in a `u32`.
    pub fn new(sizes: Vec<usize>) -> Result<Self, ConfigError> {
        crate::error::count_in("sizes.len", sizes.len(), 1, 64, "[1, 64]")?;
        let mut states: u64 = 1;
        for (i, &size) in sizes.iter().enumerate() {
            let field = format!("sizes[{i}]");
            crate::error::count_in(&field, size, 1, u32::MAX as usize, "[1, 2^32 - 1]")?;
            states = states.saturating_mul(size as u64);
            if states > u64::from(u32::MAX) {
                return Err(ConfigError::TooLarge {
                    field,
                    what: "the state space",
                    max: u64::from(u32::MAX),
                });
            }
        }
        Ok(Self {
            sizes,
            states: states as usize,
        })
    }

    /// The number of values of each feature.
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }

    /// The number of states: the product of the sizes.
    pub fn states(&self) -> usize {
        self.states
    }

    /// The index of the situation `features`.
    ///
    /// # Errors
    ///
    /// [`StepError::WrongLength`] or [`StepError::FeatureOutOfRange`], naming the feature.
    pub fn index(&self, features: &[usize]) -> Result<usize, StepError> {
        if features.len() != self.sizes.len() {
            return Err(StepError::WrongLength {
                what: "features",
                got: features.len(),
                expected: self.sizes.len(),
            });
        }
        let mut index = 0;
        for (i, (&value, &size)) in features.iter().zip(&self.sizes).enumerate() {
            if value >= size {
                return Err(StepError::FeatureOutOfRange {
                    index: i,
                    value,
                    size,
                });
            }
            index = index * size + value;
        }
        Ok(index)
    }

    /// The features of the state `index` (the inverse of [`StateSpace::index`]); `index` must be below
    /// [`StateSpace::states`].
    pub fn features(&self, mut index: usize) -> Vec<usize> {
        let mut out = vec![0; self.sizes.len()];
        for (slot, &size) in out.iter_mut().zip(&self.sizes).rev() {
            *slot = index % size;
            index /= size;
        }
        out
    }
}

impl TryFrom<Vec<usize>> for StateSpace {
    type Error = ConfigError;
    fn try_from(sizes: Vec<usize>) -> Result<Self, ConfigError> {
        Self::new(sizes)
    }
}

impl From<StateSpace> for Vec<usize> {
    fn from(space: StateSpace) -> Vec<usize> {
        space.sizes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_and_features_are_inverse() {
        let space = StateSpace::new(vec![3, 1, 4]).unwrap();
        assert_eq!(space.states(), 12);
        for s in 0..space.states() {
            assert_eq!(space.index(&space.features(s)).unwrap(), s);
        }
    }

    #[test]
    fn bad_spaces_and_situations_are_named() {
        let bad: &[(Vec<usize>, &str)] = &[
            (vec![], "sizes.len"),
            (vec![4, 0], "sizes[1]"),
            (vec![1 << 20, 1 << 20], "sizes[1]"),
        ];
        for (sizes, field) in bad {
            let err = StateSpace::new(sizes.clone()).unwrap_err();
            assert!(err.to_string().contains(field), "{sizes:?}: {err}");
        }
        let space = StateSpace::new(vec![2, 3]).unwrap();
        assert_eq!(
            space.index(&[1, 3]),
            Err(StepError::FeatureOutOfRange {
                index: 1,
                value: 3,
                size: 3
            })
        );
        assert!(matches!(
            space.index(&[1]),
            Err(StepError::WrongLength { .. })
        ));
    }
}
