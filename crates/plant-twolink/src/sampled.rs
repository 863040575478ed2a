//! The arm sampled at a fixed control period and integrated with the classical RK4 scheme.

use control_traits::Plant;
use control_traits::integrator::{Integrator, Rk4};

use crate::error::{ParamError, StepError};
use crate::params::TwoLinkParams;
use crate::twolink::{TwoLink, TwoLinkState};

/// A [`TwoLink`] arm whose joint torques are held for `period` seconds, integrated by `substeps` RK4 steps of
/// `period / substeps`; each torque is saturated at its joint's limit once per period.
///
/// # Examples
///
/// ```
/// use control_traits::Plant;
/// use plant_twolink::{SampledTwoLink, TwoLinkParams, TwoLinkState};
///
/// let plant = SampledTwoLink::standard(TwoLinkParams::standard())?;
/// let q = [0.3, 0.5];
/// let mut s = TwoLinkState::at_rest(q);
/// plant.step(&mut s, plant.arm().gravity(q))?; // the gravity torques hold the arm where it is
/// assert!(s.qd[0].abs() < 1e-12 && s.qd[1].abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampledTwoLink {
    arm: TwoLink,
    period: f64,
    substeps: u32,
}

impl SampledTwoLink {
    /// The control period of [`SampledTwoLink::standard`], 10 ms.
    pub const PERIOD: f64 = 0.01;
    /// The RK4 steps per period of [`SampledTwoLink::standard`]: 5 steps of 2 ms.
    pub const SUBSTEPS: u32 = 5;

    /// The arm `params` sampled every `period` seconds with `substeps` RK4 steps per period.
    ///
    /// # Errors
    /// [`ParamError`] for invalid parameters, a period that is not finite and positive, or zero substeps.
    pub fn new(params: TwoLinkParams, period: f64, substeps: u32) -> Result<Self, ParamError> {
        let arm = TwoLink::new(params)?;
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
            arm,
            period,
            substeps,
        })
    }

    /// The arm `params` at the standard sampling: 10 ms periods of 5 RK4 steps.
    ///
    /// # Errors
    /// As [`SampledTwoLink::new`].
    pub fn standard(params: TwoLinkParams) -> Result<Self, ParamError> {
        Self::new(params, Self::PERIOD, Self::SUBSTEPS)
    }

    /// The continuous-time arm.
    pub fn arm(&self) -> &TwoLink {
        &self.arm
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

impl Plant for SampledTwoLink {
    type State = TwoLinkState;
    type Input = [f64; 2];
    type Error = StepError;

    /// Holds `tau` (each saturated at its joint's limit) for one period; on error the state is unchanged.
    fn step(&self, state: &mut TwoLinkState, tau: [f64; 2]) -> Result<(), StepError> {
        if !tau.iter().all(|t| t.is_finite()) {
            return Err(StepError::NonFiniteTorque { value: tau });
        }
        if !state.is_finite() {
            return Err(StepError::NonFiniteState {
                state: state.to_array(),
            });
        }
        let tau = self.arm.saturate(tau);
        let dt = self.period / f64::from(self.substeps);
        let mut z = state.to_array();
        for _ in 0..self.substeps {
            z = Rk4.step(|z| self.arm.derivative(z, tau), z, dt);
        }
        let next = TwoLinkState::from_array(z);
        if !next.is_finite() {
            return Err(StepError::Diverged {
                state: state.to_array(),
            });
        }
        *state = next;
        Ok(())
    }
}
