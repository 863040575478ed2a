//! The Python exceptions: one base class, `ClError` (a `ValueError`), and one subclass per kind of Rust error.
//!
//! Each carries the Rust error's message with its causes, outermost first (`path: No such file or directory`).

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    cl_control,
    ClError,
    PyValueError,
    "Base class of every error raised by cl_control's Rust core."
);
create_exception!(
    cl_control,
    ConfigError,
    ClError,
    "A learner or task configuration field, or an argument, is out of its allowed range, or unknown."
);
create_exception!(
    cl_control,
    ProblemError,
    ClError,
    "A problem (detectors, actions, exclusive pairs) or an observation is invalid."
);
create_exception!(
    cl_control,
    LearnError,
    ClError,
    "A learning step was given input it cannot use; the learner is unchanged."
);
create_exception!(
    cl_control,
    PersistError,
    ClError,
    "A rule file could not be written or read (corrupt, another format or version, inconsistent)."
);
create_exception!(
    cl_control,
    SimulationError,
    ClError,
    "The arm diverged or was given a non-finite voltage, or an episode was stepped past its end."
);
create_exception!(
    cl_control,
    StatsError,
    ClError,
    "A score matrix, baseline or statistics parameter is invalid (empty, ragged, non-finite, out of range)."
);

/// Registers the exception classes in the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ClError", py.get_type::<ClError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("ProblemError", py.get_type::<ProblemError>())?;
    m.add("LearnError", py.get_type::<LearnError>())?;
    m.add("PersistError", py.get_type::<PersistError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("StatsError", py.get_type::<StatsError>())?;
    Ok(())
}

/// The message of `e` followed by each of its causes not already part of it, separated by `: `.
pub fn with_causes(e: &(dyn std::error::Error + 'static)) -> String {
    let mut msg = e.to_string();
    let mut source = e.source();
    while let Some(cause) = source {
        let text = cause.to_string();
        if !msg.contains(&text) {
            msg.push_str(": ");
            msg.push_str(&text);
        }
        source = cause.source();
    }
    msg
}

/// The Python exception of a harness error, by its kind, with the error's causes.
pub fn bench(e: arm_task::error::BenchError) -> PyErr {
    use arm_task::error::BenchError as B;
    let msg = with_causes(&e);
    match e {
        B::Config { .. } => ConfigError::new_err(msg),
        B::Problem(_) => ProblemError::new_err(msg),
        B::Simulation { .. } | B::Plant { .. } => SimulationError::new_err(msg),
        B::LearnerConfig(_) | B::Parameters { .. } => ConfigError::new_err(msg),
        B::Learner(_) => LearnError::new_err(msg),
        B::Persist(_) | B::Io { .. } => PersistError::new_err(msg),
        _ => ClError::new_err(msg),
    }
}
