//! The two-link task's fixed controllers: independent joint PIDs (Ziegler–Nichols and tuned) and computed torque
//! with the exact model.
//!
//! - [`Fixed::ZnPid`]: a PID per joint fed its position error with the velocity error as its rate, clipped at the
//!   joint's limit with conditional integration (the integral is frozen while the output is clipped: without it
//!   the gravity torque at joint 1 winds the integrators up and both PIDs lose the arm); each joint's gains from the classic Ziegler–Nichols rule on its own ultimate-gain experiment
//!   ([`ultimate_experiment`]): about hanging, a 0.02 rad step of that joint under a proportional law while the
//!   other joint is held by a fixed PD (full torque at 0.5 rad, a derivative time of 0.05 s).
//! - [`Fixed::TunedPid`]: the same PIDs with gains searched by Nelder–Mead (`ctrl-pid`'s [`tune_gains`]) on the
//!   mean score over the tuning cases, joint 1's three gains first (joint 2 at its ZN gains), then joint 2's.
//! - [`Fixed::ComputedTorque`]: [`ComputedTorque`] with the plant's own model and critically damped error
//!   dynamics at [`CTC_OMEGA`] rad/s on both joints.
//!
//! The tuned gains are computed once per task on first use and kept.

use std::f64::consts::FRAC_PI_2;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::BenchError;
use arm_task::error::ArmError;
use control_traits::{Controller, Plant};
use ctrl_computed_torque::{ComputedTorque, Gains};
use ctrl_pid::{
    AntiWindup, ErrorSignal, ExperimentTrace, ParallelGains, Pid, PidConfig, PidError, TuneOptions,
    UltimateGain, UltimateGainOptions, ZnRule, find_ultimate_gain, tune_gains, ziegler_nichols,
};
use learning_task::{Case, SetName};
use plant_twolink::{StepError, TwoLinkState};
use serde::{Deserialize, Serialize};

use crate::{TwoLinkObservation, TwoLinkTask};

/// The natural frequency of computed torque's error dynamics, rad/s (chosen on the tuning cases among 5, 10, 20
/// and 40: `docs/twolink.md`).
pub const CTC_OMEGA: f64 = 40.0;
/// The set-point step of the ultimate-gain experiments, rad.
const EXPERIMENT_STEP: f64 = 0.02;
/// The experiments' duration, s.
const EXPERIMENT_DURATION: f64 = 10.0;

/// A named fixed controller of the task.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Fixed {
    /// Ziegler–Nichols joint PIDs.
    ZnPid,
    /// Joint PIDs tuned on the tuning cases.
    TunedPid,
    /// Computed torque with the exact model.
    ComputedTorque,
}

/// The task's classical baseline: the tuned joint PIDs. (The suite normalises from no torque instead: on its
/// scale the tuned PIDs are within 10⁻⁴ of computed torque; `docs/suite.md`.)
pub const BASELINE: Fixed = Fixed::TunedPid;
/// The model-based reference (the suite's score 1): computed torque with the exact model.
pub const REFERENCE: Fixed = Fixed::ComputedTorque;

impl Fixed {
    /// Every fixed controller, in report order.
    pub const ALL: [Fixed; 3] = [Self::ZnPid, Self::TunedPid, Self::ComputedTorque];

    /// The controller's name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::ZnPid => "pid-zn",
            Self::TunedPid => "pid-tuned",
            Self::ComputedTorque => "computed-torque",
        }
    }
}

/// A PID per joint, each fed its joint's position error with the velocity error as its rate.
#[derive(Clone, Debug)]
pub struct JointPids([Pid; 2]);

