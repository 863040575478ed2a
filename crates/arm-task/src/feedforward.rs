//! A PID with a feedforward of the reference's motion: u = PID(e) + K_v ω_r + K_a α_r, the PID's output clipped at
//! the task's limit before the feedforward is added (the arm saturates the sum). α_r is the backward difference of
//! ω_r over one period ([`crate::observe::Errors::reference_acceleration`]): what a controller of the present sees.

use control_traits::Controller;
use serde::{Deserialize, Serialize};

use crate::error::BenchError;
use crate::observe::Errors;
use crate::task::Task;
use crate::tuned_pid::{ErrorsPid, PidSetup};

/// The feedforward gains.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Feedforward {
    /// K_v, V·s/rad: the gain on the reference's velocity.
    pub velocity: f64,
    /// K_a, V·s²/rad: the gain on the reference's acceleration.
    pub acceleration: f64,
}

impl Feedforward {
    /// No feedforward: the PID alone.
    pub const NONE: Self = Self {
        velocity: 0.0,
        acceleration: 0.0,
    };

    /// The gains chosen on the tuning references for the tuned PID ([`crate::residual::TUNED_GAINS`]): the least
    /// mean ratio to the tuned PID of a grid of 61 pairs (docs/experiments.md), K_v = 4 V·s/rad, K_a = 0.5 V·s²/rad.
    pub const TUNED: Self = Self {
        velocity: 4.0,
        acceleration: 0.5,
    };

    /// The plant steps of that grid: 61 evaluations of the tuning set's 5 238 steps.
    pub const TUNED_STEPS: u64 = 61 * 5_238;
}

/// A PID and its feedforward gains.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PidFeedforward {
    /// The PID.
    pub pid: PidSetup,
    /// The feedforward.
    pub feedforward: Feedforward,
}

impl PidFeedforward {
    /// A fresh controller for `task`.
    ///
    /// # Errors
    /// As [`PidSetup::controller`]; [`BenchError::Config`] naming `feedforward.velocity` or
    /// `feedforward.acceleration` if a gain is not finite.
    pub fn controller(&self, task: &Task) -> Result<FeedforwardPid, BenchError> {
        for (field, v) in [
            ("feedforward.velocity", self.feedforward.velocity),
            ("feedforward.acceleration", self.feedforward.acceleration),
        ] {
            if !v.is_finite() {
                return Err(BenchError::config(field, v, "a finite gain"));
            }
        }
        Ok(FeedforwardPid {
            pid: self.pid.controller(task)?,
            feedforward: self.feedforward,
        })
    }
}

/// The controller of a [`PidFeedforward`].
#[derive(Clone, Debug)]
pub struct FeedforwardPid {
    pid: ErrorsPid,
    feedforward: Feedforward,
}

impl FeedforwardPid {
    /// The PID's state between steps (the feedforward has none).
    pub fn state(&self) -> ctrl_pid::PidState {
        self.pid.state()
    }

    /// Takes up `state` ([`FeedforwardPid::state`]), continuing the saved controller exactly.
    ///
    /// # Errors
    /// [`BenchError::Config`] naming a non-finite field; the state is left unchanged.
    pub fn restore(&mut self, state: ctrl_pid::PidState) -> Result<(), BenchError> {
        self.pid.restore(state).map_err(|e| {
            BenchError::config("pid", format!("{state:?}"), format!("a PID's state: {e}"))
        })
    }
}

impl Controller<Errors> for FeedforwardPid {
    type Action = f64;
    type Error = BenchError;

    fn act(&mut self, e: &Errors) -> Result<f64, BenchError> {
        let f = self.feedforward;
        Ok(self.pid.act(e)?
            + f.velocity * e.reference_velocity
            + f.acceleration * e.reference_acceleration)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::TaskConfig;
    use crate::reference::SetName;
    use crate::residual::TUNED_GAINS;
    use crate::tuned_pid::set_mse;
    use ctrl_pid::AntiWindup;

    #[test]
    fn no_feedforward_is_the_pid_and_the_tuned_one_is_better_on_the_tuning_set() {
        let task = Task::new(TaskConfig::paper()).unwrap();
        let pid = PidSetup {
            gains: TUNED_GAINS,
            anti_windup: AntiWindup::None,
        };
        let alone = set_mse(&task, &pid, SetName::Tuning).unwrap();
        let with = |feedforward| {
            let c = PidFeedforward { pid, feedforward };
            task.set_mse(SetName::Tuning, || c.controller(&task))
                .unwrap()
        };
        assert_eq!(with(Feedforward::NONE), alone);
        let tuned = with(Feedforward::TUNED);
        let ratio: f64 = tuned.iter().zip(&alone).map(|(t, a)| t / a).sum::<f64>() / 4.0;
        assert!((ratio - 0.623).abs() < 5e-4, "{ratio}");
        let bad = PidFeedforward {
            pid,
            feedforward: Feedforward {
                velocity: f64::NAN,
                acceleration: 0.0,
            },
        };
        let e = bad.controller(&task).unwrap_err().to_string();
        assert!(e.contains("feedforward.velocity"), "{e}");
    }
}
