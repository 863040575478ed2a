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
//! Runs execute in parallel with `rayon`, taken one at a time from one queue by whichever thread is idle (the runs of
//! several configurations from one queue, the dearest configuration's first: [`run_protocols`]); each run's
//! randomness comes only from its own seeds ([`run_seeds`]), and results are collected in run order, so the outcome
//! does not depend on the number of threads or on the order in which runs start.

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

use std::sync::atomic::{AtomicUsize, Ordering};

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
    let configuration = Configuration {
        name,
        agent,
        protocol,
        cost: 1.0,
    };
    let mut outcomes = run_protocols_on(task, &[configuration], options, observer, plants);
    outcomes.pop().unwrap_or(ProtocolOutcome {
        runs: Vec::new(),
        failed: Vec::new(),
        stopped: Vec::new(),
    })
}

/// One configuration of [`run_protocols`]: `protocol.runs` runs of the agent `agent` configures, stored and shown
/// under `name`.
#[derive(Clone, Copy, Debug)]
pub struct Configuration<'a, S> {
    /// The name its runs are stored and shown under.
    pub name: &'a str,
    /// The agent's configuration (CL: a `LearnerConfig`).
    pub agent: &'a S,
    /// Its protocol (its seed and number of runs).
    pub protocol: &'a ProtocolConfig,
    /// The expected cost of one of its runs, in a unit common to the configurations run together: the runs of the
    /// dearer configurations start first, so that the threads run out of work together, each on one of the cheaper
    /// runs. Only the order in which runs start depends on it, never a result.
    pub cost: f64,
}

/// The protocols of several configurations on `task` in one parallel pool (the current rayon pool), as
/// [`run_protocol`] runs each; the outcomes in the order of `configurations`.
///
/// Every run of every configuration is one job of a single queue, in decreasing order of
/// [`Configuration::cost`] (then in the order of `configurations` and of the runs); each thread takes the next job
/// when it is idle. A pool of n threads thus ends within one of the cheapest runs of the others, where one
/// configuration after another, or a split of each configuration's runs between the threads, can leave a thread
/// idle for one of the dearest.
pub fn run_protocols<T, S>(
    task: &T,
    configurations: &[Configuration<'_, S>],
    options: RunOptions,
    observer: &dyn Observer<ResultOf<T, S>>,
) -> Vec<ProtocolOutcome<ResultOf<T, S>>>
where
    T: ProtocolTask,
    S: AgentSpec<T>,
    BenchError: From<T::EvalError>,
    T::EvalError: From<<S::Agent as TaskAgent>::PolicyError>,
{
    run_protocols_on(task, configurations, options, observer, &TaskPeriods)
}

/// [`run_protocols`], each run stepping the periods `plants` chooses for it.
fn run_protocols_on<T, S>(
    task: &T,
    configurations: &[Configuration<'_, S>],
    options: RunOptions,
    observer: &dyn Observer<ResultOf<T, S>>,
    plants: &dyn RunPeriods<T>,
) -> Vec<ProtocolOutcome<ResultOf<T, S>>>
where
    T: ProtocolTask,
    S: AgentSpec<T>,
    BenchError: From<T::EvalError>,
    T::EvalError: From<<S::Agent as TaskAgent>::PolicyError>,
{
    let runs: Vec<Runs<'_, T, S>> = configurations
        .iter()
        .map(|c| Runs {
            task,
            name: c.name,
            agent: c.agent,
            protocol: c.protocol,
            options,
            observer,
            plants,
        })
        .collect();
    let mut jobs: Vec<(usize, usize)> = configurations
        .iter()
        .enumerate()
        .flat_map(|(c, config)| (0..config.protocol.runs).map(move |k| (c, k)))
        .collect();
    // Stable: equal costs keep the configurations' order and the runs' order.
    jobs.sort_by(|a, b| {
        configurations[b.0]
            .cost
            .total_cmp(&configurations[a.0].cost)
    });
    let results = queued(jobs.len(), |j| {
        let (c, k) = jobs[j];
        runs[c].run(k)
    });
    let mut outcomes: Vec<ProtocolOutcome<ResultOf<T, S>>> = configurations
        .iter()
        .map(|_| ProtocolOutcome {
            runs: Vec::new(),
            failed: Vec::new(),
            stopped: Vec::new(),
        })
        .collect();
    let mut by_run: Vec<_> = jobs.into_iter().zip(results).collect();
    by_run.sort_by_key(|&((c, k), _)| (c, k));
    for ((c, k), r) in by_run {
        let outcome = &mut outcomes[c];
        match r {
            Ok(run) => outcome.runs.push(run),
            Err(Some(f)) => outcome.failed.push(f),
            Err(None) => outcome.stopped.push(k),
        }
    }
    outcomes
}

/// `job(0)`, …, `job(n − 1)` in the current rayon pool, started in that order from one queue: each of at most as
/// many workers as the pool has threads takes the next index whenever it is idle. The results by index.
fn queued<R: Send>(n: usize, job: impl Fn(usize) -> R + Sync) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let workers = rayon::current_num_threads().clamp(1, n.max(1));
    let mut done: Vec<(usize, R)> = (0..workers)
        .into_par_iter()
        .with_max_len(1)
        .flat_map_iter(|_| {
            std::iter::from_fn(|| {
                let j = next.fetch_add(1, Ordering::Relaxed);
                (j < n).then(|| (j, job(j)))
            })
            .collect::<Vec<_>>()
        })
        .collect();
    done.sort_by_key(|&(j, _)| j);
    done.into_iter().map(|(_, r)| r).collect()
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