impl JointPids {
    /// The PIDs of `gains` at `task`'s period, each clipped at its joint's limit.
    ///
    /// # Errors
    /// [`PidError`] for gains `ctrl-pid` refuses.
    pub fn new(task: &TwoLinkTask, gains: [ParallelGains; 2]) -> Result<Self, PidError> {
        let links = task.plant().arm().params().links;
        let pid = |j: usize| {
            let l = links[j].torque_limit;
            let config = PidConfig::new(task.plant().period())
                .with_limits(-l, l)
                .with_anti_windup(AntiWindup::ConditionalIntegration);
            Pid::from_parallel(gains[j], config)
        };
        Ok(Self([pid(0)?, pid(1)?]))
    }
}

impl Controller<TwoLinkObservation> for JointPids {
    type Action = [f64; 2];
    type Error = PidError;

    fn act(&mut self, o: &TwoLinkObservation) -> Result<[f64; 2], PidError> {
        let mut out = [0.0; 2];
        for (j, pid) in self.0.iter_mut().enumerate() {
            out[j] = pid.act(&ErrorSignal {
                error: o.errors[j].position,
                rate: Some(o.errors[j].velocity),
            })?;
        }
        Ok(out)
    }
}

/// A fixed controller built for one case.
pub enum TwoLinkController {
    /// Joint PIDs.
    Pids(JointPids),
    /// Computed torque.
    Ctc(ComputedTorque),
}

impl Controller<TwoLinkObservation> for TwoLinkController {
    type Action = [f64; 2];
    type Error = BenchError;

    fn act(&mut self, o: &TwoLinkObservation) -> Result<[f64; 2], BenchError> {
        match self {
            Self::Pids(p) => Ok(p.act(o).map_err(ArmError::from)?),
            Self::Ctc(c) => Ok(c.act(&o.tracking)?),
        }
    }
}

/// The joint PIDs' gains and what finding them cost.
#[derive(Clone, Debug, PartialEq)]
pub struct TunedJoints {
    /// Each joint's ultimate-gain experiment.
    pub ultimate: [UltimateGain; 2],
    /// The Ziegler–Nichols gains.
    pub zn: [ParallelGains; 2],
    /// The tuned gains.
    pub tuned: [ParallelGains; 2],
    /// The mean tuning score at the ZN gains and at the tuned ones, rad².
    pub objective: [f64; 2],
    /// Control periods the two searches simulated.
    pub plant_steps: u64,
}

/// Joint `joint`'s proportional experiment at gain `kp` (N·m/rad): its angle at each period, with the
/// saturation flags.
///
/// # Errors
/// The plant's error.
pub fn ultimate_experiment(
    task: &TwoLinkTask,
    joint: usize,
    kp: f64,
) -> Result<ExperimentTrace, StepError> {
    let plant = task.plant();
    let links = plant.arm().params().links;
    let hang = [-FRAC_PI_2, 0.0];
    let mut target = hang;
    target[joint] += EXPERIMENT_STEP;
    let other = 1 - joint;
    let hold_kp = links[other].torque_limit / 0.5;
    let n = (EXPERIMENT_DURATION / plant.period()).round() as usize;
    let mut s = TwoLinkState::at_rest(hang);
    let (mut output, mut saturated) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for _ in 0..n {
        output.push(s.q[joint]);
        let mut tau = [0.0; 2];
        tau[joint] = kp * (target[joint] - s.q[joint]);
        tau[other] = hold_kp * (target[other] - s.q[other] - 0.05 * s.qd[other]);
        saturated.push(tau[joint].abs() > links[joint].torque_limit);
        plant.step(&mut s, tau)?;
    }
    Ok(ExperimentTrace::new(plant.period(), output).with_saturation(saturated))
}

impl TwoLinkTask {
    /// The joint PIDs' gains, found on first use.
    ///
    /// # Errors
    /// An ultimate-gain experiment's or a search's error.
    pub fn tuned(&self) -> Result<&TunedJoints, BenchError> {
        if let Some(t) = self.tuned.get() {
            return Ok(t);
        }
        let tuned = self.tune()?;
        Ok(self.tuned.get_or_init(|| tuned))
    }

