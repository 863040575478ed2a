//! task-armload: the paper's arm with a variable load, a task of the benchmark suite, as a [`LearningTask`](learning_task::LearningTask).
//!
//! The paper motivates CL with manipulators whose loads are heavy and variable; this is that task on the paper's
//! own arm (`plant-dcmotor`, equations 5 and 6). The payload is the point mass `m` at the end of the link, so its
//! mass sets both the gravity torque `m l g cos θ` and the inertia `n² J_R + m l²`: the arm tracks the arm task's
//! sigma-shaped references (`arm_task::reference`) while its payload's mass is drawn per episode and steps once in
//! every episode and every evaluation ([`plant::LoadSchedule`], plant [`plant::VariableLoadArm`]).
//!
//! - **Loads**: uniform over [[`LOAD_MIN`], [`LOAD_MAX`]] = [2, 30] kg, a fifth to three times the paper's 10 kg
//!   ([`NOMINAL_LOAD`]). At 30 kg holding the link horizontal takes 28 V of the 48 V, leaving 20 V to accelerate;
//!   at 51 kg the motor's stall torque through the gearbox (250 N·m) could not hold it at all.
//! - **Training**: episodes of [`EPISODE_PERIODS`] periods (20 s) on the arm task's endless training stream, each
//!   with a mass before and after a step at a period drawn in its middle half, all from the run's seed; an episode
//!   is cut by [`learning_task::End::TimeLimit`] and the next starts at rest on the stream's reference.
//! - **Cases**: each tuning and test case is one of the arm task's tuning or test references with a schedule drawn
//!   from the set's own seed (so the test loads are held out like the test references); the fixed case is the
//!   paper's Figure 2 reference stepping from the nominal load to [`LOAD_MAX`] at its middle.
//! - **Learner's view**: the arm task's detectors (Table 1: the position error, its rate, its integral) and
//!   17 voltages; the reward of equation 7. The load is not a detector: the PIDs do not measure it either, and the
//!   integral of the error carries the gravity bias a load adds, for CL's categories as for a PID's integral term.
//! - **Score**: the mean squared position error of an evaluation ([`LoadEvaluation::mse`]), lower is better.
//!
//! The fixed controllers ([`controllers::Fixed`]): the Ziegler–Nichols PID at the nominal load, the PID tuned at
//! the nominal load ([`BASELINE`], score 0 of the suite), the PID tuned over the load range on the tuning cases,
//! and the receding-horizon bound with the exact model and load schedule ([`REFERENCE`], score 1).
//! See `docs/arm-load.md`.

pub mod controllers;
mod episode;
pub mod plant;

use std::sync::OnceLock;

use arm_task::config::TaskConfig;
use arm_task::observe::Errors;
use arm_task::reference::{RefPoint, Reference};
use arm_task::task::Task;
/// The harness's one error type (re-exported: the crate's one path to it).
pub use bench_base::BenchError;
use bench_base::rng::BenchRng;
use plant_dcmotor::ArmParams;
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};

pub use controllers::{BASELINE, Fixed, LoadController, REFERENCE, Tuned};
pub use episode::{LoadEpisode, SavedLoadEpisode};
pub use plant::{LoadSchedule, LoadStepError, LoadedState, VariableLoadArm};

use learning_task::{Case, SetName};

/// The lightest payload, kg.
pub const LOAD_MIN: f64 = 2.0;
/// The heaviest payload, kg.
pub const LOAD_MAX: f64 = 30.0;
/// The paper's payload, kg ([`ArmParams::paper`]).
pub const NOMINAL_LOAD: f64 = 10.0;
/// Periods per training episode (20 s at 50 ms).
pub const EPISODE_PERIODS: u64 = 400;
/// The learners that apply: CL on the task's detectors, and tabular Q over the position error and its rate
/// (a complete table of 22 × 22 cells × 17 actions fits).
pub const LEARNERS: [&str; 2] = ["cl", "tabular-q"];
/// The seeds of the tuning and test load schedules (the references are the arm task's sets).
const LOAD_SEEDS: [u64; 2] = [501, 601];
/// Added to a run's seed for the generator of its training loads (the references use the seed itself).
const LOADS_SALT: u64 = 0x4c4f_4144;

/// One evaluation case: a reference and the load's schedule over it.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadCase {
    /// The reference.
    pub reference: Reference,
    /// The payload's schedule.
    pub load: LoadSchedule,
}

/// What a controller sees at sample k of an evaluation: the tracking errors (all the PIDs and the learners use),
/// the reference and the arm's state with its load (what the model-based bound plans from).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoadObservation {
    /// The sample index k.
    pub index: usize,
    /// The reference at t_k.
    pub reference: RefPoint,
    /// The tracking errors at t_k.
    pub errors: Errors,
    /// The arm and its load at t_k.
    pub state: LoadedState,
}

/// One evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LoadEvaluation {
    /// Mean squared position error over the samples after each action, rad²: the score.
    pub mse: f64,
    /// Largest |e_θ|, rad.
    pub max_abs_error: f64,
}

/// What names the task in a saved run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoadIdentity {
    /// The arm task's configuration (references, detectors, voltages, sampling).
    pub arm: TaskConfig,
    /// The arm's parameters apart from the load.
    pub base: ArmParams,
    /// The load range, kg.
    pub range: [f64; 2],
    /// Periods per training episode.
    pub episode_periods: u64,
}

