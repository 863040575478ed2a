//! A task of one's own on another plant: balancing an inverted pendulum, built from the harness's public API only.
//!
//! The plant is a torque-driven pendulum, θ measured from upright: θ'' = (g/l) sin θ − b θ' + u / (m l²),
//! sampled every 50 ms (ten semi-implicit Euler steps of 5 ms), the torque limited to ±5 N·m.
//! The learner sees two detectors (the wrapped angle and the angular velocity), chooses one of seven torques and
//! is rewarded −|θ| after each period. Training runs episodes of [`PERIODS`] periods from random starts near
//! upright, drawn from the run's seed; the end of an episode is a truncation by the time limit
//! ([`End::TimeLimit`]: the last transition bootstraps like any other), not a terminal state.
//! The evaluation cases are fixed starts: one fixed case, 4 tuning and 10 test starts drawn from their own seeds;
//! the score is the mean θ² over an episode, and the baseline a hand-written PD law.
//!
//! As a [`LearningTask`] it runs through the harness as the arm does: [`learning_task::Run`] trains any agent on
//! it, `cl_experiment::run_file` saves and resumes a run exactly ([`ResumableTask`]), and
//! `cl_compare::drive` scores an agent on its sets at checkpoints, and `cl_experiment::protocol` runs the
//! protocol on it ([`ProtocolTask`]: independent runs, evaluations at checkpoints, reward windows, checkpoint files
//! and resume). The crate takes from the harness only `learning-task` and `bench-base` (the error type, the
//! generator, [`ResumableTask`], [`ProtocolTask`]), nothing of the arm.

use std::f64::consts::PI;

use bench_base::error::BenchError;
use bench_base::rng::BenchRng;
use bench_base::{ProtocolTask, ResumableTask, Scored};
use cl_core::{Detector, Problem};
use control_traits::{Controller, Plant};
use learning_task::{Case, End, LearningTask, Period, SetName};
use learning_task::{RunError, run_controller};
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

/// Control periods per episode (5 s).
pub const PERIODS: u64 = 100;
/// The torques of the seven actions, N·m.
pub const TORQUES: [f64; 7] = [-5.0, -3.0, -1.0, 0.0, 1.0, 3.0, 5.0];
/// The seeds of the tuning starts (4) and of the test starts (10).
const SET_SEEDS: [(SetName, u64, usize); 2] = [(SetName::Tuning, 101, 4), (SetName::Test, 201, 10)];

/// The pendulum's angle from upright (rad) and angular velocity (rad/s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// Angle from upright, rad.
    pub theta: f64,
    /// Angular velocity, rad/s.
    pub omega: f64,
}

/// A torque-driven pendulum, one control period per step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pendulum {
    /// Gravity over length g/l, 1/s².
    pub gravity: f64,
    /// Viscous damping b, 1/s.
    pub damping: f64,
    /// Torque limit, N·m (m l² = 1 kg·m²).
    pub max_torque: f64,
}

impl Pendulum {
    /// g/l = 9.81 1/s², b = 0.1 1/s, ±5 N·m.
    pub fn standard() -> Self {
        Self {
            gravity: 9.81,
            damping: 0.1,
            max_torque: 5.0,
        }
    }
}

/// A non-finite torque or state.
#[derive(Debug, thiserror::Error)]
#[error("the pendulum left the finite numbers (torque {torque} N·m, theta {theta} rad)")]
pub struct Diverged {
    torque: f64,
    theta: f64,
}

impl Plant for Pendulum {
    type State = State;
    type Input = f64;
    type Error = Diverged;

    fn step(&self, s: &mut State, torque: f64) -> Result<(), Diverged> {
        let u = torque.clamp(-self.max_torque, self.max_torque);
        for _ in 0..10 {
            let accel = self.gravity * s.theta.sin() - self.damping * s.omega + u;
            s.omega += 0.005 * accel;
            s.theta += 0.005 * s.omega;
        }
        if s.theta.is_finite() && s.omega.is_finite() && torque.is_finite() {
            Ok(())
        } else {
            Err(Diverged {
                torque,
                theta: s.theta,
            })
        }
    }
}

