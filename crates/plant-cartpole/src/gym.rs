//! Gymnasium's `CartPole-v1` update, reproduced operation for operation.

use control_traits::Plant;

use crate::cartpole::CartPoleState;
use crate::error::StepError;

/// Gymnasium's two integrators (`kinematics_integrator`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GymIntegrator {
    /// Explicit Euler, Gymnasium's default: positions advance with the old velocities.
    #[default]
    Euler,
    /// Semi-implicit Euler: velocities first, positions with the new velocities.
    SemiImplicitEuler,
}

/// Gymnasium's `CartPole-v1` (gymnasium 1.x, `envs/classic_control/cartpole.py`) as a [`Plant`] of the force.
///
/// One step evaluates Gymnasium's equations in its order, so that the results agree to the last bits the platform's
/// `sin` and `cos` allow:
///
/// ```text
/// temp = (F + m l θ̇² sin θ) / (M + m)
/// θ̈ = (g sin θ − cos θ · temp) / (l (4/3 − m cos² θ / (M + m)))
/// ẍ = temp − m l θ̈ cos θ / (M + m)
/// ```
///
/// then one Euler step of `tau` ([`GymIntegrator`]). Gymnasium's actions are 0 and 1, the forces `∓force_mag`
/// ([`GymCartPole::force`]); here the input is the force, clamped to `±force_mag`, so that a continuous
/// controller can run on it too. [`GymCartPole::terminated`] is Gymnasium's termination test.
/// It is the frictionless [`CartPoleParams::gymnasium`](crate::CartPoleParams::gymnasium) model (a uniform pole),
/// integrated more crudely.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GymCartPole {
    /// `gravity`, m/s² (9.8).
    pub gravity: f64,
    /// `masscart`, kg (1).
    pub masscart: f64,
    /// `masspole`, kg (0.1).
    pub masspole: f64,
    /// `length`, half the pole's length, m (0.5).
    pub length: f64,
    /// `force_mag`, N (10).
    pub force_mag: f64,
    /// `tau`, s (0.02).
    pub tau: f64,
    /// `kinematics_integrator` (Euler).
    pub integrator: GymIntegrator,
    /// `x_threshold`, m (2.4).
    pub x_threshold: f64,
    /// `theta_threshold_radians`, rad (12°).
    pub theta_threshold: f64,
}

impl Default for GymCartPole {
    fn default() -> Self {
        Self {
            gravity: 9.8,
            masscart: 1.0,
            masspole: 0.1,
            length: 0.5,
            force_mag: 10.0,
            tau: 0.02,
            integrator: GymIntegrator::Euler,
            x_threshold: 2.4,
            theta_threshold: 12.0 * 2.0 * std::f64::consts::PI / 360.0,
        }
    }
}

impl GymCartPole {
    /// The force of Gymnasium's action: `force_mag` for 1, `−force_mag` for anything else (as Gymnasium's
    /// `force_mag if action == 1 else -force_mag`).
    pub fn force(&self, action: usize) -> f64 {
        if action == 1 {
            self.force_mag
        } else {
            -self.force_mag
        }
    }

    /// Gymnasium's termination: the cart beyond `±x_threshold` or the pole beyond `±theta_threshold` (θ unwrapped).
    pub fn terminated(&self, s: &CartPoleState) -> bool {
        s.x < -self.x_threshold
            || s.x > self.x_threshold
            || s.theta < -self.theta_threshold
            || s.theta > self.theta_threshold
    }
}

impl Plant for GymCartPole {
    type State = CartPoleState;
    type Input = f64;
    type Error = StepError;

    /// Gymnasium's step; on error the state is unchanged.
    fn step(&self, state: &mut CartPoleState, force: f64) -> Result<(), StepError> {
        if !force.is_finite() {
            return Err(StepError::NonFiniteForce { value: force });
        }
        if !state.is_finite() {
            return Err(StepError::NonFiniteState {
                state: state.to_array(),
            });
        }
        let force = force.clamp(-self.force_mag, self.force_mag);
        let total_mass = self.masspole + self.masscart;
        let polemass_length = self.masspole * self.length;
        let CartPoleState {
            mut x,
            mut v,
            mut theta,
            mut omega,
        } = *state;
        let (costheta, sintheta) = (theta.cos(), theta.sin());
        let temp = (force + polemass_length * (omega * omega) * sintheta) / total_mass;
        let thetaacc = (self.gravity * sintheta - costheta * temp)
            / (self.length * (4.0 / 3.0 - self.masspole * (costheta * costheta) / total_mass));
        let xacc = temp - polemass_length * thetaacc * costheta / total_mass;
        match self.integrator {
            GymIntegrator::Euler => {
                x += self.tau * v;
                v += self.tau * xacc;
                theta += self.tau * omega;
                omega += self.tau * thetaacc;
            }
            GymIntegrator::SemiImplicitEuler => {
                v += self.tau * xacc;
                x += self.tau * v;
                omega += self.tau * thetaacc;
                theta += self.tau * omega;
            }
        }
        *state = CartPoleState::new(x, v, theta, omega);
        Ok(())
    }
}
