//! The error types of this crate: [`ParamError`] for parameters, [`StepError`] for steps.

/// A parameter set that cannot describe a physical pendulum, or a sampling that is not one.
///
/// Every variant names the offending field as in [`PendulumParams`](crate::PendulumParams), for example `"inertia"`.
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
    /// A field that must be strictly positive (a mass, a length, an inertia, a period) was zero or negative.
    #[error("{field} must be positive, got {value}")]
    NonPositive {
        /// Which field.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A field that may be zero but not negative (gravity, damping) was negative.
    #[error("{field} must be non-negative, got {value}")]
    Negative {
        /// Which field.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// The inertia about the pivot is below `mass · com_distance²`, which no rigid body has (parallel-axis theorem).
    #[error("inertia {inertia} kg·m² is below mass · com_distance² = {point_mass} kg·m²")]
    InertiaBelowPointMass {
        /// The inertia given.
        inertia: f64,
        /// `mass · com_distance²`, the inertia of a point mass at the centre of mass.
        point_mass: f64,
    },
    /// A sampled pendulum needs at least one integration step per control period.
    #[error("a control period needs at least one integration step")]
    NoSubsteps,
}

/// Why a step was refused. The state passed in is left unchanged: no NaN is ever written into it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StepError {
    /// The requested torque was NaN or infinite (saturation is not applied to non-finite requests).
    #[error("non-finite torque {value} N·m requested")]
    NonFiniteTorque {
        /// The torque requested.
        value: f64,
    },
    /// The state to advance was not finite.
    #[error("non-finite state theta = {theta}, omega = {omega}")]
    NonFiniteState {
        /// Angle, rad.
        theta: f64,
        /// Angular velocity, rad/s.
        omega: f64,
    },
    /// The step itself produced a non-finite state (an overflow from an extreme but finite start).
    #[error("the step diverged from theta = {theta}, omega = {omega}")]
    Diverged {
        /// Angle at the start of the step, rad.
        theta: f64,
        /// Angular velocity at the start of the step, rad/s.
        omega: f64,
    },
}
