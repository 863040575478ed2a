//! The tracking task of `arm-task` stepped one control period at a time (the core of the Gymnasium environment),
//! and evaluations of fixed controllers on the same references through `Task::evaluate`.

use arm_task::config::{Signal, TaskConfig};
use arm_task::error::BenchError;
use arm_task::observe::{ErrorTracker, Errors, reward};
use arm_task::reference::{Reference, ReferenceConfig, SetName};
use arm_task::task::{Evaluation, Task};
use control_traits::Controller;
use ctrl_pid::{ErrorSignal, Pid, PidConfig, PidGains};
use plant_dcmotor::ArmState;
use pyo3::prelude::*;

use crate::args;
use crate::core_api::DetectorArgs;
use crate::errors::{self, ConfigError, SimulationError};

/// Which reference an episode follows.
#[derive(Clone, Copy, Debug)]
pub enum Choice {
    /// The fixed evaluation reference of the reproduction (its Figure 2).
    Figure2,
    /// A reference drawn from the training distribution with this seed, as the training stream of the same seed.
    Seeded(u64),
    /// The reference of this index in a held-out set of the task (`task.reference_sets`), as the report evaluates it.
    Held(SetName, usize),
}

impl Choice {
    /// The choice named by the native form of a reference (None: the fixed evaluation reference; a seed;
    /// `("tuning" | "test", index)`), every integer bounded before use.
    pub fn from_arg(arg: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let Some(arg) = arg.filter(|a| !a.is_none()) else {
            return Ok(Self::Figure2);
        };
        if let Ok((name, index)) = arg.extract::<(String, Bound<'_, PyAny>)>() {
            let set = match name.as_str() {
                "tuning" => SetName::Tuning,
                "test" => SetName::Test,
                _ => {
                    return Err(ConfigError::new_err(format!(
                        "reference set {name:?} is invalid: must be \"tuning\" or \"test\""
                    )));
                }
            };
            let j = args::int_in(&index, "reference index", 0, u64::from(u32::MAX))?;
            return Ok(Self::Held(set, j as usize));
        }
        Ok(Self::Seeded(args::seed(arg, "reference seed")?))
    }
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

/// An episode's task, reference and length.
pub struct Episode {
    /// The paper's task (its evaluation reference drawn as `choice` asks for a seeded one).
    pub task: Task,
    /// The reference followed.
    pub reference: Reference,
    /// The episode's length, control periods.
    pub steps: usize,
}

/// The episode on the reference of `choice`, `steps` control periods long (default: a held-out reference's own
/// length, otherwise the evaluation reference's).
pub fn episode(choice: Choice, steps: Option<usize>) -> PyResult<Episode> {
    let Choice::Held(set, j) = choice else {
        let steps = steps.unwrap_or_else(figure2_steps);
        let task = task(choice, steps)?;
        let reference = task.reference().clone();
        return Ok(Episode {
            task,
            reference,
            steps,
        });
    };
    let task = task(choice, 1)?;
    let references = task.set(set);
    let Some(reference) = references.get(j).cloned() else {
        return Err(ConfigError::new_err(format!(
            "reference index = {j} is out of range for the {} set: must be in 0..={} ({} references)",
            set.as_str(),
            references.len().saturating_sub(1),
            references.len()
        )));
    };
    let steps = steps.unwrap_or_else(|| reference.steps(task.config().control_period));
    Ok(Episode {
        task,
        reference,
        steps,
    })
}

/// The number of control periods of the fixed evaluation reference: the default episode length.
pub fn figure2_steps() -> usize {
    let config = TaskConfig::paper();
    Reference::evaluation(&config.reference).steps(config.control_period)
}

/// The widest range of the detectors reading `signal`.
pub(crate) fn signal_range(config: &TaskConfig, signal: Signal) -> (f64, f64) {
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
    reference: Reference,
    requested: Option<usize>,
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
            .reference
            .at(self.k as f64 * self.task.config().control_period);
        self.errors = self.tracker.observe(r, self.state.theta, self.state.omega);
    }
}

