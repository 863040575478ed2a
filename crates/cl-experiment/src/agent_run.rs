//! One training run of any agent of detector values on the tracking task, and its greedy policy as a controller.
//!
//! [`AgentRun`] is [`arm_task::training::TrainingRun`] for agents that observe the detector values themselves rather
//! than CL's situation: the same endless training stream of the run's reference seed, the same start at rest,
//! the same error tracker and reward, one control period per iteration (explore, step, observe, learn).

use std::path::Path;

use control_traits::{Agent, Controller, End, Transition};
use plant_dcmotor::ArmState;
use serde::{Deserialize, Serialize};

use arm_task::error::BenchError;
use arm_task::observe::{ErrorTracker, Errors};
use arm_task::reference::{Reference, ReferenceStream};
use arm_task::task::{Evaluation, Task};

use crate::agent_state::Resumable;

/// Identifies a baseline run's checkpoint file.
pub const AGENT_CHECKPOINT_FORMAT: &str = "cl-bench/agent-checkpoint";
/// Version of the baseline run's checkpoint format.
pub const AGENT_CHECKPOINT_VERSION: u64 = 1;

/// A training run of `agent` in progress.
pub struct AgentRun<'t, A> {
    task: &'t Task,
    agent: A,
    stream: ReferenceStream,
    tracker: ErrorTracker,
    state: ArmState,
    values: Vec<f64>,
    next: Vec<f64>,
    done: u64,
}

impl<'t, A> AgentRun<'t, A>
where
    A: Agent<[f64], Action = usize, Error = BenchError>,
{
    /// A fresh run of `agent` on `task`, its training reference drawn from `reference_seed`
    /// (the [`arm_task::rng::RunSeeds::reference_seed`] of the run).
    pub fn new(task: &'t Task, agent: A, reference_seed: u64) -> Self {
        let cfg = task.config();
        let training = cfg.training_reference.as_ref().unwrap_or(&cfg.reference);
        let mut stream = ReferenceStream::new(training, reference_seed);
        let mut tracker = task.tracker();
        let state = ArmState::at_rest(training.start_angle);
        let first = tracker.observe(stream.at(0.0), state.theta, state.omega);
        let mut values = vec![0.0; cfg.detectors.len()];
        task.detector_values(&first, &mut values);
        let next = values.clone();
        Self {
            task,
            agent,
            stream,
            tracker,
            state,
            values,
            next,
            done: 0,
        }
    }

    /// One training iteration; returns the reward.
    ///
    /// # Errors
    /// [`BenchError::Simulation`] if the arm diverges (naming the iteration and the state), or the agent's error.
    pub fn iterate(&mut self) -> Result<f64, BenchError> {
        let task = self.task;
        let action = self.agent.explore(&self.values)?;
        let before = self.state;
        task.control()
            .step(&mut self.state, action)
            .map_err(|source| BenchError::Simulation {
                context: format!(
                    "training diverged at iteration {} (theta = {} rad, omega = {} rad/s)",
                    self.done, before.theta, before.omega
                ),
                source,
            })?;
        let t = (self.done + 1) as f64 * task.config().control_period;
        let s = self.state;
        let errors = self.tracker.observe(self.stream.at(t), s.theta, s.omega);
        let reward = task.control().reward(&errors);
        task.detector_values(&errors, &mut self.next);
        self.agent.learn(Transition {
            observation: &self.values[..],
            action,
            reward,
            next: &self.next[..],
            end: End::Continues,
        })?;
        std::mem::swap(&mut self.values, &mut self.next);
        self.done += 1;
        Ok(reward)
    }

    /// Iterations done.
    pub fn done(&self) -> u64 {
        self.done
    }

    /// The agent.
    pub fn agent(&self) -> &A {
        &self.agent
    }

    /// The greedy policy's evaluation on `reference` (the training episode is left untouched).
    ///
    /// # Errors
    /// As [`Task::evaluate_on`].
    pub fn evaluate_on(&mut self, reference: &Reference) -> Result<Evaluation, BenchError> {
        let task = self.task;
        task.evaluate_on(reference, &mut Policy::new(task, &mut self.agent))
    }
}

/// The saved state of an [`AgentRun`]: its agent's and everything the training loop carries between iterations.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AgentRunState<S> {
    /// Always [`AGENT_CHECKPOINT_FORMAT`].
    pub format: String,
    /// Always [`AGENT_CHECKPOINT_VERSION`] when written by this build.
    pub version: u64,
    /// The task the run trains on.
    pub task: arm_task::config::TaskConfig,
    /// Iterations done.
    pub done: u64,
    /// The arm's state after `done` iterations.
    pub arm: ArmState,
    /// The integral of the position error, rad·s.
    pub integral: f64,
    /// The detector values of the current observation.
    pub values: Vec<f64>,
    /// The training reference stream with its generator.
    pub stream: ReferenceStream,
    /// The agent.
    pub agent: S,
}

