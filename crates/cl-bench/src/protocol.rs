//! The protocol: independent training runs of one learner configuration, evaluated at checkpoints, in parallel.
//!
//! Each run is one endless episode: the arm starts at rest on the reference's start angle with the integral at 0,
//! the training reference is an endless random stream, and the arm is never reset (wrapping the position error makes full turns harmless).
//! Every `checkpoint_every` iterations, and after the last, the greedy policy is evaluated on the fixed reference from a fresh start;
//! the evaluation leaves the training episode untouched.
//!
//! Runs execute in parallel with `rayon`; each run's randomness comes only from its own seeds ([`run_seeds`]),
//! and results are collected in run order, so the outcome does not depend on the number of threads.

use std::path::PathBuf;
use std::time::Instant;

use cl_core::{Learner, LearnerConfig};
use plant_dcmotor::ArmState;
use rand::SeedableRng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::checkpoint::{CHECKPOINT_FORMAT, CHECKPOINT_VERSION, Expected, RunState};
use crate::config::ProtocolConfig;
use crate::error::BenchError;
use crate::observe::reward;
use crate::reference::ReferenceStream;
use crate::report::{Checkpoint, FailedRun, RunSummary};
use crate::rng::{BenchRng, RunSeeds, run_seeds};
use crate::task::{Evaluation, Task};

/// Receives progress and results while runs execute (from several threads at once).
pub trait Observer: Sync {
    /// A run started.
    fn started(&self, _config: &str, _run: usize, _iterations: u64) {}
    /// A run has done `done` iterations (called every few hundred iterations).
    fn progress(&self, _config: &str, _run: usize, _done: u64) {}
    /// A run evaluated a checkpoint.
    fn checkpoint(&self, _config: &str, _run: usize, _checkpoint: &Checkpoint) {}
    /// A run finished; its result can be saved at once.
    ///
    /// # Errors
    /// An error stops nothing but is reported with the run.
    fn finished(&self, _config: &str, _result: &RunResult) -> Result<(), BenchError> {
        Ok(())
    }
    /// A run failed.
    fn failed(&self, _config: &str, _failure: &FailedRun) {}
    /// A run saved its state ([`RunOptions::checkpoint_every`], [`RunOptions::stop_after`]); the observer stores it.
    ///
    /// # Errors
    /// An error (the checkpoint could not be written) fails the run.
    fn save_state(&self, _state: &RunState) -> Result<(), BenchError> {
        Ok(())
    }
    /// What an earlier invocation kept of run `run` of `config`: asked only when [`RunOptions::resume`] is set.
    ///
    /// # Errors
    /// An error (a kept file cannot be read) fails the run.
    fn saved(&self, _config: &str, _run: usize) -> Result<Option<Saved>, BenchError> {
        Ok(None)
    }
    /// A run finished by an earlier invocation was kept instead of run again.
    fn kept(&self, _config: &str, _result: &RunResult) {}
}

/// What an earlier invocation kept of a run.
#[derive(Clone, Debug)]
pub enum Saved {
    /// The run finished: its result.
    Finished(Box<RunResult>),
    /// The run had saved a checkpoint: the file and its text (parsed and checked by the protocol).
    Checkpoint {
        /// The checkpoint file.
        path: PathBuf,
        /// Its content.
        text: String,
    },
}

/// An observer that does nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct Silent;
impl Observer for Silent {}

/// The complete result of one run: the summary kept in the report, the final evaluation trace and, if asked, the rule set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// The summary.
    pub summary: RunSummary,
    /// The final evaluation on the reference.
    pub evaluation: Evaluation,
    /// The learned rule set (`cl-core`'s JSON), when the protocol was asked to keep it.
    #[serde(skip)]
    pub rules_json: Option<String>,
}

/// Options of [`run_protocol`] beyond the protocol itself; none of them changes the results.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// Keep each run's rule set as JSON in [`RunResult::rules_json`].
    pub keep_rules: bool,
    /// Save each run's state ([`Observer::save_state`]) every this many iterations; 0: never.
    pub checkpoint_every: u64,
    /// Stop each run after this many iterations (counted from the run's start), saving its state first.
    pub stop_after: Option<u64>,
    /// Keep the runs an earlier invocation finished and continue those it checkpointed ([`Observer::saved`]).
    pub resume: bool,
    /// Fault injection for tests of divergence handling: run `.0` applies a NaN voltage at iteration `.1`.
    pub fault: Option<(usize, u64)>,
}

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
    let results: Vec<Result<RunResult, Option<FailedRun>>> = (0..protocol.runs)
        .into_par_iter()
        .map(|k| {
            let seeds = run_seeds(protocol.seed, k);
            observer.started(name, k, protocol.iterations);
            let fail = |e: BenchError| {
                if matches!(e, BenchError::Stopped { .. }) {
                    return None;
                }
                let failure = FailedRun {
                    run: k,
                    seed: seeds.seed,
                    error: e.to_string(),
                };
                observer.failed(name, &failure);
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
                Some(Saved::Finished(r)) => {
                    let kept = check_kept(*r, name, protocol, k, seeds).map_err(fail)?;
                    observer.kept(name, &kept);
                    return Ok(kept);
                }
                Some(Saved::Checkpoint { path, text }) => RunState::parse(&text, &path, &run)
                    .and_then(|(state, l)| resume_run(task, learner, state, l, options, observer)),
                None => train_run(&run, seeds, options, observer),
            };
            let result = result.map_err(fail)?;
            if let Err(e) = observer.finished(name, &result) {
                let failure = FailedRun {
                    run: k,
                    seed: seeds.seed,
                    error: format!("saving the result: {e}"),
                };
                observer.failed(name, &failure);
            }
            Ok(result)
        })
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

