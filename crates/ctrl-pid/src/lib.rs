//! A discrete PID controller and Ziegler–Nichols tuning, generic over the plant.
//!
//! This crate is the baseline of the reproduction of Agostini & Celaya, "Feasible control of complex systems
//! using automatic learning" (ICINCO 2005): "a PID system tuned using the second method of the
//! Ziegler–Nichols rule", fed the position error, the velocity error and the integral of the position error.
//! It knows nothing about motors: the plant enters only through the experiments the caller supplies.
//!
//! * [`Pid`]: a discrete PID with explicit sample period, in ideal ([`PidGains`]) or parallel
//!   ([`ParallelGains`]) form, an optional supplied error rate for the derivative term, output limits,
//!   optional anti-windup ([`AntiWindup`]) and reset.
//! * [`ziegler_nichols`]: the classic P, PI and PID rules and the usual variants ([`ZnRule`]).
//! * [`find_ultimate_gain`]: the ultimate-gain experiment of the second method, by bracketing and bisection on
//!   the growth of the oscillation, with the period measured to sub-sample precision.
//! * [`relay_experiment`] and [`relay_estimate`]: the Åström–Hägglund relay method.
//! * [`tune_gains`]: the gains that minimise a caller's closed-loop objective (Nelder–Mead from argmin, in log-gain space).
//!
//! Non-finite gains, periods and measurements are errors ([`PidError`], [`TuneError`]), never NaN outputs.
//!
//! # Example: tuning a PID on your own plant
//!
//! ```
//! use ctrl_pid::{
//!     ExperimentTrace, Pid, PidConfig, UltimateGainOptions, ZnRule, find_ultimate_gain, ziegler_nichols,
//! };
//!
//! // The plant: 1/(s+1)³ with a constant load 0.2 at its input, simulated with a 10 ms Euler step.
//! // The controller runs every 50 ms and holds its output in between; the actuator clips at ±48.
//! let dt = 0.05;
//! let limits = (-48.0, 48.0);
//! let experiment = |k: f64| {
//!     let mut x = [0.0f64; 3];
//!     let (mut output, mut flags) = (Vec::new(), Vec::new());
//!     for _ in 0..1600 {
//!         let y = x[2];
//!         let u_raw = k * (0.1 - y);
//!         let u = u_raw.clamp(limits.0, limits.1);
//!         output.push(y);
//!         flags.push(u != u_raw);
//!         for _ in 0..5 {
//!             let d = [u + 0.2 - x[0], x[0] - x[1], x[1] - x[2]];
//!             for i in 0..3 {
//!                 x[i] += 0.01 * d[i];
//!             }
//!         }
//!     }
//!     ExperimentTrace::new(dt, output).with_saturation(flags)
//! };
//! let options = UltimateGainOptions::new(1.0, 100.0).with_settle_time(10.0);
//! let ultimate = find_ultimate_gain(experiment, &options)?;
//! // The continuous loop has K_u = 8 and T_u = 2π/√3 ≈ 3.63 s; sampling and the hold lower K_u a little.
//! assert!((ultimate.ku - 8.0).abs() < 0.8 && (ultimate.tu - 3.63).abs() < 0.3);
//! let gains = ziegler_nichols(ultimate.ku, ultimate.tu, ZnRule::ClassicPid)?;
//! let mut pid = Pid::new(gains, PidConfig::new(dt).with_limits(limits.0, limits.1))?;
//! let u = pid.update(0.1, None)?;
//! assert!(u > 0.0);
//! # Ok::<(), ctrl_pid::TuneError>(())
//! ```
//!
//! # References
//!
//! A. Agostini and E. Celaya (2005), ICINCO, pp. 284–287, section 4 (the PID baseline);
//! J. G. Ziegler and N. B. Nichols (1942), Trans. ASME 64, 759–768;
//! K. J. Åström and T. Hägglund (1984), Automatica 20(5), 645–651.
//! The design decisions are written down in `docs/pid.md`.

mod controller;
mod error;
mod gains;
mod pid;
mod relay;
mod trace;
mod tune;
mod ultimate;
mod zn;

pub use controller::ErrorSignal;
pub use error::{PidError, TuneError};
pub use gains::{ParallelGains, PidGains};
pub use pid::{AntiWindup, Pid, PidConfig, PidOutput, PidState};
pub use relay::{Relay, RelayConfig, RelayOptions, relay_estimate, relay_experiment};
pub use trace::{
    AnalysisOptions, ExperimentOutcome, ExperimentTrace, Oscillation, Response, analyze_oscillation,
};
pub use tune::{TuneOptions, TunedGains, tune_gains};
pub use ultimate::{UltimateGain, UltimateGainOptions, UltimateMethod, find_ultimate_gain};
pub use zn::{ZnRule, ziegler_nichols};