/// The arm with a variable load.
#[derive(Clone, Debug)]
pub struct ArmLoadTask {
    arm: Task,
    plant: VariableLoadArm,
    range: [f64; 2],
    fixed: LoadCase,
    tuning: Vec<LoadCase>,
    test: Vec<LoadCase>,
    tuned: OnceLock<Tuned>,
}

impl ArmLoadTask {
    /// The task on the paper's arm task ([`TaskConfig::paper`]) over [[`LOAD_MIN`], [`LOAD_MAX`]].
    ///
    /// # Errors
    /// As [`ArmLoadTask::new`] (none for these settings).
    pub fn standard() -> Result<Self, BenchError> {
        Self::new(TaskConfig::paper(), [LOAD_MIN, LOAD_MAX])
    }

    /// The quick variant for CI: references of 6 segments, 2 tuning and 3 test cases.
    ///
    /// # Errors
    /// As [`ArmLoadTask::new`] (none).
    pub fn quick() -> Result<Self, BenchError> {
        let mut config = TaskConfig::paper();
        config.reference.eval_segments = 6;
        config.reference_sets.tuning.count = 2;
        config.reference_sets.test.count = 3;
        Self::new(config, [LOAD_MIN, LOAD_MAX])
    }

    /// The task on the arm task of `config` with loads uniform over `range` (kg).
    ///
    /// # Errors
    /// [`BenchError::Config`] naming `range` unless `0 < range[0] ≤ range[1]`, both finite; the arm task's errors.
    pub fn new(config: TaskConfig, range: [f64; 2]) -> Result<Self, BenchError> {
        let [lo, hi] = range;
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
            return Err(BenchError::config(
                "range",
                format!("{lo}..{hi} kg"),
                "finite masses with 0 < min <= max",
            ));
        }
        let arm = Task::new(config)?;
        let cfg = arm.config();
        let base = *arm.arm().params();
        let plant = VariableLoadArm::new(base, cfg.control_period, cfg.integration_step)
            .map_err(|e| BenchError::config("plant", "paper arm", e.to_string()))?;
        let ts = cfg.control_period;
        let cases = |set: SetName, seed: u64| {
            let mut rng = BenchRng::seed_from_u64(seed);
            arm.set(set)
                .iter()
                .map(|r| LoadCase {
                    load: draw_schedule(&mut rng, range, r.steps(ts) as u64),
                    reference: r.clone(),
                })
                .collect::<Vec<_>>()
        };
        let fixed = LoadCase {
            reference: arm.reference().clone(),
            load: LoadSchedule {
                before: NOMINAL_LOAD.clamp(lo, hi),
                after: hi,
                at: arm.reference().steps(ts) as u64 / 2,
            },
        };
        let (tuning, test) = (
            cases(SetName::Tuning, LOAD_SEEDS[0]),
            cases(SetName::Test, LOAD_SEEDS[1]),
        );
        Ok(Self {
            arm,
            plant,
            range,
            fixed,
            tuning,
            test,
            tuned: OnceLock::new(),
        })
    }

    /// The arm task at the nominal load: the detectors, voltages, references and error tracking.
    pub fn arm_task(&self) -> &Task {
        &self.arm
    }

    /// The plant.
    pub fn plant(&self) -> &VariableLoadArm {
        &self.plant
    }

    /// The load range, kg.
    pub fn range(&self) -> [f64; 2] {
        self.range
    }

    /// The case `case`.
    pub fn case(&self, case: Case) -> &LoadCase {
        match case {
            Case::Fixed => &self.fixed,
            Case::Held(SetName::Tuning, i) => &self.tuning[i],
            Case::Held(SetName::Test, i) => &self.test[i],
        }
    }

    /// The held cases of `set`.
    pub fn set(&self, set: SetName) -> &[LoadCase] {
        match set {
            SetName::Tuning => &self.tuning,
            SetName::Test => &self.test,
        }
    }

    /// The mean squared error of the controllers `make` builds for each case of `set`, in order.
    ///
    /// # Errors
    /// `make`'s or the evaluation's.
    pub fn set_mse<C, F>(&self, set: SetName, mut make: F) -> Result<Vec<f64>, BenchError>
    where
        C: control_traits::Controller<LoadObservation, Action = f64>,
        BenchError: From<C::Error>,
        F: FnMut(Case) -> Result<C, BenchError>,
    {
        (0..self.set(set).len())
            .map(|i| {
                let case = Case::Held(set, i);
                Ok(self.evaluate_case(case, &mut make(case)?)?.mse)
            })
            .collect()
    }
}

/// A schedule over `periods` periods: two masses uniform over `range`, the step uniform over the middle half.
fn draw_schedule(rng: &mut BenchRng, [lo, hi]: [f64; 2], periods: u64) -> LoadSchedule {
    let mut mass = || {
        if hi > lo {
            rng.random_range(lo..hi)
        } else {
            lo
        }
    };
    let (before, after) = (mass(), mass());
    let at = rng.random_range(periods / 4..=(3 * periods / 4).max(periods / 4));
    LoadSchedule { before, after, at }
}
