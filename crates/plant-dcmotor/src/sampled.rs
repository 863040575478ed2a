//! The arm as a [`Plant`]: an [`Arm`] with a fixed control period and integration step.

use control_traits::Plant;

use crate::arm::{Arm, ArmState, step_count};
use crate::error::SimError;

/// An [`Arm`] sampled every `period` seconds and integrated with RK4 steps of `dt`: one [`Plant::step`] is [`Arm::advance`].
///
/// # Examples
///
/// ```
/// use control_traits::Plant;
/// use plant_dcmotor::{Arm, ArmParams, ArmState, SampledArm};
///
/// let plant = SampledArm::new(Arm::new(ArmParams::paper())?, 0.05, 0.001)?;
/// let mut state = ArmState::at_rest(0.0);
/// plant.step(&mut state, 12.0)?;
/// assert!(state.omega > 0.0);
/// assert!(SampledArm::new(plant.arm().clone(), 0.0505, 0.001).is_err());
/// # Ok::<(), plant_dcmotor::SimError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct SampledArm {
    arm: Arm,
    period: f64,
    dt: f64,
}

impl SampledArm {
    /// The arm sampled every `period` seconds with integration steps of `dt` seconds.
    ///
    /// # Errors
    /// [`SimError::InvalidTiming`] or [`SimError::PeriodNotMultiple`] for a period that is not a whole number of steps.
    pub fn new(arm: Arm, period: f64, dt: f64) -> Result<Self, SimError> {
        step_count(period, dt)?;
        Ok(Self { arm, period, dt })
    }

    /// The arm.
    pub fn arm(&self) -> &Arm {
        &self.arm
    }

    /// The control period, s.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The integration step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }
}

impl Plant for SampledArm {
    type State = ArmState;
    type Input = f64;
    type Error = SimError;

    /// Holds `volt` (saturated at the arm's limit) for one period; on error the state keeps its last finite value.
    #[inline]
    fn step(&self, state: &mut ArmState, volt: f64) -> Result<(), SimError> {
        self.arm.advance(state, volt, self.period, self.dt)
    }
}
