//! A simulator that owns an arm, its state and the simulated clock.

use crate::arm::{Arm, ArmState, Torques, step_count};
use crate::error::SimError;
use crate::params::ArmParams;
use crate::{CONTROL_PERIOD, DT};
use control_traits::integrator::{Integrator, Rk4};

/// An [`Arm`] with its state, clock, timing and integrator: one [`Simulator::step`] is one control period.
///
/// Errors carry the simulator's clock.
/// After an error the state and clock stay at the last good step boundary of the failing period
/// (the state is the last finite one; the clock is the start of the failing period).
///
/// # Examples
///
/// ```
/// use plant_dcmotor::{ArmParams, ArmState, Simulator};
///
/// let mut sim = Simulator::from_params(ArmParams::paper(), ArmState::at_rest(0.0)).unwrap();
/// for _ in 0..20 {
///     sim.step(12.0).unwrap();
/// }
/// assert!((sim.time() - 1.0).abs() < 1e-12);
/// assert!(sim.state().theta > 0.0);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Simulator<I: Integrator = Rk4> {
    arm: Arm,
    integrator: I,
    state: ArmState,
    time: f64,
    period: f64,
    dt: f64,
    applied: f64,
}

impl Simulator<Rk4> {
    /// A simulator at time 0 with the paper's timing (1 ms RK4 steps, 50 ms control period).
    ///
    /// # Errors
    ///
    /// [`SimError::NonFiniteState`] for a non-finite initial state.
    pub fn new(arm: Arm, state: ArmState) -> Result<Self, SimError> {
        Self::with_integrator(arm, state, Rk4, CONTROL_PERIOD, DT)
    }

    /// Builds the arm from `params`, then as [`Simulator::new`].
    ///
    /// # Errors
    ///
    /// [`SimError::Param`] for bad parameters, [`SimError::NonFiniteState`] for a non-finite initial state.
    pub fn from_params(params: ArmParams, state: ArmState) -> Result<Self, SimError> {
        Self::new(Arm::new(params)?, state)
    }
}

impl<I: Integrator> Simulator<I> {
    /// A simulator at time 0 with any integrator, control `period` and step `dt` (s).
    ///
    /// # Errors
    ///
    /// [`SimError::InvalidTiming`], [`SimError::PeriodNotMultiple`], [`SimError::NonFiniteState`].
    pub fn with_integrator(
        arm: Arm,
        state: ArmState,
        integrator: I,
        period: f64,
        dt: f64,
    ) -> Result<Self, SimError> {
        step_count(period, dt)?;
        if !state.is_finite() {
            return Err(SimError::NonFiniteState {
                time: 0.0,
                theta: state.theta,
                omega: state.omega,
            });
        }
        Ok(Self {
            arm,
            integrator,
            state,
            time: 0.0,
            period,
            dt,
            applied: 0.0,
        })
    }

    /// Advances one control period holding `volt` (saturated).
    ///
    /// # Errors
    ///
    /// [`SimError::NonFiniteVoltage`] or [`SimError::NonFiniteState`], with the simulator's clock.
    pub fn step(&mut self, volt: f64) -> Result<(), SimError> {
        let mut s = self.state;
        let result = self.arm.advance_with(
            &self.integrator,
            &mut s,
            volt,
            self.time,
            self.period,
            self.dt,
        );
        self.state = s;
        let end = result?;
        self.time = end;
        self.applied = self.arm.saturate(volt);
        Ok(())
    }

    /// The arm.
    pub fn arm(&self) -> &Arm {
        &self.arm
    }

    /// The current state.
    pub fn state(&self) -> ArmState {
        self.state
    }

    /// Replaces the state (the clock keeps running).
    ///
    /// # Errors
    ///
    /// [`SimError::NonFiniteState`] for a non-finite state; the state is then unchanged.
    pub fn set_state(&mut self, state: ArmState) -> Result<(), SimError> {
        if !state.is_finite() {
            return Err(SimError::NonFiniteState {
                time: self.time,
                theta: state.theta,
                omega: state.omega,
            });
        }
        self.state = state;
        Ok(())
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The voltage applied during the last period (after saturation), V; 0 before the first step.
    pub fn applied_voltage(&self) -> f64 {
        self.applied
    }

    /// Motor current at the current state under the last applied voltage, A.
    pub fn current(&self) -> f64 {
        self.arm.current(self.state, self.applied)
    }

    /// Torques at the current state under the last applied voltage, N·m.
    pub fn torques(&self) -> Torques {
        self.arm.torques(self.state, self.applied)
    }
}
