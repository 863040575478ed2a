//! The cart-pole's swing-up and balance on a bounded track as a [`LearningTask`].
//!
//! The plant is [`SampledCartPole`] (RK4, 20 ms periods) with Gymnasium's `CartPole-v1` parameters by default
//! (a 1 kg cart, a 0.1 kg uniform pole of half-length 0.5 m, a 10 N force limit); the pole starts around hanging
//! and the cart must pump its energy and then balance it, without leaving the track `|x| ≤` [`TRACK_LIMIT`].
//!
//! - **Starts**: x = U(−0.5, 0.5) m, ẋ = 0, θ = π + U(−0.5, 0.5) rad, θ̇ = U(−0.5, 0.5) rad/s; training from the
//!   run's seed, the tuning (5) and test (10) starts from their own seeds, the fixed case the hanging rest.
//! - **Actions**: five forces, [`FORCE_LEVELS`] times the limit (−10, −5, 0, 5, 10 N).
//! - **Reward**: minus the cost of the period, `wrap(θ)² + 0.1 θ̇² + 0.1 x²` at the state where the force is
//!   applied ([`cost`]: Gymnasium's pendulum cost without its input term, with the cart's distance from the centre);
//!   a period that leaves the track also costs [`CRASH_COST`] for each period left in the episode, so that the
//!   return is −[`PERIODS`] times the score and leaving the track is never cheaper than hanging still.
//! - **Episodes**: [`PERIODS`] periods (10 s), cut by [`End::TimeLimit`]; [`End::Terminal`] when the cart passes
//!   the track limit.
//! - **Detectors**: the wrapped angle (24 bins), the pole's angular velocity (16 bins over ±8 rad/s), the cart's
//!   position (8 bins over the track) and velocity (8 bins over ±4 m/s), and the pole's energy seen from the pivot
//!   (10 bins from hanging to 0.2 J above upright): the swing-up is a law of the pole's energy, the sign of
//!   θ̇ cos θ and the cart's state.
//! - **Score**: the mean cost per period over an evaluation, the periods after leaving the track at
//!   [`CRASH_COST`]; the baseline is [`ctrl_swingup::CartPoleSwingUp`] with its default design.

use std::f64::consts::PI;

use bench_base::ResumableTask;
use bench_base::error::BenchError;
use bench_base::rng::BenchRng;
use cl_core::{Detector, Problem};
use control_traits::{Controller, Plant};
use ctrl_swingup::{CartPoleSwingUp, CartPoleSwingUpConfig};
use learning_task::{Case, End, LearningTask, Period, SetName};
use plant_cartpole::{CartPoleParams, CartPoleState, SampledCartPole, StepError};
use plant_pendulum::wrap_angle;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::Evaluation;

/// Control periods per episode and per evaluation (10 s at 20 ms).
pub const PERIODS: u64 = 500;
/// The forces of the five actions, as fractions of the force limit.
pub const FORCE_LEVELS: [f64; 5] = [-1.0, -0.5, 0.0, 0.5, 1.0];
/// The track's half-length, m (Gymnasium's `x_threshold`).
pub const TRACK_LIMIT: f64 = 2.4;
/// The cost of each period left when the cart leaves the track: above the cost of hanging still (π² plus the
/// cart's term).
pub const CRASH_COST: f64 = PI * PI + 1.0;
/// A period counts as upright in [`Evaluation::upright`] when it starts within this angle of the top, rad.
pub const UPRIGHT_ANGLE: f64 = 0.1;
/// The seeds and sizes of the tuning and test starts.
const SET_SEEDS: [(SetName, u64, usize); 2] = [(SetName::Tuning, 501, 5), (SetName::Test, 601, 10)];

/// The cost of one period at `state`: `wrap(θ)² + 0.1 θ̇² + 0.1 x²`.
pub fn cost(state: &CartPoleState) -> f64 {
    let th = wrap_angle(state.theta);
    th * th + 0.1 * state.omega * state.omega + 0.1 * state.x * state.x
}

/// What names the task in a saved run: the cart-pole's parameters and its sampling.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CartPoleIdentity {
    /// Cart mass, kg.
    pub cart_mass: f64,
    /// Pole mass, kg.
    pub pole_mass: f64,
    /// Pivot to the pole's centre of mass, m.
    pub com_distance: f64,
    /// The pole's inertia about its centre of mass, kg·m².
    pub pole_inertia: f64,
    /// Gravity, m/s².
    pub gravity: f64,
    /// Force limit, N.
    pub force_limit: f64,
    /// Control period, s.
    pub period: f64,
    /// RK4 steps per period.
    pub substeps: u32,
}