impl<'t, A> AgentRun<'t, A>
where
    A: Agent<[f64], Action = usize, Error = BenchError> + Resumable,
{
    /// The run's state now, for [`AgentRun::resume`].
    pub fn save(&self) -> AgentRunState<A::State> {
        AgentRunState {
            format: AGENT_CHECKPOINT_FORMAT.into(),
            version: AGENT_CHECKPOINT_VERSION,
            task: self.task.config().clone(),
            done: self.done,
            arm: self.state,
            integral: self.tracker.integral(),
            values: self.values.clone(),
            stream: self.stream.clone(),
            agent: self.agent.save(),
        }
    }

    /// The run `saved` was taken from, on `task`: it then trains and evaluates exactly as that run would have.
    ///
    /// # Errors
    /// [`BenchError::Config`] naming what does not fit `task` (the format, the task, the detector values, the
    /// reference stream); the agent's errors ([`Resumable::restore`]).
    pub fn resume(task: &'t Task, saved: AgentRunState<A::State>) -> Result<Self, BenchError> {
        let c = task.config();
        let refuse = |field: &str, value: &dyn std::fmt::Display, allowed: &str| {
            Err(BenchError::config(field, value, allowed))
        };
        if saved.format != AGENT_CHECKPOINT_FORMAT || saved.version != AGENT_CHECKPOINT_VERSION {
            return refuse(
                "format",
                &saved.format,
                "a baseline run's checkpoint of this version",
            );
        }
        if &saved.task != c {
            return refuse("task", &"(table)", "the task the run is resumed on");
        }
        if saved.values.len() != c.detectors.len() || saved.values.iter().any(|v| !v.is_finite()) {
            return refuse(
                "values",
                &saved.values.len(),
                "one finite value per detector",
            );
        }
        if saved.stream.config() != c.training_reference.as_ref().unwrap_or(&c.reference) {
            return refuse("stream", &"(stream)", "the task's training reference");
        }
        if let Err(m) = saved
            .stream
            .check_resumable(saved.done as f64 * c.control_period)
        {
            return refuse("stream", &"(stream)", &m);
        }
        let mut tracker = task.tracker();
        tracker.set_integral(saved.integral);
        Ok(Self {
            task,
            agent: A::restore(c, saved.agent)?,
            stream: saved.stream,
            tracker,
            state: saved.arm,
            next: saved.values.clone(),
            values: saved.values,
            done: saved.done,
        })
    }

    /// Writes the run's checkpoint to `path`: its [`AgentRunState`] as JSON, sealed with a checksum, atomically.
    ///
    /// # Errors
    /// [`BenchError::Format`] if it cannot be serialized, [`BenchError::Io`] if it cannot be written.
    pub fn write_checkpoint(&self, path: &Path) -> Result<(), BenchError> {
        let json = serde_json::to_string(&self.save())
            .map_err(|e| BenchError::format(path, "cannot serialize the checkpoint", e))?;
        arm_task::write_atomic(path, arm_task::checksum::seal(&json).as_bytes())
    }

    /// The run whose checkpoint `path` holds, on `task`.
    ///
    /// # Errors
    /// [`BenchError::Io`] if it cannot be read, [`BenchError::Format`] if its seal or content is wrong; as
    /// [`AgentRun::resume`].
    pub fn read_checkpoint(task: &'t Task, path: &Path) -> Result<Self, BenchError> {
        let text = arm_task::read_text(path)?;
        let json = arm_task::checksum::unseal(&text)
            .map_err(|e| BenchError::format(path, "not a sealed checkpoint", e))?;
        let saved = serde_json::from_str(&json)
            .map_err(|e| BenchError::format(path, "not a baseline run's checkpoint", e))?;
        Self::resume(task, saved)
    }
}

/// An agent's greedy policy ([`Controller::act`]) as a controller of the task's errors: errors → detector values
/// → action → voltage.
pub struct Policy<'a, A> {
    task: &'a Task,
    agent: &'a mut A,
    values: Vec<f64>,
}

impl<'a, A> Policy<'a, A> {
    /// The greedy policy of `agent` on `task`.
    pub fn new(task: &'a Task, agent: &'a mut A) -> Self {
        let values = vec![0.0; task.config().detectors.len()];
        Self {
            task,
            agent,
            values,
        }
    }
}

impl<A> Controller<Errors> for Policy<'_, A>
where
    A: Controller<[f64], Action = usize, Error = BenchError>,
{
    type Action = f64;
    type Error = BenchError;

    fn act(&mut self, errors: &Errors) -> Result<f64, BenchError> {
        self.task.detector_values(errors, &mut self.values);
        let action = self.agent.act(&self.values)?;
        Ok(self.task.voltages()[action])
    }
}
