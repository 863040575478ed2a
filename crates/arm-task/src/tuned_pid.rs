//! PIDs tuned beyond Ziegler–Nichols, on the same footing as the paper's baseline: gains searched on the tuning set, and the relay-tuned PID.
//!
//! Every PID here is the baseline's controller ([`crate::pid_baseline`]): fed the (wrapped) position error with the velocity error as its rate,
//! its output clipped at the task's voltage limit, run from a fresh state on each reference; only the gains and the anti-windup differ.
//!
//! - [`tune_on_tuning_set`]: the gains that minimise the mean MSE over the task's **tuning** references (never the test set),
//!   found by `ctrl-pid`'s [`tune_gains`] (Nelder–Mead in log-gain space) from a start such as the Ziegler–Nichols gains.
//!   A run that diverges or whose PID fails counts as a non-finite objective, which the tuner replaces by its finite penalty.
//! - [`relay_tune`]: Åström–Hägglund's relay experiment on the arm, then the classic Ziegler–Nichols PID rule on its `K_u`, `T_u`.
//! - [`set_mse`]: any of these PIDs on each reference of a set.

use control_traits::Controller;
use ctrl_pid::{
    AntiWindup, ErrorSignal, ExperimentTrace, ParallelGains, Pid, PidConfig, PidGains, Relay,
    RelayConfig, RelayOptions, TuneOptions, TunedGains, UltimateGain, ZnRule, relay_estimate,
    tune_gains, ziegler_nichols,
};
use plant_dcmotor::ArmState;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{ArmError, BenchError};
use crate::observe::Errors;
use crate::reference::{Reference, SetName};
use crate::task::Task;

/// A PID of the comparison: its parallel-form gains and its anti-windup.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PidSetup {
    /// The gains `K_p` (V/rad), `K_i` (V/(rad·s)), `K_d` (V·s/rad).
    pub gains: ParallelGains,
    /// What the integrator does while the output is clipped.
    pub anti_windup: AntiWindup,
}

impl PidSetup {
    /// The PID with ideal-form `gains` (Ziegler–Nichols', for example) and the given anti-windup.
    pub fn new(gains: PidGains, anti_windup: AntiWindup) -> Self {
        Self {
            gains: gains.into(),
            anti_windup,
        }
    }

    /// A fresh controller for `task`: the task's period, clipped at its voltage limit.
    ///
    /// # Errors
    /// [`BenchError::Parameters`] for gains `ctrl-pid` refuses (non-finite, or `K_i ≤ 0` with `K_p > 0`, …).
    pub fn controller(&self, task: &Task) -> Result<ErrorsPid, BenchError> {
        let limit = task.config().voltage_limit;
        let config = PidConfig::new(task.config().control_period)
            .with_limits(-limit, limit)
            .with_anti_windup(self.anti_windup);
        Ok(ErrorsPid::new(
            Pid::from_parallel(self.gains, config).map_err(ArmError::from)?,
        ))
    }
}

/// A PID fed the tracking errors: the position error, with the velocity error as its rate (every PID of the harness, the baseline's too).
#[derive(Clone, Debug)]
pub struct ErrorsPid(Pid);

impl ErrorsPid {
    /// `pid` as a controller of the tracking errors.
    pub fn new(pid: Pid) -> Self {
        Self(pid)
    }

    /// The PID's state between steps (what a saved run keeps of it).
    pub fn state(&self) -> ctrl_pid::PidState {
        self.0.state()
    }

    /// Takes up `state` ([`ErrorsPid::state`]), continuing the saved PID exactly.
    ///
    /// # Errors
    /// [`ArmError::Pid`] naming a non-finite field; the state is left unchanged.
    pub fn restore(&mut self, state: ctrl_pid::PidState) -> Result<(), ArmError> {
        Ok(self.0.restore(state)?)
    }
}

impl Controller<Errors> for ErrorsPid {
    type Action = f64;
    type Error = ArmError;

    fn act(&mut self, e: &Errors) -> Result<f64, ArmError> {
        Ok(self.0.act(&ErrorSignal {
            error: e.position,
            rate: Some(e.velocity),
        })?)
    }
}

