//! Gymnasium's `Pendulum-v1` update, reproduced operation for operation.

use control_traits::Plant;

use crate::error::StepError;
use crate::pendulum::{PendulumState, wrap_angle};

/// Gymnasium's `Pendulum-v1` (gymnasium 1.x, `envs/classic_control/pendulum.py`) as a [`Plant`].
///
/// One step is Gymnasium's semi-implicit Euler update with its constants, evaluated in the same order so that the
/// results agree to the last bits the platform's `sin` allows:
///
/// ```text
/// u  = clip(u, −max_torque, max_torque)
/// θ̇' = clip(θ̇ + (3 g / (2 l) · sin θ + 3 / (m l²) · u) · dt, −max_speed, max_speed)
/// θ' = θ + θ̇' · dt
/// ```
///
/// It is the same pendulum as [`PendulumParams::gymnasium`](crate::PendulumParams::gymnasium) (a uniform rod) with
/// a cruder integrator and a velocity clip that no physical pendulum has; it exists to check the physical model's
/// equations against Gymnasium's and to run Gymnasium's task exactly. [`GymPendulum::reward`] is Gymnasium's reward.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GymPendulum {
    /// Gravity `g`, m/s² (Gymnasium's default 10, its constructor's argument).
    pub g: f64,
    /// Mass `m`, kg (1).
    pub m: f64,
    /// Rod length `l`, m (1).
    pub l: f64,
    /// Time step `dt`, s (0.05).
    pub dt: f64,
    /// Torque limit, N·m (2).
    pub max_torque: f64,
    /// Velocity limit, rad/s (8).
    pub max_speed: f64,
}

impl Default for GymPendulum {
    fn default() -> Self {
        Self {
            g: 10.0,
            m: 1.0,
            l: 1.0,
            dt: 0.05,
            max_torque: 2.0,
            max_speed: 8.0,
        }
    }
}

impl GymPendulum {
    /// Gymnasium's reward for taking `torque` in `state` (before the step):
    /// `−(wrap(θ)² + 0.1 θ̇² + 0.001 u²)` with `u` the clipped torque.
    pub fn reward(&self, state: &PendulumState, torque: f64) -> f64 {
        let u = torque.clamp(-self.max_torque, self.max_torque);
        let th = wrap_angle(state.theta);
        -(th * th + 0.1 * state.omega * state.omega + 0.001 * (u * u))
    }
}

impl Plant for GymPendulum {
    type State = PendulumState;
    type Input = f64;
    type Error = StepError;

    /// Gymnasium's step; on error the state is unchanged.
    fn step(&self, state: &mut PendulumState, torque: f64) -> Result<(), StepError> {
        if !torque.is_finite() {
            return Err(StepError::NonFiniteTorque { value: torque });
        }
        if !state.is_finite() {
            return Err(StepError::NonFiniteState {
                theta: state.theta,
                omega: state.omega,
            });
        }
        let (g, m, l, dt) = (self.g, self.m, self.l, self.dt);
        let u = torque.clamp(-self.max_torque, self.max_torque);
        let accel = 3.0 * g / (2.0 * l) * state.theta.sin() + 3.0 / (m * (l * l)) * u;
        let omega = (state.omega + accel * dt).clamp(-self.max_speed, self.max_speed);
        let theta = state.theta + omega * dt;
        *state = PendulumState::new(theta, omega);
        Ok(())
    }
}
