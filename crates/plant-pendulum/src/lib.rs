//! plant-pendulum: a rigid pendulum driven by a limited torque at its pivot, for swing-up and balance.
//!
//! `J θ̈ = m g l_c sin θ − b θ̇ + sat(u)`, with θ measured from the upright position (θ = 0 is the unstable
//! equilibrium, θ = π hangs down), `m` the mass, `l_c` the distance from the pivot to the centre of mass, `J` the
//! inertia about the pivot, `b` a viscous damping, and `sat` the clamp of the requested torque to `±u_max`.
//! Everything is SI (rad, rad/s, N·m, kg, m, s).
//!
//! With `u_max` below the gravity torque `m g l_c`, no controller lifts the pendulum from rest directly: it must pump
//! energy in swings first. [`PendulumParams::gymnasium`] (Gymnasium's `Pendulum-v1`: a 1 kg, 1 m uniform rod,
//! g = 10 m/s², `u_max` = 2 N·m against a gravity torque of 5 N·m) is such a set.
//!
//! - [`PendulumParams`]: the parameters; [`Pendulum::new`] validates them ([`ParamError`]).
//! - [`Pendulum::derivative`]: the pure right-hand side; [`Pendulum::energy`], [`Pendulum::small_oscillation_period`],
//!   [`Pendulum::linearize_upright`]: what the validation and the classical controllers use.
//! - [`SampledPendulum`]: the pendulum as a [`control_traits::Plant`], one step a control period (50 ms by default)
//!   of fixed RK4 steps (10 of 5 ms by default) under a torque held and saturated.
//! - [`GymPendulum`]: Gymnasium's own update (semi-implicit Euler, its constants, its velocity clip) as a `Plant`,
//!   with its reward, checked step for step against a trajectory Gymnasium produced (`tests/fixtures/`).
//!
//! Non-finite torques and states are errors ([`StepError`]); a refused step leaves the state unchanged.
//! The crate has no random number generator: a task draws its starts.
//!
//! # Example
//!
//! ```
//! use control_traits::Plant;
//! use plant_pendulum::{PendulumParams, PendulumState, SampledPendulum};
//!
//! let plant = SampledPendulum::standard(PendulumParams::gymnasium())?;
//! let p = plant.pendulum();
//! // The full torque held from rest at the bottom lifts the rod only part of the way, about 49° (where the
//! // torque's work u φ equals the potential gained m g l_c (1 − cos φ)); then it swings back.
//! let mut s = PendulumState::hanging();
//! let mut lift = 0.0f64;
//! for _ in 0..40 {
//!     plant.step(&mut s, p.params().torque_limit)?;
//!     lift = lift.max(s.theta - std::f64::consts::PI);
//! }
//! assert!(lift > 0.8 && lift < 0.9, "lift {lift} rad");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! See `docs/pendulum.md` for the equations' sources and the validation.

mod error;
mod gym;
mod params;
mod pendulum;
mod sampled;

pub use error::{ParamError, StepError};
pub use gym::GymPendulum;
pub use params::PendulumParams;
pub use pendulum::{Linearization, Pendulum, PendulumState, wrap_angle};
pub use sampled::SampledPendulum;
