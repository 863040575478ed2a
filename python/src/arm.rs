//! The tracking task of `cl-bench` stepped one control period at a time (the core of the Gymnasium environment),
//! and evaluations of fixed controllers on the same references through `Task::evaluate`.

use cl_bench::config::{Signal, TaskConfig};
use cl_bench::error::BenchError;
use cl_bench::observe::{ErrorTracker, Errors, reward};
use cl_bench::reference::{Reference, ReferenceConfig};
use cl_bench::task::{Evaluation, Task};
use control_traits::Controller;
use ctrl_pid::{ErrorSignal, Pid, PidConfig, PidGains};
use plant_dcmotor::ArmState;
use pyo3::prelude::*;

use crate::core_api::DetectorArgs;
use crate::errors::{self, ConfigError, SimulationError};

/// Which reference an episode follows.
#[derive(Clone, Copy, Debug)]
pub enum Choice {
    /// The fixed evaluation reference of the reproduction (its Figure 2).
    Figure2,
    /// A reference drawn from the training distribution with this seed, as the training stream of the same seed.
    Seeded(u64),
}

/// The reference of `choice`, long enough for `steps` control periods of the paper's task.
///
/// A seeded reference is `Reference::evaluation` of the training distribution with the seed as `eval_seed`:
/// the same draws, in the same order, as `ReferenceStream::new(training, seed)`.
fn task_config(choice: Choice, steps: usize) -> TaskConfig {
    let mut config = TaskConfig::paper();
    if let Choice::Seeded(seed) = choice {
        let training = config
            .training_reference
            .clone()
            .unwrap_or_else(ReferenceConfig::training);
        let span = steps as f64 * config.control_period;
        config.reference = ReferenceConfig {
            eval_seed: seed,
            eval_segments: (span / training.duration_min).ceil() as usize + 1,
            ..training
        };
    }
    config
}

/// The paper's task on the reference of `choice`.
fn task(choice: Choice, steps: usize) -> PyResult<Task> {
    Task::new(task_config(choice, steps)).map_err(errors::bench)
}

/// The number of control periods of the fixed evaluation reference: the default episode length.
pub fn figure2_steps() -> usize {
    let config = TaskConfig::paper();
    Reference::evaluation(&config.reference).steps(config.control_period)
}

/// The widest range of the detectors reading `signal`.
fn signal_range(config: &TaskConfig, signal: Signal) -> (f64, f64) {
    config
        .detectors
        .iter()
        .filter(|d| d.signal == signal)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| {
            (lo.min(d.min), hi.max(d.max))
        })
}

/// The observation: position, velocity and integral errors, clipped.
type Observation = (f64, f64, f64);

/// One step's result: the observation, the reward, whether the episode ended, the unclipped position error, the angle.
type StepResult = (Observation, f64, bool, f64, f64);

/// The arm's learner problem: detectors `(name, features, min, max)`, action labels, exclusive pairs.
type ProblemArgs = (Vec<DetectorArgs>, Vec<String>, Vec<(String, String)>);

/// The arm tracking task stepped by the caller: one episode of a fixed number of control periods on one reference.
///
/// The observation is the errors the learner sees (position, velocity, integral), each clipped to the widest range
/// of the detectors reading it: beyond that range every detector is in its edge feature.
#[pyclass(module = "cl_control._native")]
pub struct ArmCore {
    task: Task,
    steps: usize,
    low: [f64; 3],
    high: [f64; 3],
    state: ArmState,
    tracker: ErrorTracker,
    errors: Errors,
    k: usize,
    ended: bool,
}

impl ArmCore {
    /// The clipped observation of the current errors.
    fn observation(&self) -> Observation {
        let e = &self.errors;
        let c = |i: usize, x: f64| x.clamp(self.low[i], self.high[i]);
        (c(0, e.position), c(1, e.velocity), c(2, e.integral))
    }

    /// The reference at sample k.
    fn observe(&mut self) {
        let r = self
            .task
            .reference()
            .at(self.k as f64 * self.task.config().control_period);
        self.errors = self.tracker.observe(r, self.state.theta, self.state.omega);
    }
}

