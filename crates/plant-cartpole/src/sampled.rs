//! The cart-pole sampled at a fixed control period and integrated with the classical RK4 scheme.

use control_traits::Plant;
use control_traits::integrator::{Integrator, Rk4};

use crate::cartpole::{CartPole, CartPoleState};
use crate::error::{ParamError, StepError};
use crate::params::CartPoleParams;

/// A [`CartPole`] whose force is held for `period` seconds, integrated by `substeps` RK4 steps of
/// `period / substeps`; the force is saturated at `±F_max` once per period.
///
/// The track is unbounded: a task that has track limits checks them on the state.
///
/// # Examples
///
/// ```
/// use control_traits::Plant;
/// use plant_cartpole::{CartPoleParams, CartPoleState, SampledCartPole};
///
/// let plant = SampledCartPole::standard(CartPoleParams::gymnasium())?;
/// let mut s = CartPoleState::new(0.0, 0.0, 0.0, 0.0);
/// plant.step(&mut s, 10.0)?; // pushing the cart right tips the pole left
/// assert!(s.v > 0.0 && s.omega < 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampledCartPole {
    cartpole: CartPole,
    period: f64,
    substeps: u32,
}

impl SampledCartPole {
    /// The control period of [`SampledCartPole::standard`], 20 ms (Gymnasium's `tau`).
    pub const PERIOD: f64 = 0.02;
    /// The RK4 steps per period of [`SampledCartPole::standard`]: 4 steps of 5 ms.
    pub const SUBSTEPS: u32 = 4;

    /// The cart-pole `params` sampled every `period` seconds with `substeps` RK4 steps per period.
    ///
    /// # Errors
    /// [`ParamError`] for invalid parameters, a period that is not finite and positive, or zero substeps.
    pub fn new(params: CartPoleParams, period: f64, substeps: u32) -> Result<Self, ParamError> {
        let cartpole = CartPole::new(params)?;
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
            cartpole,
            period,
            substeps,
        })
    }

    /// The cart-pole `params` at the standard sampling: 20 ms periods of 4 RK4 steps.
    ///
    /// # Errors
    /// As [`SampledCartPole::new`].
    pub fn standard(params: CartPoleParams) -> Result<Self, ParamError> {
        Self::new(params, Self::PERIOD, Self::SUBSTEPS)
    }

    /// The continuous-time cart-pole.
    pub fn cartpole(&self) -> &CartPole {
        &self.cartpole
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

impl Plant for SampledCartPole {
    type State = CartPoleState;
    type Input = f64;
    type Error = StepError;

    /// Holds `force` (saturated at `±F_max`) for one period; on error the state is unchanged.
    fn step(&self, state: &mut CartPoleState, force: f64) -> Result<(), StepError> {
        if !force.is_finite() {
            return Err(StepError::NonFiniteForce { value: force });
        }
        if !state.is_finite() {
            return Err(StepError::NonFiniteState {
                state: state.to_array(),
            });
        }
        let f = self.cartpole.saturate(force);
        let dt = self.period / f64::from(self.substeps);
        let mut z = state.to_array();
        for _ in 0..self.substeps {
            z = Rk4.step(|z| self.cartpole.derivative(z, f), z, dt);
        }
        let next = CartPoleState::from_array(z);
        if !next.is_finite() {
            return Err(StepError::Diverged {
                state: state.to_array(),
            });
        }
        *state = next;
        Ok(())
    }
}
