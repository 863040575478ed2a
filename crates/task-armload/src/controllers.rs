//! The variable-load arm's fixed controllers: PIDs tuned at the nominal load and over the load range, and the
//! receding-horizon bound with the exact model and load.
//!
//! Every PID is the arm task's ([`ErrorsPid`]: the position error with the velocity error as its rate, clipped at
//! the voltage limit, no anti-windup), run from a fresh state on each case:
//!
//! - [`Fixed::ZnPid`]: Ziegler–Nichols from the ultimate-gain experiment at the nominal load (the arm task's
//!   baseline, [`pid_baseline::tune`]);
//! - [`Fixed::NominalPid`]: Nelder–Mead from the ZN gains on the arm task's tuning references at the nominal load
//!   ([`tuned_pid::tune_on_tuning_set`]): what an engineer who tunes on the nominal arm deploys;
//! - [`Fixed::RangePid`]: Nelder–Mead from the nominal PID's gains on this task's tuning cases (their loads and
//!   steps): the best fixed PID over the load range the tuning set shows;
//! - [`Fixed::Rhc`]: `ctrl-rhc`'s branch and bound over the 17 voltages with the task's own plant as the model
//!   (the state carries the load schedule, so the model knows the load and when it steps), [`RHC_STAGES`]
//!   single-period stages, the stage cost e_θ² against the true future reference: an upper bound that no
//!   controller of the present errors can reach.
//!
//! The tuned gains are computed once per task on first use and kept.

use crate::BenchError;
use arm_task::error::ArmError;
use arm_task::pid_baseline::{self, PidTuningConfig};
use arm_task::reference::Reference;
use arm_task::tuned_pid::{self, ErrorsPid, PidSetup, TunedPid};
use control_traits::Controller;
use ctrl_pid::{AntiWindup, ParallelGains, PidGains, TuneOptions, TunedGains, tune_gains};
use ctrl_rhc::{Horizon, RecedingHorizon};
use learning_task::{Case, SetName};
use serde::{Deserialize, Serialize};

use crate::{ArmLoadTask, LoadObservation, VariableLoadArm};

/// Single-period stages of the receding-horizon bound (0.15 s).
pub const RHC_STAGES: usize = 3;

/// A named fixed controller of the task.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Fixed {
    /// Ziegler–Nichols at the nominal load.
    ZnPid,
    /// Nelder–Mead at the nominal load.
    NominalPid,
    /// Nelder–Mead over the load range (this task's tuning cases).
    RangePid,
    /// The receding-horizon bound with the exact model and load.
    Rhc,
}

/// The simple baseline (the suite's score 0): the PID tuned at the nominal load.
pub const BASELINE: Fixed = Fixed::NominalPid;
/// The model-based reference (the suite's score 1): the receding-horizon bound.
pub const REFERENCE: Fixed = Fixed::Rhc;

impl Fixed {
    /// Every fixed controller, in report order.
    pub const ALL: [Fixed; 4] = [Self::ZnPid, Self::NominalPid, Self::RangePid, Self::Rhc];

    /// The controller's name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::ZnPid => "pid-zn",
            Self::NominalPid => "pid-nominal",
            Self::RangePid => "pid-range",
            Self::Rhc => "rhc-exact",
        }
    }
}

/// The tuned PIDs of a task and what tuning them cost.
#[derive(Clone, Debug, PartialEq)]
pub struct Tuned {
    /// Ziegler–Nichols at the nominal load.
    pub zn: PidGains,
    /// Nelder–Mead at the nominal load, with its search.
    pub nominal: TunedPid,
    /// Nelder–Mead over the load range.
    pub range: PidSetup,
    /// The range search.
    pub range_search: TunedGains,
    /// Control periods the range search simulated (each evaluation costs every tuning case's periods).
    pub range_plant_steps: u64,
}

/// A fixed controller built for one case.
pub enum LoadController<'a> {
    /// A PID of the tracking errors.
    Pid(ErrorsPid),
    /// The receding-horizon bound.
    Rhc(LoadRhc<'a>),
}

impl Controller<LoadObservation> for LoadController<'_> {
    type Action = f64;
    type Error = BenchError;

    fn act(&mut self, o: &LoadObservation) -> Result<f64, BenchError> {
        match self {
            Self::Pid(pid) => Ok(pid.act(&o.errors)?),
            Self::Rhc(rhc) => rhc.act(o),
        }
    }
}

/// The receding-horizon bound on one case's reference.
pub struct LoadRhc<'a> {
    task: &'a ArmLoadTask,
    reference: &'a Reference,
    search: RecedingHorizon<VariableLoadArm>,
    simulated_periods: u64,
}

