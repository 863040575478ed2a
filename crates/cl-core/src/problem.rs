//! Detectors, features, actions and situations: what the learner perceives and what it can do.
//!
//! A [`Problem`] declares its detectors (each with a number of features and a [`Discretizer`] that maps a
//! measured value to a feature), its actions, and the pairs of detectors that no rule may combine.
//! [`Problem::situation`] turns one observation (one value per detector) into a [`Situation`]:
//! the active feature of every detector.

mod detector;
mod discretizer;
mod situation;

use detector::check_name;

use serde::{Deserialize, Serialize};

pub use detector::Detector;
pub use discretizer::Discretizer;
pub use situation::Situation;

use crate::hash::splitmix64;
use crate::{LearnError, ProblemError};

/// The largest number of detectors of a problem.
///
/// Views are indexed by detector subset (a bit mask), so a problem has at most 2⁸ − 1 = 255 detector combinations.
pub const MAX_DETECTORS: usize = 8;

/// The largest number of actions of a problem.
pub const MAX_ACTIONS: usize = 256;

/// A learning problem: detectors, actions, and the detector pairs that no rule combines.
///
/// Serializes (serde) as its declarative spec: `{ "detectors": [...], "actions": [...], "exclusive": [[i, j], ...] }`.
///
/// # Examples
///
/// ```
/// use cl_core::{Detector, Problem};
/// let problem = Problem::new(
///     vec![Detector::uniform("x", 4, 0.0, 1.0)?, Detector::uniform("y", 4, 0.0, 1.0)?],
///     vec!["left".into(), "right".into()],
///     &[],
/// )?;
/// let s = problem.situation(&[0.1, 0.9])?;
/// assert_eq!(s.features(), &[0, 3]);
/// # Ok::<(), cl_core::ProblemError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ProblemSpec", into = "ProblemSpec")]
pub struct Problem {
    detectors: Vec<Detector>,
    actions: Vec<String>,
    exclusive: Vec<(usize, usize)>,
    /// Bit offset of each detector's feature index in a packed key.
    offsets: Vec<u32>,
    /// Bit width of each detector's feature index.
    widths: Vec<u32>,
    /// For every detector subset (bit mask), the key bits of its detectors.
    key_bits: Vec<u64>,
    /// For every detector subset, whether a rule may combine those detectors (non-empty, no exclusive pair).
    valid: Vec<bool>,
    fingerprint: u64,
}

/// The declarative (serialized) form of a [`Problem`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProblemSpec {
    detectors: Vec<Detector>,
    actions: Vec<String>,
    #[serde(default)]
    exclusive: Vec<(usize, usize)>,
}

impl TryFrom<ProblemSpec> for Problem {
    type Error = ProblemError;
    fn try_from(s: ProblemSpec) -> Result<Self, ProblemError> {
        Problem::new(s.detectors, s.actions, &s.exclusive)
    }
}

impl From<Problem> for ProblemSpec {
    fn from(p: Problem) -> Self {
        ProblemSpec {
            detectors: p.detectors,
            actions: p.actions,
            exclusive: p.exclusive,
        }
    }
}

/// 1 to [`MAX_DETECTORS`] detectors with valid, distinct names.
fn check_detectors(detectors: &[Detector]) -> Result<(), ProblemError> {
    if detectors.is_empty() || detectors.len() > MAX_DETECTORS {
        return Err(ProblemError::DetectorCount {
            got: detectors.len(),
            max: MAX_DETECTORS,
        });
    }
    for (i, d) in detectors.iter().enumerate() {
        check_name(&d.name)?;
        if detectors[..i].iter().any(|o| o.name == d.name) {
            return Err(ProblemError::DetectorName {
                name: d.name.clone(),
                reason: "is used by two detectors",
            });
        }
    }
    Ok(())
}

/// 1 to [`MAX_ACTIONS`] actions with non-empty, distinct labels.
fn check_actions(actions: &[String]) -> Result<(), ProblemError> {
    if actions.is_empty() || actions.len() > MAX_ACTIONS {
        return Err(ProblemError::Actions {
            reason: format!("need 1 to {MAX_ACTIONS} actions, got {}", actions.len()),
        });
    }
    for (i, a) in actions.iter().enumerate() {
        if a.is_empty() {
            return Err(ProblemError::Actions {
                reason: format!("action {i} has an empty label"),
            });
        }
        if actions[..i].contains(a) {
            return Err(ProblemError::Actions {
                reason: format!("label {a:?} is used twice"),
            });
        }
    }
    Ok(())
}

