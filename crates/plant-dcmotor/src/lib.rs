//! plant-dcmotor: the DC-motor-driven rotational arm of Agostini & Celaya (2005), section 3, equations 5 and 6.
//!
//! One rotational link, angle θ from the horizontal, a load `m` at distance `l`, driven through a gearbox of ratio `n`
//! by a DC motor with terminal resistance `R`, torque constant `k_M`, rotor inertia `J_R` and friction torque `M_R`:
//!
//! - equation 5: `(n² J_R + m l²) θ̈ + n M_R sign(θ̇) + m l g cos θ = n k_M i`,
//! - equation 6: `R i = Volt − k_M n θ̇`.
//!
//! Everything is SI (rad, rad/s, V, A, N·m, kg, m, s).
//!
//! - [`ArmParams::paper`] and [`MotorParams::maxon_re40_48v`]: the named parameter sets (the motor is a documented stand-in
//!   for the paper's "Maxon 118800"); [`Arm::new`] validates them ([`ParamError`]).
//! - [`Arm::derivative`]: the pure right-hand side of equations 5 and 6.
//! - [`Integrator`] with [`Rk4`] (default), [`Heun`], [`Euler`]: fixed-step schemes, separate from the dynamics.
//! - [`Arm::advance`]: holds a saturated voltage for one control period (50 ms = 50 steps of 1 ms), the hot path.
//! - [`Simulator`]: an arm with its state and clock, so that run errors ([`SimError`]) carry absolute times.
//! - Observables: [`ArmState`], [`Arm::current`], [`Arm::torques`], [`Arm::holding_voltage`], [`Arm::linearize`].
//!
//! # Stiction
//!
//! `sign(θ̇)` would make a fixed-step integrator chatter around θ̇ = 0.
//! The arm uses a Karnopp stick band: when `|θ̇| <` [`ArmParams::stick_velocity`] (1e-3 rad/s) and the applied torque
//! at rest `n k_M Volt / R − m l g cos θ` is inside `±n M_R`, the arm sticks and the step sets `θ̇ = 0` exactly.
//! In addition, a step across θ̇ = 0 with the torque inside the band ends stuck, whatever `dt` and the band (zero too):
//! a step whose end velocity reverses, or one whose starting friction deceleration brings θ̇ to zero before its end.
//! Outside the band kinetic friction `n M_R` opposes the motion (or, when breaking away, the applied torque).
//!
//! # Saturation and errors
//!
//! Requests beyond `±voltage_limit` (±48 V) are applied as the limit, silently.
//! Non-finite voltages and states are errors ([`SimError`]) carrying the simulated time; no NaN is written into a state.
//!
//! # Performance
//!
//! [`Arm::advance`] does not allocate. With [`Rk4`] it steps a slipping arm through an RK4 kernel written out for
//! equations 5 and 6, with no libm call on the chain from one step's θ̇ to the next, and a stuck arm through the
//! stiction shortcut; the bench `period` (`cargo bench -p plant-dcmotor --bench period`) times both.
//! See `docs/plant.md`.
//!
//! # Example
//!
//! ```
//! use plant_dcmotor::{Arm, ArmParams, ArmState, CONTROL_PERIOD, DT};
//!
//! let arm = Arm::new(ArmParams::paper()).unwrap();
//! let mut state = ArmState::at_rest(-0.5);
//! for _ in 0..40 {
//!     // A crude proportional controller towards θ = 0.5 rad, on top of the gravity feed-forward.
//!     let volt = arm.holding_voltage(state.theta) + 60.0 * (0.5 - state.theta) - 5.0 * state.omega;
//!     arm.advance(&mut state, volt, CONTROL_PERIOD, DT).unwrap();
//! }
//! assert!((state.theta - 0.5).abs() < 0.05);
//! ```
//!
//! # References
//!
//! A. Agostini and E. Celaya (2005), "Feasible control of complex systems using automatic learning", ICINCO, pp. 284–287,
//! section 3, equations 5 and 6.

mod arm;
mod error;
mod linear;
mod params;
mod sampled;
mod simulator;

pub use arm::{Arm, ArmState, Torques};
pub use control_traits::integrator::{Euler, Heun, Integrator, Rk4};
pub use error::{ParamError, SimError};
pub use linear::Linearization;
pub use params::{ArmParams, MotorParams};
pub use sampled::SampledArm;
pub use simulator::Simulator;

/// The paper's integration step, 1 ms.
pub const DT: f64 = 1e-3;

/// The paper's control (sample) period, 50 ms: the voltage is held for 50 integration steps.
pub const CONTROL_PERIOD: f64 = 0.05;
