//! The error types of this crate.
//!
//! [`PidError`] covers the controller and its gains, [`TuneError`] the tuners.
//! A controller error met while tuning converts into a tuning error with `?`.

use std::error::Error;

/// What went wrong when building or running a [`Pid`](crate::Pid), or converting gains.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PidError {
    /// An input that must be a finite number was NaN or infinite.
    #[error("`{field}` must be finite, got {value}")]
    NonFinite {
        /// Which input.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A finite input outside its allowed range.
    #[error("`{field}` = {value} is out of range: {expected}")]
    OutOfRange {
        /// Which input.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        expected: &'static str,
    },
    /// Output limits that are not an interval `low < high`.
    #[error("`output_limits` ({low}, {high}) must be finite with low < high")]
    InvalidLimits {
        /// The lower limit given.
        low: f64,
        /// The upper limit given.
        high: f64,
    },
    /// Parallel gains without an ideal-form equivalent (for example a pure integral controller, `kp = 0`, `ki != 0`).
    #[error("the parallel gains have no ideal form: {reason}")]
    NotIdealForm {
        /// Why.
        reason: &'static str,
    },
    /// The controller state or output overflowed to a non-finite value; the state was left unchanged.
    #[error("the controller output would be non-finite (integral state {integral})")]
    NonFiniteOutput {
        /// The integral state at the time.
        integral: f64,
    },
}

/// What went wrong in a Ziegler–Nichols rule, an ultimate-gain search or a relay experiment.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TuneError {
    /// An input that must be a finite number was NaN or infinite.
    #[error("`{field}` must be finite, got {value}")]
    NonFinite {
        /// Which input.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A finite input outside its allowed range.
    #[error("`{field}` = {value} is out of range: {expected}")]
    OutOfRange {
        /// Which input.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        expected: &'static str,
    },
    /// A trace returned by the experiment is malformed (non-finite sample, mismatched lengths).
    #[error("invalid trace at gain {kp}: {reason}")]
    InvalidTrace {
        /// The gain of the experiment (0 for a relay experiment).
        kp: f64,
        /// What is wrong.
        reason: String,
    },
    /// No gain up to `kp_max` gave a growing oscillation.
    #[error(
        "no sustained oscillation up to kp_max = {kp_max} (growth per period there: {growth:?})"
    )]
    NoOscillation {
        /// The largest gain tried.
        kp_max: f64,
        /// Growth of the oscillation per period at `kp_max`, if it oscillated at all.
        growth: Option<f64>,
    },
    /// Even the smallest allowed gain gave a growing oscillation, so the boundary lies below `kp_min`.
    #[error("the loop already oscillates with growth at kp_min = {kp_min}")]
    UnstableAtMinimumGain {
        /// The smallest gain tried.
        kp_min: f64,
    },
    /// The trace has too few oscillation half-cycles in its analysis window to decide growth or decay.
    #[error(
        "trace at gain {kp} too short: {half_cycles} half-cycles in {samples} samples after settling, {needed} needed"
    )]
    TraceTooShort {
        /// The gain of the experiment (0 for a relay experiment).
        kp: f64,
        /// Samples in the analysis window.
        samples: usize,
        /// Half-cycles found there.
        half_cycles: usize,
        /// Half-cycles required.
        needed: usize,
    },
    /// The actuator saturated before enough unsaturated half-cycles were seen, which hides the stability boundary.
    #[error(
        "saturation at gain {kp} from t = {time} s hides the stability boundary: {half_cycles} unsaturated half-cycles, {needed} needed"
    )]
    Saturated {
        /// The gain of the experiment (0 for a relay experiment).
        kp: f64,
        /// Time of the first saturated sample in the analysis window, in seconds from the start of the trace.
        time: f64,
        /// Unsaturated half-cycles found before it.
        half_cycles: usize,
        /// Half-cycles required.
        needed: usize,
    },
    /// The stability boundary was bracketed but neither end of the bracket oscillated measurably
    /// (the loop goes unstable without oscillating, or grows too fast to count cycles: lower `rel_tol`
    /// or lengthen the trace).
    #[error("no measurable oscillation at either end of the bracket {bracket:?}")]
    NoPeriod {
        /// The final bracket `(K_lo, K_hi)`.
        bracket: (f64, f64),
    },
    /// The relay oscillation did not settle into a limit cycle of constant amplitude.
    #[error(
        "the relay oscillation is not stationary: amplitude changes by a factor {growth} per period"
    )]
    NotStationary {
        /// Amplitude ratio per period.
        growth: f64,
    },
    /// The search used up `max_experiments` before the bracket met its tolerance.
    #[error("{limit} experiments used before the bracket met its tolerance")]
    TooManyExperiments {
        /// The limit.
        limit: usize,
    },
    /// The caller's experiment failed.
    #[error("the experiment at gain {kp} failed: {source}")]
    Experiment {
        /// The gain of the experiment (0 for a relay experiment).
        kp: f64,
        /// The experiment's own error.
        source: Box<dyn Error + Send + Sync + 'static>,
    },
    /// The optimiser of [`crate::tune_gains`] reported an error.
    #[error("the gain search failed: {0}")]
    Optimizer(String),
    /// A controller error.
    #[error(transparent)]
    Pid(#[from] PidError),
}

pub(crate) fn finite_pid(field: &'static str, value: f64) -> Result<f64, PidError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(PidError::NonFinite { field, value })
    }
}

pub(crate) fn finite_tune(field: &'static str, value: f64) -> Result<f64, TuneError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(TuneError::NonFinite { field, value })
    }
}

pub(crate) fn positive_tune(field: &'static str, value: f64) -> Result<f64, TuneError> {
    finite_tune(field, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(TuneError::OutOfRange {
            field,
            value,
            expected: "> 0",
        })
    }
}