/// The MSE of `pid` on each reference of `set`, in seed order, each run from a fresh controller (references in parallel; the result does not depend on the thread count).
///
/// # Errors
/// [`BenchError::Parameters`] for refused gains; [`BenchError::Simulation`] if the arm diverges on a reference.
pub fn set_mse(task: &Task, pid: &PidSetup, set: SetName) -> Result<Vec<f64>, BenchError> {
    references_mse(task, pid, task.set(set))
}

fn references_mse(
    task: &Task,
    pid: &PidSetup,
    references: &[Reference],
) -> Result<Vec<f64>, BenchError> {
    references
        .par_iter()
        .map(|r| Ok(task.evaluate_on(r, &mut pid.controller(task)?)?.mse))
        .collect()
}

/// A PID tuned on the tuning set by [`tune_on_tuning_set`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TunedPid {
    /// Where the search started.
    pub start: ParallelGains,
    /// The tuned PID.
    pub pid: PidSetup,
    /// The search: the gains, the mean tuning-set MSE at the start and at the end, iterations and evaluations.
    pub search: TunedGains,
    /// The tuned PID's MSE on each tuning reference, rad².
    pub tuning_mse: Vec<f64>,
    /// The plant steps (control periods of the arm) the objective simulated: each evaluation of the search costs
    /// the steps of every tuning reference. The final evaluation of `tuning_mse` repeats the best one and is not counted.
    pub plant_steps: u64,
}

/// The gains with the least mean MSE over the task's tuning references, from `start`, for a PID with `anti_windup`.
///
/// The objective is the mean of the per-reference MSEs; gains at which the arm diverges or the PID fails score NaN,
/// which [`tune_gains`] replaces with `options.penalty`.
///
/// # Errors
/// [`BenchError::Config`] naming `task.reference_sets.tuning.count` if the tuning set is empty;
/// [`BenchError::Controller`] for bad options or start gains (named), or if the optimiser fails;
/// [`BenchError::Parameters`] or [`BenchError::Simulation`] if the tuned PID itself cannot be evaluated.
pub fn tune_on_tuning_set(
    task: &Task,
    start: ParallelGains,
    anti_windup: AntiWindup,
    options: &TuneOptions,
) -> Result<TunedPid, BenchError> {
    tune_within(task, start, anti_windup, options, None)
}

/// [`tune_on_tuning_set`] with at most `budget` plant steps simulated by the objective (`None`: no limit).
///
/// An evaluation of the objective that would take the steps simulated past the budget is not run: it scores NaN
/// (the tuner's penalty), so the search keeps the best gains it could afford. The start is evaluated first; a
/// budget smaller than one evaluation leaves the search nothing, which is an error.
///
/// # Errors
/// As [`tune_on_tuning_set`]; [`BenchError::Config`] naming `budget` if it does not cover one evaluation.
pub fn tune_within(
    task: &Task,
    start: ParallelGains,
    anti_windup: AntiWindup,
    options: &TuneOptions,
    budget: Option<u64>,
) -> Result<TunedPid, BenchError> {
    let references = task.set(SetName::Tuning);
    if references.is_empty() {
        return Err(BenchError::config(
            "task.reference_sets.tuning.count",
            0,
            "at least 1: the search minimises the mean MSE over the tuning set",
        ));
    }
    let ts = task.config().control_period;
    let cost: u64 = references.iter().map(|r| r.steps(ts) as u64).sum();
    if let Some(b) = budget.filter(|&b| b < cost) {
        return Err(BenchError::config(
            "budget",
            b,
            format!("at least {cost} plant steps: one evaluation of the tuning set"),
        ));
    }
    let used = AtomicU64::new(0);
    let objective = |gains: ParallelGains| {
        let spent = used.load(Ordering::Relaxed);
        if budget.is_some_and(|b| spent + cost > b) {
            return f64::NAN;
        }
        used.store(spent + cost, Ordering::Relaxed);
        let pid = PidSetup { gains, anti_windup };
        references_mse(task, &pid, references)
            .map_or(f64::NAN, |mse| mse.iter().sum::<f64>() / mse.len() as f64)
    };
    let search = tune_gains(start, objective, options).map_err(ArmError::from)?;
    let pid = PidSetup {
        gains: search.gains,
        anti_windup,
    };
    let tuning_mse = references_mse(task, &pid, references)?;
    Ok(TunedPid {
        start,
        pid,
        search,
        tuning_mse,
        plant_steps: used.into_inner(),
    })
}

