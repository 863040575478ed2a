//! One training run of a learner of the comparison, evaluated on the test references at its checkpoints.
//!
//! Every learner trains through the one training loop ([`Run`]): CL as its [`ClAgent`], the baselines as agents of
//! detector values ([`Values`]); run `k` of every learner has the same seeds ([`run_seeds`]), so the same training
//! stream. [`drive`] trains and evaluates any agent on any task.

use std::time::Instant;

use cl_core::{Learner, LearnerConfig};
use learning_task::{Case, LearningTask, Run, SetName, TaskAgent};
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

use arm_task::control::ClAgent;
use arm_task::task::{Evaluation, Task};
use bench_base::error::BenchError;
use bench_base::rng::{BenchRng, RunSeeds, run_seeds};
use cl_experiment::agents::{AgentMemory, Values, iterate};
use cl_experiment::baseline_agents::{QAgent, SarsaAgent, Shared};

use super::method::{LearnerMethod, Learning};
use super::saved::{Continue, RunSaving, drive_resumable};
use cl_results::report::RunScores;

/// What one finished run of a learner gives the comparison.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearnerRun<E = Evaluation> {
    /// The run's index.
    pub run: usize,
    /// Its scores.
    pub scores: RunScores,
    /// Its final evaluation on the first reference of the scored set (for the figure of one reference).
    pub figure: E,
    /// CPU seconds the run took on its thread (training and evaluations; see [`thread_cpu_seconds`]).
    pub seconds: f64,
}

impl<E> LearnerRun<E> {
    /// Its final score on each reference of the scored set (the last checkpoint's).
    pub fn test_mse(&self) -> &[f64] {
        self.scores.test()
    }
}

/// The CPU time the calling thread has run, s: the first field of `/proc/thread-self/schedstat` (Linux);
/// `None` where it cannot be read.
pub fn thread_cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns as f64 * 1e-9)
}

/// The CPU time of the whole process, s: user and system time of `/proc/self/stat` in clock ticks of 1/100 s
/// (Linux's fixed `USER_HZ`); `None` where it cannot be read.
pub fn process_cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/self/stat").ok()?;
    let after_name = &text[text.rfind(')')? + 1..];
    let mut fields = after_name.split_whitespace().skip(11);
    let user: u64 = fields.next()?.parse().ok()?;
    let system: u64 = fields.next()?.parse().ok()?;
    Some((user + system) as f64 / 100.0)
}

/// A CPU-time clock: the CPU seconds its reader gives (the process's or the thread's), or the wall clock where
/// they cannot be read.
pub(super) struct CpuClock {
    read: fn() -> Option<f64>,
    cpu: Option<f64>,
    wall: Instant,
}

impl CpuClock {
    /// Starts a clock of the process's CPU time (a step that may use every thread).
    pub(super) fn process() -> Self {
        Self::start_with(process_cpu_seconds)
    }

    /// Starts a clock of this thread's CPU time (one run).
    pub(super) fn thread() -> Self {
        Self::start_with(thread_cpu_seconds)
    }

    fn start_with(read: fn() -> Option<f64>) -> Self {
        Self {
            read,
            cpu: read(),
            wall: Instant::now(),
        }
    }

    /// Seconds since the clock started: CPU time if it could be read at both ends, else wall time.
    pub(super) fn seconds(&self) -> f64 {
        match (self.cpu, (self.read)()) {
            (Some(a), Some(b)) => b - a,
            _ => self.wall.elapsed().as_secs_f64(),
        }
    }
}

/// The iterations at which a run of `iterations` is evaluated: `points` evenly spaced, the last at `iterations`.
pub fn checkpoints(iterations: u64, points: u64) -> Vec<u64> {
    let points = points.clamp(1, iterations.max(1));
    (1..=points).map(|k| iterations * k / points).collect()
}

/// Run `k` of `method` under master seed `master`, trained to the last of `at` (increasing) and evaluated on
/// every reference of `set` at each of `at`, then on the tuning references.
///
/// The comparison scores the test set; the choice of parameters scores the tuning set, and then no test
/// reference is ever evaluated.
///
/// # Errors
/// The run's error: divergence, or a learner's error.
pub fn train(
    task: &Task,
    method: &LearnerMethod,
    cl: &LearnerConfig,
    run: (u64, usize),
    at: &[u64],
    set: SetName,
) -> Result<LearnerRun, BenchError> {
    train_saved(task, method, cl, run, at, set, None)
}