/// A training episode of the cart-pole.
#[derive(Clone, Debug, PartialEq)]
pub struct CartPoleEpisode {
    /// The cart-pole's state.
    pub state: CartPoleState,
    /// The generator of the next episodes' starts.
    pub starts: BenchRng,
    /// The detector values of the current observation.
    pub values: [f64; 5],
    /// Periods of this episode so far.
    pub periods: u64,
}

/// The saved form of a [`CartPoleEpisode`] (the detector values are recomputed on restore).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SavedCartPoleEpisode {
    /// `(x, ẋ, θ, θ̇)`.
    pub state: [f64; 4],
    /// The generator of the next episodes' starts.
    pub starts: BenchRng,
    /// Periods of the episode so far.
    pub periods: u64,
}

/// The do-nothing reference on the cart-pole: no force.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NoForce;

impl Controller<CartPoleState> for NoForce {
    type Action = f64;
    type Error = BenchError;

    fn act(&mut self, _: &CartPoleState) -> Result<f64, BenchError> {
        Ok(0.0)
    }
}

/// The swing-up and balance task on a cart-pole with a bounded track.
#[derive(Clone, Debug)]
pub struct CartPoleSwingUpTask {
    plant: SampledCartPole,
    classical: CartPoleSwingUp,
    problem: Problem,
    tuning: Vec<CartPoleState>,
    test: Vec<CartPoleState>,
}

/// A start around hanging drawn from `rng`.
fn draw_start(rng: &mut BenchRng) -> CartPoleState {
    let x = rng.random_range(-0.5..0.5);
    let theta = PI + rng.random_range(-0.5..0.5);
    let omega = rng.random_range(-0.5..0.5);
    CartPoleState::new(x, 0.0, theta, omega)
}

impl CartPoleSwingUpTask {
    /// The task on Gymnasium's cart-pole at the standard sampling.
    ///
    /// # Errors
    /// As [`CartPoleSwingUpTask::new`] (none for these parameters).
    pub fn standard() -> Result<Self, BenchError> {
        let plant = SampledCartPole::standard(CartPoleParams::gymnasium())
            .map_err(|e| BenchError::config("plant", "gymnasium", e.to_string()))?;
        Self::new(plant)
    }

    /// The task on `plant`.
    ///
    /// # Errors
    /// [`BenchError::Config`] for an infinite force limit or a baseline whose LQR cannot be designed;
    /// [`BenchError::Problem`] if `cl-core` rejects the detectors.
    pub fn new(plant: SampledCartPole) -> Result<Self, BenchError> {
        let p = *plant.cartpole().params();
        if !p.force_limit.is_finite() {
            return Err(BenchError::config(
                "force_limit",
                p.force_limit,
                "a finite force limit",
            ));
        }
        let classical = CartPoleSwingUp::new(&plant, CartPoleSwingUpConfig::default())
            .map_err(|e| BenchError::config("baseline", "CartPoleSwingUp", e.to_string()))?;
        let hanging = plant.cartpole().pole_energy(&CartPoleState::hanging());
        let detectors = vec![
            Detector::uniform("angle", 24, -PI, PI)?,
            Detector::uniform("velocity", 16, -8.0, 8.0)?,
            Detector::uniform("position", 8, -TRACK_LIMIT, TRACK_LIMIT)?,
            Detector::uniform("cart_velocity", 8, -4.0, 4.0)?,
            Detector::uniform("energy", 10, hanging, 0.2)?,
        ];
        let actions = FORCE_LEVELS
            .iter()
            .map(|f| format!("{:+.1} N", f * p.force_limit))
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
    pub fn plant(&self) -> &SampledCartPole {
        &self.plant
    }

    /// The classical baseline, [`CartPoleSwingUp`] with its default design, as a controller of the harness.
    pub fn classical(&self) -> CartPoleSwingUp {
        self.classical.clone()
    }

    /// The start of `case`.
    pub fn case_start(&self, case: Case) -> CartPoleState {
        match case {
            Case::Fixed => CartPoleState::hanging(),
            Case::Held(SetName::Tuning, i) => self.tuning[i],
            Case::Held(SetName::Test, i) => self.test[i],
        }
    }

    fn observe(&self, s: &CartPoleState) -> [f64; 5] {
        let energy = self.plant.cartpole().pole_energy(s);
        [wrap_angle(s.theta), s.omega, s.x, s.v, energy]
    }

    fn episode_at(&self, state: CartPoleState, starts: BenchRng, periods: u64) -> CartPoleEpisode {
        CartPoleEpisode {
            state,
            starts,
            values: self.observe(&state),
            periods,
        }
    }
}

impl LearningTask for CartPoleSwingUpTask {
    type Observation = CartPoleState;
    type Input = f64;
    type Episode = CartPoleEpisode;
    type Evaluation = Evaluation;
    type Error = StepError;
    type EvalError = BenchError;

    fn problem(&self) -> &Problem {
        &self.problem
    }

