//! The PID baseline: Ziegler–Nichols' second method run on the arm, then the tuned PID evaluated on the reference.
//!
//! The ultimate-gain experiment is a proportional loop u = K (θ* − θ) at the task's control period with the ±48 V limit,
//! from the arm at rest at `start_angle` with the set-point `setpoint`, for `duration` seconds;
//! `ctrl-pid`'s [`find_ultimate_gain`] brackets and bisects K on the growth of the oscillation (measured peak to peak, so the gravity offset does not matter),
//! and [`ziegler_nichols`] with [`ZnRule::ClassicPid`] gives K_p = 0.6 K_u, T_i = T_u / 2, T_d = T_u / 8.
//!
//! On the reference the PID gets the same inputs as the learner: the (wrapped) position error, the velocity error as the supplied derivative,
//! and the integral of the position error, which `ctrl-pid` accumulates itself (rectangular rule, unclamped: the classic PID).
//! Its output is clipped at ±48 V, without anti-windup (`ctrl-pid`'s paper-faithful default).

use ctrl_pid::{
    ExperimentTrace, Pid, PidConfig, PidGains, UltimateGain, UltimateGainOptions, ZnRule,
    find_ultimate_gain, ziegler_nichols,
};
use plant_dcmotor::ArmState;
use serde::{Deserialize, Serialize};

use crate::error::{ArmError, BenchError};
use crate::reference::SetName;
use crate::task::{Evaluation, Task};
use crate::tuned_pid::ErrorsPid;

/// How the ultimate-gain experiment is run on the arm.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PidTuningConfig {
    /// Angle at which the arm starts at rest, rad.
    pub start_angle: f64,
    /// Set-point of the proportional loop, rad.
    pub setpoint: f64,
    /// Length of each experiment, s.
    pub duration: f64,
    /// Time discarded at the start of each trace, s.
    pub settle_time: f64,
    /// First gain tried, V/rad.
    pub kp_start: f64,
    /// Largest gain tried, V/rad.
    pub kp_max: f64,
}

impl Default for PidTuningConfig {
    /// A 0.02 rad set-point from rest at 0 rad (small, so that the growing oscillation is measured before it saturates), 20 s per experiment, 3 s settling, gains from 10 to 10 000 V/rad.
    fn default() -> Self {
        Self {
            start_angle: 0.0,
            setpoint: 0.02,
            duration: 20.0,
            settle_time: 3.0,
            kp_start: 10.0,
            kp_max: 10_000.0,
        }
    }
}

/// The tuned PID baseline.
#[derive(Clone, Debug, PartialEq)]
pub struct PidBaseline {
    /// The ultimate gain and period found on the arm.
    pub ultimate: UltimateGain,
    /// The Ziegler–Nichols gains.
    pub gains: PidGains,
    /// The experiment's setup.
    pub tuning: PidTuningConfig,
}

/// Runs the proportional loop at gain `kp` on the arm and returns its trace (with the saturation flags).
///
/// # Errors
/// [`BenchError::Simulation`] if the arm diverges.
pub fn proportional_experiment(
    task: &Task,
    tuning: &PidTuningConfig,
    kp: f64,
) -> Result<ExperimentTrace, BenchError> {
    let ts = task.config().control_period;
    let limit = task.config().voltage_limit;
    let n = (tuning.duration / ts).round() as usize;
    let mut state = ArmState::at_rest(tuning.start_angle);
    let mut output = Vec::with_capacity(n);
    let mut saturated = Vec::with_capacity(n);
    for k in 0..n {
        output.push(state.theta);
        let raw = kp * (tuning.setpoint - state.theta);
        saturated.push(raw.abs() > limit);
        task.advance(&mut state, raw).map_err(|source| {
            BenchError::simulation(
                format!("P experiment at K = {kp} V/rad diverged at sample {k}"),
                source,
            )
        })?;
    }
    Ok(ExperimentTrace::new(ts, output).with_saturation(saturated))
}

/// Finds K_u and T_u on the arm and applies the classic Ziegler–Nichols PID rule.
///
/// # Errors
/// [`BenchError::Controller`], naming the task's and the experiment's settings, if the tuner finds no ultimate
/// point (no oscillation, saturation hides it, …).
pub fn tune(task: &Task, tuning: &PidTuningConfig) -> Result<PidBaseline, BenchError> {
    let options = UltimateGainOptions::new(tuning.kp_start, tuning.kp_max)
        .with_settle_time(tuning.settle_time);
    let ultimate = find_ultimate_gain(|kp| proportional_experiment(task, tuning, kp), &options)
        .map_err(|source| {
            let settings = experiment_settings(task, tuning);
            BenchError::controller(
                format!("tuning the PID by the ultimate-gain experiment with {settings}"),
                source,
            )
        })?;
    let gains =
        ziegler_nichols(ultimate.ku, ultimate.tu, ZnRule::ClassicPid).map_err(ArmError::from)?;
    Ok(PidBaseline {
        ultimate,
        gains,
        tuning: tuning.clone(),
    })
}

/// The settings the ultimate-gain experiment depends on, for its errors: the task's voltage limit and control
/// period, the set-point and the gains searched.
fn experiment_settings(task: &Task, tuning: &PidTuningConfig) -> String {
    let cfg = task.config();
    format!(
        "task.voltage_limit = {} V, task.control_period = {} s, a set-point of {} rad, gains {} to {} V/rad",
        cfg.voltage_limit, cfg.control_period, tuning.setpoint, tuning.kp_start, tuning.kp_max
    )
}

