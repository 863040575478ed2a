//! The variable-load arm as a [`LearningTask`] and a [`ResumableTask`]: its training episodes, its evaluation.

use crate::BenchError;
use arm_task::observe::{ErrorTracker, reward};
use arm_task::reference::ReferenceStream;
use bench_base::ResumableTask;
use bench_base::rng::BenchRng;
use cl_core::Problem;
use control_traits::{Controller, Plant};
use learning_task::{Case, End, LearningTask, Period, SetName};
use learning_task::{RunError, run_controller};
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

use crate::{
    ArmLoadTask, EPISODE_PERIODS, LOADS_SALT, LoadEvaluation, LoadIdentity, LoadObservation,
    LoadStepError, LoadedState, draw_schedule,
};

/// A training episode: the arm and its load, the integral of the error, the training reference stream, the
/// generator of the loads, the detector values and the run's clock.
#[derive(Clone, Debug)]
pub struct LoadEpisode {
    /// The arm and its load (`state.periods` counts this episode's periods).
    pub state: LoadedState,
    tracker: ErrorTracker,
    /// The training reference stream with its generator.
    pub stream: ReferenceStream,
    /// The generator of the next episodes' loads.
    pub loads: BenchRng,
    /// The detector values of the current observation.
    pub values: Vec<f64>,
    /// Periods since the run started (the stream's clock).
    pub clock: u64,
}

/// The saved form of a [`LoadEpisode`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedLoadEpisode {
    /// The arm and its load.
    pub state: LoadedState,
    /// The integral of the position error, rad·s.
    pub integral: f64,
    /// The training reference stream with its generator.
    pub stream: ReferenceStream,
    /// The generator of the loads.
    pub loads: BenchRng,
    /// The detector values.
    pub values: Vec<f64>,
    /// The run's clock.
    pub clock: u64,
}

impl ArmLoadTask {
    fn ts(&self) -> f64 {
        self.arm.config().control_period
    }

    /// A new episode's arm at rest on the stream's reference at `clock`, a fresh integral and a drawn schedule.
    fn begin(&self, episode: &mut LoadEpisode) {
        let r = episode.stream.at(episode.clock as f64 * self.ts());
        let load = draw_schedule(&mut episode.loads, self.range, EPISODE_PERIODS);
        episode.state = LoadedState::at_rest(r.theta, load);
        episode.tracker = self.arm.tracker();
        let first = episode.tracker.observe(r, r.theta, 0.0);
        self.arm.detector_values(&first, &mut episode.values);
    }

    /// Runs `controller` over `case` (the loop of [`LearningTask::evaluate`] for any observation error).
    ///
    /// # Errors
    /// [`BenchError::Diverged`] if the arm diverges; the controller's error.
    pub fn evaluate_case<C>(
        &self,
        case: Case,
        controller: &mut C,
    ) -> Result<LoadEvaluation, BenchError>
    where
        C: Controller<LoadObservation, Action = f64>,
        BenchError: From<C::Error>,
    {
        let c = self.case(case);
        let ts = self.ts();
        let steps = c.reference.steps(ts);
        let mut state = LoadedState::at_rest(c.reference.at(0.0).theta, c.load);
        let mut tracker = self.arm.tracker();
        let (mut sq, mut max_abs) = (0.0, 0.0f64);
        let observe = |k: usize, s: &LoadedState| {
            let reference = c.reference.at(k as f64 * ts);
            LoadObservation {
                index: k,
                reference,
                errors: tracker.observe(reference, s.arm.theta, s.arm.omega),
                state: *s,
            }
        };
        let record = |k: usize, o: &LoadObservation, _: Option<&f64>| {
            if k > 0 {
                sq += o.errors.position * o.errors.position;
                max_abs = max_abs.max(o.errors.position.abs());
            }
        };
        let run = run_controller(&self.plant, &mut state, steps, controller, observe, record);
        match run {
            Ok(()) => Ok(LoadEvaluation {
                mse: sq / steps.max(1) as f64,
                max_abs_error: max_abs,
            }),
            Err(RunError { sample, error }) => Err(match error {
                learning_task::StepError::Controller(e) => e.into(),
                learning_task::StepError::Observation(e) => e.into(),
                learning_task::StepError::Plant(e) => BenchError::Diverged {
                    config: "arm with a variable load".into(),
                    run: 0,
                    iteration: sample as u64,
                    state: format!("evaluation of {case:?}: {:?}", state),
                    source: Box::new(e),
                },
            }),
        }
    }
}

impl LearningTask for ArmLoadTask {
    type Observation = LoadObservation;
    type Input = f64;
    type Episode = LoadEpisode;
    type Evaluation = LoadEvaluation;
    type Error = LoadStepError;
    type EvalError = BenchError;

    fn problem(&self) -> &Problem {
        self.arm.problem()
    }

