//! task-swingup: the swing-up and balance tasks of the benchmark suite, as [`learning_task::LearningTask`]s.
//!
//! On these plants the actuator is weaker than gravity, so no linear law lifts them from rest: a controller must pump
//! energy in swings and then balance. Each task is built from the harness's public API only (as
//! `crates/task-pendulum` is), trains through [`learning_task::Run`], saves and resumes exactly through
//! `cl_experiment::run_file` ([`bench_base::ResumableTask`]), and is scored against its classical
//! controller from `ctrl-swingup` by `cl_compare::drive`.
//!
//! - [`PendulumSwingUpTask`] (module [`pendulum`]): Gymnasium's `Pendulum-v1` rod (a 2 N·m limit against a gravity
//!   torque of 5 N·m) from starts around hanging, five torques, Gymnasium's cost, the energy swing-up with an LQR
//!   ([`ctrl_swingup::PendulumSwingUp`]) as the baseline.
//! - [`CartPoleSwingUpTask`] (module [`cartpole`]): Gymnasium's `CartPole-v1` cart and pole (a 10 N limit) on a
//!   track of ±2.4 m, the pole from around hanging, five forces, a cost of the angle, the pole's velocity and the
//!   cart's position, [`End::Terminal`](learning_task::End::Terminal) off the track, and
//!   [`ctrl_swingup::CartPoleSwingUp`] as the baseline.
//!
//! The swing-up tasks share one crate because they share their classical controllers' crate, their dependencies and
//! their shape (a start at the bottom, an energy detector, a cost per period); each is one module.
//!
//! See `docs/pendulum.md` and `docs/cartpole.md` ("The swing-up task") for the tasks' definitions and why.

pub mod cartpole;
pub mod pendulum;

pub use cartpole::{
    CartPoleEpisode, CartPoleIdentity, CartPoleSwingUpTask, NoForce, SavedCartPoleEpisode,
};
pub use pendulum::{NoTorque, PendulumSwingUpTask, SavedSwingEpisode, SwingEpisode, SwingIdentity};

/// One evaluation of a swing-up task over its episode length.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Evaluation {
    /// The mean cost per period (the task's `cost`; a cart-pole's periods after leaving the track at its crash
    /// cost): the score, lower is better.
    pub mean_cost: f64,
    /// The fraction of periods that start within the task's `UPRIGHT_ANGLE` of the top.
    pub upright: f64,
}

/// An evaluation as a protocol run's result keeps it (`cl_experiment::protocol`); its score is the mean cost.
impl bench_base::Scored for Evaluation {
    fn score(&self) -> f64 {
        self.mean_cost
    }
}