/// The angle wrapped to (−π, π].
pub fn wrapped(theta: f64) -> f64 {
    let y = theta.rem_euclid(2.0 * PI);
    if y > PI { y - 2.0 * PI } else { y }
}

/// A start near upright drawn from `rng`.
fn draw_start(rng: &mut BenchRng) -> State {
    State {
        theta: rng.random_range(-0.4..0.4),
        omega: rng.random_range(-0.5..0.5),
    }
}

/// A training episode: the pendulum, the generator of starts, the detector values and the periods of this episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Episode {
    /// The pendulum's state.
    pub state: State,
    /// The generator of the next episodes' starts.
    pub starts: BenchRng,
    /// The detector values of the current observation.
    pub values: Vec<f64>,
    /// Periods of this episode so far.
    pub periods: u64,
}

/// The balancing task: the pendulum, two detectors of 15 bins, seven torques, reward −|θ|.
#[derive(Clone, Debug)]
pub struct Balance {
    plant: Pendulum,
    problem: Problem,
    tuning: Vec<State>,
    test: Vec<State>,
}

/// One evaluation: the mean θ² over the samples after each action, rad².
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Mean θ², rad².
    pub mean_square_angle: f64,
}

impl Balance {
    /// The task on `plant`.
    ///
    /// # Errors
    /// [`BenchError::Problem`] if `cl-core` rejects the detectors (it does not for these).
    pub fn new(plant: Pendulum) -> Result<Self, BenchError> {
        let detectors = vec![
            Detector::uniform("theta", 15, -0.6, 0.6)?,
            Detector::uniform("omega", 15, -3.0, 3.0)?,
        ];
        let actions = TORQUES.iter().map(|u| format!("{u:+} N·m")).collect();
        let problem = Problem::new(detectors, actions, &[])?;
        let set = |seed: u64, count: usize| {
            let mut rng = BenchRng::seed_from_u64(seed);
            (0..count).map(|_| draw_start(&mut rng)).collect()
        };
        let [(_, a, n), (_, b, m)] = SET_SEEDS;
        Ok(Self {
            plant,
            problem,
            tuning: set(a, n),
            test: set(b, m),
        })
    }

    /// The plant.
    pub fn plant(&self) -> &Pendulum {
        &self.plant
    }

    /// The start of `case`.
    pub fn case_start(&self, case: Case) -> State {
        match case {
            Case::Fixed => State {
                theta: 0.3,
                omega: 0.0,
            },
            Case::Held(SetName::Tuning, i) => self.tuning[i],
            Case::Held(SetName::Test, i) => self.test[i],
        }
    }

    fn observe(state: &State, out: &mut [f64]) {
        out[0] = wrapped(state.theta);
        out[1] = state.omega;
    }
}

/// The hand-written baseline: u = −k_p θ − k_d ω (the plant clips it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pd {
    /// Proportional gain, N·m/rad.
    pub kp: f64,
    /// Derivative gain, N·m·s/rad.
    pub kd: f64,
}

impl Pd {
    /// The task's baseline: k_p = 20 N·m/rad, k_d = 4 N·m·s/rad.
    pub const BASELINE: Self = Self { kp: 20.0, kd: 4.0 };
}

impl Controller<State> for Pd {
    type Action = f64;
    type Error = BenchError;

    fn act(&mut self, s: &State) -> Result<f64, BenchError> {
        Ok(-self.kp * wrapped(s.theta) - self.kd * s.omega)
    }
}

impl LearningTask for Balance {
    type Observation = State;
    type Input = f64;
    type Episode = Episode;
    type Evaluation = Evaluation;
    type Error = Diverged;
    type EvalError = BenchError;

    fn problem(&self) -> &Problem {
        &self.problem
    }

    fn start(&self, seed: u64) -> Episode {
        let mut starts = BenchRng::seed_from_u64(seed);
        let state = draw_start(&mut starts);
        let mut values = vec![0.0; 2];
        Self::observe(&state, &mut values);
        Episode {
            state,
            starts,
            values,
            periods: 0,
        }
    }

