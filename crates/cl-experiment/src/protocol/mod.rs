//! The protocol: independent training runs of one learner configuration, evaluated at checkpoints, in parallel.
//!
//! Each run is one endless episode: the arm starts at rest on the reference's start angle with the integral at 0,
//! the training reference is an endless random stream, and the arm is never reset (wrapping the position error makes full turns harmless).
//! Every `checkpoint_every` iterations, and after the last, the greedy policy is evaluated on the fixed reference from a fresh start;
//! the evaluation leaves the training episode untouched.
//!
//! Runs execute in parallel with `rayon`; each run's randomness comes only from its own seeds ([`run_seeds`]),
//! and results are collected in run order, so the outcome does not depend on the number of threads.

mod observe;
mod run;

pub use observe::{
    ArmPlant, CheckpointInterval, Events, Observer, RunOptions, RunPlants, RunResult, RunStore,
    Saved, Silent, TaskArm,
};
use run::{resume_on, run_from};
pub use run::{resume_run, train_run};

use cl_core::LearnerConfig;
use rayon::prelude::*;

use crate::checkpoint::{Expected, RunState};
use crate::report::{FailedRun, RunSummary};
use arm_task::config::ProtocolConfig;
use arm_task::reference::SetName;
use arm_task::task::Task;
use bench_base::error::{BenchError, chain};
use bench_base::rng::{RunSeeds, run_seeds};

/// The outcome of one configuration's protocol.
#[derive(Clone, Debug)]
pub struct ProtocolOutcome {
    /// The finished runs, in run order.
    pub runs: Vec<RunResult>,
    /// The failed runs, in run order.
    pub failed: Vec<FailedRun>,
    /// The runs stopped by [`RunOptions::stop_after`] (their checkpoints are saved), in run order.
    pub stopped: Vec<usize>,
}

/// Runs `protocol.runs` independent training runs of `learner` on `task`, in parallel, in the current rayon pool.
///
/// A run that diverges stops with a [`FailedRun`] naming the iteration and the state; the other runs go on.
pub fn run_protocol(
    task: &Task,
    name: &str,
    learner: &LearnerConfig,
    protocol: &ProtocolConfig,
    options: RunOptions,
    observer: &dyn Observer,
) -> ProtocolOutcome {
    run_protocol_on(task, name, learner, protocol, options, observer, &TaskArm)
}

/// As [`run_protocol`], each run training on the arm `plants` chooses for it.
pub fn run_protocol_on(
    task: &Task,
    name: &str,
    learner: &LearnerConfig,
    protocol: &ProtocolConfig,
    options: RunOptions,
    observer: &dyn Observer,
    plants: &dyn RunPlants,
) -> ProtocolOutcome {
    let runs = Runs {
        task,
        name,
        learner,
        protocol,
        options,
        observer,
        plants,
    };
    let results: Vec<Result<RunResult, Option<FailedRun>>> = (0..protocol.runs)
        .into_par_iter()
        .map(|k| runs.run(k))
        .collect();
    let mut outcome = ProtocolOutcome {
        runs: Vec::new(),
        failed: Vec::new(),
        stopped: Vec::new(),
    };
    for (k, r) in results.into_iter().enumerate() {
        match r {
            Ok(run) => outcome.runs.push(run),
            Err(Some(f)) => outcome.failed.push(f),
            Err(None) => outcome.stopped.push(k),
        }
    }
    outcome
}

/// The runs of one configuration's protocol: what each run needs.
struct Runs<'a> {
    task: &'a Task,
    name: &'a str,
    learner: &'a LearnerConfig,
    protocol: &'a ProtocolConfig,
    options: RunOptions,
    observer: &'a dyn Observer,
    plants: &'a dyn RunPlants,
}

