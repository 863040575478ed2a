//! One training run of a learner of the comparison, evaluated on the test references at its checkpoints.
//!
//! Every learner trains through one loop: CL through [`TrainingRun`] (its `Episode` and `ClAgent`), the baselines
//! through [`AgentRun`]; run `k` of every learner has the same seeds ([`run_seeds`]), so the same training stream.

use std::time::Instant;

use cl_core::LearnerConfig;
use control_traits::Agent;

use crate::agent_run::AgentRun;
use crate::baseline_agents::{QAgent, SarsaAgent, Shared};
use arm_task::control::{Greedy, StepError};
use arm_task::error::BenchError;
use arm_task::reference::{Reference, SetName};
use arm_task::residual::ResidualRun;
use arm_task::rng::run_seeds;
use arm_task::task::{Evaluation, Task};
use arm_task::training::TrainingRun;

use super::method::{LearnerMethod, Learning, Memory, MemoryKind};

/// A run of one learner, stepped and evaluated by [`train`].
pub(super) trait Trainee {
    /// One training iteration.
    fn iterate(&mut self) -> Result<(), BenchError>;
    /// The greedy policy on each of `references`, in order (the learner does not change between them): the MSE
    /// on each, and the whole evaluation on the first.
    fn evaluate_all(&mut self, references: &[&Reference]) -> Result<Evaluated, BenchError>;
    /// What the learner keeps now.
    fn memory(&self) -> Memory;
}

impl Trainee for TrainingRun<'_> {
    fn iterate(&mut self) -> Result<(), BenchError> {
        match TrainingRun::iterate(self) {
            Ok(_) => Ok(()),
            Err(StepError::Plant(source)) => Err(BenchError::Simulation {
                context: format!("training diverged at iteration {}", self.done()),
                source,
            }),
            Err(StepError::Observation(e)) => Err(e.into()),
            Err(StepError::Controller(e)) => Err(e.into()),
        }
    }

    fn evaluate_all(&mut self, references: &[&Reference]) -> Result<Evaluated, BenchError> {
        // One policy, so one memo of the greedy actions, for every reference.
        let task = self.task();
        let mut greedy = Greedy::new(task.control(), self.learner());
        Evaluated::of(references, |r| task.evaluate_on(r, &mut greedy))
    }

    fn memory(&self) -> Memory {
        Memory {
            kind: MemoryKind::Rules,
            count: self.learner().rules_total() as u64,
            bytes: self.learner().memory_bytes() as u64,
        }
    }
}

/// What [`Trainee::evaluate_all`] keeps of its evaluations.
#[derive(Default)]
pub(super) struct Evaluated {
    /// The MSE on each reference, rad².
    pub(super) mse: Vec<f64>,
    /// The evaluation on the first reference (the default without references).
    pub(super) first: Evaluation,
}

impl Evaluated {
    /// `evaluate` on each of `references`, in order.
    pub(super) fn of(
        references: &[&Reference],
        mut evaluate: impl FnMut(&Reference) -> Result<Evaluation, BenchError>,
    ) -> Result<Self, BenchError> {
        let mut out = Self::default();
        for (j, r) in references.iter().enumerate() {
            let e = evaluate(r)?;
            out.mse.push(e.mse);
            if j == 0 {
                out.first = e;
            }
        }
        Ok(out)
    }
}

/// The memory of a baseline agent.
trait AgentMemory {
    fn memory(&self) -> Memory;
}

impl AgentMemory for QAgent {
    fn memory(&self) -> Memory {
        Memory {
            kind: MemoryKind::Cells,
            count: self.learner().cells() as u64,
            bytes: self.learner().memory_bytes() as u64,
        }
    }
}

impl AgentMemory for SarsaAgent {
    fn memory(&self) -> Memory {
        Memory {
            kind: MemoryKind::Weights,
            count: self.learner().weights() as u64,
            bytes: self.learner().memory_bytes() as u64,
        }
    }
}

impl<A> Trainee for AgentRun<'_, A>
where
    A: Agent<[f64], Action = usize, Error = BenchError> + AgentMemory,
{
    fn iterate(&mut self) -> Result<(), BenchError> {
        AgentRun::iterate(self).map(|_| ())
    }

    fn evaluate_all(&mut self, references: &[&Reference]) -> Result<Evaluated, BenchError> {
        Evaluated::of(references, |r| AgentRun::evaluate_on(self, r))
    }

    fn memory(&self) -> Memory {
        self.agent().memory()
    }
}

/// What one finished run of a learner gives the comparison.
#[derive(Clone, Debug, PartialEq)]
pub struct LearnerRun {
    /// The run's index.
    pub run: usize,
    /// Its MSE on each reference of the scored set at each checkpoint (checkpoint-major), rad².
    pub curve: Vec<Vec<f64>>,
    /// Its final MSE on each tuning reference, rad².
    pub tuning_mse: Vec<f64>,
    /// Its final evaluation on the first reference of the scored set (for the figure of one reference).
    pub figure: Evaluation,
    /// Its memory at the end.
    pub memory: Memory,
    /// CPU seconds the run took on its thread (training and evaluations; see [`thread_cpu_seconds`]).
    pub seconds: f64,
}

