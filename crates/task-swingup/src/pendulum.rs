//! The torque-limited pendulum's swing-up and balance as a [`LearningTask`].
//!
//! The plant is [`SampledPendulum`] (RK4, 50 ms periods) with Gymnasium's `Pendulum-v1` parameters by default:
//! a 1 kg, 1 m rod, g = 10 m/s², a torque limit of 2 N·m against a gravity torque of 5 N·m, so that every
//! controller must swing the rod up before it can balance it. θ is measured from upright (π hangs down).
//!
//! - **Starts**: θ = π + U(−[`START_ANGLE`], [`START_ANGLE`]), θ̇ = U(−[`START_SPEED`], [`START_SPEED`]), around
//!   hanging. Training draws them from the run's seed; the tuning (5) and test (10) starts are drawn from their own
//!   seeds and never from a training run's; the fixed case is the hanging rest.
//! - **Actions**: five torques, [`TORQUE_LEVELS`] times the limit (−2, −1, 0, 1, 2 N·m for the rod).
//! - **Reward**: minus Gymnasium's cost of the period, `wrap(θ)² + 0.1 θ̇² + 0.001 u²` at the state where the
//!   torque `u` (saturated) is applied ([`cost`]).
//! - **Episodes**: [`PERIODS`] periods (10 s, Gymnasium's 200 steps), cut by [`End::TimeLimit`]: the pendulum
//!   has no terminal state, so the last transition bootstraps like any other.
//! - **Detectors**: the wrapped angle (24 bins of 15°), the angular velocity (16 bins of 1 rad/s over ±8 rad/s)
//!   and the mechanical energy (12 bins of 1 J over [−5, 7] J for the rod, an edge at the upright energy): the
//!   swing-up is a law of the energy and the sign of the velocity, which CL can categorise on two detectors,
//!   while the balance near the top is a law of the angle and the velocity.
//! - **Score**: the mean cost per period of an evaluation ([`Evaluation::mean_cost`]), lower is better; the
//!   baseline is [`ctrl_swingup::PendulumSwingUp`] with its default design (energy pumping, then an LQR).

use std::f64::consts::PI;

use bench_base::ResumableTask;
use bench_base::error::BenchError;
use bench_base::rng::BenchRng;
use cl_core::{Detector, Problem};
use control_traits::{Controller, Plant};
use ctrl_swingup::{PendulumSwingUp, PendulumSwingUpConfig};
use learning_task::{Case, End, LearningTask, Period, SetName};
use learning_task::{RunError, run_controller};
use plant_pendulum::{PendulumParams, PendulumState, SampledPendulum, StepError, wrap_angle};
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::Evaluation;

/// Control periods per episode and per evaluation (10 s at 50 ms).
pub const PERIODS: u64 = 200;
/// The torques of the five actions, as fractions of the torque limit.
pub const TORQUE_LEVELS: [f64; 5] = [-1.0, -0.5, 0.0, 0.5, 1.0];
/// Half-width of the starts' angle around hanging, rad.
pub const START_ANGLE: f64 = 1.0;
/// Half-width of the starts' angular velocity, rad/s.
pub const START_SPEED: f64 = 1.0;
/// A period counts as upright in [`Evaluation::upright`] when it starts within this angle of the top, rad.
pub const UPRIGHT_ANGLE: f64 = 0.1;
/// The seeds and sizes of the tuning and test starts.
const SET_SEEDS: [(SetName, u64, usize); 2] = [(SetName::Tuning, 301, 5), (SetName::Test, 401, 10)];

/// Gymnasium's `Pendulum-v1` cost of applying `torque` (saturated at `±limit`) at `state`:
/// `wrap(θ)² + 0.1 θ̇² + 0.001 u²`.
pub fn cost(state: &PendulumState, torque: f64, limit: f64) -> f64 {
    let u = torque.clamp(-limit, limit);
    let th = wrap_angle(state.theta);
    th * th + 0.1 * state.omega * state.omega + 0.001 * (u * u)
}

/// What names the task in a saved run: the pendulum's parameters and its sampling.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SwingIdentity {
    /// Mass, kg.
    pub mass: f64,
    /// Pivot to centre of mass, m.
    pub com_distance: f64,
    /// Inertia about the pivot, kg·m².
    pub inertia: f64,
    /// Viscous damping, N·m·s/rad.
    pub damping: f64,
    /// Gravity, m/s².
    pub gravity: f64,
    /// Torque limit, N·m.
    pub torque_limit: f64,
    /// Control period, s.
    pub period: f64,
    /// RK4 steps per period.
    pub substeps: u32,
}

/// A training episode: the pendulum's state, the generator of the next starts, the detector values and the
/// periods of this episode so far.
#[derive(Clone, Debug, PartialEq)]
pub struct SwingEpisode {
    /// The pendulum's state.
    pub state: PendulumState,
    /// The generator of the next episodes' starts.
    pub starts: BenchRng,
    /// The detector values of the current observation (angle, velocity, energy).
    pub values: [f64; 3],
    /// Periods of this episode so far.
    pub periods: u64,
}