    /// The stream of the arm task's training reference drawn from `seed`, the loads from `seed` + a salt.
    fn start(&self, seed: u64) -> LoadEpisode {
        let mut episode = LoadEpisode {
            state: LoadedState::at_rest(0.0, crate::LoadSchedule::constant(crate::NOMINAL_LOAD)),
            tracker: self.arm.tracker(),
            stream: ReferenceStream::new(self.arm.training_reference(), seed),
            loads: BenchRng::seed_from_u64(seed.wrapping_add(LOADS_SALT)),
            values: vec![0.0; self.arm.config().detectors.len()],
            clock: 0,
        };
        self.begin(&mut episode);
        episode
    }

    fn reset(&self, episode: &mut LoadEpisode) {
        self.begin(episode);
    }

    fn values<'e>(&self, episode: &'e LoadEpisode) -> &'e [f64] {
        &episode.values
    }

    /// One period; on a plant error the arm keeps its last finite state and the clocks do not advance.
    fn step(&self, episode: &mut LoadEpisode, action: usize) -> Result<Period, LoadStepError> {
        let t = (episode.clock + 1) as f64 * self.ts();
        self.plant
            .step(&mut episode.state, self.arm.voltages()[action])?;
        let s = episode.state.arm;
        let errors = episode
            .tracker
            .observe(episode.stream.at(t), s.theta, s.omega);
        self.arm.detector_values(&errors, &mut episode.values);
        episode.clock += 1;
        let end = if episode.state.periods >= EPISODE_PERIODS {
            End::TimeLimit
        } else {
            End::Continues
        };
        Ok(Period {
            reward: reward(errors.position),
            end,
        })
    }

    fn detector_values(&self, observation: &LoadObservation, out: &mut [f64]) {
        self.arm.detector_values(&observation.errors, out);
    }

    fn input(&self, action: usize) -> f64 {
        self.arm.voltages()[action]
    }

    fn cases(&self, set: SetName) -> usize {
        self.set(set).len()
    }

    fn evaluate<C, CE>(&self, case: Case, controller: &mut C) -> Result<LoadEvaluation, BenchError>
    where
        C: Controller<LoadObservation, Action = f64, Error = CE>,
        BenchError: From<CE>,
    {
        self.evaluate_case(case, controller)
    }

    fn score(&self, evaluation: &LoadEvaluation) -> f64 {
        evaluation.mse
    }

    /// The PID tuned at the nominal load ([`crate::BASELINE`]).
    fn baseline(&self, set: SetName) -> Result<Vec<f64>, BenchError> {
        self.fixed_mse(crate::BASELINE, set)
    }
}

impl ResumableTask for ArmLoadTask {
    type Identity = LoadIdentity;
    type Saved = SavedLoadEpisode;

    fn identity(&self) -> LoadIdentity {
        LoadIdentity {
            arm: self.arm.config().clone(),
            base: *self.plant.base(),
            range: self.range,
            episode_periods: EPISODE_PERIODS,
        }
    }

    fn save_episode(&self, e: &LoadEpisode) -> SavedLoadEpisode {
        SavedLoadEpisode {
            state: e.state,
            integral: e.tracker.integral(),
            stream: e.stream.clone(),
            loads: e.loads.clone(),
            values: e.values.clone(),
            clock: e.clock,
        }
    }

    fn restore_episode(&self, saved: SavedLoadEpisode) -> Result<LoadEpisode, BenchError> {
        let [lo, hi] = self.range;
        let l = saved.state.load;
        let in_range = |m: f64| (lo..=hi).contains(&m);
        if !saved.state.arm.is_finite()
            || saved.state.periods >= EPISODE_PERIODS
            || !in_range(l.before)
            || !in_range(l.after)
        {
            return Err(BenchError::config(
                "episode",
                format!("{:?}", saved.state),
                "a finite state inside an episode, with loads in the task's range",
            ));
        }
        if saved.values.len() != self.arm.config().detectors.len()
            || saved.values.iter().any(|v| !v.is_finite())
            || !saved.integral.is_finite()
        {
            return Err(BenchError::config(
                "values",
                saved.values.len(),
                "one finite value per detector and a finite integral",
            ));
        }
        if saved.stream.config() != self.arm.training_reference() {
            return Err(BenchError::config(
                "stream",
                "(stream)",
                "the task's training reference",
            ));
        }
        let t = saved.clock as f64 * self.ts();
        saved
            .stream
            .check_resumable(t)
            .map_err(|m| BenchError::config("stream", "(stream)", m))?;
        let mut tracker = self.arm.tracker();
        tracker.set_integral(saved.integral);
        Ok(LoadEpisode {
            state: saved.state,
            tracker,
            stream: saved.stream,
            loads: saved.loads,
            values: saved.values,
            clock: saved.clock,
        })
    }
}

/// An evaluation as a protocol run's result keeps it (`cl_experiment::protocol`); its score is the MSE.
impl bench_base::Scored for LoadEvaluation {
    fn score(&self) -> f64 {
        self.mse
    }
}

/// A divergence names the arm's state and its load (`cl_experiment::protocol`, which `cl-suite train` runs).
impl bench_base::ProtocolTask for ArmLoadTask {
    fn describe(&self, episode: &LoadEpisode) -> String {
        let s = &episode.state;
        format!(
            "theta = {} rad, omega = {} rad/s, load {} kg",
            s.arm.theta,
            s.arm.omega,
            s.mass()
        )
    }
}
