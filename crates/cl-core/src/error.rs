//! The error types of this crate: one per stage (problem definition, configuration, learning, persistence).

/// A problem definition or an observation was invalid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ProblemError {
    /// A problem needs at least one detector and at most [`crate::MAX_DETECTORS`].
    #[error("a problem needs 1 to {max} detectors, got {got}")]
    DetectorCount {
        /// Detectors given.
        got: usize,
        /// The largest number supported.
        max: usize,
    },
    /// A detector's name is empty, contains `+` (the census separator) or is used twice.
    #[error("detector name {name:?} is invalid: {reason}")]
    DetectorName {
        /// The offending name.
        name: String,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// A detector's discretizer is invalid (field named in `field`).
    #[error("detector {detector:?}: {field} is invalid: {reason}")]
    Discretizer {
        /// The detector.
        detector: String,
        /// The offending field (`features`, `min`, `max`, `breakpoints`, `labels`).
        field: &'static str,
        /// Why it is rejected.
        reason: String,
    },
    /// The packed feature indices of all detectors need more than 64 bits.
    #[error("the detectors' feature indices need {bits} bits in total, at most 64 are supported")]
    TooManyBits {
        /// Bits needed.
        bits: u32,
    },
    /// The action list is empty, too long, or has an empty or duplicate label.
    #[error("actions are invalid: {reason}")]
    Actions {
        /// Why they are rejected.
        reason: String,
    },
    /// An exclusive pair names a detector that does not exist, or a detector with itself.
    #[error("exclusive pair ({0}, {1}) is invalid: indices must be distinct detectors")]
    ExclusivePair(usize, usize),
    /// An observation does not have one value per detector.
    #[error("an observation needs {expected} values (one per detector), got {got}")]
    ObservationLength {
        /// Values expected.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// An observed value is NaN or infinite.
    #[error("detector {detector:?} observed a non-finite value {value}")]
    NonFiniteObservation {
        /// The detector.
        detector: String,
        /// The value.
        value: f64,
    },
    /// A feature index is out of its detector's range.
    #[error("detector {detector:?} has {features} features, got feature index {feature}")]
    FeatureRange {
        /// The detector.
        detector: String,
        /// The detector's number of features.
        features: u16,
        /// The index given.
        feature: u16,
    },
}

/// A learner configuration field is out of its allowed range, or needs another field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// The named field has a value outside its allowed range.
    #[error("config field `{field}` = {value} is invalid: must be {allowed}")]
    Field {
        /// The field's name, as in the TOML / JSON form.
        field: &'static str,
        /// The value given, printed.
        value: String,
        /// The allowed range.
        allowed: &'static str,
    },
    /// The named field is set but only means something together with another field, which is not set.
    #[error("config field `{field}` needs `{needs}`, which is not set")]
    Conflict {
        /// The field set (dotted).
        field: &'static str,
        /// The field it needs (dotted).
        needs: &'static str,
    },
    /// A version-1 (flat) configuration sets an option that no longer exists.
    #[error("config field `{field}` is no longer supported (leave it out or at its off value)")]
    Removed {
        /// The field's name in the version-1 form.
        field: &'static str,
    },
}

impl ConfigError {
    pub(crate) fn field(
        field: &'static str,
        value: impl std::fmt::Display,
        allowed: &'static str,
    ) -> Self {
        ConfigError::Field {
            field,
            value: value.to_string(),
            allowed,
        }
    }
}

/// A learning step was given input it cannot use; the learner is left unchanged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LearnError {
    /// The action index is not one of the problem's actions.
    #[error("action index {action} is out of range: the problem has {actions} actions")]
    Action {
        /// The index given.
        action: usize,
        /// The number of actions.
        actions: usize,
    },
    /// The reward is NaN or infinite.
    #[error("reward must be finite, got {0}")]
    NonFiniteReward(f64),
    /// The reward is finite but the target r + γ·max q (equation 3) or an update overflowed.
    #[error("the learning target {target} (reward {reward}) overflows the rule statistics")]
    Overflow {
        /// The reward given.
        reward: f64,
        /// The target computed.
        target: f64,
    },
    /// The situation was not made by this learner's problem (`which` is `situation` or `next`).
    #[error("the {which} situation does not belong to this learner's problem")]
    ForeignSituation {
        /// Which argument.
        which: &'static str,
    },
    /// A situation from another problem has a feature index outside this problem's range for that detector.
    #[error(
        "the {which} situation does not belong to this learner's problem: detector {detector:?} has {features} features, the situation has feature index {feature}"
    )]
    ForeignFeature {
        /// Which argument (`situation` or `next`).
        which: &'static str,
        /// The detector of this learner's problem.
        detector: String,
        /// That detector's number of features.
        features: u16,
        /// The feature index the situation carries.
        feature: u16,
    },
}

/// A rule set could not be saved or loaded.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PersistError {
    /// The text is not valid JSON of the expected shape (truncated, corrupt, wrong types).
    #[error("rule file is not valid: {0}")]
    Json(#[from] serde_json::Error),
    /// The `format` field is not `cl-core/rules`.
    #[error("rule file format is {0:?}, expected \"cl-core/rules\"")]
    Format(String),
    /// The `version` field is not a supported version.
    #[error("rule file version {0} is not supported (this build reads versions 1 and 2)")]
    Version(u64),
    /// The checksum of a version-2 file does not match its content (a changed or corrupted file).
    #[error(
        "rule file checksum {found} does not match its content ({computed}): the file is corrupt or was edited"
    )]
    Checksum {
        /// The checksum the file carries.
        found: String,
        /// The checksum of its content.
        computed: String,
    },
    /// The embedded configuration is invalid.
    #[error("rule file config: {0}")]
    Config(#[from] ConfigError),
    /// The embedded problem is invalid.
    #[error("rule file problem: {0}")]
    Problem(#[from] ProblemError),
    /// The content is well-formed but inconsistent (duplicate rules, out-of-range features, bad statistics...).
    #[error("rule file is inconsistent: {0}")]
    Inconsistent(String),
}
