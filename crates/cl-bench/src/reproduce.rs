//! The reproduction: the PID baseline and both learner configurations through the protocol, summarized in one [`Report`].
//!
//! [`reproduce`] computes; [`write_outputs`](crate::output::write_outputs) writes `report.json`, `REPORT.md`, the figures and the CSV files.

use std::time::Instant;

use rayon::prelude::*;

use cl_core::LearnerConfig;

use crate::config::{ProtocolConfig, TaskConfig};
use crate::error::BenchError;
use crate::pid_baseline::{self, PidBaseline, PidTuningConfig};
use crate::protocol::{Observer, ProtocolOutcome, RunOptions, run_protocol};
use crate::report::{
    LearnerReport, PaperFigures, ProtocolSummary, REPORT_FORMAT, REPORT_VERSION, Report,
};
use crate::rng::GENERATOR;
use crate::task::{Evaluation, Task};

/// Name of the recommended configuration in reports.
pub const CL: &str = "cl";
/// Name of the literal configuration in reports.
pub const CL_PAPER: &str = "cl_paper";

/// What to reproduce.
#[derive(Clone, Debug, PartialEq)]
pub struct ReproduceSpec {
    /// The task.
    pub task: TaskConfig,
    /// The protocol.
    pub protocol: ProtocolConfig,
    /// Whether this is the reduced protocol (recorded in the report).
    pub quick: bool,
    /// The PID's ultimate-gain experiment.
    pub pid_tuning: PidTuningConfig,
    /// The learner configurations, by report name (`cl`, then `cl_paper`).
    pub learners: [(String, LearnerConfig); 2],
}

impl ReproduceSpec {
    /// The paper's protocol (or the reduced one), with `LearnerConfig::recommended()` as `cl` and `LearnerConfig::paper()` as `cl_paper`.
    pub fn new(quick: bool) -> Self {
        Self {
            task: TaskConfig::paper(),
            protocol: if quick {
                ProtocolConfig::quick()
            } else {
                ProtocolConfig::paper()
            },
            quick,
            pid_tuning: PidTuningConfig::default(),
            learners: [
                (CL.into(), LearnerConfig::recommended()),
                (CL_PAPER.into(), LearnerConfig::paper()),
            ],
        }
    }
}

/// Everything a reproduction computed: the report and the traces behind the figures.
#[derive(Clone, Debug)]
pub struct Reproduction {
    /// The report.
    pub report: Report,
    /// The PID's run over the evaluation reference.
    pub pid_evaluation: Evaluation,
    /// The tuned PID.
    pub pid: PidBaseline,
    /// Each configuration's runs, in the order of [`Report::learners`].
    pub outcomes: Vec<ProtocolOutcome>,
    /// The task (for the reference trace).
    pub task: Task,
}

/// Runs the whole reproduction in the current rayon pool.
///
/// # Errors
/// [`BenchError::Config`] for an invalid specification, [`BenchError::Tuning`] if the PID cannot be tuned,
/// [`BenchError::Simulation`] if the PID's evaluation diverges.
/// Failed training runs are not errors: they are listed in the report.
pub fn reproduce(
    spec: &ReproduceSpec,
    observer: &dyn Observer,
) -> Result<Reproduction, BenchError> {
    reproduce_with(spec, RunOptions::default(), observer)
}

/// [`reproduce`] with run options: checkpoints, a stop, resuming an interrupted reproduction.
///
/// The options never change the results: a reproduction resumed from its checkpoints and kept runs gives the same report.
///
/// # Errors
/// As [`reproduce`].
pub fn reproduce_with(
    spec: &ReproduceSpec,
    options: RunOptions,
    observer: &dyn Observer,
) -> Result<Reproduction, BenchError> {
    let started = Instant::now();
    spec.protocol.validate()?;
    let task = Task::new(spec.task.clone())?;
    for (name, l) in &spec.learners {
        crate::config::validate_learner(name, l)?;
    }
    let pid = pid_baseline::tune(&task, &spec.pid_tuning)?;
    let pid_evaluation = pid_baseline::evaluate(&task, pid.gains)?;
    let pid_report = pid.report(&pid_evaluation);
    // Every configuration's runs go into one parallel pool: learners × runs independent jobs.
    let outcomes: Vec<ProtocolOutcome> = spec
        .learners
        .par_iter()
        .map(|(name, learner)| {
            run_protocol(&task, name, learner, &spec.protocol, options, observer)
        })
        .collect();
    let learners = spec
        .learners
        .iter()
        .zip(&outcomes)
        .map(|((name, learner), outcome)| {
            LearnerReport::summarize(
                name,
                learner.clone(),
                outcome.runs.iter().map(|r| r.summary.clone()).collect(),
                outcome.failed.clone(),
                pid_report.mse,
                spec.protocol.acceptable_factor,
            )
        })
        .collect();
    let ts = spec.task.control_period;
    let report = Report {
        format: REPORT_FORMAT.into(),
        version: REPORT_VERSION,
        seed: spec.protocol.seed,
        generator: GENERATOR.into(),
        wall_seconds: started.elapsed().as_secs_f64(),
        protocol: ProtocolSummary {
            quick: spec.quick,
            runs: spec.protocol.runs,
            iterations: spec.protocol.iterations,
            checkpoint_every: spec.protocol.checkpoint_every,
            reward_window: spec.protocol.reward_window,
            acceptable_factor: spec.protocol.acceptable_factor,
            eval_steps: task.reference().steps(ts),
            eval_duration: task.reference().duration(),
        },
        task: spec.task.clone(),
        situations_total: task.situations_total(),
        paper: PaperFigures::agostini_celaya_2005(),
        pid: pid_report,
        learners,
    };
    Ok(Reproduction {
        report,
        pid_evaluation,
        pid,
        outcomes,
        task,
    })
}
