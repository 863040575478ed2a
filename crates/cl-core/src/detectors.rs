//! [`DetectorSet`]: a set of a problem's detectors, as the public API names a detector combination.

/// A set of detectors of a problem, by index (at most [`crate::MAX_DETECTORS`]): the detector combination of a
/// view. Converts from and to the bit mask it is stored as (bit `i` = detector `i`).
///
/// # Examples
///
/// ```
/// use cl_core::DetectorSet;
///
/// let set = DetectorSet::from_indices(&[0, 2]).unwrap();
/// assert_eq!(set.bits(), 0b101);
/// assert!(set.contains(2) && !set.contains(1));
/// assert_eq!(set.len(), 2);
/// assert_eq!(DetectorSet::from(0b101u16), set);
/// assert_eq!(DetectorSet::from_indices(&[9]), None);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct DetectorSet(u16);

impl DetectorSet {
    /// The set of the detectors at `indices`; `None` when an index is not below [`crate::MAX_DETECTORS`].
    pub fn from_indices(indices: &[usize]) -> Option<Self> {
        indices.iter().try_fold(DetectorSet(0), |s, &i| {
            (i < crate::MAX_DETECTORS).then(|| DetectorSet(s.0 | (1 << i)))
        })
    }

    /// The bit mask (bit `i` = detector `i`).
    pub fn bits(self) -> u16 {
        self.0
    }

    /// Whether detector `i` is in the set.
    pub fn contains(self, i: usize) -> bool {
        i < 16 && self.0 & (1 << i) != 0
    }

    /// The number of detectors in the set (the order of its views).
    pub fn len(self) -> u32 {
        self.0.count_ones()
    }

    /// Whether the set is empty.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
}

impl From<u16> for DetectorSet {
    /// The set of a bit mask (bit `i` = detector `i`).
    fn from(bits: u16) -> Self {
        DetectorSet(bits)
    }
}
