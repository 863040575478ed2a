//! The continuous-time pendulum: its right-hand side, energy, equilibria and linearisation.

use std::f64::consts::PI;

use crate::error::ParamError;
use crate::params::PendulumParams;

/// The pendulum's state: angle from upright and angular velocity.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PendulumState {
    /// Angle θ from the upright position, rad (not wrapped: it counts turns).
    pub theta: f64,
    /// Angular velocity θ̇, rad/s.
    pub omega: f64,
}

impl PendulumState {
    /// A state from its angle and velocity.
    pub const fn new(theta: f64, omega: f64) -> Self {
        Self { theta, omega }
    }

    /// At rest hanging down (θ = π): where a swing-up starts.
    pub const fn hanging() -> Self {
        Self::new(PI, 0.0)
    }

    /// Whether both components are finite.
    pub fn is_finite(&self) -> bool {
        self.theta.is_finite() && self.omega.is_finite()
    }
}

/// θ wrapped into `[−π, π)`, as Gymnasium's `angle_normalize`: `((θ + π) mod 2π) − π` with a floored modulo.
pub fn wrap_angle(theta: f64) -> f64 {
    (theta + PI).rem_euclid(2.0 * PI) - PI
}

/// The linearisation at the upright equilibrium (θ, θ̇) = (0, 0): `ẋ = A x + B u` with `x = (θ, θ̇)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Linearization {
    /// `A = [[0, 1], [m g l_c / J, −b / J]]`.
    pub a: [[f64; 2]; 2],
    /// `B = [0, 1 / J]`.
    pub b: [f64; 2],
}

/// A validated pendulum: `J θ̈ = m g l_c sin θ − b θ̇ + sat(u)`, with `sat` the clamp to `±u_max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pendulum {
    params: PendulumParams,
}

impl Pendulum {
    /// A pendulum with checked parameters.
    ///
    /// # Errors
    /// [`ParamError`] from [`PendulumParams::validate`].
    pub fn new(params: PendulumParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self { params })
    }

    /// The parameters.
    pub fn params(&self) -> &PendulumParams {
        &self.params
    }

    /// The torque actually applied for a request: clamped to `±u_max` (a finite request; NaN passes through).
    pub fn saturate(&self, torque: f64) -> f64 {
        torque.clamp(-self.params.torque_limit, self.params.torque_limit)
    }

    /// The right-hand side `(θ̇, θ̈)` under an already saturated torque `u`.
    #[inline]
    pub fn derivative(&self, x: &[f64; 2], u: f64) -> [f64; 2] {
        let p = &self.params;
        let accel =
            (p.mass * p.gravity * p.com_distance * x[0].sin() - p.damping * x[1] + u) / p.inertia;
        [x[1], accel]
    }

    /// The total mechanical energy `½ J θ̇² + m g l_c cos θ`, J, with the potential's zero at the pivot's height:
    /// `m g l_c` upright at rest, `−m g l_c` hanging at rest. Without damping and torque it is conserved;
    /// its rate is `θ̇ (u − b θ̇)`.
    pub fn energy(&self, s: &PendulumState) -> f64 {
        let p = &self.params;
        0.5 * p.inertia * s.omega * s.omega + p.mass * p.gravity * p.com_distance * s.theta.cos()
    }

    /// The energy at rest upright, `m g l_c`: the energy a swing-up aims at.
    pub fn upright_energy(&self) -> f64 {
        self.params.gravity_torque()
    }

    /// The period of small undamped oscillations about the hanging position, `2π √(J / (m g l_c))`, s
    /// (`2π √(l / g)` for a point mass); infinite without gravity.
    pub fn small_oscillation_period(&self) -> f64 {
        2.0 * PI * (self.params.inertia / self.params.gravity_torque()).sqrt()
    }

    /// The linearisation at the upright equilibrium.
    pub fn linearize_upright(&self) -> Linearization {
        let p = &self.params;
        Linearization {
            a: [
                [0.0, 1.0],
                [p.gravity_torque() / p.inertia, -p.damping / p.inertia],
            ],
            b: [0.0, 1.0 / p.inertia],
        }
    }
}