/// The exclusive pairs of `nd` detectors, each as (lower, higher) index, without duplicates, sorted.
fn exclusive_pairs(
    exclusive: &[(usize, usize)],
    nd: usize,
) -> Result<Vec<(usize, usize)>, ProblemError> {
    let mut ex: Vec<(usize, usize)> = Vec::new();
    for &(i, j) in exclusive {
        if i >= nd || j >= nd || i == j {
            return Err(ProblemError::ExclusivePair(i, j));
        }
        let p = (i.min(j), i.max(j));
        if !ex.contains(&p) {
            ex.push(p);
        }
    }
    ex.sort_unstable();
    Ok(ex)
}

/// The bit width and offset of each detector's feature index in a packed key (at most 64 bits in all).
fn key_layout(detectors: &[Detector]) -> Result<(Vec<u32>, Vec<u32>), ProblemError> {
    let widths: Vec<u32> = detectors
        .iter()
        .map(|d| u16::BITS - (d.features - 1).leading_zeros())
        .collect();
    let bits: u32 = widths.iter().sum();
    if bits > 64 {
        return Err(ProblemError::TooManyBits { bits });
    }
    let offsets = widths
        .iter()
        .scan(0, |off, &w| {
            let o = *off;
            *off += w;
            Some(o)
        })
        .collect();
    Ok((widths, offsets))
}

/// For every detector subset (by mask): the key bits of its detectors, and whether it is combinable (contains no
/// exclusive pair).
fn subset_tables(
    widths: &[u32],
    offsets: &[u32],
    exclusive: &[(usize, usize)],
) -> (Vec<u64>, Vec<bool>) {
    let subsets = 1usize << widths.len();
    let mut key_bits = vec![0u64; subsets];
    let mut valid = vec![false; subsets];
    for m in 1..subsets {
        key_bits[m] = (0..widths.len())
            .filter(|&i| m & (1 << i) != 0 && widths[i] > 0)
            .fold(0u64, |b, i| b | (((1u64 << widths[i]) - 1) << offsets[i]));
        valid[m] = !exclusive
            .iter()
            .any(|&(i, j)| m & (1 << i) != 0 && m & (1 << j) != 0);
    }
    (key_bits, valid)
}

impl Problem {
    /// A problem with the given detectors, action labels and exclusive detector pairs (indices into `detectors`).
    ///
    /// # Errors
    ///
    /// [`ProblemError::DetectorCount`] for 0 or more than [`MAX_DETECTORS`] detectors;
    /// [`ProblemError::DetectorName`] for a duplicate name;
    /// [`ProblemError::TooManyBits`] when the packed feature indices need more than 64 bits;
    /// [`ProblemError::Actions`] for no action, more than [`MAX_ACTIONS`], or an empty or duplicate label;
    /// [`ProblemError::ExclusivePair`] for a pair naming a missing detector or one detector twice.
    pub fn new(
        detectors: Vec<Detector>,
        actions: Vec<String>,
        exclusive: &[(usize, usize)],
    ) -> Result<Self, ProblemError> {
        check_detectors(&detectors)?;
        check_actions(&actions)?;
        let nd = detectors.len();
        let exclusive = exclusive_pairs(exclusive, nd)?;
        let (widths, offsets) = key_layout(&detectors)?;
        let (key_bits, valid) = subset_tables(&widths, &offsets, &exclusive);
        let mut p = Problem {
            detectors,
            actions,
            exclusive,
            offsets,
            widths,
            key_bits,
            valid,
            fingerprint: 0,
        };
        // The spec's `Debug` form, which cannot fail and writes every number in full (shortest round-trip form).
        let spec = format!("{:?}", ProblemSpec::from(p.clone()));
        p.fingerprint = spec.bytes().fold(0x5155_4c45_5052_4f42u64, |h, b| {
            splitmix64(h ^ u64::from(b))
        });
        Ok(p)
    }

