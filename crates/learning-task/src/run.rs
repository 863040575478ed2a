//! The one training loop of any agent on any task ([`Run`]), the agent as the loop drives it ([`TaskAgent`]) and
//! its greedy policy as a controller of the task's observations ([`Policy`]).

use cl_core::ProblemError;
use control_traits::{Controller, End, Transition};

use crate::{Case, LearningTask};

/// An agent as [`Run`] drives it: it perceives the detector values as its own percept (CL's situation, or the values
/// themselves), explores and learns on percepts, and acts greedily on detector values.
///
/// A `control_traits::Agent<[f64], Action = usize>` is one through the harness's wrapper of such agents; the CL
/// learner is one with its situation as the percept.
pub trait TaskAgent {
    /// What the agent learns on.
    type Percept: Clone;
    /// Why the agent failed.
    type Error: std::error::Error + Send + Sync + 'static;
    /// Why the greedy policy failed.
    type PolicyError: std::error::Error + Send + Sync + 'static;
    /// The greedy policy, borrowing the agent: one policy serves all the cases of one evaluation.
    type Policy<'a>: Controller<[f64], Action = usize, Error = Self::PolicyError>
    where
        Self: 'a;

    /// The percept of `values`.
    ///
    /// # Errors
    /// [`ProblemError`] for values the agent cannot perceive (a wrong count, a non-finite value).
    fn percept(&self, values: &[f64]) -> Result<Self::Percept, ProblemError>;

    /// Writes the percept of `values` into `percept`.
    ///
    /// # Errors
    /// As [`TaskAgent::percept`].
    fn perceive(&self, values: &[f64], percept: &mut Self::Percept) -> Result<(), ProblemError>;

    /// The action to try on `percept` while learning (it may explore).
    ///
    /// # Errors
    /// The agent's error.
    fn explore(&mut self, percept: &Self::Percept) -> Result<usize, Self::Error>;

    /// Learns from one transition (see `control_traits::Agent::learn` for what its `end` means).
    ///
    /// # Errors
    /// The agent's error.
    fn learn(
        &mut self,
        transition: Transition<'_, Self::Percept, usize>,
    ) -> Result<(), Self::Error>;

    /// The greedy policy now.
    fn policy(&mut self) -> Self::Policy<'_>;
}

/// Why a step of a training or evaluation loop failed.
#[derive(Debug, thiserror::Error)]
pub enum StepError<PE, CE> {
    /// The plant (the task's period) failed.
    #[error("plant: {0}")]
    Plant(#[source] PE),
    /// The observation after the step cannot be perceived (a non-finite detector value).
    #[error("observation: {0}")]
    Observation(#[source] ProblemError),
    /// The controller or the agent failed.
    #[error("controller: {0}")]
    Controller(#[source] CE),
}

/// What one learning step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// The action taken.
    pub action: usize,
    /// The reward received.
    pub reward: f64,
    /// How the episode stood after the step; after an end the run has already started a new episode.
    pub end: End,
}

/// A training run of `agent` on `task` in progress: after [`Run::done`] iterations.
///
/// [`Run::iterate`] is one control period of learning: the agent explores on its percept, the task steps, the agent
/// perceives the detector values after the step and learns from the transition, told whether the episode goes on,
/// ended or was cut; after an end the task starts a new episode ([`LearningTask::reset`]).
pub struct Run<'t, T: LearningTask, A: TaskAgent> {
    task: &'t T,
    episode: T::Episode,
    agent: A,
    percept: A::Percept,
    next: A::Percept,
    done: u64,
}

impl<T: LearningTask, A: TaskAgent> Clone for Run<'_, T, A>
where
    A: Clone,
{
    fn clone(&self) -> Self {
        Self {
            task: self.task,
            episode: self.episode.clone(),
            agent: self.agent.clone(),
            percept: self.percept.clone(),
            next: self.next.clone(),
            done: self.done,
        }
    }
}

impl<'t, T: LearningTask, A: TaskAgent> Run<'t, T, A> {
    /// A fresh run of `agent` on `task`, the task's randomness seeded from `seed` ([`LearningTask::start`]).
    ///
    /// # Errors
    /// [`ProblemError`] if the agent cannot perceive the first observation.
    pub fn new(task: &'t T, agent: A, seed: u64) -> Result<Self, ProblemError> {
        Self::resume(task, task.start(seed), agent, 0)
    }

    /// A run continued from a saved `episode` and `agent` after `done` iterations.
    ///
    /// # Errors
    /// [`ProblemError`] if the agent cannot perceive the episode's current detector values.
    pub fn resume(
        task: &'t T,
        episode: T::Episode,
        agent: A,
        done: u64,
    ) -> Result<Self, ProblemError> {
        let percept = agent.percept(task.values(&episode))?;
        Ok(Self {
            task,
            next: percept.clone(),
            percept,
            episode,
            agent,
            done,
        })
    }

