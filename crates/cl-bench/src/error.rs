//! The errors of the harness.

use std::path::PathBuf;

/// Everything that can go wrong in the harness.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BenchError {
    /// A configuration value is out of its allowed range.
    #[error("invalid configuration: `{field}` = {value}: {allowed}")]
    Config {
        /// The offending field, as a dotted TOML path (for example `task.reference.steepness`).
        field: String,
        /// The value found.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// A configuration file is not valid TOML or does not match the schema.
    #[error("cannot read the configuration: {0}")]
    ConfigParse(String),
    /// A simulation produced a non-finite state or failed.
    #[error("{config} run {run} diverged at iteration {iteration}: {detail}")]
    Diverged {
        /// The learner configuration's name (`cl`, `cl_paper`, ...).
        config: String,
        /// The run's index (0-based).
        run: usize,
        /// The iteration at which it happened.
        iteration: u64,
        /// The state and the cause.
        detail: String,
    },
    /// A run was stopped on request (`--stop-after`) after saving its checkpoint.
    #[error("{config} run {run} stopped after iteration {iteration}; its checkpoint is saved")]
    Stopped {
        /// The learner configuration's name.
        config: String,
        /// The run's index (0-based).
        run: usize,
        /// The last iteration done.
        iteration: u64,
    },
    /// The arm failed outside a training run (PID tuning or evaluation).
    #[error("simulation failed: {0}")]
    Simulation(String),
    /// The learner rejected its problem, its configuration or an update.
    #[error("learner: {0}")]
    Learner(String),
    /// The Ziegler–Nichols tuning of the PID failed.
    #[error("PID tuning: {0}")]
    Pid(String),
    /// A file could not be read or written.
    #[error("{path}: {cause}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause (printed in the message, so not chained as a source).
        cause: std::io::Error,
    },
    /// The output directory cannot be used (refused, or locked by another process).
    #[error("output directory {path}: {message}")]
    Output {
        /// The directory.
        path: PathBuf,
        /// Why, and what to do.
        message: String,
    },
    /// A report or rule file could not be serialized or parsed.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A figure could not be drawn.
    #[error("figure {path}: {message}")]
    Figure {
        /// The figure's file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The produced report differs from the committed golden copy.
    #[error("{0}")]
    GoldenMismatch(String),
}

impl BenchError {
    /// A [`BenchError::Config`] for `field`.
    pub fn config(
        field: impl Into<String>,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Self::Config {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    /// A [`BenchError::Output`] for the directory `path`.
    pub fn output(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self::Output {
            path: path.into(),
            message: message.into(),
        }
    }

    /// A [`BenchError::Io`] for `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            cause: source,
        }
    }
}
