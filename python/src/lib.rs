//! The native module of the `cl_control` Python package: the arm tracking task, the CL learner and the PID of the
//! cl-control crates. The Python layer (`cl_control/`) builds the Gymnasium environment on [`arm::ArmCore`].

mod arm;
mod core_api;
mod errors;
mod learner;

use pyo3::prelude::*;

/// The native module `cl_control._native`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    m.add_class::<learner::PyLearner>()?;
    m.add_class::<arm::ArmCore>()?;
    m.add_function(wrap_pyfunction!(arm::replay, m)?)?;
    m.add_function(wrap_pyfunction!(arm::evaluate_pid, m)?)?;
    m.add_function(wrap_pyfunction!(arm::tune_pid, m)?)?;
    m.add_function(wrap_pyfunction!(arm::arm_problem, m)?)?;
    m.add_function(wrap_pyfunction!(arm::training_stream, m)?)?;
    m.add_function(wrap_pyfunction!(arm::reference_sets, m)?)?;
    m.add("CONFIG_NAMES", core_api::CONFIG_NAMES.to_vec())?;
    Ok(())
}
