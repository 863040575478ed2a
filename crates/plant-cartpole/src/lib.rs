//! plant-cartpole: a cart on a track with a rigid pole on a pivot, driven by a limited force on the cart, for
//! swing-up and balance.
//!
//! With `J = I_c + m l²` the pole's inertia about the pivot (its inertia `I_c` about its centre of mass plus the
//! parallel-axis term), the frictionless equations of motion are
//!
//! ```text
//! (M + m) ẍ + m l cos θ · θ̈ − m l sin θ · θ̇² = sat(F)
//! m l cos θ · ẍ + J θ̈ − m g l sin θ = 0
//! ```
//!
//! with `x` the cart's position, θ the pole's angle from upright (positive towards positive `x`; θ = π hangs down),
//! `M` the cart's mass, `m` the pole's, `l` the distance from the pivot to the pole's centre of mass, and `sat` the
//! clamp of the requested force to `±F_max`. Everything is SI (m, m/s, rad, rad/s, N, kg, s).
//!
//! - [`CartPoleParams`]: the parameters; [`CartPoleParams::gymnasium`] is Gymnasium's `CartPole-v1` (a uniform
//!   pole, `I_c = m l² / 3`); [`CartPole::new`] validates them ([`ParamError`]).
//! - [`CartPole::derivative`]: the pure right-hand side; [`CartPole::energy`], [`CartPole::momentum`] (both
//!   conserved without force), [`CartPole::pole_energy`], [`CartPole::small_oscillation_period`],
//!   [`CartPole::linearize_upright`], [`CartPole::force_for`] (the force that gives a cart acceleration).
//! - [`SampledCartPole`]: the cart-pole as a [`control_traits::Plant`], one step a control period (20 ms by
//!   default) of fixed RK4 steps (4 of 5 ms by default) under a force held and saturated. The track is unbounded.
//! - [`GymCartPole`]: Gymnasium's own update (its equations in its order, explicit or semi-implicit Euler at
//!   `tau`) as a `Plant`, with its termination test, checked step for step against trajectories Gymnasium produced
//!   (`tests/fixtures/`).
//!
//! Non-finite forces and states are errors ([`StepError`]); a refused step leaves the state unchanged.
//! The crate has no random number generator.
//!
//! # Example
//!
//! ```
//! use control_traits::Plant;
//! use plant_cartpole::{CartPoleParams, CartPoleState, SampledCartPole};
//!
//! let plant = SampledCartPole::standard(CartPoleParams::gymnasium())?;
//! let cp = plant.cartpole();
//! // Shaking the cart moves the pole; with the force off, energy and momentum stay where they are (to the
//! // integrator's error).
//! let mut s = CartPoleState::hanging();
//! for k in 0..50 {
//!     plant.step(&mut s, if k % 20 < 10 { 10.0 } else { -10.0 })?;
//! }
//! let (e, p) = (cp.energy(&s), cp.momentum(&s));
//! for _ in 0..500 {
//!     plant.step(&mut s, 0.0)?;
//! }
//! assert!((cp.energy(&s) - e).abs() < 1e-6 && (cp.momentum(&s) - p).abs() < 1e-6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! See `docs/cartpole.md` for the equations' sources and the validation.
//!
//! # References
//!
//! R. V. Florian (2007), "Correct equations for the dynamics of the cart-pole system", Center for Cognitive and
//! Neural Studies (Coneural), Romania; Gymnasium's `CartPole-v1` follows it without friction.

mod cartpole;
mod error;
mod gym;
mod params;
mod sampled;

pub use cartpole::{CartPole, CartPoleState, Linearization};
pub use error::{ParamError, StepError};
pub use gym::{GymCartPole, GymIntegrator};
pub use params::CartPoleParams;
pub use sampled::SampledCartPole;