/// The saved form of a [`SwingEpisode`] (the detector values are recomputed on restore).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SavedSwingEpisode {
    /// Angle from upright, rad.
    pub theta: f64,
    /// Angular velocity, rad/s.
    pub omega: f64,
    /// The generator of the next episodes' starts.
    pub starts: BenchRng,
    /// Periods of the episode so far.
    pub periods: u64,
}

/// The do-nothing reference: no torque (the pendulum swings about hanging, damped or not).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NoTorque;

impl Controller<PendulumState> for NoTorque {
    type Action = f64;
    type Error = BenchError;

    fn act(&mut self, _: &PendulumState) -> Result<f64, BenchError> {
        Ok(0.0)
    }
}

/// The swing-up and balance task on a torque-limited pendulum.
#[derive(Clone, Debug)]
pub struct PendulumSwingUpTask {
    plant: SampledPendulum,
    classical: PendulumSwingUp,
    problem: Problem,
    tuning: Vec<PendulumState>,
    test: Vec<PendulumState>,
}

impl PendulumSwingUpTask {
    /// The task on Gymnasium's rod ([`PendulumParams::gymnasium`]) at the standard sampling.
    ///
    /// # Errors
    /// As [`PendulumSwingUpTask::new`] (none for these parameters).
    pub fn standard() -> Result<Self, BenchError> {
        let plant = SampledPendulum::standard(PendulumParams::gymnasium())
            .map_err(|e| BenchError::config("plant", "gymnasium", e.to_string()))?;
        Self::new(plant)
    }

    /// The task on `plant`.
    ///
    /// # Errors
    /// [`BenchError::Config`] if the torque limit is not finite or not below the gravity torque (then the pendulum
    /// needs no swing-up), or if the baseline's LQR cannot be designed; [`BenchError::Problem`] if `cl-core`
    /// rejects the detectors.
    pub fn new(plant: SampledPendulum) -> Result<Self, BenchError> {
        let p = *plant.pendulum().params();
        if !(p.torque_limit.is_finite() && p.torque_limit < p.gravity_torque()) {
            return Err(BenchError::config(
                "torque_limit",
                p.torque_limit.to_string(),
                format!(
                    "a finite limit below the gravity torque m g l_c = {} N·m",
                    p.gravity_torque()
                ),
            ));
        }
        let classical = PendulumSwingUp::new(&plant, PendulumSwingUpConfig::default())
            .map_err(|e| BenchError::config("baseline", "PendulumSwingUp", e.to_string()))?;
        let speed = 8.0;
        let top = p.gravity_torque();
        let detectors = vec![
            Detector::uniform("angle", 24, -PI, PI)?,
            Detector::uniform("velocity", 16, -speed, speed)?,
            Detector::uniform("energy", 12, -top, 1.4 * top)?,
        ];
        let actions = TORQUE_LEVELS
            .iter()
            .map(|f| format!("{:+.2} N·m", f * p.torque_limit))
            .collect();
        let problem = Problem::new(detectors, actions, &[])?;
        let set = |seed: u64, count: usize| {
            let mut rng = BenchRng::seed_from_u64(seed);
            (0..count).map(|_| draw_start(&mut rng)).collect()
        };
        let [(_, a, n), (_, b, m)] = SET_SEEDS;
        Ok(Self {
            plant,
            classical,
            problem,
            tuning: set(a, n),
            test: set(b, m),
        })
    }

    /// The plant.
    pub fn plant(&self) -> &SampledPendulum {
        &self.plant
    }

    /// The classical baseline, [`PendulumSwingUp`] with its default design, as a controller of the harness.
    pub fn classical(&self) -> PendulumSwingUp {
        self.classical.clone()
    }

    /// The start of `case`.
    pub fn case_start(&self, case: Case) -> PendulumState {
        match case {
            Case::Fixed => PendulumState::hanging(),
            Case::Held(SetName::Tuning, i) => self.tuning[i],
            Case::Held(SetName::Test, i) => self.test[i],
        }
    }

    /// Gymnasium's cost of applying `torque` at `state` on this plant.
    pub fn cost(&self, state: &PendulumState, torque: f64) -> f64 {
        cost(state, torque, self.plant.pendulum().params().torque_limit)
    }

    fn observe(&self, state: &PendulumState) -> [f64; 3] {
        [
            wrap_angle(state.theta),
            state.omega,
            self.plant.pendulum().energy(state),
        ]
    }

    fn episode_at(&self, state: PendulumState, starts: BenchRng, periods: u64) -> SwingEpisode {
        SwingEpisode {
            state,
            starts,
            values: self.observe(&state),
            periods,
        }
    }
}

/// A start around hanging drawn from `rng`.
fn draw_start(rng: &mut BenchRng) -> PendulumState {
    PendulumState::new(
        PI + rng.random_range(-START_ANGLE..START_ANGLE),
        rng.random_range(-START_SPEED..START_SPEED),
    )
}

