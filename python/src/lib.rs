//! The native module of the `cl_control` Python package: the arm tracking task, the swing-up tasks, the balance
//! task, the tracking tasks of the suite (the arm with a variable load, the two-link arm), the suite's plan, the CL
//! learner, the PID and the evaluation statistics of the cl-control crates. The Python layer (`cl_control/`) builds
//! the Gymnasium environments on [`arm::ArmCore`], [`swingup::PendulumCore`], [`swingup::CartPoleCore`],
//! [`balance::BalanceCore`], [`tracking::ArmLoadCore`] and [`tracking::TwoLinkCore`].

mod args;
mod arm;
mod balance;
mod core_api;
mod errors;
mod learner;
mod stats;
mod suite;
mod swingup;
mod swingup_runs;
mod tracking;
mod tracking_runs;
mod tracking_tasks;
mod train;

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
    m.add_class::<swingup::PendulumCore>()?;
    m.add_class::<swingup::CartPoleCore>()?;
    m.add_function(wrap_pyfunction!(swingup_runs::swingup_replay, m)?)?;
    m.add_function(wrap_pyfunction!(swingup_runs::swingup_baseline, m)?)?;
    m.add_function(wrap_pyfunction!(swingup_runs::swingup_sets, m)?)?;
    m.add_function(wrap_pyfunction!(swingup_runs::swingup_training, m)?)?;
    m.add_class::<balance::BalanceCore>()?;
    m.add_function(wrap_pyfunction!(balance::balance_replay, m)?)?;
    m.add_function(wrap_pyfunction!(balance::balance_training, m)?)?;
    m.add_function(wrap_pyfunction!(balance::balance_baseline, m)?)?;
    m.add_function(wrap_pyfunction!(balance::balance_sets, m)?)?;
    m.add_function(wrap_pyfunction!(suite::suite_plan, m)?)?;
    m.add_class::<tracking::ArmLoadCore>()?;
    m.add_class::<tracking::TwoLinkCore>()?;
    m.add_function(wrap_pyfunction!(tracking_runs::tracking_replay, m)?)?;
    m.add_function(wrap_pyfunction!(tracking_runs::tracking_training, m)?)?;
    m.add_function(wrap_pyfunction!(train::harness_run, m)?)?;
    m.add_function(wrap_pyfunction!(stats::stats_summary, m)?)?;
    m.add_function(wrap_pyfunction!(stats::stats_estimate, m)?)?;
    m.add_function(wrap_pyfunction!(stats::stats_profile, m)?)?;
    m.add_function(wrap_pyfunction!(stats::stats_curve, m)?)?;
    m.add_function(wrap_pyfunction!(stats::stats_set_report, m)?)?;
    m.add("STATISTICS", stats::STATISTICS.to_vec())?;
    m.add("DEFAULT_RESAMPLES", eval_stats::DEFAULT_RESAMPLES)?;
    m.add("DEFAULT_CONFIDENCE", eval_stats::DEFAULT_CONFIDENCE)?;
    m.add("MAX_STEPS", args::MAX_STEPS)?;
    m.add("MAX_ITERATIONS", args::MAX_ITERATIONS)?;
    m.add("CONFIG_NAMES", core_api::CONFIG_NAMES.to_vec())?;
    Ok(())
}
