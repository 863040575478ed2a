//! The error types of this crate: [`ParamError`] for parameters, [`StepError`] for steps.

/// A parameter set that cannot describe a physical cart-pole, or a sampling that is not one.
///
/// Every variant names the offending field as in [`CartPoleParams`](crate::CartPoleParams), for example `"pole_mass"`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ParamError {
    /// A field that must be a finite number was NaN or infinite.
    #[error("{field} must be finite, got {value}")]
    NonFinite {
        /// Which field.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A field that must be strictly positive (a mass, a length, a period, the force limit) was zero or negative.
    #[error("{field} must be positive, got {value}")]
    NonPositive {
        /// Which field.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A field that may be zero but not negative (gravity, the pole's own inertia) was negative.
    #[error("{field} must be non-negative, got {value}")]
    Negative {
        /// Which field.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A sampled cart-pole needs at least one integration step per control period.
    #[error("a control period needs at least one integration step")]
    NoSubsteps,
}

/// Why a step was refused. The state passed in is left unchanged: no NaN is ever written into it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StepError {
    /// The requested force was NaN or infinite (saturation is not applied to non-finite requests).
    #[error("non-finite force {value} N requested")]
    NonFiniteForce {
        /// The force requested.
        value: f64,
    },
    /// The state to advance was not finite.
    #[error("non-finite state {state:?} (x, ẋ, θ, θ̇)")]
    NonFiniteState {
        /// The state.
        state: [f64; 4],
    },
    /// The step itself produced a non-finite state (an overflow from an extreme but finite start).
    #[error("the step diverged from {state:?} (x, ẋ, θ, θ̇)")]
    Diverged {
        /// The state at the start of the step.
        state: [f64; 4],
    },
}
