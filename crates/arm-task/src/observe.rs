//! What the controllers see: the tracking errors, the wrapped position error and the integral of the position error.
//!
//! The position error is e_θ = wrap(θ_r − θ), wrapped to (−π, π]: the link has no joint limits, and without wrapping an arm that has turned once sees an error it can never undo (every detector in an edge bin).
//! The velocity error is ė_θ = ω_r − ω.
//! The integral of the position error, the 4th detector of Table 1, is the rectangular sum
//! I_k = clamp(I_{k−1} · exp(−λ T_s) + T_s e_k, ±I_max), with the leak rate λ (1/s, 0 = a pure integral) and the clamp I_max configurable.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use crate::reference::RefPoint;

/// Wraps an angle to (−π, π].
pub fn wrap_angle(x: f64) -> f64 {
    let y = x.rem_euclid(2.0 * PI);
    if y > PI { y - 2.0 * PI } else { y }
}

/// How the integral of the position error is accumulated.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegralConfig {
    /// Clamp of the integrator state, rad·s: |I| never exceeds it (`None` for no clamp).
    pub clamp: Option<f64>,
    /// Leak rate λ, 1/s: each period the integral decays by exp(−λ T_s) before the new error is added (0 for a pure integral).
    pub leak: f64,
}

impl IntegralConfig {
    /// The reproduction's integrator: clamped at ±0.0025 rad·s, no leak (see `docs/reproduction.md`).
    pub fn recommended() -> Self {
        Self {
            clamp: Some(0.0025),
            leak: 0.0,
        }
    }
}

/// The errors the controllers see at one sample.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Errors {
    /// Position error e_θ = θ_r − θ (wrapped to (−π, π] unless wrapping is off), rad.
    pub position: f64,
    /// Velocity error ė_θ = ω_r − ω, rad/s.
    pub velocity: f64,
    /// Integral of the position error, rad·s.
    pub integral: f64,
    /// The arm's angle θ wrapped to (−π, π], rad (not one of the paper's inputs; available to extra detectors).
    pub angle: f64,
    /// The reference's velocity ω_r, rad/s (not one of the paper's inputs: a feedforward signal for extra detectors).
    pub reference_velocity: f64,
    /// The reference's acceleration, the backward difference (ω_r(t_k) − ω_r(t_{k−1})) / T_s, rad/s² (0 at the first
    /// sample after a reset; not one of the paper's inputs: a feedforward signal for extra detectors).
    pub reference_acceleration: f64,
}

/// Tracks the errors and the integral of the position error from one sample to the next.
#[derive(Clone, Debug)]
pub struct ErrorTracker {
    period: f64,
    wrap: bool,
    clamp: f64,
    decay: f64,
    integral: f64,
    last_reference_velocity: Option<f64>,
}

impl ErrorTracker {
    /// A tracker for the sample period `period` (s), with the integral starting at 0.
    pub fn new(period: f64, wrap: bool, integral: &IntegralConfig) -> Self {
        Self {
            period,
            wrap,
            clamp: integral.clamp.unwrap_or(f64::INFINITY),
            decay: (-integral.leak * period).exp(),
            integral: 0.0,
            last_reference_velocity: None,
        }
    }

    /// Resets the integral to 0 and forgets the reference's last velocity.
    pub fn reset(&mut self) {
        self.integral = 0.0;
        self.last_reference_velocity = None;
    }

    /// The errors of the arm at (`theta`, `omega`) against `reference`, with the integral advanced by one period.
    pub fn observe(&mut self, reference: RefPoint, theta: f64, omega: f64) -> Errors {
        let raw = reference.theta - theta;
        let position = if self.wrap { wrap_angle(raw) } else { raw };
        let velocity = reference.omega - omega;
        self.integral =
            (self.integral * self.decay + self.period * position).clamp(-self.clamp, self.clamp);
        let last = self
            .last_reference_velocity
            .replace(reference.omega)
            .unwrap_or(reference.omega);
        Errors {
            position,
            velocity,
            integral: self.integral,
            angle: wrap_angle(theta),
            reference_velocity: reference.omega,
            reference_acceleration: (reference.omega - last) / self.period,
        }
    }

    /// The current integral, rad·s.
    pub fn integral(&self) -> f64 {
        self.integral
    }

