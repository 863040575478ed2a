//! The fixed controllers of the comparison: the PID tuned on the tuning references (with and without
//! anti-windup), the relay-tuned PID, and the receding-horizon controller on the exact model (three previews).
//! Every tuning they do looks at the tuning references only ([`arm_task::tuned_pid`], [`arm_task::rhc_baseline`]).

use ctrl_pid::{AntiWindup, ParallelGains, TuneOptions};
use rayon::prelude::*;

use arm_task::feedforward::{Feedforward, PidFeedforward};
use arm_task::pid_baseline::{self, PidTuningConfig};
use arm_task::reference::SetName;
use arm_task::residual::{TUNED_GAINS, TUNED_STEPS};
use arm_task::rhc_baseline::{self, Preview, RhcConfig};
use arm_task::task::{Evaluation, Task};
use arm_task::tuned_pid::{PidSetup, RelayTuningConfig, relay_tune, tune_within};
use bench_base::error::BenchError;

use super::method::{FixedEvaluation, FixedMethod, Memory, MemoryKind};

/// Which fixed controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FixedKind {
    /// The PID whose gains minimise the mean MSE on the tuning references (Nelder–Mead from the ZN gains).
    TunedPid(AntiWindup),
    /// As `TunedPid`, the search's objective stopped at this many plant steps.
    TunedPidWithin(AntiWindup, u64),
    /// The tuned PID (its recorded gains) with a feedforward of the reference's velocity and acceleration, the
    /// feedforward gains chosen by a grid on the tuning references ([`Feedforward::TUNED`]).
    TunedPidFeedforward,
    /// The PID tuned by the classic Ziegler–Nichols rule on the relay experiment's ultimate point.
    RelayPid,
    /// The receding-horizon controller on the exact arm model, with this preview of the reference.
    Rhc(Preview),
}

/// A fixed controller of the comparison, with its name and legend.
#[derive(Clone, Debug, PartialEq)]
pub struct Fixed {
    /// Short name.
    pub name: String,
    /// Legend.
    pub label: String,
    /// Which controller.
    pub kind: FixedKind,
}

/// Name of the PID tuned on the tuning set without a budget: the reference of the CL-against-PID headline.
pub const TUNED_PID: &str = "tuned_pid";

/// Name of the PID tuned on the tuning set within 50 000 plant steps (the learners' budget).
pub const TUNED_PID_50K: &str = "tuned_pid_50k";

/// Name of the tuned PID with a feedforward of the reference's motion.
pub const TUNED_PID_FEEDFORWARD: &str = "tuned_pid_feedforward";

/// Name of the receding-horizon controller that previews the true reference: the headline's bound.
pub const RHC_EXACT: &str = "rhc_exact";

impl Fixed {
    /// The fixed controllers of the comparison, in table order.
    pub fn standard() -> Vec<Self> {
        let f = |name: &str, label: &str, kind| Self {
            name: name.into(),
            label: label.into(),
            kind,
        };
        vec![
            f(
                "relay_pid",
                "PID, relay experiment + ZN rule",
                FixedKind::RelayPid,
            ),
            f(
                TUNED_PID,
                "PID tuned on the tuning set (Nelder–Mead)",
                FixedKind::TunedPid(AntiWindup::None),
            ),
            f(
                TUNED_PID_50K,
                "PID tuned on the tuning set, 50 000 plant steps (Nelder–Mead)",
                FixedKind::TunedPidWithin(AntiWindup::None, 50_000),
            ),
            f(
                TUNED_PID_FEEDFORWARD,
                "PID tuned on the tuning set + reference feedforward (grid)",
                FixedKind::TunedPidFeedforward,
            ),
            f(
                "tuned_pid_aw",
                "PID tuned on the tuning set, anti-windup",
                FixedKind::TunedPid(AntiWindup::ConditionalIntegration),
            ),
            f(
                "rhc_held",
                "receding horizon, exact model, reference held",
                FixedKind::Rhc(Preview::Held),
            ),
            f(
                "rhc_extrapolated",
                "receding horizon, exact model, reference extrapolated",
                FixedKind::Rhc(Preview::Extrapolated),
            ),
            f(
                RHC_EXACT,
                "receding horizon, exact model, true future reference (bound)",
                FixedKind::Rhc(Preview::Exact),
            ),
        ]
    }
}