/// How the relay experiment is run on the arm.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RelayTuningConfig {
    /// Angle at which the arm starts at rest, and the relay's set-point, rad.
    pub setpoint: f64,
    /// Relay amplitude d about the holding voltage at the set-point, V.
    pub amplitude: f64,
    /// Relay hysteresis ε, rad.
    pub hysteresis: f64,
    /// Length of the experiment, s.
    pub duration: f64,
    /// Time discarded at the start of the trace, s.
    pub settle_time: f64,
}

impl Default for RelayTuningConfig {
    /// A 2 V relay with no hysteresis about the holding voltage at 0.02 rad, for 20 s with 5 s of settling.
    fn default() -> Self {
        Self {
            setpoint: 0.02,
            amplitude: 2.0,
            hysteresis: 0.0,
            duration: 20.0,
            settle_time: 5.0,
        }
    }
}

/// The relay-tuned PID: the relay's estimate of the ultimate point and the classic Ziegler–Nichols PID gains from it.
#[derive(Clone, Debug, PartialEq)]
pub struct RelayPid {
    /// `K_u` and `T_u` estimated from the relay's limit cycle.
    pub ultimate: UltimateGain,
    /// `K_p = 0.6 K_u`, `T_i = T_u / 2`, `T_d = T_u / 8`.
    pub gains: PidGains,
}

/// Runs the relay experiment on the arm: from rest at the set-point, u = holding voltage ± d, switching on the sign of the error.
///
/// # Errors
/// [`BenchError::Simulation`] if the arm diverges; [`BenchError::Controller`] for a bad relay.
pub fn relay_experiment_on_arm(
    task: &Task,
    config: &RelayTuningConfig,
    relay: &mut Relay,
) -> Result<ExperimentTrace, BenchError> {
    let ts = task.config().control_period;
    let n = (config.duration / ts).round() as usize;
    let mut state = ArmState::at_rest(config.setpoint);
    let mut output = Vec::with_capacity(n);
    for k in 0..n {
        output.push(state.theta);
        let volt = relay
            .update(config.setpoint - state.theta)
            .map_err(ArmError::from)?;
        task.advance(&mut state, volt).map_err(|source| {
            BenchError::simulation(format!("relay experiment diverged at sample {k}"), source)
        })?;
    }
    Ok(ExperimentTrace::new(ts, output))
}