    fn start(&self, seed: u64) -> CartPoleEpisode {
        let mut starts = BenchRng::seed_from_u64(seed);
        let state = draw_start(&mut starts);
        self.episode_at(state, starts, 0)
    }

    fn reset(&self, episode: &mut CartPoleEpisode) {
        episode.state = draw_start(&mut episode.starts);
        episode.periods = 0;
        episode.values = self.observe(&episode.state);
    }

    fn values<'e>(&self, episode: &'e CartPoleEpisode) -> &'e [f64] {
        &episode.values
    }

    /// One period; on a plant error the episode is unchanged.
    fn step(&self, episode: &mut CartPoleEpisode, action: usize) -> Result<Period, StepError> {
        let mut reward = -cost(&episode.state);
        self.plant.step(&mut episode.state, self.input(action))?;
        episode.periods += 1;
        episode.values = self.observe(&episode.state);
        let end = if episode.state.x.abs() > TRACK_LIMIT {
            reward -= CRASH_COST * (PERIODS - episode.periods) as f64;
            End::Terminal
        } else if episode.periods >= PERIODS {
            End::TimeLimit
        } else {
            End::Continues
        };
        Ok(Period { reward, end })
    }

    fn detector_values(&self, observation: &CartPoleState, out: &mut [f64]) {
        out.copy_from_slice(&self.observe(observation));
    }

    fn input(&self, action: usize) -> f64 {
        FORCE_LEVELS[action] * self.plant.cartpole().params().force_limit
    }

    fn cases(&self, set: SetName) -> usize {
        match set {
            SetName::Tuning => self.tuning.len(),
            SetName::Test => self.test.len(),
        }
    }

    /// Runs `controller` from the case's start for [`PERIODS`] periods or until the cart leaves the track.
    fn evaluate<C, CE>(&self, case: Case, controller: &mut C) -> Result<Evaluation, BenchError>
    where
        C: Controller<CartPoleState, Action = f64, Error = CE>,
        BenchError: From<CE>,
    {
        let mut s = self.case_start(case);
        let (mut sum, mut upright) = (0.0, 0u64);
        for k in 0..PERIODS {
            let force = controller.act(&s)?;
            sum += cost(&s);
            upright += u64::from(wrap_angle(s.theta).abs() < UPRIGHT_ANGLE);
            self.plant
                .step(&mut s, force)
                .map_err(|e| BenchError::Diverged {
                    config: "cart-pole swing-up".into(),
                    run: 0,
                    iteration: k,
                    state: format!("evaluation of {case:?}"),
                    source: Box::new(e),
                })?;
            if s.x.abs() > TRACK_LIMIT {
                sum += CRASH_COST * (PERIODS - k - 1) as f64;
                break;
            }
        }
        Ok(Evaluation {
            mean_cost: sum / PERIODS as f64,
            upright: upright as f64 / PERIODS as f64,
        })
    }

    fn score(&self, evaluation: &Evaluation) -> f64 {
        evaluation.mean_cost
    }

    /// [`CartPoleSwingUp`] with its default design.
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

impl ResumableTask for CartPoleSwingUpTask {
    type Identity = CartPoleIdentity;
    type Saved = SavedCartPoleEpisode;

    fn identity(&self) -> CartPoleIdentity {
        let p = self.plant.cartpole().params();
        CartPoleIdentity {
            cart_mass: p.cart_mass,
            pole_mass: p.pole_mass,
            com_distance: p.com_distance,
            pole_inertia: p.pole_inertia,
            gravity: p.gravity,
            force_limit: p.force_limit,
            period: self.plant.period(),
            substeps: self.plant.substeps(),
        }
    }

    fn save_episode(&self, episode: &CartPoleEpisode) -> SavedCartPoleEpisode {
        SavedCartPoleEpisode {
            state: episode.state.to_array(),
            starts: episode.starts.clone(),
            periods: episode.periods,
        }
    }

    fn restore_episode(&self, saved: SavedCartPoleEpisode) -> Result<CartPoleEpisode, BenchError> {
        let state = CartPoleState::from_array(saved.state);
        if !state.is_finite() || state.x.abs() > TRACK_LIMIT || saved.periods >= PERIODS {
            return Err(BenchError::config(
                "episode",
                format!("{:?}, periods {}", saved.state, saved.periods),
                "a finite state on the track and fewer periods than an episode's",
            ));
        }
        Ok(self.episode_at(state, saved.starts, saved.periods))
    }
}

/// A divergence names the cart-pole's state (`cl_experiment::protocol`, which `cl-suite train` runs).
impl bench_base::ProtocolTask for CartPoleSwingUpTask {
    fn describe(&self, episode: &CartPoleEpisode) -> String {
        let s = &episode.state;
        format!(
            "x = {} m, v = {} m/s, theta = {} rad, omega = {} rad/s",
            s.x, s.v, s.theta, s.omega
        )
    }
}
