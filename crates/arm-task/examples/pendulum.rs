//! A second task on a different plant, built from public API only: balancing an inverted pendulum.
//!
//! The plant is a torque-driven pendulum, θ measured from upright: θ'' = (g/l) sin θ − b θ' + u / (m l²),
//! sampled every 50 ms (ten semi-implicit Euler steps of 5 ms), the torque limited to ±5 N·m.
//! The learner sees two detectors (the wrapped angle and the angular velocity), chooses one of seven torques and
//! is rewarded −|θ| after each period. Training uses fixed-length episodes from random starts near upright;
//! the end of an episode is a truncation by the time limit ([`End::TimeLimit`]: the last transition bootstraps like
//! any other), not a terminal state.
//! The CL learner's greedy policy is then compared with a hand-written PD law on the same fixed starts.
//!
//! Run it with `cargo run --release -p arm-task --example pendulum [episodes]`.

use std::f64::consts::PI;

use arm_task::control::{ClAgent, ControlTask, Episode, Greedy, run_controller};
use arm_task::rng::BenchRng;
use cl_core::{Detector, Learner, LearnerConfig, Problem};
use control_traits::{Controller, End, Plant};
use rand::{RngExt, SeedableRng};

/// The pendulum's angle from upright (rad) and angular velocity (rad/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Angle from upright, rad.
    pub theta: f64,
    /// Angular velocity, rad/s.
    pub omega: f64,
}

/// A torque-driven pendulum, one control period per step.
#[derive(Clone, Debug)]
pub struct Pendulum {
    /// Gravity over length g/l, 1/s².
    pub gravity: f64,
    /// Viscous damping b, 1/s.
    pub damping: f64,
    /// Torque limit, N·m (m l² = 1 kg·m²).
    pub max_torque: f64,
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
fn wrapped(theta: f64) -> f64 {
    let y = theta.rem_euclid(2.0 * PI);
    if y > PI { y - 2.0 * PI } else { y }
}

/// The balancing task: the pendulum, two detectors of 15 bins, seven torques, reward −|θ|.
pub fn task() -> Result<ControlTask<Pendulum, State>, Box<dyn std::error::Error>> {
    let plant = Pendulum {
        gravity: 9.81,
        damping: 0.1,
        max_torque: 5.0,
    };
    let detectors = vec![
        Detector::uniform("theta", 15, -0.6, 0.6)?,
        Detector::uniform("omega", 15, -3.0, 3.0)?,
    ];
    let torques = vec![-5.0, -3.0, -1.0, 0.0, 1.0, 3.0, 5.0];
    let problem = Problem::new(
        detectors,
        torques.iter().map(|u| format!("{u:+} N·m")).collect(),
        &[],
    )?;
    let observe = |s: &State, out: &mut [f64]| {
        out[0] = wrapped(s.theta);
        out[1] = s.omega;
    };
    Ok(ControlTask::new(
        plant,
        problem,
        torques,
        observe,
        |s: &State| -wrapped(s.theta).abs(),
    )?)
}

/// The hand-written baseline: u = −k_p θ − k_d ω (the plant clips it).
pub struct Pd {
    /// Proportional gain, N·m/rad.
    pub kp: f64,
    /// Derivative gain, N·m·s/rad.
    pub kd: f64,
}

impl Controller<State> for Pd {
    type Action = f64;
    type Error = std::convert::Infallible;

    fn act(&mut self, s: &State) -> Result<f64, Self::Error> {
        Ok(-self.kp * wrapped(s.theta) - self.kd * s.omega)
    }
}

/// Control periods per episode (5 s).
pub const PERIODS: usize = 100;

/// A start near upright drawn from `rng`.
fn start(rng: &mut BenchRng) -> State {
    State {
        theta: rng.random_range(-0.4..0.4),
        omega: rng.random_range(-0.5..0.5),
    }
}

/// Mean θ² over `starts` episodes of [`PERIODS`] periods under `controller`, rad².
pub fn mean_square_angle<C>(
    task: &ControlTask<Pendulum, State>,
    controller: &mut C,
    starts: &[State],
) -> Result<f64, Box<dyn std::error::Error>>
where
    C: Controller<State, Action = f64>,
{
    let (mut sum, mut n) = (0.0, 0usize);
    for &s0 in starts {
        let mut state = s0;
        let record = |k: usize, s: &State, _: Option<&f64>| {
            if k > 0 {
                sum += wrapped(s.theta).powi(2);
                n += 1;
            }
        };
        run_controller(
            task.plant(),
            &mut state,
            PERIODS,
            controller,
            |_, s| *s,
            record,
        )?;
    }
    Ok(sum / n as f64)
}

/// Trains the CL learner for `episodes` episodes and returns it.
pub fn train(
    task: &ControlTask<Pendulum, State>,
    episodes: usize,
    seed: u64,
) -> Result<Learner, Box<dyn std::error::Error>> {
    let learner = Learner::new(
        task.problem().clone(),
        LearnerConfig::recommended().check()?,
    );
    let mut agent = ClAgent::new(learner, BenchRng::seed_from_u64(seed));
    let mut starts = BenchRng::seed_from_u64(seed ^ 1);
    for _ in 0..episodes {
        let s0 = start(&mut starts);
        let mut episode = Episode::new(task, s0, &s0)?.with_time_limit(PERIODS as u64, 0);
        while episode.step(&mut agent, |s| *s)?.end == End::Continues {}
    }
    Ok(agent.into_parts().0)
}

/// The comparison: the MSE of the angle under the trained CL policy, the PD law and no torque, on 20 fixed starts.
pub fn compare(episodes: usize) -> Result<[f64; 3], Box<dyn std::error::Error>> {
    let task = task()?;
    let learner = train(&task, episodes, 2005)?;
    let mut rng = BenchRng::seed_from_u64(7);
    let starts: Vec<State> = (0..20).map(|_| start(&mut rng)).collect();
    let cl = mean_square_angle(&task, &mut Greedy::new(&task, &learner), &starts)?;
    let pd = mean_square_angle(&task, &mut Pd { kp: 20.0, kd: 4.0 }, &starts)?;
    let zero = mean_square_angle(&task, &mut Pd { kp: 0.0, kd: 0.0 }, &starts)?;
    println!(
        "{} rules after {episodes} episodes of {PERIODS} periods",
        learner.rules_total()
    );
    Ok([cl, pd, zero])
}

#[allow(dead_code, reason = "the test includes this file and calls compare")]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let episodes = std::env::args().nth(1).map_or(Ok(5000), |a| a.parse())?;
    let [cl, pd, zero] = compare(episodes)?;
    println!("mean θ², rad²: CL {cl:.4}, PD {pd:.4}, no torque {zero:.4}");
    Ok(())
}
