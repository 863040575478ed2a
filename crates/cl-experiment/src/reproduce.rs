//! The reproduction: the PID baseline and both learner configurations through the protocol, summarized in one [`Report`].
//!
//! [`reproduce`] computes; `cl-report` writes `report.json`, `REPORT.md`, the figures and the CSV files
//! (`cl_report::write_outputs`) and keeps and compares the golden copy (`cl_report::bless`, `cl_report::check`).

use std::time::Instant;

use rayon::prelude::*;

use cl_core::{LearnerConfig, WinnerRule};

use crate::checkpoint_bands::checkpoint_bands;
use crate::held_out::{self, BootstrapRecord, SetReport};
use crate::protocol::{Configuration, Observer, ProtocolOutcome, RunOptions, run_protocols};
use crate::report::{
    LearnerReport, PaperFigures, ProtocolSummary, REPORT_FORMAT, REPORT_VERSION, Report,
};
use arm_task::config::TaskConfig;
use arm_task::limits::{MAX_MASTER_SEEDS, count_in};
use arm_task::pid_baseline::{self, PidBaseline, PidTuningConfig};
use arm_task::reference::SetName;
use arm_task::task::{Evaluation, Task};
use bench_base::ProtocolConfig;
use bench_base::error::BenchError;
use bench_base::rng::GENERATOR;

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
    /// Master seeds: `protocol.seed`, `protocol.seed + 1`, … (the held-out figures pool their runs; at least 1).
    pub master_seeds: usize,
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
            master_seeds: 1,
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
    /// Each configuration's runs under the first master seed, in the order of [`Report::learners`].
    pub outcomes: Vec<ProtocolOutcome>,
    /// The task (for the reference trace).
    pub task: Task,
}

/// The master seeds `first`, `first + 1`, … (`count` of them).
fn seed_list(first: u64, count: usize) -> Result<Vec<u64>, BenchError> {
    if first.checked_add(count as u64).is_none() {
        return Err(BenchError::config(
            "--seed",
            first,
            format!(
                "at most {} with {count} master seeds",
                u64::MAX - count as u64
            ),
        ));
    }
    Ok((0..count as u64).map(|j| first + j).collect())
}

/// The name a configuration's runs under master seed `seed` are stored and shown under: the name itself under the first seed,
/// `<name>.seed<seed>` under the others (so their run files do not collide).
pub fn store_name(name: &str, seed: u64, first: u64) -> String {
    if seed == first {
        name.to_string()
    } else {
        format!("{name}.seed{seed}")
    }
}

/// Every configuration's runs under every master seed, in one parallel pool and one queue ([`run_protocols`]),
/// the dearer configuration's runs first ([`run_cost`]); the outcomes learner-major.
fn run_all(
    spec: &ReproduceSpec,
    task: &Task,
    master_seeds: &[u64],
    options: RunOptions,
    observer: &dyn Observer,
) -> Vec<ProtocolOutcome> {
    let jobs: Vec<(String, &LearnerConfig, ProtocolConfig)> = spec
        .learners
        .iter()
        .flat_map(|(name, learner)| {
            master_seeds.iter().map(move |&m| {
                let protocol = ProtocolConfig {
                    seed: m,
                    ..spec.protocol.clone()
                };
                (store_name(name, m, spec.protocol.seed), learner, protocol)
            })
        })
        .collect();
    let configurations: Vec<Configuration<'_, LearnerConfig>> = jobs
        .iter()
        .map(|(name, learner, protocol)| Configuration {
            name,
            agent: *learner,
            protocol,
            cost: run_cost(learner, protocol),
        })
        .collect();
    run_protocols(task, &configurations, options, observer)
}

/// The expected cost of one run of `learner` under `protocol`, only to start the dearer runs first (it changes no
/// result): its iterations, times 1.5 under the paper's winner rule ([`WinnerRule::Dispersion`]), which draws
/// equation 1 for every competing rule of an action where the others draw among a few tied rules or not at all.
/// `LearnerConfig::paper()`'s run costs about 1.45 × `recommended()`'s on the paper's task
/// (`docs/performance.md`).
fn run_cost(learner: &LearnerConfig, protocol: &ProtocolConfig) -> f64 {
    let per_iteration = match learner.selection.winner {
        WinnerRule::Dispersion => 1.5,
        _ => 1.0,
    };
    protocol.iterations as f64 * per_iteration
}

/// The protocol as the report records it.
fn protocol_summary(spec: &ReproduceSpec, task: &Task) -> ProtocolSummary {
    let ts = spec.task.control_period;
    ProtocolSummary {
        quick: spec.quick,
        runs: spec.protocol.runs,
        iterations: spec.protocol.iterations,
        checkpoint_every: spec.protocol.checkpoint_every,
        reward_window: spec.protocol.reward_window,
        acceptable_factor: spec.protocol.acceptable_factor,
        eval_steps: task.reference().steps(ts),
        eval_duration: task.reference().duration(),
    }
}

/// The figures of one learner's runs under every master seed on `set`.
fn set_report(
    task: &Task,
    set: SetName,
    pid_mse: &[f64],
    per_seed: &[(u64, ProtocolOutcome)],
    bootstrap: &eval_stats::Bootstrap,
) -> Result<SetReport, BenchError> {
    let runs = per_seed
        .iter()
        .flat_map(|(m, o)| o.runs.iter().map(move |r| (*m, &r.summary)));
    let failed = per_seed.iter().map(|(_, o)| o.failed.len()).sum();
    held_out::set_report(
        set,
        task.config(),
        pid_mse.to_vec(),
        runs,
        failed,
        bootstrap,
    )
}

