//! Every agent as the one training loop ([`learning_task::Run`]) drives it: the CL learner ([`ClAgent`], whose
//! percept is its situation), and any agent of detector values ([`Values`]: Q-learning, SARSA(λ), a user's agent),
//! with what each keeps in memory ([`AgentMemory`]); [`iterate`], one period of any agent's run with its failures as
//! [`BenchError`]s.

use bench_base::error::BenchError;
use cl_core::ProblemError;
use control_traits::{Agent, Controller, Transition};
use learning_task::{LearningTask, Run, StepError, TaskAgent};
use rand::Rng;

use crate::baseline_agents::{QAgent, SarsaAgent};
use crate::memory::{Memory, MemoryKind};
use arm_task::control::ClAgent;

/// An agent of detector values (a `control_traits::Agent<[f64], Action = usize>`) as the training loop drives it:
/// its percept is the values themselves, its greedy policy its [`Controller::act`].
#[derive(Clone, Debug, PartialEq)]
pub struct Values<A>(pub A);

impl<A> Values<A> {
    /// The agent.
    pub fn inner(&self) -> &A {
        &self.0
    }

    /// The agent, unwrapped.
    pub fn into_inner(self) -> A {
        self.0
    }
}

impl<A: Agent<[f64], Action = usize>> TaskAgent for Values<A> {
    type Percept = Vec<f64>;
    type Error = A::Error;
    type PolicyError = A::Error;
    type Policy<'a>
        = Greedy<'a, A>
    where
        Self: 'a;

    fn percept(&self, values: &[f64]) -> Result<Vec<f64>, ProblemError> {
        Ok(values.to_vec())
    }

    fn perceive(&self, values: &[f64], percept: &mut Vec<f64>) -> Result<(), ProblemError> {
        percept.clear();
        percept.extend_from_slice(values);
        Ok(())
    }

    fn explore(&mut self, values: &Vec<f64>) -> Result<usize, A::Error> {
        self.0.explore(values)
    }

    fn learn(&mut self, t: Transition<'_, Vec<f64>, usize>) -> Result<(), A::Error> {
        self.0.learn(Transition {
            observation: t.observation.as_slice(),
            action: t.action,
            reward: t.reward,
            next: t.next.as_slice(),
            end: t.end,
        })
    }

    fn policy(&mut self) -> Greedy<'_, A> {
        Greedy(&mut self.0)
    }
}

/// The greedy policy of an agent of detector values, borrowing it.
pub struct Greedy<'a, A>(&'a mut A);

impl<A: Controller<[f64], Action = usize>> Controller<[f64]> for Greedy<'_, A> {
    type Action = usize;
    type Error = A::Error;

    fn act(&mut self, values: &[f64]) -> Result<usize, A::Error> {
        self.0.act(values)
    }
}

/// What an agent keeps in memory (rules, cells or weights, and their bytes), for the comparison's table.
pub trait AgentMemory {
    /// The memory now.
    fn memory(&self) -> Memory;
}

impl<R: Rng> AgentMemory for ClAgent<R> {
    fn memory(&self) -> Memory {
        Memory {
            kind: MemoryKind::Rules,
            count: self.learner().rules_total() as u64,
            bytes: self.learner().memory_bytes() as u64,
        }
    }
}

impl<A: AgentMemory> AgentMemory for Values<A> {
    fn memory(&self) -> Memory {
        self.0.memory()
    }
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

/// One training iteration of run `label.1` of `label.0`, its failures as [`BenchError`]s.
///
/// # Errors
/// [`BenchError::Diverged`] (the task's period failed, naming the run and the iteration), the perception's or the
/// agent's error.
pub fn iterate<T, A>(run: &mut Run<'_, T, A>, label: (&str, usize)) -> Result<(), BenchError>
where
    T: LearningTask,
    A: TaskAgent,
    BenchError: From<A::Error>,
{
    let iteration = run.done();
    match run.iterate() {
        Ok(_) => Ok(()),
        Err(StepError::Plant(source)) => Err(BenchError::Diverged {
            config: label.0.to_string(),
            run: label.1,
            iteration,
            state: "the task's period failed".into(),
            source: Box::new(source),
        }),
        Err(StepError::Observation(e)) => Err(e.into()),
        Err(StepError::Controller(e)) => Err(e.into()),
    }
}
