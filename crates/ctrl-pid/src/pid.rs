//! The discrete PID controller.
//!
//! At every sample `k` (period `dt`) with error `e_k`:
//!
//! * integral, backward rectangular rule: `I_k = I_{k-1} + dt · e_k` (the current error acts at once);
//! * derivative: the supplied error rate `ė_k` if given (the paper feeds the velocity error), otherwise the
//!   backward difference `(e_k − e_{k−1}) / dt`, taken as 0 on the first sample after [`Pid::reset`];
//! * output: `v_k = K_p e_k + K_i I_k + K_d ė_k`, then clipped to the output limits.
//!
//! Anti-windup is an option ([`AntiWindup`]); the default, [`AntiWindup::None`], is the paper's baseline as
//! written: a PID "saturated at ±48 V" with nothing said about the integrator.

use serde::{Deserialize, Serialize};

use crate::error::{PidError, finite_pid};
use crate::gains::{ParallelGains, PidGains};

/// How the integrator behaves while the output is clipped.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[non_exhaustive]
pub enum AntiWindup {
    /// The integrator always integrates; only the output is clipped.
    /// This is the paper-faithful default: the paper saturates the PID output and says nothing more.
    #[default]
    None,
    /// Conditional integration (clamping): the error is not integrated on a sample where the output is
    /// clipped and integrating would push it further into the limit.
    ConditionalIntegration,
    /// Back-calculation (Åström & Hägglund, *Advanced PID Control*, 2006, §3.5): after each sample the
    /// integral is corrected by `dt · (u_clipped − v) / (K_i T_t)`, so that `K_i I` tracks the limit with time
    /// constant `T_t`.
    BackCalculation {
        /// Tracking time constant `T_t`, in seconds, `> 0`; `sqrt(T_i T_d)` or `T_i` are the usual choices.
        tracking_time: f64,
    },
}

/// Sampling, output limits and anti-windup of a [`Pid`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PidConfig {
    /// Sample period, in seconds, finite and `> 0`.
    pub dt: f64,
    /// Output limits `(low, high)`, in output units, with `low < high`; `None` for an unbounded output.
    pub output_limits: Option<(f64, f64)>,
    /// Integrator behaviour while clipped.
    pub anti_windup: AntiWindup,
}

impl PidConfig {
    /// A configuration with sample period `dt`, no output limits and no anti-windup.
    pub fn new(dt: f64) -> Self {
        Self {
            dt,
            output_limits: None,
            anti_windup: AntiWindup::None,
        }
    }

    /// The same configuration with output limits `(low, high)`.
    pub fn with_limits(mut self, low: f64, high: f64) -> Self {
        self.output_limits = Some((low, high));
        self
    }

    /// The same configuration with the given anti-windup.
    pub fn with_anti_windup(mut self, anti_windup: AntiWindup) -> Self {
        self.anti_windup = anti_windup;
        self
    }

    /// Checks the configuration.
    ///
    /// # Errors
    ///
    /// [`PidError::NonFinite`] or [`PidError::OutOfRange`] naming `dt` or `tracking_time`,
    /// [`PidError::InvalidLimits`] unless both limits are finite with `low < high`.
    pub fn validate(&self) -> Result<(), PidError> {
        finite_pid("dt", self.dt)?;
        if self.dt <= 0.0 {
            return Err(PidError::OutOfRange {
                field: "dt",
                value: self.dt,
                expected: "> 0",
            });
        }
        if let Some((low, high)) = self.output_limits
            && !(low.is_finite() && high.is_finite() && low < high)
        {
            return Err(PidError::InvalidLimits { low, high });
        }
        if let AntiWindup::BackCalculation { tracking_time } = self.anti_windup {
            finite_pid("tracking_time", tracking_time)?;
            if tracking_time <= 0.0 {
                return Err(PidError::OutOfRange {
                    field: "tracking_time",
                    value: tracking_time,
                    expected: "> 0",
                });
            }
        }
        Ok(())
    }
}