impl LoadRhc<'_> {
    /// Control periods simulated on the model so far.
    pub fn simulated_periods(&self) -> u64 {
        self.simulated_periods
    }
}

impl Controller<LoadObservation> for LoadRhc<'_> {
    type Action = f64;
    type Error = BenchError;

    /// The first voltage of the best sequence from the observed state and load.
    fn act(&mut self, o: &LoadObservation) -> Result<f64, BenchError> {
        let (arm, reference) = (self.task.arm_task(), self.reference);
        let ts = arm.config().control_period;
        let plan = self
            .search
            .plan(&o.state, |_, s| {
                let e = arm.position_error(reference.at(s.periods as f64 * ts), s.arm.theta);
                e * e
            })
            .map_err(ArmError::from)?;
        self.simulated_periods += plan.simulated_periods;
        Ok(self.search.actions()[plan.action])
    }
}

impl ArmLoadTask {
    /// The tuned PIDs, tuned on first use.
    ///
    /// # Errors
    /// The ultimate-gain experiment's or a search's error.
    pub fn tuned(&self) -> Result<&Tuned, BenchError> {
        if let Some(t) = self.tuned.get() {
            return Ok(t);
        }
        let tuned = self.tune()?;
        Ok(self.tuned.get_or_init(|| tuned))
    }

    fn tune(&self) -> Result<Tuned, BenchError> {
        let arm = self.arm_task();
        let zn = pid_baseline::tune(arm, &PidTuningConfig::default())?.gains;
        let options = TuneOptions::default();
        let nominal = tuned_pid::tune_on_tuning_set(arm, zn.into(), AntiWindup::None, &options)?;
        let cases = self.cases_periods(SetName::Tuning);
        let used = std::sync::atomic::AtomicU64::new(0);
        let objective = |gains: ParallelGains| {
            used.fetch_add(cases, std::sync::atomic::Ordering::Relaxed);
            let pid = PidSetup {
                gains,
                anti_windup: AntiWindup::None,
            };
            self.set_mse(SetName::Tuning, |_| {
                Ok(LoadController::Pid(pid.controller(arm)?))
            })
            .map_or(f64::NAN, |m| m.iter().sum::<f64>() / m.len().max(1) as f64)
        };
        let range_search =
            tune_gains(nominal.pid.gains, objective, &options).map_err(ArmError::from)?;
        Ok(Tuned {
            zn,
            range: PidSetup {
                gains: range_search.gains,
                anti_windup: AntiWindup::None,
            },
            nominal,
            range_search,
            range_plant_steps: used.into_inner(),
        })
    }

    /// The control periods of one evaluation of every case of `set`.
    pub fn cases_periods(&self, set: SetName) -> u64 {
        let ts = self.arm_task().config().control_period;
        self.set(set)
            .iter()
            .map(|c| c.reference.steps(ts) as u64)
            .sum()
    }

    /// The fixed controller `fixed` for `case`.
    ///
    /// # Errors
    /// The tuning's error ([`ArmLoadTask::tuned`]); [`BenchError::Parameters`] or [`BenchError::Controller`] if the controller
    /// cannot be built.
    pub fn controller(&self, fixed: Fixed, case: Case) -> Result<LoadController<'_>, BenchError> {
        let arm = self.arm_task();
        let pid = |setup: PidSetup| Ok(LoadController::Pid(setup.controller(arm)?));
        match fixed {
            Fixed::ZnPid => pid(PidSetup::new(self.tuned()?.zn, AntiWindup::None)),
            Fixed::NominalPid => pid(self.tuned()?.nominal.pid),
            Fixed::RangePid => pid(self.tuned()?.range),
            Fixed::Rhc => Ok(LoadController::Rhc(self.rhc(case, RHC_STAGES)?)),
        }
    }

    /// The receding-horizon bound for `case` with `stages` single-period stages.
    ///
    /// # Errors
    /// [`BenchError::Controller`] if `stages` is 0 or the search would be too large.
    pub fn rhc(&self, case: Case, stages: usize) -> Result<LoadRhc<'_>, BenchError> {
        let horizon = Horizon { stages, hold: 1 };
        let voltages = self.arm_task().voltages().to_vec();
        Ok(LoadRhc {
            task: self,
            reference: &self.case(case).reference,
            search: RecedingHorizon::new(*self.plant(), voltages, horizon)
                .map_err(ArmError::from)?,
            simulated_periods: 0,
        })
    }

    /// The MSE of `fixed` on each case of `set`, in order.
    ///
    /// # Errors
    /// As [`ArmLoadTask::controller`] and the evaluation.
    pub fn fixed_mse(&self, fixed: Fixed, set: SetName) -> Result<Vec<f64>, BenchError> {
        self.set_mse(set, |case| self.controller(fixed, case))
    }
}