#[pymethods]
impl ArmCore {
    /// A task whose episodes last `steps` control periods (default: the reference's length, see `episode`).
    #[new]
    #[pyo3(signature = (steps = None))]
    fn new(steps: Option<Bound<'_, PyAny>>) -> PyResult<Self> {
        let steps = args::steps(steps.as_ref(), "steps")?;
        let Episode {
            task,
            reference,
            steps: length,
        } = episode(Choice::Figure2, steps)?;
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
            reference,
            requested: steps,
            steps: length,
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

    /// The number of control periods of the current (or last) episode.
    fn steps(&self) -> usize {
        self.steps
    }

    /// Starts an episode on the fixed evaluation reference (`reference` None), on the reference drawn from a seed,
    /// or on the reference `(set, index)` of a held-out set.
    #[pyo3(signature = (reference = None))]
    fn reset(&mut self, reference: Option<Bound<'_, PyAny>>) -> PyResult<Observation> {
        let ep = episode(Choice::from_arg(reference.as_ref())?, self.requested)?;
        self.task = ep.task;
        self.reference = ep.reference;
        self.steps = ep.steps;
        self.state = ArmState::at_rest(self.reference.at(0.0).theta);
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
    fn step_action(&mut self, action: &Bound<'_, PyAny>) -> PyResult<StepResult> {
        let count = self.task.voltages().len();
        let action = args::int_in(action, "action", 0, count as u64 - 1).map_err(|e| {
            if e.is_instance_of::<ConfigError>(action.py()) {
                SimulationError::new_err(format!(
                    "{} (the task has {count} actions)",
                    e.value(action.py())
                ))
            } else {
                e
            }
        })?;
        self.step(self.task.voltages()[action as usize])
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
        self.0
            .act(&ErrorSignal {
                error: e.position,
                rate: Some(e.velocity),
            })
            .map_err(|e| arm_task::error::ArmError::from(e).into())
    }
}

/// An evaluation cut to its first `steps` periods: (mse, mean reward, max |e|, trace rows).
pub type Summary = (f64, f64, f64, Vec<(f64, f64, f64, f64, f64)>);

/// The evaluation's figures over samples 1 … `steps` and its trace rows 0 … `steps`.
pub fn summarize(ev: &Evaluation, steps: usize) -> Summary {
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

/// Runs `controller` with `Task::evaluate_on` (the report's evaluation loop) on the reference named by `reference`.
fn evaluate_on<C>(
    reference: Option<&Bound<'_, PyAny>>,
    steps: Option<usize>,
    controller: &mut C,
) -> PyResult<Summary>
where
    C: Controller<Errors, Action = f64, Error = BenchError>,
{
    let ep = episode(Choice::from_arg(reference)?, steps)?;
    let ev = ep
        .task
        .evaluate_on(&ep.reference, controller)
        .map_err(errors::bench)?;
    Ok(summarize(&ev, ep.steps))
}

/// Replays `volts` on the reference named by `reference` (None: the evaluation reference; a seed; or
/// `(set, index)`) through the Rust task's own evaluation loop; returns (mse, mean reward, max |e|, trace of
/// (time, reference, theta, error, volt)).
#[pyfunction]
#[pyo3(signature = (volts, reference = None, steps = None))]
pub fn replay(
    volts: Vec<f64>,
    reference: Option<Bound<'_, PyAny>>,
    steps: Option<Bound<'_, PyAny>>,
) -> PyResult<Summary> {
    let steps = match args::steps(steps.as_ref(), "steps")? {
        Some(s) => s,
        None if volts.len() as u64 > args::MAX_STEPS => {
            return Err(ConfigError::new_err(format!(
                "volts holds {} voltages: at most {} can be replayed",
                volts.len(),
                args::MAX_STEPS
            )));
        }
        None => volts.len().max(1),
    };
    evaluate_on(reference.as_ref(), Some(steps), &mut Replay { volts, k: 0 })
}

/// Evaluates the PID of gains (kp, ti, td), output clipped at the voltage limit, on the reference named by
/// `reference` (as `replay`); returns (mse, mean reward, max |e|, trace) as `replay`.
#[pyfunction]
#[pyo3(signature = (kp, ti, td, reference = None, steps = None))]
pub fn evaluate_pid(
    kp: f64,
    ti: f64,
    td: f64,
    reference: Option<Bound<'_, PyAny>>,
    steps: Option<Bound<'_, PyAny>>,
) -> PyResult<Summary> {
    let steps = args::steps(steps.as_ref(), "steps")?;
    let bad = |e: ctrl_pid::PidError| ConfigError::new_err(e.to_string());
    let gains = PidGains::new(kp, ti, td).map_err(bad)?;
    let config = TaskConfig::paper();
    let limit = config.voltage_limit;
    let pid_config = PidConfig::new(config.control_period).with_limits(-limit, limit);
    let pid = Pid::new(gains, pid_config).map_err(bad)?;
    evaluate_on(reference.as_ref(), steps, &mut ErrorsPid(pid))
}

/// Ziegler–Nichols on the arm (the reproduction's ultimate-gain experiment and classic PID rule):
/// returns (ku, tu, kp, ti, td).
#[pyfunction]
pub fn tune_pid() -> PyResult<(f64, f64, f64, f64, f64)> {
    use arm_task::pid_baseline::{PidTuningConfig, tune};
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

/// The reference angle of the training stream of `seed` (the harness's `ReferenceStream`) at samples 0 … `steps`
/// (`steps` in 1 ..= `MAX_STEPS`).
#[pyfunction]
pub fn training_stream(seed: Bound<'_, PyAny>, steps: Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let seed = args::seed(&seed, "seed")?;
    let steps = args::int_in(&steps, "steps", 1, args::MAX_STEPS)? as usize;
    let config = TaskConfig::paper();
    let training = config
        .training_reference
        .clone()
        .unwrap_or_else(ReferenceConfig::training);
    let mut stream = arm_task::reference::ReferenceStream::new(&training, seed);
    Ok((0..=steps)
        .map(|k| stream.at(k as f64 * config.control_period).theta)
        .collect())
}

/// The held-out reference sets of the paper's task: `{"tuning": (first seed, count), "test": (first seed, count)}`.
#[pyfunction]
pub fn reference_sets() -> std::collections::BTreeMap<&'static str, (u64, usize)> {
    let sets = TaskConfig::paper().reference_sets;
    [SetName::Tuning, SetName::Test]
        .into_iter()
        .map(|set| {
            let q = sets.seeds(set);
            (set.as_str(), (q.first, q.count))
        })
        .collect()
}