impl LearnerRun {
    /// Its final MSE on each reference of the scored set (the last checkpoint's), rad².
    pub fn test_mse(&self) -> &[f64] {
        self.curve.last().map_or(&[], Vec::as_slice)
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

/// The clock of a step that may use every thread: the process's CPU time, or the wall clock where that cannot be read.
pub(super) struct ProcessClock {
    cpu: Option<f64>,
    wall: Instant,
}

impl ProcessClock {
    /// Starts the clock.
    pub(super) fn start() -> Self {
        Self {
            cpu: process_cpu_seconds(),
            wall: Instant::now(),
        }
    }

    /// Seconds since [`ProcessClock::start`]: the process's CPU time if it could be read at both ends, else wall time.
    pub(super) fn seconds(&self) -> f64 {
        match (self.cpu, process_cpu_seconds()) {
            (Some(a), Some(b)) => b - a,
            _ => self.wall.elapsed().as_secs_f64(),
        }
    }
}

/// The clock of one run: its thread's CPU time, or the wall clock where that cannot be read.
pub(super) struct RunClock {
    cpu: Option<f64>,
    wall: Instant,
}

impl RunClock {
    /// Starts the clock.
    pub(super) fn start() -> Self {
        Self {
            cpu: thread_cpu_seconds(),
            wall: Instant::now(),
        }
    }

    /// Seconds since [`RunClock::start`]: CPU time of this thread if it could be read at both ends, else wall time.
    pub(super) fn seconds(&self) -> f64 {
        match (self.cpu, thread_cpu_seconds()) {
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
    (master, k): (u64, usize),
    at: &[u64],
    set: SetName,
) -> Result<LearnerRun, BenchError> {
    let clock = RunClock::start();
    let seeds = run_seeds(master, k);
    let shared = Shared::of(cl);
    let mut run = match &method.learning {
        Learning::Cl(config) => drive(task, TrainingRun::new(task, config, seeds)?, at, set),
        Learning::ClOnTask(config, own) => {
            check_own_task(task, method)?;
            let own = Task::new((**own).clone())?;
            drive(&own, TrainingRun::new(&own, config, seeds)?, at, set)
        }
        Learning::ClResidual(config, spec) => {
            let own = super::residual::own_task(task, method, spec)?;
            drive(own.task(), ResidualRun::new(&own, config, seeds)?, at, set)
        }
        Learning::Q(tuning) => {
            let agent = QAgent::new(
                task.config(),
                QAgent::config(shared, *tuning),
                seeds.learner_seed,
            )?;
            drive(
                task,
                AgentRun::new(task, agent, seeds.reference_seed),
                at,
                set,
            )
        }
        Learning::Sarsa(tuning) => {
            let (config, inputs) = SarsaAgent::config(task.config(), shared, *tuning)?;
            let actions = task.voltages().len();
            let agent = SarsaAgent::new(config, inputs, actions, seeds.learner_seed)?;
            drive(
                task,
                AgentRun::new(task, agent, seeds.reference_seed),
                at,
                set,
            )
        }
    }?;
    run.run = k;
    run.seconds = clock.seconds();
    Ok(run)
}

/// Refuses a learner on its own task whose references are not `task`'s: its ratios would divide by the PID's
/// MSE on other references.
///
/// # Errors
/// [`BenchError::Config`] naming `<method>.task.reference_sets`.
pub fn check_own_task(task: &Task, method: &LearnerMethod) -> Result<(), BenchError> {
    let own = match &method.learning {
        Learning::ClOnTask(_, own) => Some(&**own),
        Learning::ClResidual(_, spec) => Some(&spec.task),
        Learning::Cl(_) | Learning::Q(_) | Learning::Sarsa(_) => None,
    };
    if let Some(own) = own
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

/// Trains `trainee` to the last of `at`, evaluating `set` at each.
///
/// The last checkpoint's evaluations include the tuning references (when `set` is the test set), and its
/// evaluation of the set's first reference is the figure's: the learner is the same for all of them.
fn drive(
    task: &Task,
    mut trainee: impl Trainee,
    at: &[u64],
    set: SetName,
) -> Result<LearnerRun, BenchError> {
    let test: Vec<&Reference> = task.set(set).iter().collect();
    let tuning: Vec<&Reference> = match set {
        SetName::Tuning => Vec::new(),
        SetName::Test => task.set(SetName::Tuning).iter().collect(),
    };
    let mut curve = Vec::with_capacity(at.len());
    let mut done = 0;
    let mut last = Evaluated::default();
    for (c, &until) in at.iter().enumerate() {
        while done < until {
            trainee.iterate()?;
            done += 1;
        }
        let mut references = test.clone();
        if c + 1 == at.len() {
            references.extend(&tuning);
        }
        last = trainee.evaluate_all(&references)?;
        curve.push(last.mse[..test.len()].to_vec());
    }
    if at.is_empty() {
        let references: Vec<&Reference> = test.iter().chain(&tuning).copied().collect();
        last = trainee.evaluate_all(&references)?;
    }
    let tuning_mse = match set {
        SetName::Tuning => last.mse[..test.len()].to_vec(),
        SetName::Test => last.mse[test.len()..].to_vec(),
    };
    // The figure's reference is the set's first: its evaluation at the last checkpoint.
    let figure = if test.is_empty() {
        Evaluation::default()
    } else {
        last.first
    };
    Ok(LearnerRun {
        run: 0,
        curve,
        tuning_mse,
        figure,
        memory: trainee.memory(),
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
