//! What the protocol asks of a task ([`ProtocolTask`]), of an agent ([`ProtocolAgent`]) and of a named agent
//! configuration ([`AgentSpec`]) beyond the one training loop: how a divergence names the task's state, what a run's
//! summary reports of the agent (CL: its rule census), the agent's own file kept beside a run's result (CL: its rule
//! file), and how a kept or saved run is checked against the configuration it is to continue. The arm's task and the
//! CL agent are the first implementations; a user's task or agent implements the same traits.

use std::fmt::Debug;
use std::marker::PhantomData;
use std::path::Path;

use cl_core::{Learner, LearnerConfig};
use learning_task::{LearningTask, Period};
use rand::{Rng, SeedableRng};
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::agent_state::Resumable;
use crate::agents::{AgentMemory, Values};
use crate::memory::Memory;
use crate::report::ClCensus;
use arm_task::control::ClAgent;
use bench_base::rng::{BenchRng, RunSeeds};
use bench_base::{BenchError, ResumableTask};
pub use bench_base::{ProtocolTask, Scored};

/// An agent the protocol trains: the loop's agent, resumable on the task, with what a run's summary reports of it.
pub trait ProtocolAgent<T: ResumableTask>:
    learning_task::TaskAgent + Resumable<T> + AgentMemory
{
    /// What a run's summary reports of the agent at its end, beside the scores (CL: [`ClCensus`]).
    type Census: Serialize + DeserializeOwned + Clone + Debug + PartialEq + Send;

    /// The agent's size at a checkpoint (CL: its rules).
    fn size(&self) -> usize;

    /// The census at the end of a run.
    fn census(&self) -> Self::Census;

    /// The agent's own file, kept beside a run's result when the protocol is asked to (CL: its rule file); `None`
    /// for an agent that has none.
    ///
    /// # Errors
    /// The agent's error writing it.
    fn kept_file(&self) -> Result<Option<String>, BenchError>;
}

impl<T: ResumableTask, R: Rng> ProtocolAgent<T> for ClAgent<R>
where
    ClAgent<R>: Resumable<T>,
{
    type Census = ClCensus;

    fn size(&self) -> usize {
        self.learner().rules_total()
    }

    fn census(&self) -> ClCensus {
        let learner = self.learner();
        let census = learner.census();
        ClCensus {
            rules_total: learner.rules_total(),
            rules_by_detectors: census.by_detectors.clone(),
            rules_by_order: census
                .by_order
                .iter()
                .map(|(k, v)| (k.to_string(), *v))
                .collect(),
            counters: learner.counters(),
        }
    }

    fn kept_file(&self) -> Result<Option<String>, BenchError> {
        Ok(Some(self.learner().to_json()?))
    }
}

/// An agent of detector values (Q-learning, SARSA(λ), a user's agent): its census is its memory, its size the count
/// of its memory's unit, and it keeps no file of its own.
impl<T: ResumableTask, A: AgentMemory> ProtocolAgent<T> for Values<A>
where
    Values<A>: learning_task::TaskAgent + Resumable<T>,
{
    type Census = Memory;

    fn size(&self) -> usize {
        usize::try_from(self.memory().count).unwrap_or(usize::MAX)
    }

    fn census(&self) -> Memory {
        self.memory()
    }

    fn kept_file(&self) -> Result<Option<String>, BenchError> {
        Ok(None)
    }
}

/// A named agent configuration: what the protocol makes each run's agent from, and what a kept or saved run is
/// held to.
pub trait AgentSpec<T: ResumableTask>: Sync {
    /// The agent.
    type Agent: ProtocolAgent<T>;
    /// The configuration, stored with a run's result.
    type Config: Serialize + DeserializeOwned + Clone + Debug + PartialEq + Send + Sync;

    /// The configuration.
    fn config(&self) -> &Self::Config;

    /// A fresh agent for a run with `seeds`.
    ///
    /// # Errors
    /// The configuration's error.
    fn agent(&self, task: &T, seeds: RunSeeds) -> Result<Self::Agent, BenchError>;

    /// Whether the agent keeps a file of its own ([`ProtocolAgent::kept_file`]), so that a kept result without it is
    /// a run to do again when the protocol is asked to keep them.
    fn keeps_file(&self) -> bool;

    /// Checks an agent restored from a checkpoint against this configuration; the message says what differs.
    ///
    /// # Errors
    /// What differs.
    fn check_restored(&self, agent: &Self::Agent) -> Result<(), String>;