/// Everything one controller step computed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PidOutput {
    /// The output after clipping.
    pub output: f64,
    /// The output before clipping, `K_p e + K_i I + K_d ė`.
    pub unclipped: f64,
    /// Whether the output was clipped to a limit.
    pub saturated: bool,
    /// Proportional term `K_p e`.
    pub proportional: f64,
    /// Integral term `K_i I` (before any back-calculation correction of this step).
    pub integral: f64,
    /// Derivative term `K_d ė`.
    pub derivative: f64,
}

/// What a [`Pid`] remembers between steps: saved with a run, it continues the controller exactly
/// ([`Pid::state`], [`Pid::restore`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PidState {
    /// The integral of the error `I_k`, in error units · seconds.
    pub integral: f64,
    /// The previous step's error, `None` before the first step.
    pub previous_error: Option<f64>,
    /// The previous step's terms, `None` before the first step.
    pub last: Option<PidOutput>,
}

/// A discrete PID controller with explicit sample period.
///
/// # Examples
///
/// ```
/// use ctrl_pid::{Pid, PidConfig, PidGains};
/// // K_p = 2, T_i = 4 s, T_d = 0.5 s, so K_i = 0.5 and K_d = 1; dt = 0.1 s.
/// let mut pid = Pid::new(PidGains::new(2.0, 4.0, 0.5)?, PidConfig::new(0.1))?;
/// // e = 1, ė = 0: 2·1 + 0.5·(0.1·1) + 0 = 2.05.
/// assert!((pid.update(1.0, Some(0.0))? - 2.05).abs() < 1e-12);
/// # Ok::<(), ctrl_pid::PidError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Pid {
    gains: PidGains,
    parallel: ParallelGains,
    config: PidConfig,
    integral: f64,
    previous_error: Option<f64>,
    last: Option<PidOutput>,
}

impl Pid {
    /// Builds a controller with zero state.
    ///
    /// # Errors
    ///
    /// Any error of [`PidGains::validate`] or [`PidConfig::validate`].
    pub fn new(gains: PidGains, config: PidConfig) -> Result<Self, PidError> {
        gains.validate()?;
        config.validate()?;
        Ok(Self {
            gains,
            parallel: gains.into(),
            config,
            integral: 0.0,
            previous_error: None,
            last: None,
        })
    }

    /// Builds a controller from parallel-form gains.
    ///
    /// # Errors
    ///
    /// As [`PidGains::try_from`] and [`PidConfig::validate`].
    pub fn from_parallel(gains: ParallelGains, config: PidConfig) -> Result<Self, PidError> {
        Self::new(PidGains::try_from(gains)?, config)
    }

    /// One controller step: returns the (clipped) output.
    ///
    /// `error` is the control error `e_k = r_k − y_k`; `error_rate`, if given, is used as `ė_k` for the
    /// derivative term instead of differencing successive errors.
    /// Whether the output was clipped is available from [`Pid::saturated`], and all terms from
    /// [`Pid::step`].
    ///
    /// # Errors
    ///
    /// [`PidError::NonFinite`] naming `error` or `error_rate`, and [`PidError::NonFiniteOutput`] if the
    /// output would overflow; in both cases the state is left unchanged.
    pub fn update(&mut self, error: f64, error_rate: Option<f64>) -> Result<f64, PidError> {
        self.step(error, error_rate).map(|o| o.output)
    }