    /// Sets the integral (to continue a checkpointed run), rad·s.
    pub fn set_integral(&mut self, integral: f64) {
        self.integral = integral;
    }

    /// The reference's velocity at the last sample, rad/s (`None` before the first sample after a reset): what the
    /// next sample's reference acceleration differences against.
    pub fn last_reference_velocity(&self) -> Option<f64> {
        self.last_reference_velocity
    }

    /// Sets the last sample's reference velocity (to continue a checkpointed run), rad/s.
    pub fn set_last_reference_velocity(&mut self, velocity: Option<f64>) {
        self.last_reference_velocity = velocity;
    }
}

/// The reward of equation (7): r = −|e_θ|, with the (wrapped) position error after the action.
///
/// # References
/// Agostini & Celaya (2005), equation (7); the minus sign, lost in the extracted text, follows Figure 3.
pub fn reward(position_error: f64) -> f64 {
    -position_error.abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_acceleration_is_the_backward_difference_and_a_reset_forgets_it() {
        let mut t = ErrorTracker::new(0.05, true, &IntegralConfig::recommended());
        let at = |omega| RefPoint { theta: 0.0, omega };
        let first = t.observe(at(1.0), 0.0, 0.0);
        assert_eq!(
            (first.reference_velocity, first.reference_acceleration),
            (1.0, 0.0)
        );
        let next = t.observe(at(1.5), 0.0, 0.0);
        assert!((next.reference_acceleration - 10.0).abs() < 1e-12);
        t.reset();
        assert_eq!(t.observe(at(3.0), 0.0, 0.0).reference_acceleration, 0.0);
    }

    #[test]
    fn wrap_table() {
        let cases = [
            (0.0, 0.0),
            (PI, PI),
            (-PI, PI),
            (PI + 0.1, -PI + 0.1),
            (-PI - 0.1, PI - 0.1),
            (2.0 * PI + 0.3, 0.3),
            (-4.0 * PI - 0.3, -0.3),
            (1.0, 1.0),
        ];
        for (x, want) in cases {
            let got = wrap_angle(x);
            assert!((got - want).abs() < 1e-12, "wrap({x}) = {got}, want {want}");
            assert!(got > -PI && got <= PI);
        }
    }

    #[test]
    fn integral_clamps_and_leaks() {
        let r = RefPoint {
            theta: 1.0,
            omega: 0.0,
        };
        let mut t = ErrorTracker::new(
            0.05,
            true,
            &IntegralConfig {
                clamp: Some(0.005),
                leak: 0.0,
            },
        );
        let e = t.observe(r, 0.9, 0.0);
        assert!(
            (e.integral - 0.005).abs() < 1e-15,
            "clamped at 0.005, got {}",
            e.integral
        );
        let mut t = ErrorTracker::new(
            0.05,
            true,
            &IntegralConfig {
                clamp: None,
                leak: 0.0,
            },
        );
        for _ in 0..10 {
            t.observe(r, 0.9, 0.0);
        }
        assert!((t.integral() - 0.05).abs() < 1e-12);
        let mut t = ErrorTracker::new(
            0.05,
            true,
            &IntegralConfig {
                clamp: None,
                leak: 2.0,
            },
        );
        for _ in 0..2000 {
            t.observe(r, 0.9, 0.0);
        }
        // Fixed point of I = I exp(-λT) + T e.
        let fixed = 0.05 * 0.1 / (1.0 - (-0.1f64).exp());
        assert!((t.integral() - fixed).abs() < 1e-9);
    }

    #[test]
    fn errors_sign_convention_and_reward() {
        let mut t = ErrorTracker::new(0.05, true, &IntegralConfig::recommended());
        let e = t.observe(
            RefPoint {
                theta: 0.5,
                omega: 1.0,
            },
            0.2,
            3.0,
        );
        assert!((e.position - 0.3).abs() < 1e-15);
        assert!((e.velocity + 2.0).abs() < 1e-15);
        assert_eq!(reward(-0.25), -0.25);
        assert_eq!(reward(0.25), -0.25);
        let mut t = ErrorTracker::new(0.05, false, &IntegralConfig::recommended());
        let e = t.observe(
            RefPoint {
                theta: 0.0,
                omega: 0.0,
            },
            7.0,
            0.0,
        );
        assert_eq!(e.position, -7.0);
    }
}
