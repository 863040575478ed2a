//! Any plant as a learning task: [`ControlTask`] ties a [`Plant`] to the learner's [`Problem`], with the caller's
//! mapping from observations to detector values, the caller's reward and, for an episodic task, which observations
//! are terminal; [`ClAgent`] is the CL learner as an agent (of situations, and as the one training loop
//! [`learning_task::Run`] drives it), [`Greedy`] and [`ClPolicy`] its greedy policy, and [`run_controller`] the one
//! evaluation loop.
//!
//! One step is one control period: the controller (or the agent) sees the observation at t_k, the plant holds the
//! chosen input over [t_k, t_{k+1}), and the observation at t_{k+1} gives the reward and the next situation.
//! What an observation is (a plant state, tracking errors) and how it is produced (from a reference, a clock)
//! stays with the caller: the loops only ask for it through a closure.

use std::fmt;
use std::sync::Arc;

use cl_core::{GreedyMemo, LearnError, Learner, Problem, ProblemError, Situation};
use control_traits::{Agent, Controller, End, Plant, Transition};
use rand::Rng;

pub use learning_task::{RunError, Step, StepError, run_controller};

use crate::rng::BenchRng;

/// The observation → detector values mapping of a task: writes one value per detector, in detector order.
pub type DetectorValues<O> = Arc<dyn Fn(&O, &mut [f64]) + Send + Sync>;
/// The reward of a task: the reward for arriving at an observation.
pub type Reward<O> = Arc<dyn Fn(&O) -> f64 + Send + Sync>;
/// Which observations of an episodic task are terminal.
pub type Terminal<O> = Arc<dyn Fn(&O) -> bool + Send + Sync>;

/// A plant with a finite set of inputs, the learner's problem over them, what the detectors read from an
/// observation of type `O` and the reward.
pub struct ControlTask<P: Plant, O> {
    plant: P,
    problem: Problem,
    inputs: Vec<P::Input>,
    detectors: DetectorValues<O>,
    reward: Reward<O>,
    terminal: Option<Terminal<O>>,
}

impl<P: Plant + Clone, O> Clone for ControlTask<P, O>
where
    P::Input: Clone,
{
    fn clone(&self) -> Self {
        Self {
            plant: self.plant.clone(),
            problem: self.problem.clone(),
            inputs: self.inputs.clone(),
            detectors: Arc::clone(&self.detectors),
            reward: Arc::clone(&self.reward),
            terminal: self.terminal.clone(),
        }
    }
}

impl<P: Plant + fmt::Debug, O> fmt::Debug for ControlTask<P, O>
where
    P::Input: fmt::Debug,
{
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ControlTask")
            .field("plant", &self.plant)
            .field("problem", &self.problem)
            .field("inputs", &self.inputs)
            .finish_non_exhaustive()
    }
}

