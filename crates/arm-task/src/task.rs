//! The tracking task: the arm of `plant-dcmotor` sampled every 50 ms, the learner's problem (Table 1), and the evaluation of any controller on the fixed reference.
//!
//! One iteration is one control period: at sample k the controller sees the errors at t_k, chooses a voltage,
//! the voltage is held for the period (50 integration steps of 1 ms), and the errors at t_{k+1} give the reward of equation (7).
//! The evaluation MSE is the mean of e_θ(t_k)² over the samples k = 1 … N after each action, N = ⌊duration / T_s⌋.

use cl_core::{Detector, Problem};
use control_traits::Controller;
use plant_dcmotor::{Arm, ArmParams, ArmState, SampledArm, SimError};
use serde::{Deserialize, Serialize};

use crate::config::{Signal, TaskConfig};
use crate::control::{ControlTask, RunError, StepError, run_controller};
use crate::error::{ArmError, BenchError};
use crate::observe::{ErrorTracker, Errors, reward, wrap_angle};
use crate::reference::{RefPoint, Reference, SetName};

/// The arm tracking task as a [`ControlTask`]: the arm sampled at the task's period, observed through the tracking [`Errors`].
pub type ArmTask = ControlTask<SampledArm, Errors>;

/// The tracking task, built once from a validated [`TaskConfig`].
#[derive(Clone, Debug)]
pub struct Task {
    config: TaskConfig,
    control: ArmTask,
    reference: Reference,
    tuning: Vec<Reference>,
    test: Vec<Reference>,
}

/// One controller's run over the evaluation reference.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Mean squared position error over the samples after each action, rad².
    pub mse: f64,
    /// Mean reward −|e_θ| over the same samples, rad.
    pub mean_reward: f64,
    /// Largest |e_θ|, rad.
    pub max_abs_error: f64,
    /// The trace, one row per sample k = 0 … N.
    pub trace: Vec<TraceRow>,
}

/// One sample of an evaluation trace.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TraceRow {
    /// Time t_k, s.
    pub time: f64,
    /// Reference angle θ_r, rad.
    pub reference: f64,
    /// Arm angle θ, rad.
    pub theta: f64,
    /// Position error e_θ, rad.
    pub error: f64,
    /// Voltage applied over [t_k, t_{k+1}), V (0 on the last row).
    pub volt: f64,
}

/// The value of `signal` in `errors`: the detector mapping of the tracking task.
fn signal_value(signal: Signal, errors: &Errors) -> f64 {
    match signal {
        Signal::PositionError => errors.position,
        Signal::VelocityError => errors.velocity,
        Signal::IntegralError => errors.integral,
        Signal::Angle => errors.angle,
        Signal::ReferenceVelocity => errors.reference_velocity,
        Signal::ReferenceAcceleration => errors.reference_acceleration,
    }
}

/// The learner's problem of the configuration: its detectors, exclusive pairs and one action per voltage.
fn problem(config: &TaskConfig, voltages: &[f64]) -> Result<Problem, BenchError> {
    let detectors = config
        .detectors
        .iter()
        .map(|d| Detector::uniform(d.name.clone(), d.features, d.min, d.max))
        .collect::<Result<Vec<_>, _>>()?;
    let index = |name: &str| {
        config
            .detectors
            .iter()
            .position(|d| d.name == name)
            .unwrap_or(usize::MAX)
    };
    let exclusive: Vec<(usize, usize)> = config
        .exclusive
        .iter()
        .map(|[a, b]| (index(a), index(b)))
        .collect();
    let actions = voltages.iter().map(|v| format!("{v:+} V")).collect();
    Ok(Problem::new(detectors, actions, &exclusive)?)
}

