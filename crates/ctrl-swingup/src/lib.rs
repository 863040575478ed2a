//! ctrl-swingup: model-based swing-up and balance controllers for underactuated plants.
//!
//! Each controller has two parts and switches between them on the state alone (no memory):
//!
//! - **Swing-up by energy** (Åström & Furuta 2000): far from the top, the actuator pumps the plant's mechanical
//!   energy towards that of the upright equilibrium at rest, as fast as its limit allows, and stops pumping there;
//!   the plant then coasts along (close to) the homoclinic orbit that ends upright.
//! - **Balance by LQR**: near the top, the discrete-time LQR of the plant's upright linearisation, sampled with a
//!   zero-order hold at the plant's control period ([`ctrl_lqr`]), saturated at the actuator's limit.
//!
//! The controllers know their plant's model: they are built from the plant crate's parameters and linearisation,
//! so the model lives in one place. [`PendulumSwingUp`] is the pendulum's ([`plant_pendulum`]), [`CartPoleSwingUp`]
//! the cart-pole's ([`plant_cartpole`]).
//!
//! # References
//!
//! K. J. Åström and K. Furuta (2000), "Swinging up a pendulum by energy control", Automatica 36(2), 287–295.

mod cartpole;
mod error;
mod pendulum;

pub use cartpole::{CartPoleSwingUp, CartPoleSwingUpConfig};
pub use error::DesignError;
pub use pendulum::{PendulumSwingUp, PendulumSwingUpConfig};
