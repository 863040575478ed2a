//! The arm whose payload's mass follows a schedule: one mass before a period index, another from it on.
//!
//! The load is the point mass `m` of equation 5 (`ArmParams::mass`), so a heavier payload raises both the gravity
//! torque `m l g cos θ` and the inertia `n² J_R + m l²`; the motor, gearbox and link are the paper's. At the step
//! the state (θ, θ̇) is continuous: the payload changes while moving with the link, as a carried load that is
//! grasped or released at the link's velocity, and the next period integrates with the new mass.

use control_traits::Plant;
use plant_dcmotor::{Arm, ArmParams, ArmState, ParamError, SimError};
use serde::{Deserialize, Serialize};

/// When the payload's mass changes: `before` (kg) over the periods `0 .. at`, `after` (kg) from period `at` on.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoadSchedule {
    /// The mass before the step, kg.
    pub before: f64,
    /// The mass from the step on, kg.
    pub after: f64,
    /// The period index of the step.
    pub at: u64,
}

impl LoadSchedule {
    /// One mass throughout.
    pub const fn constant(mass: f64) -> Self {
        Self {
            before: mass,
            after: mass,
            at: 0,
        }
    }

    /// The mass over period `k`, kg.
    pub fn mass(&self, k: u64) -> f64 {
        if k < self.at { self.before } else { self.after }
    }
}

/// The arm's state with its load: the joint, the schedule and the periods stepped under it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoadedState {
    /// The joint's angle and velocity.
    pub arm: ArmState,
    /// The payload's schedule.
    pub load: LoadSchedule,
    /// Periods stepped so far (the index of the next period).
    pub periods: u64,
}

impl LoadedState {
    /// The arm at rest at `theta` with `load`, at period 0.
    pub fn at_rest(theta: f64, load: LoadSchedule) -> Self {
        Self {
            arm: ArmState::at_rest(theta),
            load,
            periods: 0,
        }
    }

    /// The mass over the next period, kg.
    pub fn mass(&self) -> f64 {
        self.load.mass(self.periods)
    }
}

/// Why a period of the loaded arm failed.
#[derive(Debug, thiserror::Error)]
pub enum LoadStepError {
    /// The arm refused the mass of the period (not finite and positive).
    #[error("load: {0}")]
    Load(#[from] ParamError),
    /// The arm's step failed (a non-finite voltage or state).
    #[error(transparent)]
    Step(#[from] SimError),
}

/// The paper's arm with the payload of [`LoadedState::mass`], sampled at `period` with integration steps of `dt`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VariableLoadArm {
    base: ArmParams,
    period: f64,
    dt: f64,
}

impl VariableLoadArm {
    /// The arm `base` (its mass replaced by each period's load) sampled every `period` s in steps of `dt` s.
    ///
    /// # Errors
    /// [`LoadStepError::Load`] for invalid parameters; [`LoadStepError::Step`] for a period that is not a whole
    /// number of steps.
    pub fn new(base: ArmParams, period: f64, dt: f64) -> Result<Self, LoadStepError> {
        let arm = Arm::new(base)?;
        plant_dcmotor::SampledArm::new(arm, period, dt)?;
        Ok(Self { base, period, dt })
    }

    /// The parameters apart from the mass.
    pub fn base(&self) -> &ArmParams {
        &self.base
    }

    /// The control period, s.
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The integration step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The arm carrying `mass` kg.
    ///
    /// # Errors
    /// [`ParamError`] for a mass that is not finite and positive.
    pub fn arm(&self, mass: f64) -> Result<Arm, ParamError> {
        Arm::new(ArmParams { mass, ..self.base })
    }
}

impl Plant for VariableLoadArm {
    type State = LoadedState;
    type Input = f64;
    type Error = LoadStepError;

    /// Holds `volt` (saturated) for one period with the period's mass; on error the joint keeps its last finite
    /// state and the clock does not advance.
    fn step(&self, state: &mut LoadedState, volt: f64) -> Result<(), LoadStepError> {
        let arm = self.arm(state.mass())?;
        arm.advance(&mut state.arm, volt, self.period, self.dt)?;
        state.periods += 1;
        Ok(())
    }
}