/// The arm as a [`ControlTask`] of `config`'s detectors and reward, with one action per input of `inputs`.
fn arm_control(
    config: &TaskConfig,
    plant: SampledArm,
    inputs: Vec<f64>,
) -> Result<ArmTask, BenchError> {
    let problem = problem(config, &inputs)?;
    let signals: Vec<Signal> = config.detectors.iter().map(|d| d.signal).collect();
    let detectors = move |errors: &Errors, out: &mut [f64]| {
        for (o, &s) in out.iter_mut().zip(&signals) {
            *o = signal_value(s, errors);
        }
    };
    Ok(ControlTask::new(
        plant,
        problem,
        inputs,
        detectors,
        |e: &Errors| reward(e.position),
    )?)
}

impl Task {
    /// Builds the task: the arm ([`ArmParams::paper`] with the task's voltage limit), the learner's problem and the evaluation reference.
    ///
    /// # Errors
    /// [`BenchError::Config`] if the configuration is invalid; [`BenchError::Problem`] if `cl-core` rejects the problem;
    /// [`BenchError::Parameters`] or [`BenchError::Plant`] if the arm rejects its parameters or timing.
    pub fn new(config: TaskConfig) -> Result<Self, BenchError> {
        config.validate()?;
        let params = ArmParams {
            voltage_limit: config.voltage_limit,
            ..ArmParams::paper()
        };
        let plant = SampledArm::new(
            Arm::new(params).map_err(ArmError::from)?,
            config.control_period,
            config.integration_step,
        )
        .map_err(ArmError::from)?;
        let control = arm_control(&config, plant, config.action_voltages())?;
        let reference = Reference::evaluation(&config.reference);
        let set = |name| {
            config
                .reference_sets
                .seeds(name)
                .seeds()
                .map(|seed| Reference::evaluation_with_seed(&config.reference, seed))
                .collect()
        };
        let (tuning, test) = (set(SetName::Tuning), set(SetName::Test));
        Ok(Self {
            config,
            control,
            reference,
            tuning,
            test,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &TaskConfig {
        &self.config
    }

    /// The task as a [`ControlTask`]: plant, problem, voltages, detector mapping and reward.
    pub fn control(&self) -> &ArmTask {
        &self.control
    }

    /// The task's plant, detectors and reward with one action per input of `inputs` (V) instead of the voltages:
    /// for a task whose actions are not the voltages themselves (offsets added to a controller's, for example).
    ///
    /// # Errors
    /// [`BenchError::Problem`] if `cl-core` rejects the problem (no inputs, too many).
    pub fn control_with_inputs(&self, inputs: Vec<f64>) -> Result<ArmTask, BenchError> {
        arm_control(&self.config, self.control.plant().clone(), inputs)
    }

    /// The arm.
    pub fn arm(&self) -> &Arm {
        self.control.plant().arm()
    }

    /// The learner's problem (Table 1).
    pub fn problem(&self) -> &Problem {
        self.control.problem()
    }

    /// The action voltages, V.
    pub fn voltages(&self) -> &[f64] {
        self.control.inputs()
    }

    /// The fixed evaluation reference.
    pub fn reference(&self) -> &Reference {
        &self.reference
    }

    /// The references of `set`, in seed order ([`crate::reference::ReferenceSets`]).
    pub fn set(&self, set: SetName) -> &[Reference] {
        match set {
            SetName::Tuning => &self.tuning,
            SetName::Test => &self.test,
        }
    }

    /// The MSE of a fresh controller from `make` on each reference of `set`, in seed order.
    ///
    /// # Errors
    /// As [`Task::evaluate`], or `make`'s error.
    pub fn set_mse<C, F>(&self, set: SetName, mut make: F) -> Result<Vec<f64>, BenchError>
    where
        C: Controller<Errors, Action = f64>,
        BenchError: From<C::Error>,
        F: FnMut() -> Result<C, BenchError>,
    {
        self.set(set)
            .iter()
            .map(|r| Ok(self.evaluate_on(r, &mut make()?)?.mse))
            .collect()
    }

    /// Number of possible situations × actions, computed from the discretization (see [`Problem::situations_total`]).
    pub fn situations_total(&self) -> u64 {
        u64::try_from(self.problem().situations_total()).unwrap_or(u64::MAX)
    }

    /// A fresh error tracker (integral at 0).
    pub fn tracker(&self) -> ErrorTracker {
        ErrorTracker::new(
            self.config.control_period,
            self.config.wrap_position_error,
            &self.config.integral,
        )
    }

    /// The detector values of one observation, in detector order, written into `out` (one value per detector).
    pub fn detector_values(&self, errors: &Errors, out: &mut [f64]) {
        self.control.detector_values(errors, out);
    }

    /// The position error of the arm at `theta` against `reference`, wrapped if the task wraps.
    pub fn position_error(&self, reference: RefPoint, theta: f64) -> f64 {
        let raw = reference.theta - theta;
        if self.config.wrap_position_error {
            wrap_angle(raw)
        } else {
            raw
        }
    }

    /// Advances the arm by one control period under `volt`.
    ///
    /// # Errors
    /// The plant's error (non-finite voltage or state); the state keeps its last finite value.
    pub fn advance(&self, state: &mut ArmState, volt: f64) -> Result<(), SimError> {
        use control_traits::Plant;
        self.control.plant().step(state, volt)
    }

    /// Runs `controller` over the evaluation reference, from the arm at rest on the reference's start with the integral at 0.
    ///
    /// The controller's voltage is held for the next period (saturated by the arm).
    ///
    /// # Errors
    /// [`BenchError::Simulation`] if the arm diverges (naming the sample and the state), or the controller's own error.
    pub fn evaluate<C>(&self, controller: &mut C) -> Result<Evaluation, BenchError>
    where
        C: Controller<Errors, Action = f64>,
        BenchError: From<C::Error>,
    {
        self.evaluate_on(&self.reference, controller)
    }

    /// [`Task::evaluate`] on another reference (one of a [`crate::reference::ReferenceSets`] set).
    ///
    /// # Errors
    /// As [`Task::evaluate`].
    pub fn evaluate_on<C>(
        &self,
        reference: &Reference,
        controller: &mut C,
    ) -> Result<Evaluation, BenchError>
    where
        C: Controller<Errors, Action = f64>,
        BenchError: From<C::Error>,
    {
        self.evaluate_with(reference, &mut Observed(controller))
    }

    /// [`Task::evaluate_on`] for a controller that sees the whole [`Sample`]: the time, the reference, the errors and the arm's state.
    ///
    /// A model-based controller needs the state; the learner and the PID see only the errors.
    ///
    /// # Errors
    /// As [`Task::evaluate`].
    pub fn evaluate_samples_on<C>(
        &self,
        reference: &Reference,
        controller: &mut C,
    ) -> Result<Evaluation, BenchError>
    where
        C: Controller<Sample, Action = f64>,
        BenchError: From<C::Error>,
    {
        self.evaluate_with(reference, &mut Converted(controller))
    }

    /// The evaluation loop of [`Task::evaluate_samples_on`], for a controller whose error is already a [`BenchError`].
    fn evaluate_with<C>(
        &self,
        reference: &Reference,
        controller: &mut C,
    ) -> Result<Evaluation, BenchError>
    where
        C: Controller<Sample, Action = f64, Error = BenchError>,
    {
        let ts = self.config.control_period;
        let steps = reference.steps(ts);
        let mut state = ArmState::at_rest(reference.at(0.0).theta);
        let mut tracker = self.tracker();
        let mut trace = Vec::with_capacity(steps + 1);
        let (mut sq, mut abs_sum, mut max_abs) = (0.0, 0.0, 0.0f64);
        let arm = self.arm();
        let observe = |k: usize, s: &ArmState| {
            let r = reference.at(k as f64 * ts);
            Sample {
                index: k,
                reference: r,
                errors: tracker.observe(r, s.theta, s.omega),
                state: *s,
            }
        };
        let record = |k: usize, sample: &Sample, volt: Option<&f64>| {
            let errors = sample.errors;
            if k > 0 {
                sq += errors.position * errors.position;
                abs_sum -= reward(errors.position);
                max_abs = max_abs.max(errors.position.abs());
            }
            trace.push(TraceRow {
                time: k as f64 * ts,
                reference: sample.reference.theta,
                theta: sample.state.theta,
                error: errors.position,
                volt: volt.map_or(0.0, |&v| arm.saturate(v)),
            });
        };
        let run = run_controller(
            self.control.plant(),
            &mut state,
            steps,
            controller,
            observe,
            record,
        );
        if let Err(RunError { sample, error }) = run {
            return Err(match error {
                StepError::Plant(source) => BenchError::simulation(
                    format!(
                        "evaluation diverged at sample {sample} (t = {:.2} s, theta = {}, omega = {})",
                        sample as f64 * ts,
                        state.theta,
                        state.omega
                    ),
                    source,
                ),
                StepError::Controller(e) => e,
                StepError::Observation(e) => e.into(),
            });
        }
        let n = steps.max(1) as f64;
        Ok(Evaluation {
            mse: sq / n,
            mean_reward: -abs_sum / n,
            max_abs_error: max_abs,
            trace,
        })
    }
}

/// What a controller may see at sample k of an evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// The sample index k (time k · T_s).
    pub index: usize,
    /// The reference at t_k.
    pub reference: RefPoint,
    /// The tracking errors at t_k (what the learner and the PID see).
    pub errors: Errors,
    /// The arm's state at t_k.
    pub state: ArmState,
}

/// A controller of [`Sample`]s with its error converted into a [`BenchError`].
struct Converted<'c, C>(&'c mut C);

impl<C> Controller<Sample> for Converted<'_, C>
where
    C: Controller<Sample, Action = f64>,
    BenchError: From<C::Error>,
{
    type Action = f64;
    type Error = BenchError;

    fn act(&mut self, sample: &Sample) -> Result<f64, BenchError> {
        Ok(self.0.act(sample)?)
    }
}

/// A controller of [`Errors`] seen as a controller of the evaluation's [`Sample`]s.
struct Observed<'c, C>(&'c mut C);