    /// Checks a kept agent file `text` ([`ProtocolAgent::kept_file`]) read from `path` against `task` and this
    /// configuration, naming the run `label` in the error.
    ///
    /// # Errors
    /// [`BenchError::Format`] naming `path`.
    fn check_kept_file(
        &self,
        task: &T,
        path: &Path,
        text: &str,
        label: &str,
    ) -> Result<(), BenchError>;
}

/// The CL learner of this configuration, its generator seeded with the run's learner seed.
impl<T: ResumableTask> AgentSpec<T> for LearnerConfig
where
    ClAgent: Resumable<T>,
{
    type Agent = ClAgent;
    type Config = LearnerConfig;

    fn config(&self) -> &LearnerConfig {
        self
    }

    fn agent(&self, task: &T, seeds: RunSeeds) -> Result<ClAgent, BenchError> {
        let learner = Learner::new(task.problem().clone(), self.check()?);
        Ok(ClAgent::new(
            learner,
            BenchRng::seed_from_u64(seeds.learner_seed),
        ))
    }

    fn keeps_file(&self) -> bool {
        true
    }

    fn check_restored(&self, agent: &ClAgent) -> Result<(), String> {
        if agent.learner().config() != self {
            return Err("the checkpoint's learner has another configuration".into());
        }
        Ok(())
    }

    fn check_kept_file(
        &self,
        task: &T,
        path: &Path,
        text: &str,
        label: &str,
    ) -> Result<(), BenchError> {
        let learner = Learner::from_json(text).map_err(|e| {
            BenchError::format(
                path,
                "the kept rule set is not a whole rule file (remove it to run the run again)",
                e,
            )
        })?;
        if learner.problem() != task.problem() || learner.config() != self {
            return Err(BenchError::invalid(
                path,
                format!(
                    "the kept rule set of {label} was learned with another {} than this invocation's; remove it or run without --resume",
                    if learner.problem() != task.problem() {
                        "problem"
                    } else {
                        "learner configuration"
                    }
                ),
            ));
        }
        Ok(())
    }
}

/// An agent configuration of any agent: the configuration `config`, stored with each run's result, and `make`,
/// which builds a run's agent from its seeds. A restored agent is held to the configuration by the checkpoint's name
/// only (the agent does not carry its configuration), and it keeps no file of its own to check.
pub struct AgentFactory<C, F, A> {
    config: C,
    make: F,
    agent: PhantomData<fn() -> A>,
}

impl<C, F, A> AgentFactory<C, F, A> {
    /// The configuration `config` whose runs train the agents `make(task, seeds)` builds.
    pub fn new(config: C, make: F) -> Self {
        Self {
            config,
            make,
            agent: PhantomData,
        }
    }
}

impl<T, C, F, A> AgentSpec<T> for AgentFactory<C, F, A>
where
    T: ResumableTask,
    A: ProtocolAgent<T>,
    C: Serialize + DeserializeOwned + Clone + Debug + PartialEq + Send + Sync,
    F: Fn(&T, RunSeeds) -> Result<A, BenchError> + Sync,
{
    type Agent = A;
    type Config = C;

    fn config(&self) -> &C {
        &self.config
    }

    fn agent(&self, task: &T, seeds: RunSeeds) -> Result<A, BenchError> {
        (self.make)(task, seeds)
    }

    fn keeps_file(&self) -> bool {
        false
    }

    fn check_restored(&self, _agent: &A) -> Result<(), String> {
        Ok(())
    }

    fn check_kept_file(&self, _: &T, _: &Path, _: &str, _: &str) -> Result<(), BenchError> {
        Ok(())
    }
}

/// One training period of a run, stepped by something else than the task's own [`LearningTask::step`].
pub type PeriodFn<'a, T> = Box<
    dyn FnMut(
            &mut <T as LearningTask>::Episode,
            usize,
        ) -> Result<Period, <T as LearningTask>::Error>
        + 'a,
>;

/// Chooses how each training run of [`run_protocol_on`](super::run_protocol_on) steps its periods: the task's own
/// [`LearningTask::step`], or an instrumented or perturbed period (a fault injected to test divergence handling).
/// Evaluations always use the task's own.
pub trait RunPeriods<T: LearningTask>: Sync {
    /// The period of run `run` on `task`; `None` for the task's own.
    fn periods<'a>(&'a self, run: usize, task: &'a T) -> Option<PeriodFn<'a, T>>;
}

/// Every run steps the task's own periods (what [`run_protocol`](super::run_protocol) uses).
#[derive(Clone, Copy, Debug, Default)]
pub struct TaskPeriods;

impl<T: LearningTask> RunPeriods<T> for TaskPeriods {
    fn periods<'a>(&'a self, _run: usize, _task: &'a T) -> Option<PeriodFn<'a, T>> {
        None
    }
}
