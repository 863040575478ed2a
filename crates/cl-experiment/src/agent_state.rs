//! The saved state of a learning baseline ([`Resumable`]), so that its run continues exactly where it stopped:
//! the learner's table or weights and traces, its generator and, for SARSA(λ), the action it already chose.

use rl_baselines::{QLearning, QLearningState, SarsaLambda, SarsaLambdaState};
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::baseline_agents::{CompleteSituations, QAgent, SarsaAgent};
use arm_task::config::TaskConfig;
use arm_task::error::BenchError;
use arm_task::rng::BenchRng;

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
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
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
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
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
