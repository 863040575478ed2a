//! The Åström–Hägglund relay experiment, a second way to estimate `K_u` and `T_u`.
//!
//! Under relay feedback `u = u_0 ± d` (switching on the sign of the error, with hysteresis `ε`) most plants
//! settle into a limit cycle.
//! By the describing function of the relay, `N(a) = 4d / (π a)` (or `4d / (π sqrt(a² − ε²))` with
//! hysteresis, ignoring its phase), the cycle sits where `N(a) G(jω) = −1`: at the ultimate frequency, with
//! `K_u ≈ N(a)` where `a` is the amplitude of the output oscillation.
//! The estimate is approximate because the output is not a pure sinusoid; the error is small when the plant
//! filters the relay's harmonics well and larger when the output is nearly triangular.
//! Against the exact relay cycles computed in `tests/ctrl-pid/relay.rs`: for `1/(s+1)³`, `K_u` is read 2.4 % low and
//! `T_u` 1.4 % high; for a sampled integrator with one sample of delay, `K_u` is read 15 % low.
//!
//! Set [`RelayConfig::bias`] to the input that holds the plant at the set-point (against gravity, for example):
//! with a wrong bias the cycle is asymmetric and the estimate is worse.
//!
//! # References
//!
//! K. J. Åström and T. Hägglund (1984), "Automatic tuning of simple regulators with specifications on phase
//! and amplitude margins", Automatica 20(5), 645–651.

use serde::{Deserialize, Serialize};

use crate::error::{TuneError, finite_tune, positive_tune};
use crate::trace::{
    AnalysisOptions, ExperimentOutcome, ExperimentTrace, Response, analyze_oscillation,
};
use crate::ultimate::{UltimateGain, UltimateMethod};

/// The relay: output `bias ± amplitude`, switching when the error leaves `[−hysteresis, hysteresis]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RelayConfig {
    /// Relay amplitude `d`, in output units, `> 0`.
    pub amplitude: f64,
    /// Output level `u_0` the relay switches about, in output units (for example the input that holds the
    /// plant at the set-point against a load), finite.
    pub bias: f64,
    /// Hysteresis `ε`, in error units, `>= 0`.
    pub hysteresis: f64,
}

impl RelayConfig {
    /// A symmetric relay of amplitude `d` about 0 without hysteresis.
    pub fn new(amplitude: f64) -> Self {
        Self {
            amplitude,
            bias: 0.0,
            hysteresis: 0.0,
        }
    }

    /// Checks the configuration.
    ///
    /// # Errors
    ///
    /// [`TuneError::NonFinite`] or [`TuneError::OutOfRange`] naming the bad field.
    pub fn validate(&self) -> Result<(), TuneError> {
        positive_tune("amplitude", self.amplitude)?;
        finite_tune("bias", self.bias)?;
        finite_tune("hysteresis", self.hysteresis)?;
        if self.hysteresis < 0.0 {
            return Err(TuneError::OutOfRange {
                field: "hysteresis",
                value: self.hysteresis,
                expected: ">= 0",
            });
        }
        Ok(())
    }
}

/// A relay controller with hysteresis.
#[derive(Debug, Clone, PartialEq)]
pub struct Relay {
    config: RelayConfig,
    high: Option<bool>,
}

impl Relay {
    /// Builds a relay; its first output follows the sign of the first error (high for `e >= 0`).
    ///
    /// # Errors
    ///
    /// As [`RelayConfig::validate`].
    pub fn new(config: RelayConfig) -> Result<Self, TuneError> {
        config.validate()?;
        Ok(Self { config, high: None })
    }

    /// One step: `bias + d` after the error rose above `ε`, `bias − d` after it fell below `−ε`.
    ///
    /// # Errors
    ///
    /// [`TuneError::NonFinite`] naming `error`.
    pub fn update(&mut self, error: f64) -> Result<f64, TuneError> {
        finite_tune("error", error)?;
        let eps = self.config.hysteresis;
        let high = match self.high {
            None => error >= 0.0,
            Some(_) if error > eps => true,
            Some(_) if error < -eps => false,
            Some(h) => h,
        };
        self.high = Some(high);
        let d = self.config.amplitude;
        Ok(if high {
            self.config.bias + d
        } else {
            self.config.bias - d
        })
    }

    /// Forgets the relay's state.
    pub fn reset(&mut self) {
        self.high = None;
    }

    /// The configuration.
    pub fn config(&self) -> RelayConfig {
        self.config
    }
}

/// Options of [`relay_estimate`] and [`relay_experiment`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RelayOptions {
    /// The relay used.
    pub relay: RelayConfig,
    /// How the trace is analysed (set `settle_time` past the start-up of the limit cycle).
    pub analysis: AnalysisOptions,
    /// Largest accepted `|growth per period − 1|` of the limit cycle, `> 0`.
    pub max_growth_change: f64,
}