#[pymethods]
impl ArmCore {
    /// A task whose episodes last `steps` control periods (default: the evaluation reference's length).
    #[new]
    #[pyo3(signature = (steps = None))]
    fn new(steps: Option<usize>) -> PyResult<Self> {
        let steps = steps.unwrap_or_else(figure2_steps);
        if steps == 0 {
            return Err(ConfigError::new_err(
                "episode steps = 0 is invalid: must be at least 1",
            ));
        }
        let task = task(Choice::Figure2, steps)?;
        let config = task.config().clone();
        let ranges = [
            Signal::PositionError,
            Signal::VelocityError,
            Signal::IntegralError,
        ]
        .map(|s| signal_range(&config, s));
        let tracker = task.tracker();
        Ok(Self {
            task,
            steps,
            low: ranges.map(|r| r.0),
            high: ranges.map(|r| r.1),
            state: ArmState::at_rest(0.0),
            tracker,
            errors: Errors::default(),
            k: 0,
            ended: true,
        })
    }

    /// The observation's lower and upper bounds.
    fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        (self.low, self.high)
    }

    /// The action voltages, V.
    fn voltages(&self) -> Vec<f64> {
        self.task.voltages().to_vec()
    }

    /// The voltage limit, V.
    fn voltage_limit(&self) -> f64 {
        self.task.config().voltage_limit
    }

    /// The control period, s.
    fn period(&self) -> f64 {
        self.task.config().control_period
    }

    /// The number of control periods of an episode.
    fn steps(&self) -> usize {
        self.steps
    }

    /// Starts an episode on the fixed evaluation reference (`seed` None) or on the reference drawn from `seed`.
    #[pyo3(signature = (seed = None))]
    fn reset(&mut self, seed: Option<u64>) -> PyResult<Observation> {
        let choice = seed.map_or(Choice::Figure2, Choice::Seeded);
        self.task = task(choice, self.steps)?;
        self.state = ArmState::at_rest(self.task.reference().at(0.0).theta);
        self.tracker = self.task.tracker();
        self.k = 0;
        self.ended = false;
        self.observe();
        Ok(self.observation())
    }

    /// Holds `volt` (saturated by the arm) for one control period; returns the observation, the reward of
    /// equation (7), whether the episode has reached its length, the unclipped position error and the angle.
    fn step(&mut self, volt: f64) -> PyResult<StepResult> {
        if self.ended {
            return Err(SimulationError::new_err(
                "the episode is over (or not started): call reset() first",
            ));
        }
        if let Err(e) = self.task.advance(&mut self.state, volt) {
            self.ended = true;
            return Err(SimulationError::new_err(format!(
                "the arm diverged at sample {} under {volt} V: {e}",
                self.k
            )));
        }
        self.k += 1;
        self.observe();
        let truncated = self.k >= self.steps;
        self.ended = truncated;
        let e = self.errors;
        Ok((
            self.observation(),
            reward(e.position),
            truncated,
            e.position,
            self.state.theta,
        ))
    }

    /// Holds the voltage of action `action` for one control period; see `step`.
    fn step_action(&mut self, action: usize) -> PyResult<StepResult> {
        let Some(&volt) = self.task.voltages().get(action) else {
            return Err(SimulationError::new_err(format!(
                "action {action} is out of range: the task has {} actions",
                self.task.voltages().len()
            )));
        };
        self.step(volt)
    }
}

/// A controller that replays a list of voltages, then holds 0 V.
struct Replay {
    volts: Vec<f64>,
    k: usize,
}

impl Controller<Errors> for Replay {
    type Action = f64;
    type Error = BenchError;

    fn act(&mut self, _: &Errors) -> Result<f64, BenchError> {
        let v = self.volts.get(self.k).copied().unwrap_or(0.0);
        self.k += 1;
        Ok(v)
    }
}

/// The PID fed the tracking errors (the velocity error as its rate), as in the reproduction's baseline.
struct ErrorsPid(Pid);

impl Controller<Errors> for ErrorsPid {
    type Action = f64;
    type Error = BenchError;

    fn act(&mut self, e: &Errors) -> Result<f64, BenchError> {
        Ok(self.0.act(&ErrorSignal {
            error: e.position,
            rate: Some(e.velocity),
        })?)
    }
}

/// An evaluation cut to its first `steps` periods: (mse, mean reward, max |e|, trace rows).
type Summary = (f64, f64, f64, Vec<(f64, f64, f64, f64, f64)>);