/// [`train`], saving the run at each checkpoint but the last into `saving`'s file and resuming from it when it
/// holds the run.
///
/// # Errors
/// As [`train`]; [`BenchError::Stopped`] once the run has saved a checkpoint at or after `saving`'s stop;
/// [`BenchError::Format`] naming a saved file that is corrupt or of another run.
pub(super) fn train_saved(
    task: &Task,
    method: &LearnerMethod,
    cl: &LearnerConfig,
    (master, k): (u64, usize),
    at: &[u64],
    set: SetName,
    saving: Option<&RunSaving>,
) -> Result<LearnerRun, BenchError> {
    let clock = CpuClock::thread();
    let seeds = run_seeds(master, k);
    let shared = Shared::of(cl);
    let label = (method.name.as_str(), k);
    let go = (label, at, set, saving, &clock);
    let mut run = match &method.learning {
        Learning::Cl(config) => drive_resumable(task, || cl_agent(task, config, seeds), seeds, go),
        Learning::ClOnTask(config, own) => {
            check_own_task(task, method)?;
            let own = Task::new((**own).clone())?;
            drive_resumable(&own, || cl_agent(&own, config, seeds), seeds, go)
        }
        Learning::ClResidual(config, spec) => {
            let own = super::residual::own_task(task, method, spec)?;
            drive_resumable(&own, || cl_agent(&own, config, seeds), seeds, go)
        }
        Learning::Q(tuning) => {
            let make = || {
                let config = QAgent::config(shared, *tuning);
                Ok(Values(QAgent::new(
                    task.config(),
                    config,
                    seeds.learner_seed,
                )?))
            };
            drive_resumable(task, make, seeds, go)
        }
        Learning::Sarsa(tuning) => {
            let make = || {
                let (config, inputs) = SarsaAgent::config(task.config(), shared, *tuning)?;
                let actions = task.voltages().len();
                let agent = SarsaAgent::new(config, inputs, actions, seeds.learner_seed)?;
                Ok(Values(agent))
            };
            drive_resumable(task, make, seeds, go)
        }
    }?;
    run.run = k;
    Ok(run)
}

/// The CL agent of `config` on `task`, its generator seeded from the run's learner seed.
///
/// # Errors
/// [`BenchError::LearnerConfig`] if `cl-core` rejects the configuration.
pub fn cl_agent<T: LearningTask + ?Sized>(
    task: &T,
    config: &LearnerConfig,
    seeds: RunSeeds,
) -> Result<ClAgent, BenchError> {
    let learner = Learner::new(task.problem().clone(), config.check()?);
    Ok(ClAgent::new(
        learner,
        BenchRng::seed_from_u64(seeds.learner_seed),
    ))
}

/// Refuses a learner on its own task whose references are not `task`'s: its ratios would divide by the PID's
/// MSE on other references.
///
/// # Errors
/// [`BenchError::Config`] naming `<method>.task.reference_sets`.
pub fn check_own_task(task: &Task, method: &LearnerMethod) -> Result<(), BenchError> {
    if let Learning::ClOnTask(_, own) = &method.learning
        && (own.reference != task.config().reference
            || own.reference_sets != task.config().reference_sets)
    {
        return Err(BenchError::config(
            format!("{}.task.reference_sets", method.name),
            "other references",
            "the comparison's references",
        ));
    }
    Ok(())
}

/// Trains `run` (run `label.1` of `label.0`) to the last of `at`, evaluating every case of `set` at each.
///
/// The last checkpoint's evaluations include the tuning cases (when `set` is the test set), and its evaluation
/// of the set's first case is the figure's: the agent is the same for all of them.
///
/// # Errors
/// The run's error ([`iterate`]) or an evaluation's.
pub fn drive<T, A>(
    run: Run<'_, T, A>,
    label: (&str, usize),
    at: &[u64],
    set: SetName,
) -> Result<LearnerRun<T::Evaluation>, BenchError>
where
    T: LearningTask,
    T::Evaluation: Default,
    A: TaskAgent + AgentMemory,
    BenchError: From<A::Error> + From<T::EvalError>,
    T::EvalError: From<A::PolicyError>,
{
    drive_from(run, Vec::new(), label, at, set, |_, _| Ok(Continue::Yes))
}

