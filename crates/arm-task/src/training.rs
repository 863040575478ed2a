//! One training run of the CL learner on the tracking task: the [`Episode`] of the arm, the [`ClAgent`], the endless
//! training reference and the error tracker. The protocol, checkpoints and benches all drive this one loop.
//!
//! Each run is one endless episode: the arm starts at rest on the training reference's start angle with the
//! integral at 0, and it is never reset (wrapping the position error makes full turns harmless).

use cl_core::{LearnError, Learner, LearnerConfig};
use control_traits::Plant;
use plant_dcmotor::{ArmState, SampledArm, SimError};
use rand::SeedableRng;

use crate::control::{ClAgent, Episode, Greedy, Step, StepError};
use crate::error::BenchError;
use crate::observe::{ErrorTracker, Errors};
use crate::reference::ReferenceStream;
use crate::rng::{BenchRng, RunSeeds};
use crate::task::{Evaluation, Task};

/// Why an iteration of a [`TrainingRun`] failed.
pub type IterationError = StepError<SimError, LearnError>;

/// A training run in progress: after [`TrainingRun::done`] iterations.
pub struct TrainingRun<'t> {
    task: &'t Task,
    episode: Episode<'t, SampledArm, Errors>,
    agent: ClAgent,
    stream: ReferenceStream,
    tracker: ErrorTracker,
    done: u64,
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
        let cfg = task.config();
        let training = cfg.training_reference.as_ref().unwrap_or(&cfg.reference);
        let mut stream = ReferenceStream::new(training, seeds.reference_seed);
        let mut tracker = task.tracker();
        let state = ArmState::at_rest(training.start_angle);
        let first = tracker.observe(stream.at(0.0), state.theta, state.omega);
        let episode = Episode::new(task.control(), state, &first)?;
        let agent = ClAgent::new(learner, BenchRng::seed_from_u64(seeds.learner_seed));
        Ok(Self {
            task,
            episode,
            agent,
            stream,
            tracker,
            done: 0,
        })
    }

    /// A run continued from the parts a checkpoint saved.
    ///
    /// # Errors
    /// [`BenchError::Problem`] if the saved detector values have no situation.
    pub fn resume(task: &'t Task, saved: Restore) -> Result<Self, BenchError> {
        let mut tracker = task.tracker();
        tracker.set_integral(saved.integral);
        let episode = Episode::resume(task.control(), saved.arm, saved.values)?;
        Ok(Self {
            task,
            episode,
            agent: ClAgent::new(saved.learner, saved.rng),
            stream: saved.stream,
            tracker,
            done: saved.done,
        })
    }

    /// One training iteration (select, one control period of the arm, learn).
    ///
    /// # Errors
    /// [`IterationError`]: the arm diverged, the observation has no situation, or the learner failed.
    pub fn iterate(&mut self) -> Result<Step, IterationError> {
        self.iterate_on(self.task.control().plant())
    }

    /// As [`TrainingRun::iterate`], with the chosen voltage applied to `plant` (a perturbed arm) instead of the task's.
    ///
    /// # Errors
    /// As [`TrainingRun::iterate`].
    pub fn iterate_on<Q>(&mut self, plant: &Q) -> Result<Step, IterationError>
    where
        Q: Plant<State = ArmState, Input = f64, Error = SimError> + ?Sized,
    {
        let t = (self.done + 1) as f64 * self.task.config().control_period;
        let (stream, tracker) = (&mut self.stream, &mut self.tracker);
        let step = self.episode.step_on(plant, &mut self.agent, |s| {
            tracker.observe(stream.at(t), s.theta, s.omega)
        })?;
        self.done += 1;
        Ok(step)
    }

    /// The greedy policy's evaluation on the task's reference (the training episode is left untouched).
    ///
    /// # Errors
    /// As [`evaluate_learner`].
    pub fn evaluate(&self) -> Result<Evaluation, BenchError> {
        evaluate_learner(self.task, self.agent.learner())
    }

    /// Iterations done.
    pub fn done(&self) -> u64 {
        self.done
    }

    /// The task.
    pub fn task(&self) -> &'t Task {
        self.task
    }

    /// The arm's state.
    pub fn state(&self) -> ArmState {
        *self.episode.state()
    }

    /// The learner.
    pub fn learner(&self) -> &Learner {
        self.agent.learner()
    }

    /// The learner's generator.
    pub fn rng(&self) -> &BenchRng {
        self.agent.rng()
    }

    /// The training reference stream.
    pub fn stream(&self) -> &ReferenceStream {
        &self.stream
    }

    /// The integral of the position error, rad·s.
    pub fn integral(&self) -> f64 {
        self.tracker.integral()
    }

    /// The detector values of the current situation.
    pub fn values(&self) -> &[f64] {
        self.episode.values()
    }

    /// The learner, ending the run.
    pub fn into_learner(self) -> Learner {
        self.agent.into_parts().0
    }
}

/// Evaluates the greedy policy of `learner` on the task's reference.
///
/// # Errors
/// [`BenchError::Problem`] if an observation cannot be discretized; [`BenchError::Simulation`] if the arm diverges.
pub fn evaluate_learner(task: &Task, learner: &Learner) -> Result<Evaluation, BenchError> {
    task.evaluate(&mut Greedy::new(task.control(), learner))
}
