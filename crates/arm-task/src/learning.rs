//! The tracking task as a [`LearningTask`]: one endless training episode per run on the training reference stream
//! of the run's reference seed, the fixed reference and the held-out sets as the evaluation cases, and the
//! Ziegler–Nichols PID as the fixed baseline.
//!
//! A run's episode starts with the arm at rest on the training reference's start angle and the integral at 0; it is
//! never cut or ended (wrapping the position error makes full turns harmless), so [`LearningTask::reset`] is never
//! asked for by the training loop.

use control_traits::Plant;
use learning_task::{Case, LearningTask, Period, SetName};
use plant_dcmotor::{ArmState, SimError};
use serde::{Deserialize, Serialize};

use bench_base::{ProtocolTask, ResumableTask, Scored};

use crate::error::BenchError;
use crate::observe::{ErrorTracker, Errors};
use crate::pid_baseline::{self, PidTuningConfig};
use crate::reference::{ReferenceConfig, ReferenceStream};
use crate::task::{Evaluation, Task};

/// The state of the arm's training episode: the arm, the integral of the position error, the training reference
/// stream with its generator, the detector values of the current observation and the periods stepped.
#[derive(Clone, Debug)]
pub struct ArmEpisode {
    /// The arm's state.
    pub arm: ArmState,
    tracker: ErrorTracker,
    /// The training reference stream with its generator.
    pub stream: ReferenceStream,
    /// The detector values of the current observation.
    pub values: Vec<f64>,
    /// Periods stepped since the run started (the clock: the next observation is at `(periods + 1) · T_s`).
    pub periods: u64,
}

/// The saved form of an [`ArmEpisode`]: what a checkpoint holds of it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmEpisodeState {
    /// The arm's state.
    pub arm: ArmState,
    /// The integral of the position error, rad·s.
    pub integral: f64,
    /// The training reference stream with its generator.
    pub stream: ReferenceStream,
    /// The detector values of the current observation.
    pub values: Vec<f64>,
    /// Periods stepped.
    pub periods: u64,
    /// The reference's velocity at the last sample, rad/s, from which the next sample's reference acceleration is
    /// differenced (`None` before the first sample; absent in a checkpoint written before it was kept).
    #[serde(default)]
    pub last_reference_velocity: Option<f64>,
}

impl ArmEpisode {
    /// The integral of the position error, rad·s.
    pub fn integral(&self) -> f64 {
        self.tracker.integral()
    }

    /// The reference's velocity at the last sample, rad/s (`None` before the first).
    pub fn last_reference_velocity(&self) -> Option<f64> {
        self.tracker.last_reference_velocity()
    }

    /// The saved form.
    pub fn save(&self) -> ArmEpisodeState {
        ArmEpisodeState {
            arm: self.arm,
            integral: self.integral(),
            stream: self.stream.clone(),
            values: self.values.clone(),
            periods: self.periods,
            last_reference_velocity: self.tracker.last_reference_velocity(),
        }
    }
}

impl Task {
    /// The reference distribution training draws from: the training reference if set, else the evaluation's.
    pub fn training_reference(&self) -> &ReferenceConfig {
        let cfg = self.config();
        cfg.training_reference.as_ref().unwrap_or(&cfg.reference)
    }

    /// The episode a saved state describes, on this task.
    ///
    /// # Errors
    /// [`BenchError::Config`] naming what does not fit the task: the detector values (count, finiteness), the
    /// reference stream (its distribution, or a segment that does not cover the clock).
    pub fn restore_episode(&self, saved: ArmEpisodeState) -> Result<ArmEpisode, BenchError> {
        let detectors = self.config().detectors.len();
        if saved.values.len() != detectors || saved.values.iter().any(|v| !v.is_finite()) {
            return Err(BenchError::config(
                "values",
                saved.values.len(),
                "one finite value per detector",
            ));
        }
        if saved.stream.config() != self.training_reference() {
            return Err(BenchError::config(
                "stream",
                "(stream)",
                "the task's training reference",
            ));
        }
        let t = saved.periods as f64 * self.config().control_period;
        if let Err(m) = saved.stream.check_resumable(t) {
            return Err(BenchError::config("stream", "(stream)", m));
        }
        Ok(self.episode_from(saved))
    }

    /// The episode of a saved state, unchecked (a checkpoint checks it on load).
    pub fn episode_from(&self, saved: ArmEpisodeState) -> ArmEpisode {
        let mut tracker = self.tracker();
        tracker.set_integral(saved.integral);
        tracker.set_last_reference_velocity(saved.last_reference_velocity);
        ArmEpisode {
            arm: saved.arm,
            tracker,
            stream: saved.stream,
            values: saved.values,
            periods: saved.periods,
        }
    }

    /// One training period of `episode` under action `action`, its voltage applied to `plant` (the task's arm, or a
    /// perturbed or instrumented copy of it).
    ///
    /// # Errors
    /// The plant's error; the episode keeps the arm's state the plant left (its last finite one) and its clock.
    pub fn step_on<Q>(
        &self,
        plant: &Q,
        episode: &mut ArmEpisode,
        action: usize,
    ) -> Result<Period, SimError>
    where
        Q: Plant<State = ArmState, Input = f64, Error = SimError> + ?Sized,
    {
        self.step_input_on(plant, episode, self.voltages()[action])
            .map(|(period, _)| period)
    }