    fn reset(&self, episode: &mut Episode) {
        episode.state = draw_start(&mut episode.starts);
        episode.periods = 0;
        Self::observe(&episode.state, &mut episode.values);
    }

    fn values<'e>(&self, episode: &'e Episode) -> &'e [f64] {
        &episode.values
    }

    fn step(&self, episode: &mut Episode, action: usize) -> Result<Period, Diverged> {
        self.plant.step(&mut episode.state, TORQUES[action])?;
        episode.periods += 1;
        Self::observe(&episode.state, &mut episode.values);
        let end = if episode.periods >= PERIODS {
            End::TimeLimit
        } else {
            End::Continues
        };
        Ok(Period {
            reward: -wrapped(episode.state.theta).abs(),
            end,
        })
    }

    fn detector_values(&self, observation: &State, out: &mut [f64]) {
        Self::observe(observation, out);
    }

    fn input(&self, action: usize) -> f64 {
        TORQUES[action]
    }

    fn cases(&self, set: SetName) -> usize {
        match set {
            SetName::Tuning => self.tuning.len(),
            SetName::Test => self.test.len(),
        }
    }

    fn evaluate<C, CE>(&self, case: Case, controller: &mut C) -> Result<Evaluation, BenchError>
    where
        C: Controller<State, Action = f64, Error = CE>,
        BenchError: From<CE>,
    {
        let mut state = self.case_start(case);
        let (mut sum, mut n) = (0.0, 0u64);
        let record = |k: usize, s: &State, _: Option<&f64>| {
            if k > 0 {
                sum += wrapped(s.theta).powi(2);
                n += 1;
            }
        };
        let run = run_controller(
            &self.plant,
            &mut state,
            PERIODS as usize,
            controller,
            |_, s| *s,
            record,
        );
        match run {
            Ok(()) => Ok(Evaluation {
                mean_square_angle: sum / n.max(1) as f64,
            }),
            Err(RunError { sample, error }) => Err(match error {
                learning_task::StepError::Controller(e) => e.into(),
                learning_task::StepError::Observation(e) => e.into(),
                learning_task::StepError::Plant(e) => BenchError::Diverged {
                    config: "pendulum".into(),
                    run: 0,
                    iteration: sample as u64,
                    state: format!("evaluation of {case:?}"),
                    source: Box::new(e),
                },
            }),
        }
    }

    fn score(&self, evaluation: &Evaluation) -> f64 {
        evaluation.mean_square_angle
    }

    /// The PD law [`Pd::BASELINE`].
    fn baseline(&self, set: SetName) -> Result<Vec<f64>, BenchError> {
        (0..self.cases(set))
            .map(|i| {
                let e = self.evaluate(Case::Held(set, i), &mut { Pd::BASELINE })?;
                Ok(e.mean_square_angle)
            })
            .collect()
    }
}

impl ResumableTask for Balance {
    type Identity = Pendulum;
    type Saved = Episode;

    fn identity(&self) -> Pendulum {
        self.plant.clone()
    }

    fn save_episode(&self, episode: &Episode) -> Episode {
        episode.clone()
    }

    fn restore_episode(&self, saved: Episode) -> Result<Episode, BenchError> {
        let finite = [saved.state.theta, saved.state.omega]
            .iter()
            .chain(&saved.values)
            .all(|v| v.is_finite());
        if saved.values.len() != 2 || !finite || saved.periods >= PERIODS {
            return Err(BenchError::config(
                "episode",
                "(state)",
                "a finite state, two detector values and fewer periods than an episode's",
            ));
        }
        Ok(saved)
    }
}

/// An evaluation as a protocol run's result keeps it; its score is the mean θ².
impl Scored for Evaluation {
    fn score(&self) -> f64 {
        self.mean_square_angle
    }
}

/// A divergence names the pendulum's state.
impl ProtocolTask for Balance {
    fn describe(&self, episode: &Episode) -> String {
        format!(
            "theta = {} rad, omega = {} rad/s",
            episode.state.theta, episode.state.omega
        )
    }
}