/// Estimates the arm's ultimate point with a relay and applies the classic Ziegler–Nichols PID rule.
///
/// # Errors
/// [`BenchError::Controller`] if the relay's cycle is not stationary or too short; [`BenchError::Simulation`] if the arm diverges.
pub fn relay_tune(task: &Task, config: &RelayTuningConfig) -> Result<RelayPid, BenchError> {
    let relay = RelayConfig {
        amplitude: config.amplitude,
        bias: task.arm().holding_voltage(config.setpoint),
        hysteresis: config.hysteresis,
    };
    let options = RelayOptions::new(relay).with_settle_time(config.settle_time);
    let trace = relay_experiment_on_arm(
        task,
        config,
        &mut Relay::new(relay).map_err(ArmError::from)?,
    )?;
    let ultimate = relay_estimate(&trace, &options).map_err(ArmError::from)?;
    let gains =
        ziegler_nichols(ultimate.ku, ultimate.tu, ZnRule::ClassicPid).map_err(ArmError::from)?;
    Ok(RelayPid { ultimate, gains })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::TaskConfig;
    use crate::pid_baseline;

    fn task() -> Task {
        Task::new(TaskConfig::paper()).unwrap()
    }

    fn zn(task: &Task) -> PidGains {
        pid_baseline::tune(task, &Default::default()).unwrap().gains
    }

    #[test]
    fn the_zn_setup_is_the_baseline_bit_for_bit() {
        let task = task();
        let gains = zn(&task);
        let setup = PidSetup::new(gains, AntiWindup::None);
        for set in [SetName::Tuning, SetName::Test] {
            let ours = set_mse(&task, &setup, set).unwrap();
            let baseline = pid_baseline::evaluate_set(&task, gains, set).unwrap();
            assert_eq!(ours, baseline);
        }
    }

    #[test]
    fn a_short_search_improves_on_its_start_and_reports_it() {
        let task = task();
        let start = ParallelGains::from(zn(&task));
        let options = TuneOptions {
            max_iterations: 8,
            ..TuneOptions::default()
        };
        let tuned =
            tune_on_tuning_set(&task, start, AntiWindup::ConditionalIntegration, &options).unwrap();
        assert!(tuned.search.objective < tuned.search.start_objective);
        assert_eq!(tuned.search.iterations, 8);
        let mean = tuned.tuning_mse.iter().sum::<f64>() / tuned.tuning_mse.len() as f64;
        assert_eq!(mean, tuned.search.objective);
        assert_eq!(tuned.pid.anti_windup, AntiWindup::ConditionalIntegration);
    }

    #[test]
    fn gains_that_overflow_are_a_typed_error_in_evaluation_and_a_penalty_in_the_search() {
        let task = task();
        let huge = ParallelGains {
            kp: f64::MAX / 2.0,
            ki: f64::MAX / 2.0,
            kd: f64::MAX / 2.0,
        };
        let setup = PidSetup {
            gains: huge,
            anti_windup: AntiWindup::None,
        };
        assert!(set_mse(&task, &setup, SetName::Tuning).is_err());
        let options = TuneOptions {
            max_iterations: 2,
            ..TuneOptions::default()
        };
        // Every vertex of the first simplex overflows: the search still ends, with the penalty as its objective.
        match tune_on_tuning_set(&task, huge, AntiWindup::None, &options) {
            Ok(tuned) => panic!("the tuned PID cannot be evaluated: {tuned:?}"),
            Err(e) => assert!(e.source_as::<ctrl_pid::PidError>().is_some(), "{e}"),
        }
    }

    #[test]
    fn a_budget_bounds_the_steps_the_search_simulates_and_keeps_its_best_gains() {
        let task = task();
        let start = ParallelGains::from(zn(&task));
        let ts = task.config().control_period;
        let cost: u64 = task
            .set(SetName::Tuning)
            .iter()
            .map(|r| r.steps(ts) as u64)
            .sum();
        let options = TuneOptions {
            max_iterations: 30,
            ..TuneOptions::default()
        };
        let free = tune_within(&task, start, AntiWindup::None, &options, None).unwrap();
        assert_eq!(free.plant_steps, cost * free.search.evaluations);
        let budget = 6 * cost + cost / 2;
        let tight = tune_within(&task, start, AntiWindup::None, &options, Some(budget)).unwrap();
        assert_eq!(tight.plant_steps, 6 * cost, "six whole evaluations fit");
        assert!(tight.search.objective < tight.search.start_objective);
        assert!(tight.search.objective >= free.search.objective);
        let mean = tight.tuning_mse.iter().sum::<f64>() / tight.tuning_mse.len() as f64;
        assert_eq!(
            mean, tight.search.objective,
            "the kept gains were evaluated"
        );
        let err =
            tune_within(&task, start, AntiWindup::None, &options, Some(cost - 1)).unwrap_err();
        assert!(err.to_string().contains("`budget`"), "{err}");
    }

    #[test]
    fn an_empty_tuning_set_is_a_configuration_error() {
        let mut config = TaskConfig::paper();
        config.reference_sets.tuning.count = 0;
        let task = Task::new(config).unwrap();
        let start = ParallelGains::from(zn(&task));
        let err = tune_on_tuning_set(&task, start, AntiWindup::None, &TuneOptions::default())
            .unwrap_err();
        assert!(
            err.to_string().contains("task.reference_sets.tuning.count"),
            "{err}"
        );
    }

    #[test]
    fn the_relay_finds_the_sampled_loops_cycle_and_bad_relays_are_named() {
        let task = task();
        let relay = relay_tune(&task, &RelayTuningConfig::default()).unwrap();
        // The arm's relay cycle lasts four control periods.
        assert!((relay.ultimate.tu - 0.2).abs() < 1e-6, "{relay:?}");
        assert!(relay.ultimate.ku > 100.0 && relay.gains.kp > 0.0);
        let bad = RelayTuningConfig {
            amplitude: -1.0,
            ..RelayTuningConfig::default()
        };
        let err = relay_tune(&task, &bad).unwrap_err();
        assert!(
            matches!(
                err.source_as::<ctrl_pid::TuneError>(),
                Some(ctrl_pid::TuneError::OutOfRange {
                    field: "amplitude",
                    ..
                })
            ),
            "{err:?}"
        );
    }
}
