//! The methods of the comparison: learners trained by the harness, fixed controllers, and what each keeps in memory.

use arm_task::config::TaskConfig;
use cl_core::LearnerConfig;
use ctrl_pid::AntiWindup;
use serde::{Deserialize, Serialize};

use arm_task::pid_baseline::{self, PidBaseline, PidTuningConfig};
use arm_task::preset::Preset;
use arm_task::reference::SetName;
use arm_task::residual::ResidualSpec;
use arm_task::task::{Evaluation, Task};
use arm_task::tuned_pid::PidSetup;
use bench_base::error::BenchError;
use cl_experiment::baseline_agents::{QTuning, SarsaTuning};
pub use cl_results::memory::{Memory, MemoryKind};

/// The plant steps (control periods of the arm, the unit of a learner's iteration) a method consumed.
///
/// Evaluations that only score a method (the test references, the checkpoints) are not counted: they are the
/// comparison's measurement, not the method's experience.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PlantSteps {
    /// Steps of one run: a learner's training iterations; 0 for a fixed controller.
    pub per_run: u64,
    /// Steps spent choosing the method's parameters (a grid of training runs and their tuning-set evaluations, a
    /// gain search's objective, the ultimate-gain or relay experiment); `None` where the choice is not counted.
    pub choosing: Option<u64>,
}

/// A fixed controller's evaluations and the plant steps its tuning took.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FixedEvaluation {
    /// Its evaluation on each reference of the set, in seed order.
    pub evaluations: Vec<Evaluation>,
    /// The plant steps of its tuning ([`PlantSteps::choosing`]).
    pub choosing_steps: Option<u64>,
}

/// How a learner of the comparison learns.
#[derive(Clone, Debug, PartialEq)]
pub enum Learning {
    /// The CL learner with this configuration.
    Cl(LearnerConfig),
    /// The CL learner with this configuration on its own task: other detectors over the same arm, actions,
    /// reward and references (the references are checked to be the comparison's).
    ClOnTask(LearnerConfig, Box<TaskConfig>),
    /// The CL learner with this configuration correcting a PID: its actions are offsets added to the PID's voltage
    /// on the task of the spec (its references are checked to be the comparison's).
    ClResidual(LearnerConfig, Box<ResidualSpec>),
    /// Tabular Q-learning over the complete situations with these hyper-parameters.
    Q(QTuning),
    /// SARSA(λ) over tile-coded errors with these hyper-parameters.
    Sarsa(SarsaTuning),
}

impl Learning {
    /// Whether the learner is CL's (on any task).
    pub fn is_cl(&self) -> bool {
        match self {
            Self::Cl(_) | Self::ClOnTask(..) | Self::ClResidual(..) => true,
            Self::Q(_) | Self::Sarsa(_) => false,
        }
    }

    /// The CL learner of `preset`: on `task` if that is the preset's task, else on the preset's own task.
    pub fn preset(preset: Preset, task: &TaskConfig) -> Self {
        if preset.task() == *task {
            Self::Cl(preset.learner())
        } else {
            Self::ClOnTask(preset.learner(), Box::new(preset.task()))
        }
    }
}

/// A learner of the comparison: its name, its legend, how it learns and its budget.
#[derive(Clone, Debug, PartialEq)]
pub struct LearnerMethod {
    /// Short name (a file-name part).
    pub name: String,
    /// Legend of tables and figures.
    pub label: String,
    /// How it learns.
    pub learning: Learning,
    /// Its iteration budget as a multiple of the protocol's.
    pub budget_factor: u64,
    /// The plant steps spent choosing its parameters ([`PlantSteps::choosing`]).
    pub choosing_steps: Option<u64>,
    /// The fixed controller's row that this learner corrects (a corrector's own base), if any: the headline sets
    /// the learned part against it.
    pub corrects: Option<String>,
}

impl LearnerMethod {
    /// A learner with the protocol's budget times `budget_factor`.
    pub fn new(name: &str, label: &str, learning: Learning, budget_factor: u64) -> Self {
        Self {
            name: name.into(),
            label: label.into(),
            learning,
            budget_factor,
            choosing_steps: None,
            corrects: None,
        }
    }

    /// The learner as a corrector of the fixed controller named `controller` ([`LearnerMethod::corrects`]).
    pub fn correcting(mut self, controller: &str) -> Self {
        self.corrects = Some(controller.into());
        self
    }

    /// The learner with `steps` plant steps spent choosing its parameters.
    pub fn with_choosing_steps(mut self, steps: u64) -> Self {
        self.choosing_steps = Some(steps);
        self
    }
}

/// A controller that needs no training runs (any tuning it needs is done on the tuning references only):
/// evaluated once on every reference. The tuned PIDs and the receding-horizon bound slot in here.
pub trait FixedMethod: Send + Sync {
    /// Short name (a file-name part).
    fn name(&self) -> &str;
    /// Legend of tables and figures.
    fn label(&self) -> String;
    /// What it keeps to act.
    fn memory(&self) -> Memory;
    /// Its tuning (on the tuning references only) and its evaluation on each reference of `set`, in seed order.
    ///
    /// # Errors
    /// The controller's or the simulation's error.
    fn evaluate(&self, task: &Task, set: SetName) -> Result<FixedEvaluation, BenchError>;
}

/// The Ziegler–Nichols PID of the paper, tuned on the arm by the ultimate-gain experiment: the baseline of every ratio.
#[derive(Clone, Debug)]
pub struct ZnPid {
    pid: PidBaseline,
}

impl ZnPid {
    /// Runs the ultimate-gain experiment on `task`'s arm ([`pid_baseline::tune`]).
    ///
    /// # Errors
    /// As [`pid_baseline::tune`].
    pub fn tune(task: &Task) -> Result<Self, BenchError> {
        Ok(Self {
            pid: pid_baseline::tune(task, &PidTuningConfig::default())?,
        })
    }

    /// The tuned PID.
    pub fn baseline(&self) -> &PidBaseline {
        &self.pid
    }
}

/// Name of the Ziegler–Nichols PID in the comparison.
pub const ZN_PID: &str = "zn_pid";

impl FixedMethod for ZnPid {
    fn name(&self) -> &str {
        ZN_PID
    }

    fn label(&self) -> String {
        "PID, Ziegler–Nichols (the paper's baseline)".into()
    }

    fn memory(&self) -> Memory {
        Memory {
            kind: MemoryKind::Parameters,
            count: 3,
            bytes: 3 * 8,
        }
    }

    /// A fresh PID of the ZN gains, without anti-windup, on each reference: the baseline's PID bit for bit. Its
    /// tuning is the ultimate-gain experiment of [`ZnPid::tune`].
    fn evaluate(&self, task: &Task, set: SetName) -> Result<FixedEvaluation, BenchError> {
        let setup = PidSetup::new(self.pid.gains, AntiWindup::None);
        let evaluations = task
            .set(set)
            .iter()
            .map(|r| task.evaluate_on(r, &mut setup.controller(task)?))
            .collect::<Result<_, _>>()?;
        Ok(FixedEvaluation {
            evaluations,
            choosing_steps: Some(self.pid.plant_steps(task)),
        })
    }
}
