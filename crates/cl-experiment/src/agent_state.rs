//! The saved state of an agent ([`Resumable`]), so that its run continues exactly where it stopped: the CL
//! learner and its generator; a baseline's table or weights and traces, its generator and, for SARSA(λ), the action
//! it already chose. The saved run around it, of any task and any agent, is [`crate::run_file`]'s.

use cl_core::Learner;
use learning_task::LearningTask;
use rl_baselines::{QLearning, QLearningState, SarsaLambda, SarsaLambdaState};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::agents::Values;
use crate::baseline_agents::{CompleteSituations, QAgent, SarsaAgent};
use arm_task::control::ClAgent;
use arm_task::task::Task;
use bench_base::error::BenchError;
use bench_base::rng::BenchRng;

/// An agent whose state can be saved and restored on a task of type `T`, continuing exactly.
pub trait Resumable<T: ?Sized>: Sized {
    /// What is saved.
    type State: Serialize + DeserializeOwned + Clone + std::fmt::Debug + PartialEq;

    /// The agent's state now.
    fn save(&self) -> Self::State;

    /// The agent `state` was saved from, on `task`.
    ///
    /// # Errors
    /// [`BenchError::BaselineConfig`] for a state that does not fit its configuration, [`BenchError::Config`] for
    /// one that does not fit `task`.
    fn restore(task: &T, state: Self::State) -> Result<Self, BenchError>;
}

/// The saved state of a [`ClAgent`]: the learner (`cl-core`'s rule file) and its generator.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ClAgentState {
    /// The learner (`cl-core`'s rule file, checksummed and checked on the way in).
    #[serde(deserialize_with = "learner_field")]
    pub learner: Learner,
    /// The learner's generator.
    pub rng: BenchRng,
}

/// The learner of a saved agent, with the member named in the error of a rule file that does not load.
fn learner_field<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<Learner, D::Error> {
    Learner::deserialize(deserializer)
        .map_err(|e| serde::de::Error::custom(format!("the agent's learner: {e}")))
}

/// Two states are equal when their generators are and their learners write the same rule file.
impl PartialEq for ClAgentState {
    fn eq(&self, other: &Self) -> bool {
        self.rng == other.rng
            && matches!(
                (self.learner.to_json(), other.learner.to_json()),
                (Ok(a), Ok(b)) if a == b
            )
    }
}

impl<T: LearningTask + ?Sized> Resumable<T> for ClAgent {
    type State = ClAgentState;

    fn save(&self) -> ClAgentState {
        ClAgentState {
            learner: self.learner().clone(),
            rng: self.rng().clone(),
        }
    }

    fn restore(task: &T, state: ClAgentState) -> Result<Self, BenchError> {
        if state.learner.problem() != task.problem() {
            return Err(BenchError::config(
                "agent.learner",
                "(rule file)",
                "a learner of the task's problem (its detectors and actions)",
            ));
        }
        Ok(ClAgent::new(state.learner, state.rng))
    }
}

impl<T: ?Sized, A: Resumable<T>> Resumable<T> for Values<A> {
    type State = A::State;

    fn save(&self) -> A::State {
        self.inner().save()
    }

    fn restore(task: &T, state: A::State) -> Result<Self, BenchError> {
        A::restore(task, state).map(Values)
    }
}

/// The saved state of a [`QAgent`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct QAgentState {
    /// The table.
    pub q: QLearningState,
    /// The exploration's generator.
    pub rng: BenchRng,
}

impl Resumable<Task> for QAgent {
    type State = QAgentState;

    fn save(&self) -> QAgentState {
        QAgentState {
            q: self.q.state(),
            rng: self.rng.clone(),
        }
    }

    fn restore(task: &Task, state: QAgentState) -> Result<Self, BenchError> {
        let task = task.config();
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

impl Resumable<Task> for SarsaAgent {
    type State = SarsaAgentState;

    fn save(&self) -> SarsaAgentState {
        SarsaAgentState {
            inputs: self.inputs,
            sarsa: self.sarsa.state(),
            rng: self.rng.clone(),
            pending: self.pending,
        }
    }

    fn restore(task: &Task, state: SarsaAgentState) -> Result<Self, BenchError> {
        let task = task.config();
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
