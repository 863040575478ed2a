//! The saved state of a learning baseline ([`Resumable`]), so that its run continues exactly where it stopped:
//! the learner's table or weights and traces, its generator and, for SARSA(λ), the action it already chose;
//! and the saved state of its training run ([`AgentRunState`], [`AgentRun::save`], [`AgentRun::resume`], the
//! sealed checkpoint file of [`AgentRun::write_checkpoint`]).

use std::path::Path;

use control_traits::Agent;
use plant_dcmotor::ArmState;

use rl_baselines::{QLearning, QLearningState, SarsaLambda, SarsaLambdaState};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::agent_run::AgentRun;
use crate::baseline_agents::{CompleteSituations, QAgent, SarsaAgent};
use arm_task::config::TaskConfig;
use arm_task::error::BenchError;
use arm_task::reference::ReferenceStream;
use arm_task::rng::BenchRng;
use arm_task::task::Task;

/// Identifies a baseline run's checkpoint file.
pub const AGENT_CHECKPOINT_FORMAT: &str = "cl-bench/agent-checkpoint";
/// Version of the baseline run's checkpoint format.
pub const AGENT_CHECKPOINT_VERSION: u64 = 1;

/// An agent whose state can be saved and restored on its task, continuing exactly.
pub trait Resumable: Sized {
    /// What is saved.
    type State: Serialize + DeserializeOwned + Clone + std::fmt::Debug + PartialEq;

    /// The agent's state now.
    fn save(&self) -> Self::State;

    /// The agent `state` was saved from, on `task`.
    ///
    /// # Errors
    /// [`BenchError::BaselineConfig`] for a state that does not fit its configuration, [`BenchError::Config`] for
    /// one that does not fit `task`.
    fn restore(task: &TaskConfig, state: Self::State) -> Result<Self, BenchError>;
}

/// The saved state of a [`QAgent`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct QAgentState {
    /// The table.
    pub q: QLearningState,
    /// The exploration's generator.
    pub rng: BenchRng,
}

impl Resumable for QAgent {
    type State = QAgentState;

    fn save(&self) -> QAgentState {
        QAgentState {
            q: self.q.state(),
            rng: self.rng.clone(),
        }
    }

    fn restore(task: &TaskConfig, state: QAgentState) -> Result<Self, BenchError> {
        let situations = CompleteSituations::new(task)?;
        let (states, actions) = (situations.space().states(), usize::from(task.actions));
        if (state.q.states, state.q.actions) != (states, actions) {
            return Err(BenchError::config(
                "agent.q.states",
                format!("{} × {}", state.q.states, state.q.actions),
                format!("the task's {states} complete situations × {actions} actions"),
            ));
        }
        Ok(Self {
            situations,
            q: QLearning::from_state(state.q)?,
            rng: state.rng,
        })
    }
}

/// The saved state of a [`SarsaAgent`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SarsaAgentState {
    /// Which detector feeds each input.
    pub inputs: [usize; 3],
    /// The weights and traces.
    pub sarsa: SarsaLambdaState,
    /// The exploration's generator.
    pub rng: BenchRng,
    /// The action already chosen for the current input (on-policy), if any.
    pub pending: Option<usize>,
}

impl Resumable for SarsaAgent {
    type State = SarsaAgentState;

    fn save(&self) -> SarsaAgentState {
        SarsaAgentState {
            inputs: self.inputs,
            sarsa: self.sarsa.state(),
            rng: self.rng.clone(),
            pending: self.pending,
        }
    }

    fn restore(task: &TaskConfig, state: SarsaAgentState) -> Result<Self, BenchError> {
        let actions = usize::from(task.actions);
        if let Some(&i) = state.inputs.iter().find(|&&i| i >= task.detectors.len()) {
            return Err(BenchError::config(
                "agent.inputs",
                i,
                "a detector of the task",
            ));
        }
        if state.sarsa.actions != actions || state.pending.is_some_and(|a| a >= actions) {
            return Err(BenchError::config(
                "agent.sarsa.actions",
                state.sarsa.actions,
                format!("the task's {actions} actions, and a pending action below it"),
            ));
        }
        let mut agent = SarsaAgent::new(state.sarsa.config.clone(), state.inputs, actions, 0)?;
        agent.sarsa = SarsaLambda::from_state(state.sarsa)?;
        agent.rng = state.rng;
        agent.pending = state.pending;
        Ok(agent)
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
