//! The error types of this crate: [`ParamError`] for parameters, [`StepError`] for steps.

/// A parameter set that cannot describe a physical arm, or a sampling that is not one.
///
/// Every variant names the offending field as in [`TwoLinkParams`](crate::TwoLinkParams), for example
/// `"links[1].mass"`.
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
    /// A field that must be strictly positive (a mass, a length, a period, a torque limit) was zero or negative.
    #[error("{field} must be positive, got {value}")]
    NonPositive {
        /// Which field.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A field that may be zero but not negative (gravity, friction, a link's own inertia) was negative.
    #[error("{field} must be non-negative, got {value}")]
    Negative {
        /// Which field.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A link's centre of mass lies beyond its ends.
    #[error("{field} = {value} m is not within the link (0 to {length} m)")]
    CentreOutsideLink {
        /// Which field.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The link's length.
        length: f64,
    },
    /// A link without inertia about its joint: the mass matrix is singular at some configuration.
    #[error("the mass matrix is singular: give link 1 or link 2 an inertia about its joint")]
    SingularMassMatrix,
    /// A sampled arm needs at least one integration step per control period.
    #[error("a control period needs at least one integration step")]
    NoSubsteps,
}

/// Why a step was refused. The state passed in is left unchanged: no NaN is ever written into it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StepError {
    /// A requested torque was NaN or infinite (saturation is not applied to non-finite requests).
    #[error("non-finite torques {value:?} N·m requested")]
    NonFiniteTorque {
        /// The torques requested.
        value: [f64; 2],
    },
    /// The state to advance was not finite.
    #[error("non-finite state {state:?} (q₁, q₂, q̇₁, q̇₂)")]
    NonFiniteState {
        /// The state.
        state: [f64; 4],
    },
    /// The step itself produced a non-finite state (an overflow from an extreme but finite start).
    #[error("the step diverged from {state:?} (q₁, q₂, q̇₁, q̇₂)")]
    Diverged {
        /// The state at the start of the step.
        state: [f64; 4],
    },
}