/// Each reference of `set` evaluated with a fresh PID of `setup` (in parallel, collected in order).
fn pid_evaluations(
    task: &Task,
    setup: &PidSetup,
    set: SetName,
) -> Result<Vec<Evaluation>, BenchError> {
    task.set(set)
        .par_iter()
        .map(|r| task.evaluate_on(r, &mut setup.controller(task)?))
        .collect()
}

impl FixedMethod for Fixed {
    fn name(&self) -> &str {
        &self.name
    }

    fn label(&self) -> String {
        self.label.clone()
    }

    fn memory(&self) -> Memory {
        match self.kind {
            FixedKind::TunedPid(_) | FixedKind::TunedPidWithin(..) | FixedKind::RelayPid => {
                Memory {
                    kind: MemoryKind::Parameters,
                    count: 3,
                    bytes: 3 * 8,
                }
            }
            FixedKind::TunedPidFeedforward => Memory {
                kind: MemoryKind::Parameters,
                count: 5,
                bytes: 5 * 8,
            },
            FixedKind::Rhc(_) => Memory {
                kind: MemoryKind::Model,
                count: 0,
                bytes: 0,
            },
        }
    }

    /// The tuning (on the tuning references) and the evaluation on `set`, so that the CPU time counts both.
    fn evaluate(&self, task: &Task, set: SetName) -> Result<FixedEvaluation, BenchError> {
        let (setup, choosing_steps) = match self.kind {
            FixedKind::TunedPid(anti_windup) => tuned(task, anti_windup, None)?,
            FixedKind::TunedPidWithin(anti_windup, budget) => {
                tuned(task, anti_windup, Some(budget))?
            }
            FixedKind::TunedPidFeedforward => {
                let c = PidFeedforward {
                    pid: PidSetup {
                        gains: TUNED_GAINS,
                        anti_windup: AntiWindup::None,
                    },
                    feedforward: Feedforward::TUNED,
                };
                let evaluations = task
                    .set(set)
                    .par_iter()
                    .map(|r| task.evaluate_on(r, &mut c.controller(task)?))
                    .collect::<Result<_, BenchError>>()?;
                return Ok(FixedEvaluation {
                    evaluations,
                    choosing_steps: Some(TUNED_STEPS + Feedforward::TUNED_STEPS),
                });
            }
            FixedKind::RelayPid => {
                let config = RelayTuningConfig::default();
                let relay = relay_tune(task, &config)?;
                let steps = (config.duration / task.config().control_period).round() as u64;
                (PidSetup::new(relay.gains, AntiWindup::None), Some(steps))
            }
            FixedKind::Rhc(preview) => {
                let config = RhcConfig::recommended(preview);
                let evaluations = task
                    .set(set)
                    .par_iter()
                    .map(|r| Ok(rhc_baseline::evaluate_on(task, &config, r)?.evaluation))
                    .collect::<Result<_, BenchError>>()?;
                // The horizon was chosen by the experiments of docs/experiments.md: not counted here.
                return Ok(FixedEvaluation {
                    evaluations,
                    choosing_steps: None,
                });
            }
        };
        Ok(FixedEvaluation {
            evaluations: pid_evaluations(task, &setup, set)?,
            choosing_steps,
        })
    }
}

/// The PID tuned on the tuning set from the ZN gains (within `budget` plant steps of the objective), and the plant
/// steps of its tuning: the ultimate-gain experiment's and the objective's.
fn tuned(
    task: &Task,
    anti_windup: AntiWindup,
    budget: Option<u64>,
) -> Result<(PidSetup, Option<u64>), BenchError> {
    let zn = pid_baseline::tune(task, &PidTuningConfig::default())?;
    let start = ParallelGains::from(zn.gains);
    let tuned = tune_within(task, start, anti_windup, &TuneOptions::default(), budget)?;
    Ok((tuned.pid, Some(zn.plant_steps(task) + tuned.plant_steps)))
}
