//! plant-twolink: a two-link planar arm in a vertical plane, driven by a limited torque at each joint.
//!
//! The rigid-body dynamics `M(q) q̈ + C(q, q̇) q̇ + g(q) = sat(τ) − B q̇` of two links in series (see [`TwoLink`] for
//! the terms): `q₁` is link 1's angle from the horizontal, `q₂` link 2's relative to link 1, both positive
//! counter-clockwise; each link has a mass, a length, a centre of mass on it, an inertia about that centre, viscous
//! friction at its joint and a torque limit. The coupling is what a PID per joint does not model: the inertia link 1
//! sees depends on `q₂`, each joint's motion drives the other through the Coriolis and centrifugal terms, and the
//! gravity torques depend on both angles. Everything is SI (rad, rad/s, N·m, kg, m, s).
//!
//! - [`TwoLinkParams`], [`Link`]: the parameters; [`TwoLinkParams::standard`] a human-arm-sized pair of rods;
//!   [`TwoLink::new`] validates them ([`ParamError`]).
//! - [`TwoLink`]: the pure right-hand side and the model's terms for model-based control —
//!   [`TwoLink::mass_matrix`], [`TwoLink::coriolis_matrix`], [`TwoLink::coriolis`], [`TwoLink::gravity`],
//!   [`TwoLink::friction`] — and the energy ([`TwoLink::energy`]).
//! - [`SampledTwoLink`]: the arm as a [`control_traits::Plant`] of the two joint torques, one step a control period
//!   (10 ms by default) of fixed RK4 steps (5 of 2 ms by default).
//!
//! Non-finite torques and states are errors ([`StepError`]); a refused step leaves the state unchanged.
//! The crate has no random number generator.
//!
//! # Example
//!
//! ```
//! use control_traits::Plant;
//! use plant_twolink::{SampledTwoLink, TwoLinkParams, TwoLinkState};
//!
//! let plant = SampledTwoLink::standard(TwoLinkParams::standard().conservative())?;
//! let arm = plant.arm();
//! // Dropped from horizontal, the arm swings without torque and friction: its energy stays where it was.
//! let mut s = TwoLinkState::at_rest([0.0, 0.0]);
//! let e0 = arm.energy(&s);
//! for _ in 0..200 {
//!     plant.step(&mut s, [0.0, 0.0])?;
//! }
//! assert!(s.q[0] < -0.5, "it fell");
//! assert!((arm.energy(&s) - e0).abs() < 1e-6 * arm.potential_energy([std::f64::consts::FRAC_PI_2, 0.0]));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! See `docs/twolink.md` for the equations' sources and the validation.
//!
//! # References
//!
//! M. W. Spong, S. Hutchinson and M. Vidyasagar (2006), *Robot Modeling and Control*, Wiley, chapter 7 (the
//! planar elbow manipulator's Euler–Lagrange equations).

mod error;
mod params;
mod sampled;
mod twolink;

pub use error::{ParamError, StepError};
pub use params::{Link, TwoLinkParams};
pub use sampled::SampledTwoLink;
pub use twolink::{Mat2, TwoLink, TwoLinkState, solve2};