impl LearningTask for PendulumSwingUpTask {
    type Observation = PendulumState;
    type Input = f64;
    type Episode = SwingEpisode;
    type Evaluation = Evaluation;
    type Error = StepError;
    type EvalError = BenchError;

    fn problem(&self) -> &Problem {
        &self.problem
    }

    fn start(&self, seed: u64) -> SwingEpisode {
        let mut starts = BenchRng::seed_from_u64(seed);
        let state = draw_start(&mut starts);
        self.episode_at(state, starts, 0)
    }

    fn reset(&self, episode: &mut SwingEpisode) {
        episode.state = draw_start(&mut episode.starts);
        episode.periods = 0;
        episode.values = self.observe(&episode.state);
    }

    fn values<'e>(&self, episode: &'e SwingEpisode) -> &'e [f64] {
        &episode.values
    }

    /// One period; on a plant error the episode is unchanged.
    fn step(&self, episode: &mut SwingEpisode, action: usize) -> Result<Period, StepError> {
        let torque = self.input(action);
        let before = episode.state;
        self.plant.step(&mut episode.state, torque)?;
        episode.periods += 1;
        episode.values = self.observe(&episode.state);
        let end = if episode.periods >= PERIODS {
            End::TimeLimit
        } else {
            End::Continues
        };
        Ok(Period {
            reward: -self.cost(&before, torque),
            end,
        })
    }

    fn detector_values(&self, observation: &PendulumState, out: &mut [f64]) {
        out.copy_from_slice(&self.observe(observation));
    }

    fn input(&self, action: usize) -> f64 {
        TORQUE_LEVELS[action] * self.plant.pendulum().params().torque_limit
    }

    fn cases(&self, set: SetName) -> usize {
        match set {
            SetName::Tuning => self.tuning.len(),
            SetName::Test => self.test.len(),
        }
    }

    fn evaluate<C, CE>(&self, case: Case, controller: &mut C) -> Result<Evaluation, BenchError>
    where
        C: Controller<PendulumState, Action = f64, Error = CE>,
        BenchError: From<CE>,
    {
        let mut state = self.case_start(case);
        let (mut sum, mut upright) = (0.0, 0u64);
        let record = |_: usize, s: &PendulumState, u: Option<&f64>| {
            if let Some(&u) = u {
                sum += self.cost(s, u);
                upright += u64::from(wrap_angle(s.theta).abs() < UPRIGHT_ANGLE);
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
                mean_cost: sum / PERIODS as f64,
                upright: upright as f64 / PERIODS as f64,
            }),
            Err(RunError { sample, error }) => Err(match error {
                learning_task::StepError::Controller(e) => e.into(),
                learning_task::StepError::Observation(e) => e.into(),
                learning_task::StepError::Plant(e) => BenchError::Diverged {
                    config: "pendulum swing-up".into(),
                    run: 0,
                    iteration: sample as u64,
                    state: format!("evaluation of {case:?}"),
                    source: Box::new(e),
                },
            }),
        }
    }

    fn score(&self, evaluation: &Evaluation) -> f64 {
        evaluation.mean_cost
    }

    /// [`PendulumSwingUp`] with its default design.
    fn baseline(&self, set: SetName) -> Result<Vec<f64>, BenchError> {
        (0..self.cases(set))
            .map(|i| {
                Ok(self
                    .evaluate(Case::Held(set, i), &mut self.classical())?
                    .mean_cost)
            })
            .collect()
    }
}

impl ResumableTask for PendulumSwingUpTask {
    type Identity = SwingIdentity;
    type Saved = SavedSwingEpisode;

    fn identity(&self) -> SwingIdentity {
        let p = self.plant.pendulum().params();
        SwingIdentity {
            mass: p.mass,
            com_distance: p.com_distance,
            inertia: p.inertia,
            damping: p.damping,
            gravity: p.gravity,
            torque_limit: p.torque_limit,
            period: self.plant.period(),
            substeps: self.plant.substeps(),
        }
    }

    fn save_episode(&self, episode: &SwingEpisode) -> SavedSwingEpisode {
        SavedSwingEpisode {
            theta: episode.state.theta,
            omega: episode.state.omega,
            starts: episode.starts.clone(),
            periods: episode.periods,
        }
    }

    fn restore_episode(&self, saved: SavedSwingEpisode) -> Result<SwingEpisode, BenchError> {
        let state = PendulumState::new(saved.theta, saved.omega);
        if !state.is_finite() || saved.periods >= PERIODS {
            return Err(BenchError::config(
                "episode",
                format!(
                    "theta {}, omega {}, periods {}",
                    saved.theta, saved.omega, saved.periods
                ),
                "a finite state and fewer periods than an episode's",
            ));
        }
        Ok(self.episode_at(state, saved.starts, saved.periods))
    }
}

/// A divergence names the pendulum's state (`cl_experiment::protocol`, which `cl-suite train` runs).
impl bench_base::ProtocolTask for PendulumSwingUpTask {
    fn describe(&self, episode: &SwingEpisode) -> String {
        format!(
            "theta = {} rad, omega = {} rad/s",
            episode.state.theta, episode.state.omega
        )
    }
}