impl RelayOptions {
    /// Options for `relay` with the default analysis and a 5 % stationarity tolerance.
    pub fn new(relay: RelayConfig) -> Self {
        Self {
            relay,
            analysis: AnalysisOptions::default(),
            max_growth_change: 0.05,
        }
    }

    /// The same options with `settle_time` seconds discarded at the start of the trace.
    pub fn with_settle_time(mut self, settle_time: f64) -> Self {
        self.analysis.settle_time = settle_time;
        self
    }
}

/// Estimates `K_u ≈ 4d / (π sqrt(a² − ε²))` and `T_u` from the output of a relay experiment.
///
/// # Errors
///
/// Invalid options; the trace-analysis errors ([`TuneError::InvalidTrace`], [`TuneError::TraceTooShort`],
/// [`TuneError::Saturated`]); [`TuneError::NotStationary`] if the cycle's amplitude still changes by more than
/// `max_growth_change` per period; [`TuneError::OutOfRange`] naming `hysteresis` if the amplitude is not
/// larger than it.
///
/// # References
///
/// Åström and Hägglund (1984), Automatica 20(5), 645–651.
pub fn relay_estimate(
    trace: &ExperimentTrace,
    options: &RelayOptions,
) -> Result<UltimateGain, TuneError> {
    options.relay.validate()?;
    positive_tune("max_growth_change", options.max_growth_change)?;
    let o = match analyze_oscillation(trace, &options.analysis, 0.0)? {
        Response::Oscillating(o) => o,
        Response::Settled | Response::Growing => {
            return Err(TuneError::TraceTooShort {
                kp: 0.0,
                samples: trace.len(),
                half_cycles: 0,
                needed: options.analysis.min_half_cycles,
            });
        }
    };
    let growth = o.growth_per_period();
    if (growth - 1.0).abs() > options.max_growth_change {
        return Err(TuneError::NotStationary { growth });
    }
    let eps = options.relay.hysteresis;
    let a = o.amplitude;
    if a <= eps {
        return Err(TuneError::OutOfRange {
            field: "hysteresis",
            value: eps,
            expected: "< the oscillation amplitude",
        });
    }
    let root = (a * a - eps * eps).sqrt();
    let ku = 4.0 * options.relay.amplitude / (std::f64::consts::PI * root);
    // d ku / d a = -ku a / (a² − ε²).
    let ku_uncertainty = ku * a / (root * root) * o.amplitude_std_error;
    Ok(UltimateGain {
        ku,
        tu: o.period,
        bracket: (ku, ku),
        growth_at_bracket: (Some(growth), Some(growth)),
        ku_uncertainty,
        tu_uncertainty: o.period_std_error,
        half_cycles: o.half_cycles,
        experiments: 1,
        method: UltimateMethod::Relay,
    })
}

/// Runs a relay experiment and estimates `K_u` and `T_u` from it.
///
/// `experiment(&mut relay)` must run the closed loop with `u = relay.update(e)` and return the output trace.
///
/// # Errors
///
/// As [`relay_estimate`], and [`TuneError::Experiment`] if the experiment failed.
///
/// # Examples
///
/// ```
/// use ctrl_pid::{ExperimentTrace, RelayConfig, RelayOptions, relay_experiment};
///
/// // y(k+1) = y(k) + 0.1 u(k−1): an integrator with one sample of delay, sampled every 0.1 s.
/// let options = RelayOptions::new(RelayConfig::new(1.0)).with_settle_time(2.0);
/// let est = relay_experiment(
///     |relay| -> Result<ExperimentTrace, ctrl_pid::TuneError> {
///         let (mut y, mut u_prev, mut out) = (0.0, 0.0, Vec::new());
///         for _ in 0..300 {
///             out.push(y);
///             let u = relay.update(0.05 - y)?;
///             y += 0.1 * u_prev;
///             u_prev = u;
///         }
///         Ok(ExperimentTrace::new(0.1, out))
///     },
///     &options,
/// )?;
/// assert!(est.ku > 0.0 && est.tu > 0.0);
/// # Ok::<(), ctrl_pid::TuneError>(())
/// ```
pub fn relay_experiment<E, R>(
    experiment: E,
    options: &RelayOptions,
) -> Result<UltimateGain, TuneError>
where
    E: FnOnce(&mut Relay) -> R,
    R: ExperimentOutcome,
{
    let mut relay = Relay::new(options.relay)?;
    let trace = experiment(&mut relay)
        .into_trace()
        .map_err(|source| TuneError::Experiment { kp: 0.0, source })?;
    relay_estimate(&trace, options)
}
