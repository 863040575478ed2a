//! The pendulum sampled at a fixed control period and integrated with the classical RK4 scheme.

use control_traits::Plant;
use control_traits::integrator::{Integrator, Rk4};

use crate::error::{ParamError, StepError};
use crate::params::PendulumParams;
use crate::pendulum::{Pendulum, PendulumState};

/// A [`Pendulum`] whose torque is held for `period` seconds, integrated by `substeps` RK4 steps of `period / substeps`.
///
/// The torque is saturated at `±u_max` once per period (a zero-order hold of the saturated request).
///
/// # Examples
///
/// ```
/// use control_traits::Plant;
/// use plant_pendulum::{PendulumParams, PendulumState, SampledPendulum};
///
/// let plant = SampledPendulum::new(PendulumParams::gymnasium(), 0.05, 10)?;
/// let mut s = PendulumState::hanging();
/// plant.step(&mut s, 100.0)?; // applied as the limit, 2 N·m
/// assert!(s.omega > 0.0 && s.omega < 2.0 * 0.05 / plant.pendulum().params().inertia + 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampledPendulum {
    pendulum: Pendulum,
    period: f64,
    substeps: u32,
}

impl SampledPendulum {
    /// The control period of [`SampledPendulum::standard`], 50 ms (Gymnasium's `dt`).
    pub const PERIOD: f64 = 0.05;
    /// The RK4 steps per period of [`SampledPendulum::standard`]: 10 steps of 5 ms.
    pub const SUBSTEPS: u32 = 10;

    /// The pendulum `params` sampled every `period` seconds with `substeps` RK4 steps per period.
    ///
    /// # Errors
    /// [`ParamError`] for invalid parameters, a period that is not finite and positive, or zero substeps.
    pub fn new(params: PendulumParams, period: f64, substeps: u32) -> Result<Self, ParamError> {
        let pendulum = Pendulum::new(params)?;
        if !period.is_finite() {
            return Err(ParamError::NonFinite {
                field: "period",
                value: period,
            });
        }
        if period <= 0.0 {
            return Err(ParamError::NonPositive {
                field: "period",
                value: period,
            });
        }
        if substeps == 0 {
            return Err(ParamError::NoSubsteps);
        }
        Ok(Self {
            pendulum,
            period,
            substeps,
        })
    }

    /// The pendulum `params` at the standard sampling: 50 ms periods of 10 RK4 steps.
    ///
    /// # Errors
    /// As [`SampledPendulum::new`].
    pub fn standard(params: PendulumParams) -> Result<Self, ParamError> {
        Self::new(params, Self::PERIOD, Self::SUBSTEPS)
    }

    /// The continuous-time pendulum.
    pub fn pendulum(&self) -> &Pendulum {
        &self.pendulum
    }

    /// The control period, s.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The RK4 steps per period.
    pub fn substeps(&self) -> u32 {
        self.substeps
    }
}

impl Plant for SampledPendulum {
    type State = PendulumState;
    type Input = f64;
    type Error = StepError;

    /// Holds `torque` (saturated at `±u_max`) for one period; on error the state is unchanged.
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
        let u = self.pendulum.saturate(torque);
        let dt = self.period / f64::from(self.substeps);
        let mut x = [state.theta, state.omega];
        for _ in 0..self.substeps {
            x = Rk4.step(|x| self.pendulum.derivative(x, u), x, dt);
        }
        let next = PendulumState::new(x[0], x[1]);
        if !next.is_finite() {
            return Err(StepError::Diverged {
                theta: state.theta,
                omega: state.omega,
            });
        }
        *state = next;
        Ok(())
    }
}