impl<C> Controller<Sample> for Observed<'_, C>
where
    C: Controller<Errors, Action = f64>,
    BenchError: From<C::Error>,
{
    type Action = f64;
    type Error = BenchError;

    fn act(&mut self, sample: &Sample) -> Result<f64, BenchError> {
        Ok(self.0.act(&sample.errors)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A controller that always applies 0 V.
    struct Zero;

    impl Controller<Errors> for Zero {
        type Action = f64;
        type Error = BenchError;
        fn act(&mut self, _: &Errors) -> Result<f64, BenchError> {
            Ok(0.0)
        }
    }

    #[test]
    fn paper_task_has_362_032_situations() {
        let task = Task::new(TaskConfig::paper()).unwrap();
        assert_eq!(task.situations_total(), 362_032);
        assert_eq!(task.problem().num_actions(), 17);
        assert_eq!(task.voltages()[8], 0.0);
    }

    #[test]
    fn situations_total_follows_the_discretization() {
        let mut cfg = TaskConfig::paper();
        cfg.detectors[2].features = 10;
        cfg.actions = 5;
        let task = Task::new(cfg.clone()).unwrap();
        assert_eq!(task.situations_total(), 44 * 10 * 22 * 5);
        cfg.exclusive.clear();
        let task = Task::new(cfg).unwrap();
        assert_eq!(task.situations_total(), 22 * 22 * 10 * 22 * 5);
    }

    #[test]
    fn a_zero_controller_lets_the_arm_fall_and_the_error_is_wrapped() {
        let task = Task::new(TaskConfig::paper()).unwrap();
        let ev = task.evaluate(&mut Zero).unwrap();
        assert_eq!(ev.trace.len(), task.reference().steps(0.05) + 1);
        assert!(ev.max_abs_error <= std::f64::consts::PI + 1e-12);
        assert!(ev.mse > 0.1, "an uncontrolled arm tracks badly: {}", ev.mse);
        assert!(
            ev.trace.last().unwrap().theta < -1.0,
            "gravity pulls the arm down"
        );
    }
}