/// Checks that a result kept from an earlier invocation is run `k` of this protocol, finished.
fn check_kept(
    r: RunResult,
    name: &str,
    protocol: &ProtocolConfig,
    k: usize,
    seeds: RunSeeds,
) -> Result<RunResult, BenchError> {
    let s = &r.summary;
    let last = s.checkpoints.last().map(|c| c.iteration);
    if s.run != k || s.seeds != seeds || last != Some(protocol.iterations) {
        return Err(BenchError::Format {
            path: PathBuf::from(format!("{name}-{k}.json")),
            message: format!(
                "the kept result of {name} run {k} belongs to another protocol (run {}, seed {}, last evaluation at {:?}); remove it or run without --resume",
                s.run, s.seed, last
            ),
        });
    }
    Ok(r)
}

/// Evaluates the greedy policy of `learner` on the task's reference.
///
/// # Errors
/// [`BenchError::Learner`] if an observation cannot be discretized; [`BenchError::Simulation`] if the arm diverges.
pub fn evaluate_learner(task: &Task, learner: &Learner) -> Result<Evaluation, BenchError> {
    let mut values = vec![0.0; task.config().detectors.len()];
    let problem = learner.problem();
    task.evaluate(|errors| {
        task.detector_values(errors, &mut values);
        let s = problem
            .situation(&values)
            .map_err(|e| BenchError::Learner(e.to_string()))?;
        Ok(task.voltages()[learner.greedy(&s)])
    })
}

/// One training run (`run`, with `seeds`), from the start, with its evaluations (and its checkpoints if `options` asks).
///
/// # Errors
/// [`BenchError::Diverged`] naming the configuration, the run, the iteration and the state;
/// [`BenchError::Stopped`] when `options.stop_after` is reached (after the checkpoint is saved);
/// the observer's error if a checkpoint cannot be saved.
pub fn train_run(
    run: &Expected<'_>,
    seeds: RunSeeds,
    options: RunOptions,
    observer: &dyn Observer,
) -> Result<RunResult, BenchError> {
    run_from(run, seeds, options, observer, None)
}

/// Continues a run from a checkpoint (see [`RunState::parse`]) to the end of its protocol.
///
/// The result is bit for bit the one the uninterrupted run gives (timing fields aside).
///
/// # Errors
/// As [`train_run`].
pub fn resume_run(
    task: &Task,
    learner_config: &LearnerConfig,
    state: RunState,
    learner: Learner,
    options: RunOptions,
    observer: &dyn Observer,
) -> Result<RunResult, BenchError> {
    let (name, protocol, seeds) = (state.config.clone(), state.protocol.clone(), state.seeds);
    let run = Expected {
        task,
        config: &name,
        learner: learner_config,
        protocol: &protocol,
        run: state.run,
    };
    run_from(&run, seeds, options, observer, Some((state, learner)))
}