/// Evaluates a PID with `gains` on the task's reference.
///
/// # Errors
/// [`BenchError::Parameters`] for invalid gains; [`BenchError::Simulation`] if the arm diverges.
pub fn evaluate(task: &Task, gains: PidGains) -> Result<Evaluation, BenchError> {
    let limit = task.config().voltage_limit;
    let config = PidConfig::new(task.config().control_period).with_limits(-limit, limit);
    let mut pid = ErrorsPid::new(Pid::new(gains, config).map_err(ArmError::from)?);
    task.evaluate(&mut pid)
}

/// The MSE of a PID with `gains` on each reference of `set`, in seed order, each run from a fresh PID.
///
/// # Errors
/// As [`evaluate`].
pub fn evaluate_set(task: &Task, gains: PidGains, set: SetName) -> Result<Vec<f64>, BenchError> {
    let limit = task.config().voltage_limit;
    let config = PidConfig::new(task.config().control_period).with_limits(-limit, limit);
    task.set_mse(set, || {
        Ok(ErrorsPid::new(
            Pid::new(gains, config).map_err(ArmError::from)?,
        ))
    })
}

impl PidBaseline {
    /// The plant steps (control periods of the arm) the ultimate-gain experiment consumed: its experiments times
    /// the periods of each.
    pub fn plant_steps(&self, task: &Task) -> u64 {
        let per = (self.tuning.duration / task.config().control_period).round() as u64;
        self.ultimate.experiments as u64 * per
    }

    /// The report's PID section, with the evaluation on the reference.
    pub fn report(&self, evaluation: &Evaluation) -> PidReport {
        let u = &self.ultimate;
        let tuning = PidTuningRecord {
            setpoint: self.tuning.setpoint,
            start_angle: self.tuning.start_angle,
            experiment_duration: self.tuning.duration,
            ku_uncertainty: u.ku_uncertainty,
            tu_uncertainty: u.tu_uncertainty,
            bracket_low: u.bracket.0,
            bracket_high: u.bracket.1,
            experiments: u.experiments,
            half_cycles: u.half_cycles,
        };
        PidReport {
            ku: u.ku,
            tu: u.tu,
            kp: self.gains.kp,
            ti: self.gains.ti,
            td: self.gains.td,
            mse: evaluation.mse,
            mean_reward: evaluation.mean_reward,
            tuning,
        }
    }
}

/// How the PID's ultimate-gain experiment was set up and how sure its result is.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PidTuningRecord {
    /// The experiment's set-point θ*, rad.
    pub setpoint: f64,
    /// The arm's angle at rest at the start of each experiment, rad.
    pub start_angle: f64,
    /// The length of each experiment, s.
    pub experiment_duration: f64,
    /// Half the width of the final bracket of K_u, V/rad.
    pub ku_uncertainty: f64,
    /// The uncertainty of T_u, s.
    pub tu_uncertainty: f64,
    /// The final bracket of K_u, low end, V/rad.
    pub bracket_low: f64,
    /// The final bracket of K_u, high end, V/rad.
    pub bracket_high: f64,
    /// The number of proportional experiments run.
    pub experiments: usize,
    /// The number of half cycles T_u was measured over.
    pub half_cycles: usize,
}

/// The PID baseline: its Ziegler–Nichols tuning on the arm and its MSE on the reference.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PidReport {
    /// Ultimate gain K_u, V/rad.
    pub ku: f64,
    /// Ultimate period T_u, s.
    pub tu: f64,
    /// Proportional gain K_p = 0.6 K_u, V/rad.
    pub kp: f64,
    /// Integral time T_i = T_u / 2, s.
    pub ti: f64,
    /// Derivative time T_d = T_u / 8, s.
    pub td: f64,
    /// MSE of the position error over the evaluation reference, rad².
    pub mse: f64,
    /// Mean reward −|e_θ| per control period over the evaluation reference, rad.
    pub mean_reward: f64,
    /// How the ultimate-gain experiment was set up and how sure its result is.
    pub tuning: PidTuningRecord,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::TaskConfig;

    /// A voltage limit too low for the experiment, or a control period too long for it, fails with the settings
    /// the experiment depends on named, not with the tuner's message alone.
    #[test]
    fn a_failed_ultimate_gain_experiment_names_the_settings() {
        for (field, change) in [
            (
                "task.voltage_limit = 6 V",
                (|c: &mut TaskConfig| c.voltage_limit = 6.0) as fn(&mut _),
            ),
            ("task.control_period = 0.5 s", |c: &mut TaskConfig| {
                c.control_period = 0.5
            }),
        ] {
            let mut config = TaskConfig::paper();
            change(&mut config);
            let task = Task::new(config).expect("a valid task");
            let err = tune(&task, &PidTuningConfig::default()).expect_err("no ultimate point");
            assert!(
                matches!(err, BenchError::Controller { .. })
                    && err.source_as::<ctrl_pid::TuneError>().is_some(),
                "{field}: {err:?}"
            );
            let text = crate::error::chain(&err);
            assert!(text.contains(field), "{field} not in: {text}");
            assert!(text.contains("hides the stability boundary"), "{text}");
        }
    }
}