    /// The detectors, in declaration order.
    pub fn detectors(&self) -> &[Detector] {
        &self.detectors
    }

    /// The number of actions.
    pub fn num_actions(&self) -> usize {
        self.actions.len()
    }

    /// The action labels.
    pub fn actions(&self) -> &[String] {
        &self.actions
    }

    /// The exclusive detector pairs, normalized (`i < j`), sorted, without duplicates.
    pub fn exclusive(&self) -> &[(usize, usize)] {
        &self.exclusive
    }

    /// Whether a rule may combine the detectors `detectors` (a [`crate::DetectorSet`] or its bit mask):
    /// non-empty, within the problem, and without an exclusive pair.
    pub fn combinable(&self, detectors: impl Into<crate::DetectorSet>) -> bool {
        self.valid
            .get(usize::from(detectors.into().bits()))
            .copied()
            .unwrap_or(false)
    }

    /// The detector names of a detector set, joined with `+` in declaration order (the census key).
    pub fn combination_name(&self, detectors: impl Into<crate::DetectorSet>) -> String {
        let detectors = detectors.into().bits();
        let mut s = String::new();
        for (i, d) in self.detectors.iter().enumerate() {
            if detectors & (1 << i) != 0 {
                if !s.is_empty() {
                    s.push('+');
                }
                s.push_str(&d.name);
            }
        }
        s
    }

    /// The number of partial rules the problem can hold: every view over a combinable detector subset (one feature
    /// per detector of the subset) times every action, the order-1 rules included.
    ///
    /// For the paper's problem: 17 actions × (4 · 22 + 5 · 22² + 2 · 22³) = 404 668.
    pub fn possible_rules(&self) -> u128 {
        let n = self.detectors.len();
        (1u16..(1 << n))
            .filter(|&m| self.combinable(m))
            .map(|m| {
                (0..n)
                    .filter(|i| m & (1 << i) != 0)
                    .map(|i| u128::from(self.detectors[i].features()))
                    .product::<u128>()
            })
            .sum::<u128>()
            * self.num_actions() as u128
    }

    /// The number of distinct (situation, action) pairs, counting exclusive detectors as describing one quantity.
    ///
    /// Detectors linked by exclusive pairs form groups; a group contributes the sum of its detectors' feature
    /// counts, a lone detector its own count; the product over groups times the number of actions.
    /// For the paper's configuration this is (22 + 22) · 22 · 22 · 17 = 362 032 ("about 362E3").
    pub fn situations_total(&self) -> u128 {
        let nd = self.detectors.len();
        let mut group: Vec<usize> = (0..nd).collect();
        fn root(g: &mut [usize], mut i: usize) -> usize {
            while g[i] != i {
                i = g[i];
            }
            i
        }
        for &(i, j) in &self.exclusive {
            let (a, b) = (root(&mut group, i), root(&mut group, j));
            group[a.max(b)] = a.min(b);
        }
        let mut sums = vec![0u128; nd];
        for i in 0..nd {
            let r = root(&mut group, i);
            sums[r] += u128::from(self.detectors[i].features);
        }
        sums.iter().filter(|&&s| s > 0).product::<u128>() * self.actions.len() as u128
    }

    /// Discretizes one observation (one value per detector, in declaration order) into a [`Situation`].
    ///
    /// # Errors
    ///
    /// [`ProblemError::ObservationLength`] for a wrong number of values;
    /// [`ProblemError::NonFiniteObservation`] naming the detector whose value is NaN or infinite.
    pub fn situation(&self, values: &[f64]) -> Result<Situation, ProblemError> {
        if values.len() != self.detectors.len() {
            return Err(ProblemError::ObservationLength {
                expected: self.detectors.len(),
                got: values.len(),
            });
        }
        let mut f = [0u16; MAX_DETECTORS];
        for (i, (d, &x)) in self.detectors.iter().zip(values).enumerate() {
            f[i] = d.feature(x)?;
        }
        Ok(self.make_situation(f))
    }

