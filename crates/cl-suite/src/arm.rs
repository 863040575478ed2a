//! The paper's arm-tracking task (`arm_task::Task` on `TaskConfig::paper()`) as a suite task: its fixed controllers
//! are the arm comparison's (`cargo xtask compare`, which stays the arm's own report).
//!
//! - 0, the simple baseline: the Ziegler–Nichols PID of the default ultimate-gain experiment, the paper's baseline and
//!   the denominator of every ratio of the arm comparison;
//! - 1, the model-based reference: the comparison's bound, `rhc_exact` (the receding horizon over the 17 voltages,
//!   `RhcConfig::recommended(Preview::Exact)`: 5 single-period stages, the exact model, the true future reference);
//! - classical rows: no voltage, and the PID tuned by Nelder–Mead on the tuning references from the ZN gains (its
//!   recorded gains, `arm_task::residual::TUNED_GAINS`, which a test of `arm-task` repeats).

use arm_task::config::TaskConfig;
use arm_task::error::ArmError;
use arm_task::pid_baseline::{self, PidTuningConfig};
use arm_task::residual::TUNED_GAINS;
use arm_task::rhc_baseline::{Preview, RhcConfig, RhcController};
use arm_task::task::Task;
use arm_task::tuned_pid::{ErrorsPid, PidSetup};
use bench_base::BenchError;
use ctrl_pid::{AntiWindup, Pid, PidConfig};
use learning_task::Case;

use crate::registry::score;

/// The paper's task.
///
/// # Errors
/// As `Task::new` (none for the paper's configuration).
pub fn build() -> Result<Task, BenchError> {
    Task::new(TaskConfig::paper())
}

/// The Ziegler–Nichols PID's score on `case`, as the arm comparison evaluates it (`pid_baseline::evaluate`).
///
/// # Errors
/// The ultimate-gain experiment's; the evaluation's.
pub fn zn_pid(task: &Task, case: Case) -> Result<f64, BenchError> {
    let zn = pid_baseline::tune(task, &PidTuningConfig::default())?;
    let limit = task.config().voltage_limit;
    let config = PidConfig::new(task.config().control_period).with_limits(-limit, limit);
    let mut pid = ErrorsPid::new(Pid::new(zn.gains, config).map_err(ArmError::from)?);
    score(task, case, &mut pid)
}

/// The tuned PID's score on `case`.
///
/// # Errors
/// The evaluation's.
pub fn tuned_pid(task: &Task, case: Case) -> Result<f64, BenchError> {
    let pid = PidSetup {
        gains: TUNED_GAINS,
        anti_windup: AntiWindup::None,
    };
    score(task, case, &mut pid.controller(task)?)
}

/// The bound's score on `case` (the future it previews is the case's reference's).
///
/// # Errors
/// The search's and the evaluation's.
pub fn rhc_exact(task: &Task, case: Case) -> Result<f64, BenchError> {
    let reference = match case {
        Case::Held(set, i) => &task.set(set)[i],
        Case::Fixed => task.reference(),
    };
    let config = RhcConfig::recommended(Preview::Exact);
    let mut controller = RhcController::new(task, &config, reference)?;
    Ok(task.evaluate_samples_on(reference, &mut controller)?.mse)
}