    /// One training period of `episode` with the voltage `input` held on `plant`: the period and the errors observed
    /// at its end (what a controller in the loop acts on next, as the PID a learner corrects).
    ///
    /// # Errors
    /// As [`Task::step_on`].
    pub fn step_input_on<Q>(
        &self,
        plant: &Q,
        episode: &mut ArmEpisode,
        input: f64,
    ) -> Result<(Period, Errors), SimError>
    where
        Q: Plant<State = ArmState, Input = f64, Error = SimError> + ?Sized,
    {
        let t = (episode.periods + 1) as f64 * self.config().control_period;
        plant.step(&mut episode.arm, input)?;
        let s = episode.arm;
        let errors = episode
            .tracker
            .observe(episode.stream.at(t), s.theta, s.omega);
        let reward = self.control().reward(&errors);
        self.detector_values(&errors, &mut episode.values);
        episode.periods += 1;
        let period = Period {
            reward,
            end: learning_task::End::Continues,
        };
        Ok((period, errors))
    }

    /// A training run's first episode ([`LearningTask::start`]) and the errors of its first observation.
    pub fn start_observed(&self, seed: u64) -> (ArmEpisode, Errors) {
        let training = self.training_reference();
        let mut stream = ReferenceStream::new(training, seed);
        let mut tracker = self.tracker();
        let arm = ArmState::at_rest(training.start_angle);
        let first = tracker.observe(stream.at(0.0), arm.theta, arm.omega);
        let mut values = vec![0.0; self.config().detectors.len()];
        self.detector_values(&first, &mut values);
        let episode = ArmEpisode {
            arm,
            tracker,
            stream,
            values,
            periods: 0,
        };
        (episode, first)
    }
}

/// The arm is resumable: its identity is its configuration, its saved episode an [`ArmEpisodeState`].
impl ResumableTask for Task {
    type Identity = crate::config::TaskConfig;
    type Saved = ArmEpisodeState;

    fn identity(&self) -> Self::Identity {
        self.config().clone()
    }

    fn save_episode(&self, episode: &ArmEpisode) -> ArmEpisodeState {
        episode.save()
    }

    fn restore_episode(&self, saved: ArmEpisodeState) -> Result<ArmEpisode, BenchError> {
        Task::restore_episode(self, saved)
    }
}

impl LearningTask for Task {
    type Observation = Errors;
    type Input = f64;
    type Episode = ArmEpisode;
    type Evaluation = Evaluation;
    type Error = SimError;
    type EvalError = BenchError;

    fn problem(&self) -> &cl_core::Problem {
        Task::problem(self)
    }

    /// The arm at rest on the training reference's start angle, the integral at 0, on the endless training stream
    /// drawn from `seed` (a run's [`crate::rng::RunSeeds::reference_seed`]).
    fn start(&self, seed: u64) -> ArmEpisode {
        self.start_observed(seed).0
    }

    /// The arm at rest on the stream's reference at the episode's clock, the integral at 0 (the arm's episodes never
    /// end, so the training loop never asks for this).
    fn reset(&self, episode: &mut ArmEpisode) {
        let t = episode.periods as f64 * self.config().control_period;
        let r = episode.stream.at(t);
        episode.arm = ArmState::at_rest(r.theta);
        episode.tracker = self.tracker();
        let first = episode.tracker.observe(r, r.theta, 0.0);
        self.detector_values(&first, &mut episode.values);
    }

    fn values<'e>(&self, episode: &'e ArmEpisode) -> &'e [f64] {
        &episode.values
    }

    fn step(&self, episode: &mut ArmEpisode, action: usize) -> Result<Period, SimError> {
        self.step_on(self.control().plant(), episode, action)
    }

    fn detector_values(&self, observation: &Errors, out: &mut [f64]) {
        Task::detector_values(self, observation, out);
    }

    fn input(&self, action: usize) -> f64 {
        self.voltages()[action]
    }

    fn cases(&self, set: SetName) -> usize {
        self.set(set).len()
    }

    fn evaluate<C, CE>(&self, case: Case, controller: &mut C) -> Result<Evaluation, BenchError>
    where
        C: control_traits::Controller<Errors, Action = f64, Error = CE>,
        BenchError: From<CE>,
    {
        let reference = match case {
            Case::Fixed => self.reference(),
            Case::Held(set, i) => &self.set(set)[i],
        };
        self.evaluate_on(reference, controller)
    }

    fn score(&self, evaluation: &Evaluation) -> f64 {
        evaluation.mse
    }

    /// The Ziegler–Nichols PID of the default ultimate-gain experiment ([`PidTuningConfig::default`]).
    fn baseline(&self, set: SetName) -> Result<Vec<f64>, BenchError> {
        let pid = pid_baseline::tune(self, &PidTuningConfig::default())?;
        pid_baseline::evaluate_set(self, pid.gains, set)
    }
}

/// The arm's evaluation is kept in a run's result; its score is its MSE.
impl Scored for Evaluation {
    fn score(&self) -> f64 {
        self.mse
    }
}

/// The protocol runs the arm; a divergence names the arm's angle and velocity.
impl ProtocolTask for Task {
    fn describe(&self, episode: &ArmEpisode) -> String {
        let state = episode.arm;
        format!("theta = {} rad, omega = {} rad/s", state.theta, state.omega)
    }
}
