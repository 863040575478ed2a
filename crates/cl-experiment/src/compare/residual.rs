//! The CL learner correcting a PID in the comparison ([`arm_task::residual`]): its task and its run as a
//! [`Trainee`] of the one training loop.

use arm_task::error::BenchError;
use arm_task::reference::Reference;
use arm_task::residual::{ResidualRun, ResidualSpec, ResidualTask};
use arm_task::task::Task;

use super::method::{LearnerMethod, Memory, MemoryKind};
use super::train::{Evaluated, Trainee, check_own_task};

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

impl Trainee for ResidualRun<'_> {
    fn iterate(&mut self) -> Result<(), BenchError> {
        ResidualRun::iterate(self)
    }

    fn evaluate_all(&mut self, references: &[&Reference]) -> Result<Evaluated, BenchError> {
        let evaluations = self.task().evaluate_all(references, self.learner())?;
        let mut evaluations = evaluations.into_iter();
        let mut out = Evaluated::default();
        for (j, e) in evaluations.by_ref().enumerate() {
            out.mse.push(e.mse);
            if j == 0 {
                out.first = e;
            }
        }
        Ok(out)
    }

    fn memory(&self) -> Memory {
        Memory {
            kind: MemoryKind::Rules,
            count: self.learner().rules_total() as u64,
            bytes: self.learner().memory_bytes() as u64,
        }
    }
}
