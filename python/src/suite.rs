//! The benchmark suite's plan as the deep-RL benchmark reads it: each task's name and training budget, the master
//! seeds and the checkpoints, from `cl_suite` itself, so that a run trained from Python has the same budget as the
//! suite's learners on the same task.

use cl_compare::checkpoints;
use cl_suite::{Plan, registry};
use pyo3::prelude::*;

/// One task of the suite: (name, training periods of a run, the checkpoints' periods).
type SuiteTaskPlan = (String, u64, Vec<u64>);

/// The suite's tasks in the registry's order, each with its training periods and the periods at which the suite
/// scores its learners on the test cases, under the full plan (`quick = False`) or the quick one; and the plan's
/// master seeds.
#[pyfunction]
#[pyo3(signature = (quick = false))]
pub fn suite_plan(quick: bool) -> (Vec<SuiteTaskPlan>, Vec<u64>) {
    let plan = Plan::new(quick);
    let tasks = registry()
        .iter()
        .map(|t| {
            let budget = t.budget();
            let iterations = if quick { budget.quick } else { budget.full };
            (
                t.name().to_string(),
                iterations,
                checkpoints(iterations, plan.checkpoints),
            )
        })
        .collect();
    (tasks, plan.seeds)
}