    /// One training iteration on the task's own period.
    ///
    /// # Errors
    /// [`StepError`]: the task's, the perception's or the agent's error.
    pub fn iterate(&mut self) -> Result<Step, StepError<T::Error, A::Error>> {
        self.iterate_with(|task, episode, action| task.step(episode, action))
    }

    /// As [`Run::iterate`], the period stepped by `period` instead of [`LearningTask::step`] (a perturbed or
    /// instrumented plant; the rest of the loop is the same).
    ///
    /// # Errors
    /// As [`Run::iterate`], with `period`'s error as the task's.
    pub fn iterate_with<E>(
        &mut self,
        period: impl FnOnce(&T, &mut T::Episode, usize) -> Result<crate::Period, E>,
    ) -> Result<Step, StepError<E, A::Error>> {
        let action = self
            .agent
            .explore(&self.percept)
            .map_err(StepError::Controller)?;
        let crate::Period { reward, end } =
            period(self.task, &mut self.episode, action).map_err(StepError::Plant)?;
        self.agent
            .perceive(self.task.values(&self.episode), &mut self.next)
            .map_err(StepError::Observation)?;
        self.agent
            .learn(Transition {
                observation: &self.percept,
                action,
                reward,
                next: &self.next,
                end,
            })
            .map_err(StepError::Controller)?;
        if end.ends() {
            self.task.reset(&mut self.episode);
            self.agent
                .perceive(self.task.values(&self.episode), &mut self.percept)
                .map_err(StepError::Observation)?;
        } else {
            std::mem::swap(&mut self.percept, &mut self.next);
        }
        self.done += 1;
        Ok(Step {
            action,
            reward,
            end,
        })
    }

    /// The greedy policy's evaluation on each of `cases`, in order, with one policy for all of them (the training
    /// episode is left untouched).
    ///
    /// # Errors
    /// The first evaluation's error.
    pub fn evaluate(&mut self, cases: &[Case]) -> Result<Vec<T::Evaluation>, T::EvalError>
    where
        T::EvalError: From<A::PolicyError>,
    {
        let mut out = Vec::with_capacity(cases.len());
        self.evaluate_each(cases, |_, e| out.push(e))?;
        Ok(out)
    }

    /// As [`Run::evaluate`], handing each evaluation to `each` with its index in `cases` as it is made (a caller
    /// that keeps only scores keeps no trace).
    ///
    /// # Errors
    /// The first evaluation's error.
    pub fn evaluate_each(
        &mut self,
        cases: &[Case],
        mut each: impl FnMut(usize, T::Evaluation),
    ) -> Result<(), T::EvalError>
    where
        T::EvalError: From<A::PolicyError>,
    {
        let task = self.task;
        let mut policy = Policy::new(task, self.agent.policy());
        for (i, &c) in cases.iter().enumerate() {
            each(i, task.evaluate(c, &mut policy)?);
        }
        Ok(())
    }

    /// Iterations done.
    pub fn done(&self) -> u64 {
        self.done
    }

    /// The task.
    pub fn task(&self) -> &'t T {
        self.task
    }

    /// The current episode.
    pub fn episode(&self) -> &T::Episode {
        &self.episode
    }

    /// The agent.
    pub fn agent(&self) -> &A {
        &self.agent
    }

    /// The agent, for its greedy policy or its introspection (the run's percept is unchanged).
    pub fn agent_mut(&mut self) -> &mut A {
        &mut self.agent
    }

    /// The episode and the agent, ending the run.
    pub fn into_parts(self) -> (T::Episode, A) {
        (self.episode, self.agent)
    }
}

/// A greedy policy of detector values as a controller of a task's observations: observation → detector values →
/// action → input.
pub struct Policy<'t, T: LearningTask, C> {
    task: &'t T,
    policy: C,
    values: Vec<f64>,
}

impl<'t, T: LearningTask, C> Policy<'t, T, C> {
    /// `policy` on `task`'s observations.
    pub fn new(task: &'t T, policy: C) -> Self {
        let values = vec![0.0; task.problem().detectors().len()];
        Self {
            task,
            policy,
            values,
        }
    }

    /// The policy of detector values.
    pub fn inner(&self) -> &C {
        &self.policy
    }
}

impl<T: LearningTask, C: Controller<[f64], Action = usize>> Controller<T::Observation>
    for Policy<'_, T, C>
{
    type Action = T::Input;
    type Error = C::Error;

    fn act(&mut self, observation: &T::Observation) -> Result<T::Input, C::Error> {
        self.task.detector_values(observation, &mut self.values);
        let action = self.policy.act(&self.values)?;
        Ok(self.task.input(action))
    }
}

#[cfg(test)]
mod tests;