    /// One controller step, returning every term.
    ///
    /// # Errors
    ///
    /// As [`Pid::update`].
    pub fn step(&mut self, error: f64, error_rate: Option<f64>) -> Result<PidOutput, PidError> {
        finite_pid("error", error)?;
        if let Some(rate) = error_rate {
            finite_pid("error_rate", rate)?;
        }
        let dt = self.config.dt;
        let ParallelGains { kp, ki, kd } = self.parallel;
        let rate = match (error_rate, self.previous_error) {
            (Some(rate), _) => rate,
            (None, Some(prev)) => (error - prev) / dt,
            (None, None) => 0.0,
        };
        let proportional = kp * error;
        let derivative = kd * rate;
        let mut integral = self.integral + dt * error;
        let mut unclipped = proportional + ki * integral + derivative;
        if let (AntiWindup::ConditionalIntegration, Some((low, high))) =
            (self.config.anti_windup, self.config.output_limits)
        {
            let push = ki * error;
            if (unclipped > high && push > 0.0) || (unclipped < low && push < 0.0) {
                integral = self.integral;
                unclipped = proportional + ki * integral + derivative;
            }
        }
        let (output, saturated) = match self.config.output_limits {
            Some((_, high)) if unclipped > high => (high, true),
            Some((low, _)) if unclipped < low => (low, true),
            _ => (unclipped, false),
        };
        let integral_term = ki * integral;
        if let AntiWindup::BackCalculation { tracking_time } = self.config.anti_windup
            && ki != 0.0
        {
            integral += dt * (output - unclipped) / (ki * tracking_time);
        }
        if !(unclipped.is_finite() && integral.is_finite() && integral_term.is_finite()) {
            return Err(PidError::NonFiniteOutput {
                integral: self.integral,
            });
        }
        self.integral = integral;
        self.previous_error = Some(error);
        let out = PidOutput {
            output,
            unclipped,
            saturated,
            proportional,
            integral: integral_term,
            derivative,
        };
        self.last = Some(out);
        Ok(out)
    }

    /// Clears the integral, the stored previous error and the last output.
    pub fn reset(&mut self) {
        self.integral = 0.0;
        self.previous_error = None;
        self.last = None;
    }

    /// Whether the last output was clipped (false before the first step).
    pub fn saturated(&self) -> bool {
        self.last.is_some_and(|o| o.saturated)
    }

    /// The last step's terms, `None` before the first step or after a reset.
    pub fn last_output(&self) -> Option<PidOutput> {
        self.last
    }

    /// The controller's state between steps.
    pub fn state(&self) -> PidState {
        PidState {
            integral: self.integral,
            previous_error: self.previous_error,
            last: self.last,
        }
    }

    /// Takes up `state` (one [`Pid::state`] gave), so that the next steps are those the saved controller takes.
    ///
    /// # Errors
    ///
    /// [`PidError::NonFinite`] naming `integral` or `previous_error`; the state is left unchanged.
    pub fn restore(&mut self, state: PidState) -> Result<(), PidError> {
        finite_pid("integral", state.integral)?;
        if let Some(e) = state.previous_error {
            finite_pid("previous_error", e)?;
        }
        self.integral = state.integral;
        self.previous_error = state.previous_error;
        self.last = state.last;
        Ok(())
    }

    /// The integral of the error `I_k`, in error units · seconds.
    pub fn integral(&self) -> f64 {
        self.integral
    }

    /// Sets the integral state, for bumpless transfer or to preload a known offset.
    ///
    /// # Errors
    ///
    /// [`PidError::NonFinite`] naming `integral`.
    pub fn set_integral(&mut self, integral: f64) -> Result<(), PidError> {
        self.integral = finite_pid("integral", integral)?;
        Ok(())
    }

    /// Replaces the gains, keeping the state (the integral of the error, so `K_i I` jumps if `K_i` changes).
    ///
    /// # Errors
    ///
    /// As [`PidGains::validate`].
    pub fn set_gains(&mut self, gains: PidGains) -> Result<(), PidError> {
        gains.validate()?;
        self.gains = gains;
        self.parallel = gains.into();
        Ok(())
    }

    /// The ideal-form gains.
    pub fn gains(&self) -> PidGains {
        self.gains
    }

    /// The parallel-form gains.
    pub fn parallel_gains(&self) -> ParallelGains {
        self.parallel
    }

    /// The configuration.
    pub fn config(&self) -> PidConfig {
        self.config
    }
}
