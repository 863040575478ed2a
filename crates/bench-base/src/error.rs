//! The errors of the harness: one type, [`BenchError`], for every task, agent and experiment.
//!
//! A task's own errors (its plant's, its fixed controllers') are kept as typed sources, boxed, in the variants of
//! their kind ([`BenchError::Simulation`], [`BenchError::Plant`], [`BenchError::Parameters`],
//! [`BenchError::Controller`]), so this crate names no plant and no controller.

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
    #[error("cannot read the configuration")]
    ConfigParse(#[from] toml::de::Error),
    /// A configuration could not be written as TOML.
    #[error("cannot write the configuration")]
    ConfigWrite(#[from] toml::ser::Error),
    /// A training run's plant or learner failed (a non-finite state, an observation without situation, a failed update).
    #[error("{config} run {run} diverged at iteration {iteration} ({state})")]
    Diverged {
        /// The learner configuration's name (`cl`, `cl_paper`, ...).
        config: String,
        /// The run's index (0-based).
        run: usize,
        /// The iteration at which it happened.
        iteration: u64,
        /// The plant's state (and the action) when it happened.
        state: String,
        /// The cause.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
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
    /// A task's plant failed outside a training run (a fixed controller's tuning or evaluation).
    #[error("{context}")]
    Simulation {
        /// Which simulation, at which sample and state.
        context: String,
        /// The plant's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A task's plant refused its timing (the control period, the integration step).
    #[error("{context}")]
    Plant {
        /// Which plant and what of it (`the arm's timing`).
        context: String,
        /// The plant's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A plant or a fixed controller refused its parameters (a plant's physical parameters, a PID's gains).
    #[error("{context}")]
    Parameters {
        /// Whose parameters (`the arm's parameters`, `the PID`).
        context: String,
        /// The refusing crate's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A fixed controller could not be set up or tuned, or found no action (a PID's tuning, a receding-horizon search).
    #[error("{context}")]
    Controller {
        /// Which controller and what was done with it (`tuning the PID`, with the settings it depends on).
        context: String,
        /// The controller's or tuner's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// `cl-core` rejected the learner's problem or an observation.
    #[error("the learner's problem")]
    Problem(#[from] cl_core::ProblemError),
    /// `cl-core` rejected a learner configuration.
    #[error("the learner's configuration")]
    LearnerConfig(#[from] cl_core::ConfigError),
    /// The learner rejected an update.
    #[error("learning")]
    Learner(#[from] cl_core::LearnError),
    /// A learner could not be written or read as a rule file.
    #[error("the rule file")]
    Persist(#[from] cl_core::PersistError),
    /// A file could not be read or written.
    #[error("{}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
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
    /// A file could not be serialized or parsed, or holds something else than expected.
    #[error("{}: {message}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
        /// The parser's or writer's error, if one caused it.
        #[source]
        source: Option<FormatSource>,
    },
    /// A figure could not be drawn.
    #[error("figure {}", path.display())]
    Figure {
        /// The figure's file.
        path: PathBuf,
        /// The drawing library's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A report lacks a learner that its output needs.
    #[error(
        "the report lacks {0}: REPORT.md sets two configurations side by side (a reproduction's report holds `cl` and `cl_paper`)"
    )]
    MissingLearner(String),
    /// The evaluation statistics refused their input (a ragged or non-finite score matrix, a bad PID MSE).
    #[error("the evaluation statistics")]
    Statistics(#[from] eval_stats::EvalStatsError),
    /// The statistics of one named part of a result (a sweep learner's set, with its cells) refused their input.
    #[error("the statistics of {part}")]
    StatisticsOf {
        /// The part, as a reader finds it (the learner, the set and the cells' files).
        part: String,
        /// The error of those statistics.
        #[source]
        source: Box<BenchError>,
    },
    /// The produced report differs from the committed golden copy.
    #[error("{0}")]
    GoldenMismatch(String),
    /// A baseline learner refused its configuration (naming the field, its value and its range).
    #[error("the baseline learner's configuration")]
    BaselineConfig(#[from] rl_baselines::ConfigError),
    /// A baseline learner refused a step (an input out of its range, a non-finite value, a divergence).
    #[error("the baseline learner")]
    Baseline(#[from] rl_baselines::StepError),
}

/// The error beneath a [`BenchError::Format`]: the parser or writer that failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FormatSource {
    /// JSON.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// CSV.
    #[error(transparent)]
    Csv(#[from] csv::Error),
    /// A rule file of `cl-core`.
    #[error(transparent)]
    Rules(#[from] cl_core::PersistError),
    /// A file's seal ([`crate::checksum`]).
    #[error(transparent)]
    Seal(#[from] crate::checksum::SealError),
}

/// A controller or plant that cannot fail (`Error = Infallible`) in the harness's loops, which convert its errors.
impl From<std::convert::Infallible> for BenchError {
    fn from(never: std::convert::Infallible) -> Self {
        match never {}
    }
}

impl BenchError {
    /// A [`BenchError::Format`] for the file `path`: `message` says what is wrong, `source` is the error that caused it.
    pub fn format(
        path: impl Into<PathBuf>,
        message: impl Into<String>,
        source: impl Into<FormatSource>,
    ) -> Self {
        Self::Format {
            path: path.into(),
            message: message.into(),
            source: Some(source.into()),
        }
    }

    /// A [`BenchError::Format`] for the file `path` that no other error caused: `message` says what is wrong.
    pub fn invalid(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self::Format {
            path: path.into(),
            message: message.into(),
            source: None,
        }
    }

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

    /// A [`BenchError::Simulation`]: `source` failed in the simulation `context` describes.
    pub fn simulation(
        context: impl Into<String>,
        source: impl std::error::Error + Send + Sync + 'static,
    ) -> Self {
        Self::Simulation {
            context: context.into(),
            source: Box::new(source),
        }
    }

    /// A [`BenchError::Plant`]: the plant `context` names refused its timing.
    pub fn plant(
        context: impl Into<String>,
        source: impl std::error::Error + Send + Sync + 'static,
    ) -> Self {
        Self::Plant {
            context: context.into(),
            source: Box::new(source),
        }
    }

    /// A [`BenchError::Parameters`]: whatever `context` names refused its parameters.
    pub fn parameters(
        context: impl Into<String>,
        source: impl std::error::Error + Send + Sync + 'static,
    ) -> Self {
        Self::Parameters {
            context: context.into(),
            source: Box::new(source),
        }
    }

    /// A [`BenchError::Controller`]: the controller `context` names could not be set up or tuned.
    pub fn controller(
        context: impl Into<String>,
        source: impl std::error::Error + Send + Sync + 'static,
    ) -> Self {
        Self::Controller {
            context: context.into(),
            source: Box::new(source),
        }
    }

    /// The typed source of a boxed variant ([`BenchError::Simulation`], [`BenchError::Plant`],
    /// [`BenchError::Parameters`], [`BenchError::Controller`]) if it is an `E`.
    pub fn source_as<E: std::error::Error + 'static>(&self) -> Option<&E> {
        match self {
            Self::Simulation { source, .. }
            | Self::Plant { source, .. }
            | Self::Parameters { source, .. }
            | Self::Controller { source, .. } => source.downcast_ref::<E>(),
            _ => None,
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

/// `error` and its chain of sources, joined by `: ` (how a failed run's error is recorded).
pub fn chain(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(e) = source {
        text.push_str(": ");
        text.push_str(&e.to_string());
        source = e.source();
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plant's error, as a task's crate would have one.
    #[derive(Debug, PartialEq, thiserror::Error)]
    #[error("non-finite voltage NaN V")]
    struct NonFinite;

    #[test]
    fn the_chain_names_every_source() {
        let e = BenchError::simulation("evaluation diverged at sample 30", NonFinite);
        let text = chain(&e);
        assert!(
            text.starts_with("evaluation diverged at sample 30: non-finite voltage NaN V"),
            "{text}"
        );
        assert!(
            std::error::Error::source(&e).is_some(),
            "the cause stays a typed source"
        );
        assert_eq!(e.source_as::<NonFinite>(), Some(&NonFinite));
        assert!(
            BenchError::invalid("x", "y")
                .source_as::<NonFinite>()
                .is_none()
        );
    }
}
