//! One training run of any agent of detector values on the tracking task, and its greedy policy as a controller.
//!
//! [`AgentRun`] is [`arm_task::training::TrainingRun`] for agents that observe the detector values themselves rather
//! than CL's situation: the same endless training stream of the run's reference seed, the same start at rest,
//! the same error tracker and reward, one control period per iteration (explore, step, observe, learn).

use control_traits::{Agent, Controller, End, Transition};
use plant_dcmotor::ArmState;

use arm_task::error::BenchError;
use arm_task::observe::{ErrorTracker, Errors};
use arm_task::reference::{Reference, ReferenceStream};
use arm_task::task::{Evaluation, Task};

/// A training run of `agent` in progress.
pub struct AgentRun<'t, A> {
    pub(crate) task: &'t Task,
    pub(crate) agent: A,
    pub(crate) stream: ReferenceStream,
    pub(crate) tracker: ErrorTracker,
    pub(crate) state: ArmState,
    pub(crate) values: Vec<f64>,
    pub(crate) next: Vec<f64>,
    pub(crate) done: u64,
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