/// [`drive`] from a run that has reached the first `curve.len()` checkpoints of `at` with that `curve`, calling
/// `checkpoint` with the run and the curve after each checkpoint but the last; it stops the run
/// ([`BenchError::Stopped`]) when that answers [`Continue::No`].
///
/// # Errors
/// As [`drive`]; [`BenchError::Stopped`]; `checkpoint`'s errors.
pub(super) fn drive_from<T, A>(
    mut run: Run<'_, T, A>,
    mut curve: Vec<Vec<f64>>,
    label: (&str, usize),
    at: &[u64],
    set: SetName,
    mut checkpoint: impl FnMut(&Run<'_, T, A>, &[Vec<f64>]) -> Result<Continue, BenchError>,
) -> Result<LearnerRun<T::Evaluation>, BenchError>
where
    T: LearningTask,
    T::Evaluation: Default,
    A: TaskAgent + AgentMemory,
    BenchError: From<A::Error> + From<T::EvalError>,
    T::EvalError: From<A::PolicyError>,
{
    let task = run.task();
    let cases = |s: SetName| (0..task.cases(s)).map(move |i| Case::Held(s, i));
    let test: Vec<Case> = cases(set).collect();
    let tuning: Vec<Case> = match set {
        SetName::Tuning => Vec::new(),
        SetName::Test => cases(SetName::Tuning).collect(),
    };
    // The scores of the last evaluation, and its evaluation of the set's first case (the figure's).
    let (mut scores, mut figure) = (Vec::new(), T::Evaluation::default());
    let first_is_figure = !test.is_empty();
    let evaluate = |run: &mut Run<'_, T, A>,
                    cases: &[Case],
                    scores: &mut Vec<f64>,
                    figure: &mut T::Evaluation| {
        scores.clear();
        run.evaluate_each(cases, |i, e| {
            scores.push(task.score(&e));
            if i == 0 && first_is_figure {
                *figure = e;
            }
        })
    };
    for c in curve.len()..at.len() {
        while run.done() < at[c] {
            iterate(&mut run, label)?;
        }
        let mut all = test.clone();
        if c + 1 == at.len() {
            all.extend(&tuning);
        }
        evaluate(&mut run, &all, &mut scores, &mut figure)?;
        curve.push(scores[..test.len()].to_vec());
        if c + 1 < at.len() && checkpoint(&run, &curve)? == Continue::No {
            return Err(BenchError::Stopped {
                config: label.0.to_string(),
                run: label.1,
                iteration: run.done(),
            });
        }
    }
    if at.is_empty() {
        let all: Vec<Case> = test.iter().chain(&tuning).copied().collect();
        evaluate(&mut run, &all, &mut scores, &mut figure)?;
    }
    let tuning = match set {
        SetName::Tuning => scores[..test.len()].to_vec(),
        SetName::Test => scores[test.len()..].to_vec(),
    };
    Ok(LearnerRun {
        run: 0,
        scores: RunScores {
            curve,
            tuning,
            memory: run.agent().memory(),
        },
        figure,
        seconds: 0.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkpoints_are_evenly_spaced_and_end_at_the_budget() {
        assert_eq!(checkpoints(50_000, 10)[..3], [5_000, 10_000, 15_000]);
        assert_eq!(checkpoints(50_000, 10).last(), Some(&50_000));
        assert_eq!(
            checkpoints(3, 10),
            [1, 2, 3],
            "no more checkpoints than iterations"
        );
        assert_eq!(checkpoints(7, 0), [7]);
    }

    #[test]
    fn the_cpu_clocks_advance_with_work_where_they_can_be_read() {
        let (thread, process) = (thread_cpu_seconds(), process_cpu_seconds());
        let mut x = 0u64;
        let wall = Instant::now();
        while wall.elapsed().as_millis() < 50 {
            x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        }
        std::hint::black_box(x);
        if let (Some(a), Some(b)) = (thread, thread_cpu_seconds()) {
            assert!(b > a, "thread clock {a} -> {b}");
        }
        if let (Some(a), Some(b)) = (process, process_cpu_seconds()) {
            assert!(b >= a, "process clock {a} -> {b}");
        }
    }
}
