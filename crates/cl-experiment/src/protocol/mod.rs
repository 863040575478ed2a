//! The protocol: independent training runs of one agent configuration on one task, evaluated at checkpoints, in
//! parallel.
//!
//! Each run is the one training loop ([`learning_task::Run`]) of the agent the configuration makes ([`AgentSpec`])
//! on a [`ProtocolTask`]; the protocol adds its segments around the loop: every `checkpoint_every` iterations, and
//! after the last, the greedy policy is evaluated on the task's fixed case (after the last also on the tuning and
//! test sets), the rewards are averaged in windows, and the run's state is saved when asked, in
//! [`crate::run_file`]'s format inside the checkpoint ([`crate::checkpoint`]). The evaluations leave the training
//! episode untouched. What a run's summary reports of the agent (CL: its rule census) and the agent's kept file (CL:
//! its rule file) are the agent's ([`ProtocolAgent`]). For the reproduction, the task is the arm's (one endless
//! episode on an endless random reference) and the agent CL (a `LearnerConfig` is its [`AgentSpec`]).
//!
//! Runs execute in parallel with `rayon`; each run's randomness comes only from its own seeds ([`run_seeds`]),
//! and results are collected in run order, so the outcome does not depend on the number of threads.

mod agent;
mod observe;
mod run;

pub use agent::{
    AgentFactory, AgentSpec, PeriodFn, ProtocolAgent, ProtocolTask, RunPeriods, Scored, TaskPeriods,
};
pub use observe::{
    CheckpointInterval, Events, Observer, RunOptions, RunResult, RunStore, Saved, Silent,
};
use run::run_from;
pub use run::{resume_run, train_run};

use learning_task::{LearningTask, SetName, TaskAgent};
use rayon::prelude::*;

use crate::checkpoint::{Expected, RunStateOf};
use crate::report::{FailedRun, RunSummary};
pub use bench_base::ProtocolConfig;
use bench_base::error::{BenchError, chain};
use bench_base::rng::{RunSeeds, run_seeds};

/// The result of a run of `S`'s agent on `T`.
pub type ResultOf<T, S> = RunResult<
    <T as LearningTask>::Evaluation,
    <<S as AgentSpec<T>>::Agent as ProtocolAgent<T>>::Census,
    <S as AgentSpec<T>>::Config,
>;

/// The outcome of one configuration's protocol; `R` is a run's result (CL's on the arm by default).
#[derive(Clone, Debug)]
pub struct ProtocolOutcome<R = RunResult> {
    /// The finished runs, in run order.
    pub runs: Vec<R>,
    /// The failed runs, in run order.
    pub failed: Vec<FailedRun>,
    /// The runs stopped by [`RunOptions::stop_after`] (their checkpoints are saved), in run order.
    pub stopped: Vec<usize>,
}

/// Runs `protocol.runs` independent training runs of the agent `agent` configures (CL: a `LearnerConfig`) on
/// `task`, in parallel, in the current rayon pool.
///
/// A run that diverges stops with a [`FailedRun`] naming the iteration and the state; the other runs go on.
pub fn run_protocol<T, S>(
    task: &T,
    name: &str,
    agent: &S,
    protocol: &ProtocolConfig,
    options: RunOptions,
    observer: &dyn Observer<ResultOf<T, S>>,
) -> ProtocolOutcome<ResultOf<T, S>>
where
    T: ProtocolTask,
    S: AgentSpec<T>,
    BenchError: From<T::EvalError>,
    T::EvalError: From<<S::Agent as TaskAgent>::PolicyError>,
{
    run_protocol_on(task, name, agent, protocol, options, observer, &TaskPeriods)
}

/// As [`run_protocol`], each run stepping the periods `plants` chooses for it.
pub fn run_protocol_on<T, S>(
    task: &T,
    name: &str,
    agent: &S,
    protocol: &ProtocolConfig,
    options: RunOptions,
    observer: &dyn Observer<ResultOf<T, S>>,
    plants: &dyn RunPeriods<T>,
) -> ProtocolOutcome<ResultOf<T, S>>
where
    T: ProtocolTask,
    S: AgentSpec<T>,
    BenchError: From<T::EvalError>,
    T::EvalError: From<<S::Agent as TaskAgent>::PolicyError>,
{
    let runs = Runs {
        task,
        name,
        agent,
        protocol,
        options,
        observer,
        plants,
    };
    let results: Vec<Result<ResultOf<T, S>, Option<FailedRun>>> = (0..protocol.runs)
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
struct Runs<'a, T: ProtocolTask, S: AgentSpec<T>> {
    task: &'a T,
    name: &'a str,
    agent: &'a S,
    protocol: &'a ProtocolConfig,
    options: RunOptions,
    observer: &'a dyn Observer<ResultOf<T, S>>,
    plants: &'a dyn RunPeriods<T>,
}

impl<T, S> Runs<'_, T, S>
where
    T: ProtocolTask,
    S: AgentSpec<T>,
    BenchError: From<T::EvalError>,
    T::EvalError: From<<S::Agent as TaskAgent>::PolicyError>,
{
    /// Run `k`: kept, continued or trained from the start, stored, and reported to the observer;
    /// `Err(None)` when stopped by [`RunOptions::stop_after`].
    fn run(&self, k: usize) -> Result<ResultOf<T, S>, Option<FailedRun>> {
        let Runs {
            task,
            name,
            agent,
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
            agent,
            protocol,
            run: k,
        };
        let result = match saved {
            // A result kept without the agent's file (CL: the rule set), the set evaluations or the learner configuration it must have is a
            // run to do again.
            Some(Saved::Finished(r))
                if !(options.keep_rules && agent.keeps_file() && r.rules_json.is_none())
                    && has_set_evaluations(task, &r.summary)
                    && r.learner.is_some() =>
            {
                let kept = check_kept(*r, &run, seeds).map_err(fail)?;
                observer.kept(name, &kept);
                return Ok(kept);
            }
            Some(Saved::Checkpoint { path, text }) => RunStateOf::<T, S>::parse(&text, &path, &run)
                .and_then(|state| state.restore(&path, &run))
                .and_then(|restored| {
                    run_from(&run, seeds, options, observer, Some(restored), plants)
                }),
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

/// Whether `summary` holds one final score per case of the task's tuning and test sets.
fn has_set_evaluations<T: LearningTask, C>(task: &T, summary: &RunSummary<C>) -> bool {
    summary.scores.curve.len() == 1
        && summary.scores.tuning.len() == task.cases(SetName::Tuning)
        && summary.scores.test().len() == task.cases(SetName::Test)
}

/// Checks that a result kept from an earlier invocation is run `run.run` of this protocol, finished, trained with this
/// agent configuration, and that the agent's file, when kept, is whole and of this task and configuration
/// ([`AgentSpec::check_kept_file`]).
fn check_kept<T, S>(
    r: ResultOf<T, S>,
    run: &Expected<'_, T, S>,
    seeds: RunSeeds,
) -> Result<ResultOf<T, S>, BenchError>
where
    T: ProtocolTask,
    S: AgentSpec<T>,
{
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
    if r.learner.as_ref() != Some(run.agent.config()) {
        return Err(BenchError::invalid(
            format!("{name}-{k}.json"),
            format!(
                "the kept result of {name} run {k} was trained with another learner configuration than this invocation's; remove it or run without --resume"
            ),
        ));
    }
    if let Some(rules) = &r.rules_json {
        let path = std::path::PathBuf::from(format!("{name}-{k}.rules.json"));
        run.agent
            .check_kept_file(run.task, &path, rules, &format!("{name} run {k}"))?;
    }
    Ok(r)
}