fn run_from(
    run: &Expected<'_>,
    seeds: RunSeeds,
    options: RunOptions,
    observer: &dyn Observer,
    start: Option<(RunState, Learner)>,
) -> Result<RunResult, BenchError> {
    let &Expected {
        task,
        config: name,
        learner: learner_config,
        protocol,
        run: k,
    } = run;
    let started = Instant::now();
    let diverged = |iteration: u64, detail: String| BenchError::Diverged {
        config: name.to_string(),
        run: k,
        iteration,
        detail,
    };
    let cfg = task.config();
    let ts = cfg.control_period;
    let training = cfg.training_reference.as_ref().unwrap_or(&cfg.reference);
    let problem = task.problem();
    let mut tracker = task.tracker();
    let mut values = vec![0.0; cfg.detectors.len()];
    let mut last_eval = None;
    let (
        mut learner,
        mut stream,
        mut rng,
        mut state,
        first,
        mut window_sum,
        mut window_n,
        mut reward_curve,
        mut checkpoints,
        wall_before,
    ) = match start {
        None => {
            let checked = learner_config
                .check()
                .map_err(|e| BenchError::Learner(e.to_string()))?;
            let learner = Learner::new(task.problem().clone(), checked);
            let mut stream = ReferenceStream::new(training, seeds.reference_seed);
            let state = ArmState::at_rest(training.start_angle);
            let errors = tracker.observe(stream.at(0.0), state.theta, state.omega);
            task.detector_values(&errors, &mut values);
            (
                learner,
                stream,
                BenchRng::seed_from_u64(seeds.learner_seed),
                state,
                0,
                0.0,
                0u64,
                Vec::with_capacity((protocol.iterations / protocol.reward_window) as usize + 1),
                Vec::new(),
                0.0,
            )
        }
        Some((saved, learner)) => {
            tracker.set_integral(saved.integral);
            values.copy_from_slice(&saved.values);
            (
                learner,
                saved.stream,
                saved.learner_rng,
                saved.arm,
                saved.done,
                saved.window_sum,
                saved.window_n,
                saved.reward_curve,
                saved.checkpoints,
                saved.wall_seconds,
            )
        }
    };
    let mut situation = problem
        .situation(&values)
        .map_err(|e| diverged(first, e.to_string()))?;
    for it in first..protocol.iterations {
        let action = learner.select(&situation, &mut rng);
        let before = state;
        let volt = if options.fault == Some((k, it)) {
            f64::NAN
        } else {
            task.voltages()[action]
        };
        task.advance(&mut state, volt).map_err(|e| {
            diverged(
                it,
                format!(
                    "theta = {} rad, omega = {} rad/s, action {action}: {e}",
                    before.theta, before.omega
                ),
            )
        })?;
        let t = (it + 1) as f64 * ts;
        let errors = tracker.observe(stream.at(t), state.theta, state.omega);
        let r = reward(errors.position);
        task.detector_values(&errors, &mut values);
        let next = problem.situation(&values).map_err(|e| {
            diverged(
                it,
                format!(
                    "theta = {} rad, omega = {} rad/s: {e}",
                    state.theta, state.omega
                ),
            )
        })?;
        learner
            .learn(&situation, action, r, &next, &mut rng)
            .map_err(|e| diverged(it, format!("learning: {e}")))?;
        situation = next;
        window_sum += r;
        window_n += 1;
        if window_n == protocol.reward_window {
            reward_curve.push(window_sum / window_n as f64);
            window_sum = 0.0;
            window_n = 0;
        }
        let done = it + 1;
        if done % protocol.checkpoint_every == 0 || done == protocol.iterations {
            let ev = evaluate_learner(task, &learner)
                .map_err(|e| diverged(done, format!("evaluation: {e}")))?;
            let ck = Checkpoint {
                iteration: done,
                mse: ev.mse,
                rules_total: learner.rules_total(),
            };
            observer.checkpoint(name, k, &ck);
            checkpoints.push(ck);
            last_eval = Some(ev);
        }
        if done % 500 == 0 {
            observer.progress(name, k, done);
        }
        let stop = options.stop_after == Some(done);
        let save = options.checkpoint_every > 0 && done % options.checkpoint_every == 0;
        if done < protocol.iterations && (save || stop) {
            let learner_json = learner
                .to_json()
                .map_err(|e| BenchError::Learner(e.to_string()))?;
            let saved = RunState {
                format: CHECKPOINT_FORMAT.into(),
                version: CHECKPOINT_VERSION,
                config: name.to_string(),
                run: k,
                seeds,
                protocol: protocol.clone(),
                task: cfg.clone(),
                done,
                arm: state,
                integral: tracker.integral(),
                values: values.clone(),
                stream: stream.clone(),
                learner_rng: rng.clone(),
                window_sum,
                window_n,
                reward_curve: reward_curve.clone(),
                checkpoints: checkpoints.clone(),
                wall_seconds: wall_before + started.elapsed().as_secs_f64(),
                learner: serde_json::from_str(&learner_json)
                    .map_err(|e| BenchError::Learner(e.to_string()))?,
            };
            observer.save_state(&saved)?;
            if stop {
                return Err(BenchError::Stopped {
                    config: name.to_string(),
                    run: k,
                    iteration: done,
                });
            }
        }
    }
    // The last iteration is always evaluated: its evaluation is the run's final one.
    let evaluation = match last_eval {
        Some(ev) => ev,
        None => evaluate_learner(task, &learner)
            .map_err(|e| diverged(protocol.iterations, format!("evaluation: {e}")))?,
    };
    let census = learner.census();
    let c = learner.counters();
    let counters = [
        ("steps", c.steps),
        ("selections", c.selections),
        ("explorations", c.explorations),
        ("updates", c.updates),
        ("generation_events", c.generation_events),
        ("rules_generated", c.rules_generated),
        ("generation_refused", c.generation_refused),
        ("generation_capped", c.generation_capped),
        ("elimination_tests", c.elimination_tests),
        ("eliminations", c.eliminations),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    let rules_json = if options.keep_rules {
        Some(
            learner
                .to_json()
                .map_err(|e| BenchError::Learner(e.to_string()))?,
        )
    } else {
        None
    };
    let summary = RunSummary {
        run: k,
        seed: seeds.seed,
        seeds,
        mse: evaluation.mse,
        rules_total: learner.rules_total(),
        rules_by_detectors: census.by_detectors.clone(),
        rules_by_order: census
            .by_order
            .iter()
            .map(|(k, v)| (k.to_string(), *v))
            .collect(),
        counters,
        checkpoints,
        reward_curve,
        wall_seconds: wall_before + started.elapsed().as_secs_f64(),
    };
    Ok(RunResult {
        summary,
        evaluation,
        rules_json,
    })
}