/// Each learner's report (Figure 2 figures from the first master seed, held-out figures from all) and its first seed's outcome.
///
/// `all` holds the outcomes learner-major, one per master seed. The learners are summarized in parallel (each
/// learner's statistics depend only on its own runs and the bootstrap's seed).
fn summarize_learners(
    spec: &ReproduceSpec,
    task: &Task,
    pid_mse: f64,
    pid_sets: &[(SetName, Vec<f64>)],
    master_seeds: &[u64],
    all: Vec<ProtocolOutcome>,
    b: &eval_stats::Bootstrap,
) -> Result<(Vec<LearnerReport>, Vec<ProtocolOutcome>), BenchError> {
    if master_seeds.is_empty() {
        return Err(BenchError::config("--seeds", 0, "at least 1"));
    }
    let mut all = all.into_iter();
    let per_learner: Vec<Vec<(u64, ProtocolOutcome)>> = spec
        .learners
        .iter()
        .map(|_| {
            master_seeds
                .iter()
                .copied()
                .zip(all.by_ref().take(master_seeds.len()))
                .collect()
        })
        .collect();
    let summarized: Vec<Result<(LearnerReport, ProtocolOutcome), BenchError>> = spec
        .learners
        .par_iter()
        .zip(per_learner)
        .map(|((name, learner), per_seed)| {
            summarize_learner(spec, task, name, learner, pid_mse, pid_sets, per_seed, b)
        })
        .collect();
    let mut outcomes = Vec::with_capacity(spec.learners.len());
    let mut learners = Vec::with_capacity(spec.learners.len());
    for s in summarized {
        let (report, first) = s?;
        learners.push(report);
        outcomes.push(first);
    }
    Ok((learners, outcomes))
}

/// One learner's report and its first master seed's outcome, from its outcomes under every master seed
/// (`per_seed`, in the order of the master seeds, at least one).
#[allow(clippy::too_many_arguments)]
fn summarize_learner(
    spec: &ReproduceSpec,
    task: &Task,
    name: &str,
    learner: &LearnerConfig,
    pid_mse: f64,
    pid_sets: &[(SetName, Vec<f64>)],
    mut per_seed: Vec<(u64, ProtocolOutcome)>,
    b: &eval_stats::Bootstrap,
) -> Result<(LearnerReport, ProtocolOutcome), BenchError> {
    let sets = pid_sets
        .iter()
        .map(|(set, pid_set_mse)| set_report(task, *set, pid_set_mse, &per_seed, b))
        .collect::<Result<_, _>>()?;
    let bands = checkpoint_bands(
        per_seed
            .iter()
            .flat_map(|(_, o)| o.runs.iter().map(|r| &r.summary)),
        pid_mse,
        b,
    )?;
    // The Figure 2 figures come from the first master seed.
    if per_seed.is_empty() {
        return Err(BenchError::config("--seeds", 0, "at least 1"));
    }
    let (_, first) = per_seed.swap_remove(0);
    let mut report = LearnerReport::summarize(
        name,
        learner.clone(),
        first.runs.iter().map(|r| r.summary.clone()).collect(),
        first.failed.clone(),
        pid_mse,
        spec.protocol.acceptable_factor,
    );
    report.sets = sets;
    report.checkpoint_bands = bands;
    Ok((report, first))
}

/// Runs the whole reproduction in the current rayon pool.
///
/// # Errors
/// [`BenchError::Config`] for an invalid specification, [`BenchError::Controller`] if the PID cannot be tuned,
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
    count_in(
        "--seeds",
        spec.master_seeds as u64,
        1,
        MAX_MASTER_SEEDS as u64,
    )?;
    let task = Task::new(spec.task.clone())?;
    for (name, l) in &spec.learners {
        arm_task::config::validate_learner(name, l)?;
    }
    let pid = pid_baseline::tune(&task, &spec.pid_tuning)?;
    let pid_evaluation = pid_baseline::evaluate(&task, pid.gains)?;
    let pid_report = pid.report(&pid_evaluation);
    let pid_sets = [SetName::Test, SetName::Tuning]
        .map(|set| pid_baseline::evaluate_set(&task, pid.gains, set).map(|mse| (set, mse)));
    let master_seeds = seed_list(spec.protocol.seed, spec.master_seeds)?;
    let all = run_all(spec, &task, &master_seeds, options, observer);
    let bootstrap = BootstrapRecord::new(spec.protocol.seed);
    let b = bootstrap.bootstrap()?;
    let pid_sets = pid_sets.into_iter().collect::<Result<Vec<_>, _>>()?;
    let (learners, outcomes) = summarize_learners(
        spec,
        &task,
        pid_report.mse,
        &pid_sets,
        &master_seeds,
        all,
        &b,
    )?;
    let report = Report {
        format: REPORT_FORMAT.into(),
        version: REPORT_VERSION,
        seed: spec.protocol.seed,
        master_seeds,
        bootstrap,
        generator: GENERATOR.into(),
        wall_seconds: started.elapsed().as_secs_f64(),
        protocol: protocol_summary(spec, &task),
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