impl Runs<'_> {
    /// Run `k`: kept, continued or trained from the start, stored, and reported to the observer;
    /// `Err(None)` when stopped by [`RunOptions::stop_after`].
    fn run(&self, k: usize) -> Result<RunResult, Option<FailedRun>> {
        let Runs {
            task,
            name,
            learner,
            protocol,
            options,
            observer,
            plants,
        } = *self;
        let seeds = run_seeds(protocol.seed, k);
        observer.started(name, k, protocol.iterations);
        let fail = |e: BenchError| {
            if matches!(e, BenchError::Stopped { .. }) {
                return None;
            }
            let failure = FailedRun {
                run: k,
                seed: seeds.seed,
                error: chain(&e),
            };
            observer.failed(name, &failure);
            observer.save_failure(name, &failure);
            Some(failure)
        };
        let saved = if options.resume {
            observer.saved(name, k).map_err(fail)?
        } else {
            None
        };
        let run = Expected {
            task,
            config: name,
            learner,
            protocol,
            run: k,
        };
        let result = match saved {
            // A result kept without the rule set, the set evaluations or the learner configuration it must have is a
            // run to do again.
            Some(Saved::Finished(r))
                if !(options.keep_rules && r.rules_json.is_none())
                    && has_set_evaluations(task, &r.summary)
                    && r.learner.is_some() =>
            {
                let kept = check_kept(*r, &run, seeds).map_err(fail)?;
                observer.kept(name, &kept);
                return Ok(kept);
            }
            Some(Saved::Checkpoint { path, text }) => RunState::parse(&text, &path, &run)
                .and_then(|state| resume_on(task, learner, state, options, observer, plants)),
            Some(Saved::Finished(_)) | None => {
                run_from(&run, seeds, options, observer, None, plants)
            }
        };
        let result = result.map_err(fail)?;
        if let Err(e) = observer.save_result(name, &result) {
            let failure = FailedRun {
                run: k,
                seed: seeds.seed,
                error: format!("saving the result: {}", chain(&e)),
            };
            observer.failed(name, &failure);
            observer.save_failure(name, &failure);
            return Err(Some(failure));
        }
        observer.finished(name, &result);
        Ok(result)
    }
}

/// Whether `summary` holds one final MSE per reference of the task's tuning and test sets.
fn has_set_evaluations(task: &Task, summary: &RunSummary) -> bool {
    summary.tuning_mse.len() == task.set(SetName::Tuning).len()
        && summary.test_mse.len() == task.set(SetName::Test).len()
}

/// Checks that a result kept from an earlier invocation is run `run.run` of this protocol, finished, trained with this
/// learner configuration, and that its rule set, when kept, is whole (its checksum), of this task's problem and of this
/// learner configuration.
fn check_kept(r: RunResult, run: &Expected<'_>, seeds: RunSeeds) -> Result<RunResult, BenchError> {
    let (name, k) = (run.config, run.run);
    let s = &r.summary;
    let last = s.checkpoints.last().map(|c| c.iteration);
    if s.run != k || s.seeds != seeds || last != Some(run.protocol.iterations) {
        return Err(BenchError::invalid(
            format!("{name}-{k}.json"),
            format!(
                "the kept result of {name} run {k} belongs to another protocol (run {}, seed {}, last evaluation at {:?}); remove it or run without --resume",
                s.run, s.seed, last
            ),
        ));
    }
    if r.learner.as_ref() != Some(run.learner) {
        return Err(BenchError::invalid(
            format!("{name}-{k}.json"),
            format!(
                "the kept result of {name} run {k} was trained with another learner configuration than this invocation's; remove it or run without --resume"
            ),
        ));
    }
    if let Some(rules) = &r.rules_json {
        let path = format!("{name}-{k}.rules.json");
        let learner = cl_core::Learner::from_json(rules).map_err(|e| {
            BenchError::format(
                &path,
                "the kept rule set is not a whole rule file (remove it to run the run again)",
                e,
            )
        })?;
        if learner.problem() != run.task.problem() || learner.config() != run.learner {
            return Err(BenchError::invalid(
                path,
                format!(
                    "the kept rule set of {name} run {k} was learned with another {} than this invocation's; remove it or run without --resume",
                    if learner.problem() != run.task.problem() {
                        "problem"
                    } else {
                        "learner configuration"
                    }
                ),
            ));
        }
    }
    Ok(r)
}