    /// A [`Situation`] from feature indices computed by the caller (one per detector).
    ///
    /// # Errors
    ///
    /// [`ProblemError::ObservationLength`] for a wrong number of indices; [`ProblemError::FeatureRange`] for an index
    /// out of its detector's range.
    pub fn situation_from_features(&self, features: &[u16]) -> Result<Situation, ProblemError> {
        if features.len() != self.detectors.len() {
            return Err(ProblemError::ObservationLength {
                expected: self.detectors.len(),
                got: features.len(),
            });
        }
        let mut f = [0u16; MAX_DETECTORS];
        for (i, (d, &j)) in self.detectors.iter().zip(features).enumerate() {
            if j >= d.features {
                return Err(ProblemError::FeatureRange {
                    detector: d.name.clone(),
                    features: d.features,
                    feature: j,
                });
            }
            f[i] = j;
        }
        Ok(self.make_situation(f))
    }

    fn make_situation(&self, features: [u16; MAX_DETECTORS]) -> Situation {
        Situation {
            features,
            len: self.detectors.len() as u8,
            fingerprint: self.fingerprint,
        }
    }

    /// A fingerprint of the problem's spec: situations carry it so a learner can refuse another problem's situation.
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }

    /// The packed key of all of a situation's features, or `None` if the situation is not from this problem.
    #[inline]
    pub(crate) fn key(&self, s: &Situation) -> Option<u64> {
        if s.fingerprint != self.fingerprint || usize::from(s.len) != self.detectors.len() {
            return None;
        }
        let mut k = 0u64;
        for (i, d) in self.detectors.iter().enumerate() {
            let f = s.features[i];
            if f >= d.features {
                return None;
            }
            k |= u64::from(f) << self.offsets[i];
        }
        Some(k)
    }

    /// The packed key of a situation, or the error that names why it is not from this problem (`which` names the argument).
    #[inline]
    pub(crate) fn key_checked(
        &self,
        s: &Situation,
        which: &'static str,
    ) -> Result<u64, LearnError> {
        self.key(s).ok_or_else(|| self.foreign(s, which))
    }

    /// Why `s` is not from this problem: the first detector whose feature is out of range, else another problem's fingerprint.
    #[cold]
    fn foreign(&self, s: &Situation, which: &'static str) -> LearnError {
        let out_of_range = self
            .detectors
            .iter()
            .zip(s.features())
            .find(|(d, f)| **f >= d.features);
        match out_of_range {
            Some((d, &feature)) => LearnError::ForeignFeature {
                which,
                detector: d.name.clone(),
                features: d.features,
                feature,
            },
            None => LearnError::ForeignSituation { which },
        }
    }

    /// The key of a situation, clamping any out-of-range feature into range (the explicitly lenient entry points).
    #[inline]
    pub(crate) fn key_lenient(&self, s: &Situation) -> u64 {
        let mut k = 0u64;
        for (i, d) in self.detectors.iter().enumerate() {
            let f = s.features.get(i).copied().unwrap_or(0).min(d.features - 1);
            k |= u64::from(f) << self.offsets[i];
        }
        k
    }

    /// The key bits of every detector subset, indexed by mask.
    #[inline]
    pub(crate) fn key_bits_all(&self) -> &[u64] {
        &self.key_bits
    }

    /// The key bits of the detector subset `mask`.
    #[inline]
    pub(crate) fn key_bits(&self, mask: u16) -> u64 {
        self.key_bits[usize::from(mask)]
    }

    /// The feature of detector `i` in a packed key.
    #[inline]
    pub(crate) fn feature_in_key(&self, key: u64, i: usize) -> u16 {
        if self.widths[i] == 0 {
            0
        } else {
            ((key >> self.offsets[i]) & ((1u64 << self.widths[i]) - 1)) as u16
        }
    }

    /// The packed key of the given per-detector features (only detectors in `mask` are read).
    pub(crate) fn pack(&self, mask: u16, features: &[u16]) -> u64 {
        let mut k = 0u64;
        for (i, (&f, &off)) in features.iter().zip(&self.offsets).enumerate() {
            if mask & (1 << i) != 0 {
                k |= u64::from(f) << off;
            }
        }
        k
    }

    /// The number of detector subsets (2^detectors).
    #[inline]
    pub(crate) fn subsets(&self) -> usize {
        1 << self.detectors.len()
    }
}

#[cfg(test)]
mod tests;
