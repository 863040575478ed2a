//! The CL learner correcting a PID in the comparison ([`arm_task::residual`]): its task, checked against the
//! comparison's; its runs go through the one training loop ([`super::train::drive`]).

use arm_task::residual::{ResidualSpec, ResidualTask};
use arm_task::task::Task;
use bench_base::error::BenchError;

use super::method::LearnerMethod;
use super::train::check_own_task;

/// The PID-correcting task of `spec`, after checking that its references are `task`'s.
///
/// # Errors
/// As [`check_own_task`]; as [`ResidualTask::new`].
pub(super) fn own_task(
    task: &Task,
    method: &LearnerMethod,
    spec: &ResidualSpec,
) -> Result<ResidualTask, BenchError> {
    check_own_task(task, method)?;
    ResidualTask::new(spec)
}