    fn tune(&self) -> Result<TunedJoints, BenchError> {
        let ultimate = [0, 1].map(|j| {
            let options = UltimateGainOptions::new(1.0, 10_000.0).with_settle_time(2.0);
            find_ultimate_gain(|kp| ultimate_experiment(self, j, kp), &options)
        });
        let [a, b] = ultimate;
        let ultimate = [a.map_err(ArmError::from)?, b.map_err(ArmError::from)?];
        let zn =
            [0, 1].map(|j| ziegler_nichols(ultimate[j].ku, ultimate[j].tu, ZnRule::ClassicPid));
        let [a, b] = zn;
        let zn = [
            ParallelGains::from(a.map_err(ArmError::from)?),
            ParallelGains::from(b.map_err(ArmError::from)?),
        ];
        let periods: u64 = self
            .set(SetName::Tuning)
            .iter()
            .map(|c| c.steps(self.plant().period()) as u64)
            .sum();
        let used = AtomicU64::new(0);
        let score = |gains: [ParallelGains; 2]| {
            used.fetch_add(periods, Ordering::Relaxed);
            self.set_mse(SetName::Tuning, |_| {
                Ok(TwoLinkController::Pids(
                    JointPids::new(self, gains).map_err(ArmError::from)?,
                ))
            })
            .map_or(f64::NAN, |m| m.iter().sum::<f64>() / m.len().max(1) as f64)
        };
        let start = score(zn);
        let options = TuneOptions::default();
        let first = tune_gains(zn[0], |g| score([g, zn[1]]), &options).map_err(ArmError::from)?;
        let second =
            tune_gains(zn[1], |g| score([first.gains, g]), &options).map_err(ArmError::from)?;
        Ok(TunedJoints {
            ultimate,
            zn,
            tuned: [first.gains, second.gains],
            objective: [start, second.objective],
            plant_steps: used.into_inner(),
        })
    }

    /// The fixed controller `fixed` (the same for every case).
    ///
    /// # Errors
    /// The tuning's error ([`TwoLinkTask::tuned`]); [`BenchError::Parameters`] if the PIDs refuse their gains.
    pub fn controller(&self, fixed: Fixed, _case: Case) -> Result<TwoLinkController, BenchError> {
        Ok(match fixed {
            Fixed::ZnPid => TwoLinkController::Pids(
                JointPids::new(self, self.tuned()?.zn).map_err(ArmError::from)?,
            ),
            Fixed::TunedPid => TwoLinkController::Pids(
                JointPids::new(self, self.tuned()?.tuned).map_err(ArmError::from)?,
            ),
            Fixed::ComputedTorque => {
                let gains = Gains::critically_damped([CTC_OMEGA; 2])
                    .map_err(|e| BenchError::config("ctc_omega", CTC_OMEGA, e.to_string()))?;
                TwoLinkController::Ctc(ComputedTorque::new(*self.plant().arm(), gains))
            }
        })
    }

    /// The score of `make`'s controller on each case of `set`.
    ///
    /// # Errors
    /// `make`'s or the evaluation's.
    pub fn set_mse<C, F>(&self, set: SetName, mut make: F) -> Result<Vec<f64>, BenchError>
    where
        C: Controller<TwoLinkObservation, Action = [f64; 2]>,
        BenchError: From<C::Error>,
        F: FnMut(Case) -> Result<C, BenchError>,
    {
        (0..self.set(set).len())
            .map(|i| {
                let case = Case::Held(set, i);
                Ok(self.evaluate_case(case, &mut make(case)?)?.mse)
            })
            .collect()
    }

    /// The score of `fixed` on each case of `set`.
    ///
    /// # Errors
    /// As [`TwoLinkTask::controller`] and the evaluation.
    pub fn fixed_mse(&self, fixed: Fixed, set: SetName) -> Result<Vec<f64>, BenchError> {
        self.set_mse(set, |case| self.controller(fixed, case))
    }
}