impl<P: Plant, O> ControlTask<P, O>
where
    P::Input: Clone,
{
    /// The task of driving `plant` with one of `inputs` (action `a` applies `inputs[a]`), discretized by `problem`.
    ///
    /// `detectors(observation, out)` writes the value of each of the problem's detectors; `reward(observation)` is
    /// the reward for arriving at `observation`.
    ///
    /// # Errors
    /// [`ProblemError::Actions`] if the problem's number of actions is not the number of inputs.
    pub fn new(
        plant: P,
        problem: Problem,
        inputs: Vec<P::Input>,
        detectors: impl Fn(&O, &mut [f64]) + Send + Sync + 'static,
        reward: impl Fn(&O) -> f64 + Send + Sync + 'static,
    ) -> Result<Self, ProblemError> {
        if problem.num_actions() != inputs.len() {
            return Err(ProblemError::Actions {
                reason: format!(
                    "the problem has {} actions but the task {} inputs",
                    problem.num_actions(),
                    inputs.len()
                ),
            });
        }
        Ok(Self {
            plant,
            problem,
            inputs,
            detectors: Arc::new(detectors),
            reward: Arc::new(reward),
            terminal: None,
        })
    }

    /// The task with `terminal(observation)` saying which observations end an episode (a fallen pendulum, a goal
    /// reached). Without it no observation is terminal (the arm's tracking task never ends).
    pub fn with_terminal(mut self, terminal: impl Fn(&O) -> bool + Send + Sync + 'static) -> Self {
        self.terminal = Some(Arc::new(terminal));
        self
    }

    /// Whether `observation` ends an episode.
    pub fn is_terminal(&self, observation: &O) -> bool {
        self.terminal.as_ref().is_some_and(|t| t(observation))
    }

    /// The plant.
    pub fn plant(&self) -> &P {
        &self.plant
    }

    /// The learner's problem.
    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// The inputs, one per action.
    pub fn inputs(&self) -> &[P::Input] {
        &self.inputs
    }

    /// Writes the detector values of `observation` into `out` (one per detector).
    pub fn detector_values(&self, observation: &O, out: &mut [f64]) {
        (self.detectors)(observation, out);
    }

    /// The reward for arriving at `observation`.
    pub fn reward(&self, observation: &O) -> f64 {
        (self.reward)(observation)
    }

    /// The learner's situation for `observation`, with its detector values left in `values`.
    ///
    /// # Errors
    /// [`ProblemError`] for a wrong number of values or a non-finite value.
    pub fn situation(
        &self,
        observation: &O,
        values: &mut [f64],
    ) -> Result<Situation, ProblemError> {
        self.detector_values(observation, values);
        self.problem.situation(values)
    }

    /// Advances `state` by one control period under action `action`'s input.
    ///
    /// # Errors
    /// The plant's error.
    ///
    /// # Panics
    /// If `action` is not below the number of inputs.
    pub fn step(&self, state: &mut P::State, action: usize) -> Result<(), P::Error> {
        self.plant.step(state, self.inputs[action].clone())
    }
}

/// The CL learner as an [`Agent`] on situations: it explores with [`Learner::select`] and acts greedily with
/// [`Learner::greedy`]; the actions are indices into the task's inputs.
#[derive(Clone, Debug)]
pub struct ClAgent<R: Rng = BenchRng> {
    learner: Learner,
    rng: R,
}

impl<R: Rng> ClAgent<R> {
    /// The agent learning with `learner` and drawing from `rng`.
    pub fn new(learner: Learner, rng: R) -> Self {
        Self { learner, rng }
    }

    /// The learner.
    pub fn learner(&self) -> &Learner {
        &self.learner
    }

    /// The generator.
    pub fn rng(&self) -> &R {
        &self.rng
    }

    /// The learner and the generator.
    pub fn into_parts(self) -> (Learner, R) {
        (self.learner, self.rng)
    }
}

impl<R: Rng> Controller<Situation> for ClAgent<R> {
    type Action = usize;
    type Error = LearnError;

    fn act(&mut self, situation: &Situation) -> Result<usize, LearnError> {
        self.learner.greedy(situation)
    }
}

impl<R: Rng> Agent<Situation> for ClAgent<R> {
    fn explore(&mut self, situation: &Situation) -> Result<usize, LearnError> {
        self.learner.select(situation, &mut self.rng)
    }

    /// [`Learner::learn`], or [`Learner::learn_terminal`] into a terminal situation (equation 3 without its second
    /// term). A time limit bootstraps from `next` as a continuing step does.
    fn learn(&mut self, t: Transition<'_, Situation, usize>) -> Result<(), LearnError> {
        match t.end {
            End::Terminal => {
                self.learner
                    .learn_terminal(t.observation, t.action, t.reward, &mut self.rng)
            }
            End::Continues | End::TimeLimit => {
                self.learner
                    .learn(t.observation, t.action, t.reward, t.next, &mut self.rng)
            }
        }
    }
}

