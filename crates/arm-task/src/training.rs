//! One training run of the CL learner on the tracking task: the one training loop ([`learning_task::Run`]) of the
//! [`ClAgent`] on the arm's [`LearningTask`](learning_task::LearningTask), with the arm's accessors. The Python
//! package and the benches drive it; the protocol (`cl_experiment::protocol`) drives the same `Run` of the same
//! agent directly, generic over the task and the agent.
//!
//! Each run is one endless episode: the arm starts at rest on the training reference's start angle with the
//! integral at 0, and it is never reset (wrapping the position error makes full turns harmless).

use cl_core::{LearnError, Learner, LearnerConfig};
use control_traits::Plant;
use learning_task::Run;
use plant_dcmotor::{ArmState, SimError};
use rand::SeedableRng;

use crate::control::{ClAgent, Greedy, Step, StepError};
use crate::error::BenchError;
use crate::learning::ArmEpisodeState;
use crate::reference::ReferenceStream;
use crate::rng::{BenchRng, RunSeeds};
use crate::task::{Evaluation, Task};

/// Why an iteration of a [`TrainingRun`] failed.
pub type IterationError = StepError<SimError, LearnError>;

/// A training run in progress: after [`TrainingRun::done`] iterations.
pub struct TrainingRun<'t> {
    run: Run<'t, Task, ClAgent>,
}

/// The parts of a run that a checkpoint restores.
#[derive(Clone, Debug)]
pub struct Restore {
    /// The learner.
    pub learner: Learner,
    /// The learner's generator.
    pub rng: BenchRng,
    /// The training reference stream with its generator.
    pub stream: ReferenceStream,
    /// The arm's state.
    pub arm: ArmState,
    /// The integral of the position error, rad·s.
    pub integral: f64,
    /// The detector values of the current situation.
    pub values: Vec<f64>,
    /// Iterations done.
    pub done: u64,
    /// The reference's velocity at the last sample, rad/s ([`TrainingRun::last_reference_velocity`]), from which the
    /// next sample's reference acceleration is differenced.
    pub last_reference_velocity: Option<f64>,
}

impl<'t> TrainingRun<'t> {
    /// A fresh run of `config` on `task` with `seeds`.
    ///
    /// # Errors
    /// [`BenchError::LearnerConfig`] if `cl-core` rejects the configuration, [`BenchError::Problem`] if the first
    /// observation has no situation.
    pub fn new(
        task: &'t Task,
        config: &LearnerConfig,
        seeds: RunSeeds,
    ) -> Result<Self, BenchError> {
        let learner = Learner::new(task.problem().clone(), config.check()?);
        let agent = ClAgent::new(learner, BenchRng::seed_from_u64(seeds.learner_seed));
        let run = Run::new(task, agent, seeds.reference_seed)?;
        Ok(Self { run })
    }

    /// A run continued from the parts a checkpoint saved.
    ///
    /// # Errors
    /// [`BenchError::Problem`] if the saved detector values have no situation.
    pub fn resume(task: &'t Task, saved: Restore) -> Result<Self, BenchError> {
        let episode = task.episode_from(ArmEpisodeState {
            arm: saved.arm,
            integral: saved.integral,
            stream: saved.stream,
            values: saved.values,
            periods: saved.done,
            last_reference_velocity: saved.last_reference_velocity,
        });
        let agent = ClAgent::new(saved.learner, saved.rng);
        let run = Run::resume(task, episode, agent, saved.done)?;
        Ok(Self { run })
    }

    /// One training iteration (select, one control period of the arm, learn).
    ///
    /// # Errors
    /// [`IterationError`]: the arm diverged, the observation has no situation, or the learner failed.
    pub fn iterate(&mut self) -> Result<Step, IterationError> {
        self.run.iterate()
    }

    /// As [`TrainingRun::iterate`], with the chosen voltage applied to `plant` (a perturbed arm) instead of the task's.
    ///
    /// # Errors
    /// As [`TrainingRun::iterate`].
    pub fn iterate_on<Q>(&mut self, plant: &Q) -> Result<Step, IterationError>
    where
        Q: Plant<State = ArmState, Input = f64, Error = SimError> + ?Sized,
    {
        self.run
            .iterate_with(|task, episode, action| task.step_on(plant, episode, action))
    }

    /// The greedy policy's evaluation on the task's reference (the training episode is left untouched).
    ///
    /// # Errors
    /// As [`evaluate_learner`].
    pub fn evaluate(&self) -> Result<Evaluation, BenchError> {
        evaluate_learner(self.task(), self.learner())
    }

    /// Iterations done.
    pub fn done(&self) -> u64 {
        self.run.done()
    }

    /// The task.
    pub fn task(&self) -> &'t Task {
        self.run.task()
    }

    /// The arm's state.
    pub fn state(&self) -> ArmState {
        self.run.episode().arm
    }

    /// The learner.
    pub fn learner(&self) -> &Learner {
        self.run.agent().learner()
    }

    /// The learner's generator.
    pub fn rng(&self) -> &BenchRng {
        self.run.agent().rng()
    }

    /// The training reference stream.
    pub fn stream(&self) -> &ReferenceStream {
        &self.run.episode().stream
    }

    /// The integral of the position error, rad·s.
    pub fn integral(&self) -> f64 {
        self.run.episode().integral()
    }

    /// The detector values of the current situation.
    pub fn values(&self) -> &[f64] {
        &self.run.episode().values
    }

    /// The reference's velocity at the last sample, rad/s (`None` before the first).
    pub fn last_reference_velocity(&self) -> Option<f64> {
        self.run.episode().last_reference_velocity()
    }

    /// The learner, ending the run.
    pub fn into_learner(self) -> Learner {
        self.run.into_parts().1.into_parts().0
    }
}

/// Evaluates the greedy policy of `learner` on the task's reference.
///
/// # Errors
/// [`BenchError::Problem`] if an observation cannot be discretized; [`BenchError::Simulation`] if the arm diverges.
pub fn evaluate_learner(task: &Task, learner: &Learner) -> Result<Evaluation, BenchError> {
    task.evaluate(&mut Greedy::new(task.control(), learner))
}