/// The evaluation's figures over samples 1 … `steps` and its trace rows 0 … `steps`.
fn summarize(ev: &Evaluation, steps: usize) -> Summary {
    let rows = &ev.trace[..ev.trace.len().min(steps + 1)];
    let (mut sq, mut abs_sum, mut max_abs) = (0.0, 0.0, 0.0f64);
    for r in &rows[1..] {
        sq += r.error * r.error;
        abs_sum -= reward(r.error);
        max_abs = max_abs.max(r.error.abs());
    }
    let n = (rows.len() - 1).max(1) as f64;
    let trace = rows
        .iter()
        .map(|r| (r.time, r.reference, r.theta, r.error, r.volt))
        .collect();
    (sq / n, -abs_sum / n, max_abs, trace)
}

/// Runs `controller` with `Task::evaluate` on the reference of `seed` (None: the evaluation reference).
fn evaluate_on<C>(seed: Option<u64>, steps: Option<usize>, controller: &mut C) -> PyResult<Summary>
where
    C: Controller<Errors, Action = f64, Error = BenchError>,
{
    let steps = steps.unwrap_or_else(figure2_steps);
    let task = task(seed.map_or(Choice::Figure2, Choice::Seeded), steps)?;
    let ev = task.evaluate(controller).map_err(errors::bench)?;
    Ok(summarize(&ev, steps))
}

/// Replays `volts` on the reference of `seed` (None: the evaluation reference) through the Rust task's own
/// evaluation loop; returns (mse, mean reward, max |e|, trace of (time, reference, theta, error, volt)).
#[pyfunction]
#[pyo3(signature = (volts, seed = None, steps = None))]
pub fn replay(volts: Vec<f64>, seed: Option<u64>, steps: Option<usize>) -> PyResult<Summary> {
    let steps = steps.or(Some(volts.len()));
    evaluate_on(seed, steps, &mut Replay { volts, k: 0 })
}

/// Evaluates the PID of gains (kp, ti, td), output clipped at the voltage limit, on the reference of `seed`
/// (None: the evaluation reference); returns (mse, mean reward, max |e|, trace) as `replay`.
#[pyfunction]
#[pyo3(signature = (kp, ti, td, seed = None, steps = None))]
pub fn evaluate_pid(
    kp: f64,
    ti: f64,
    td: f64,
    seed: Option<u64>,
    steps: Option<usize>,
) -> PyResult<Summary> {
    let bad = |e: ctrl_pid::PidError| ConfigError::new_err(e.to_string());
    let gains = PidGains::new(kp, ti, td).map_err(bad)?;
    let config = TaskConfig::paper();
    let limit = config.voltage_limit;
    let pid_config = PidConfig::new(config.control_period).with_limits(-limit, limit);
    let pid = Pid::new(gains, pid_config).map_err(bad)?;
    evaluate_on(seed, steps, &mut ErrorsPid(pid))
}

/// Ziegler–Nichols on the arm (the reproduction's ultimate-gain experiment and classic PID rule):
/// returns (ku, tu, kp, ti, td).
#[pyfunction]
pub fn tune_pid() -> PyResult<(f64, f64, f64, f64, f64)> {
    use cl_bench::pid_baseline::{PidTuningConfig, tune};
    let task = task(Choice::Figure2, figure2_steps())?;
    let b = tune(&task, &PidTuningConfig::default()).map_err(errors::bench)?;
    Ok((
        b.ultimate.ku,
        b.ultimate.tu,
        b.gains.kp,
        b.gains.ti,
        b.gains.td,
    ))
}

/// The learner's problem of the paper's task (Table 1): detectors `(name, features, min, max)`, action labels
/// and exclusive pairs, as the harness builds it.
#[pyfunction]
pub fn arm_problem() -> ProblemArgs {
    let config = TaskConfig::paper();
    let detectors = config
        .detectors
        .iter()
        .map(|d| (d.name.clone(), d.features, d.min, d.max))
        .collect();
    let actions = config
        .action_voltages()
        .iter()
        .map(|v| format!("{v:+} V"))
        .collect();
    let exclusive = config
        .exclusive
        .iter()
        .map(|[a, b]| (a.clone(), b.clone()))
        .collect();
    (detectors, actions, exclusive)
}

/// The reference angle of the training stream of `seed` (the harness's `ReferenceStream`) at samples 0 … `steps`.
#[pyfunction]
pub fn training_stream(seed: u64, steps: usize) -> Vec<f64> {
    let config = TaskConfig::paper();
    let training = config
        .training_reference
        .clone()
        .unwrap_or_else(ReferenceConfig::training);
    let mut stream = cl_bench::reference::ReferenceStream::new(&training, seed);
    (0..=steps)
        .map(|k| stream.at(k as f64 * config.control_period).theta)
        .collect()
}