/// The CL learner as the training loop drives it: its percept is the situation of the detector values, its greedy
/// policy [`ClPolicy`] (one memo of greedy actions per evaluation).
impl<R: Rng> learning_task::TaskAgent for ClAgent<R> {
    type Percept = Situation;
    type Error = LearnError;
    type PolicyError = ProblemError;
    type Policy<'a>
        = ClPolicy<'a>
    where
        Self: 'a;

    fn percept(&self, values: &[f64]) -> Result<Situation, ProblemError> {
        self.learner.problem().situation(values)
    }

    fn perceive(&self, values: &[f64], percept: &mut Situation) -> Result<(), ProblemError> {
        *percept = self.learner.problem().situation(values)?;
        Ok(())
    }

    fn explore(&mut self, situation: &Situation) -> Result<usize, LearnError> {
        Agent::explore(self, situation)
    }

    fn learn(&mut self, t: Transition<'_, Situation, usize>) -> Result<(), LearnError> {
        Agent::learn(self, t)
    }

    fn policy(&mut self) -> ClPolicy<'_> {
        ClPolicy::new(&self.learner)
    }
}

/// A learner's greedy policy as a [`Controller`] of detector values: values → situation → [`GreedyMemo::greedy`].
///
/// Each situation's action is kept while the policy lives (the learner is borrowed, so it cannot change).
pub struct ClPolicy<'a> {
    problem: &'a Problem,
    memo: GreedyMemo<'a>,
}

impl<'a> ClPolicy<'a> {
    /// The greedy policy of `learner`.
    pub fn new(learner: &'a Learner) -> Self {
        Self {
            problem: learner.problem(),
            memo: GreedyMemo::new(learner),
        }
    }

    /// The memo of the actions so far.
    pub fn memo(&self) -> &GreedyMemo<'a> {
        &self.memo
    }
}

impl Controller<[f64]> for ClPolicy<'_> {
    type Action = usize;
    type Error = ProblemError;

    fn act(&mut self, values: &[f64]) -> Result<usize, ProblemError> {
        let s = self.problem.situation(values)?;
        Ok(self.memo.greedy(&s))
    }
}

/// A learner's greedy policy as a [`Controller`] of a task's observations: detector values → situation → action → input.
///
/// Each situation's action is kept while the policy lives ([`GreedyMemo`]: the learner is borrowed, so it cannot
/// change), and one policy may run over several references in turn: the actions are [`Learner::greedy`]'s.
pub struct Greedy<'a, P: Plant, O> {
    task: &'a ControlTask<P, O>,
    memo: GreedyMemo<'a>,
    values: Vec<f64>,
}

impl<'a, P: Plant, O> Greedy<'a, P, O>
where
    P::Input: Clone,
{
    /// The greedy policy of `learner` on `task`.
    pub fn new(task: &'a ControlTask<P, O>, learner: &'a Learner) -> Self {
        Self::with_memo(task, GreedyMemo::new(learner))
    }

    /// The greedy policy of `memo`'s learner on `task`, asking `memo` (which may hold answers already, or keep none).
    pub fn with_memo(task: &'a ControlTask<P, O>, memo: GreedyMemo<'a>) -> Self {
        let values = vec![0.0; task.problem().detectors().len()];
        Self { task, memo, values }
    }

    /// The memo of the actions so far.
    pub fn memo(&self) -> &GreedyMemo<'a> {
        &self.memo
    }
}

impl<P: Plant, O> Controller<O> for Greedy<'_, P, O>
where
    P::Input: Clone,
{
    type Action = P::Input;
    type Error = ProblemError;

    fn act(&mut self, observation: &O) -> Result<P::Input, ProblemError> {
        let s = self.task.situation(observation, &mut self.values)?;
        Ok(self.task.inputs()[self.memo.greedy(&s)].clone())
    }
}

#[cfg(test)]
mod tests;
