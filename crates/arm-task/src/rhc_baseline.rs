//! The model-based bound: a receding-horizon controller that knows the arm exactly and searches the task's actions.
//!
//! The controller's model is a copy of the task's own [`SampledArm`], made once when the controller is built
//! (equations 5 and 6, stiction, saturation, the same RK4 steps), so its predictions are the plant's, bit for bit; a search clones only states.
//! `ctrl-rhc`'s branch and bound finds the sequence of [`RhcConfig::stages`] actions, each held [`RhcConfig::hold`] periods,
//! that minimises the sum of the squared (wrapped) position errors e_θ² at every period of the horizon, and applies its first action.
//! The stage cost is e_θ², not the learner's reward |e_θ|, because the comparison's figure is the MSE: the bound minimises what is scored.
//!
//! The variants differ only in the reference the cost is measured against ([`Preview`]):
//! - [`Preview::Held`]: the reference stays at its current angle over the horizon (it uses only the present, as the learner does);
//! - [`Preview::Extrapolated`]: the reference moves on at its current velocity (also only the present: the learner sees ω_r through ė_θ);
//! - [`Preview::Exact`]: the true future reference θ_r(t_{k+j}), an upper bound that no controller of the present errors can reach.

use control_traits::Controller;
use ctrl_rhc::{Horizon, RecedingHorizon};
use plant_dcmotor::SampledArm;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{ArmError, BenchError};
use crate::reference::{RefPoint, Reference, SetName};
use crate::task::{Evaluation, Sample, Task};

/// Which reference the receding-horizon controller plans against.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preview {
    /// The reference held at its current angle over the horizon.
    Held,
    /// The reference extrapolated from its current angle at its current velocity, θ_r(t_k) + ω_r(t_k) · j T_s
    /// (the present errors and state give both, so this too uses only what the learner sees).
    Extrapolated,
    /// The true future reference.
    Exact,
}

/// The horizon and the preview of the receding-horizon controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RhcConfig {
    /// Decisions per planned sequence.
    pub stages: usize,
    /// Control periods each decision is held.
    pub hold: usize,
    /// The reference planned against.
    pub preview: Preview,
}

impl RhcConfig {
    /// The comparison's horizon for `preview`, each chosen on the tuning references as the least mean MSE among the horizons
    /// whose evaluation stays within 5 s per reference (`docs/baselines.md`), all with single-period stages:
    /// 1 stage for [`Preview::Held`], 3 for [`Preview::Extrapolated`], 5 (0.25 s) for [`Preview::Exact`].
    pub fn recommended(preview: Preview) -> Self {
        let stages = match preview {
            Preview::Held => 1,
            Preview::Extrapolated => 3,
            Preview::Exact => 5,
        };
        Self {
            stages,
            hold: 1,
            preview,
        }
    }
}

/// The receding-horizon controller on one reference, as a controller of the evaluation's [`Sample`]s.
pub struct RhcController<'a> {
    task: &'a Task,
    reference: &'a Reference,
    search: RecedingHorizon<SampledArm>,
    preview: Preview,
    targets: Vec<RefPoint>,
    simulated_periods: u64,
}

impl<'a> RhcController<'a> {
    /// The controller of `config` for `reference` (the reference it previews under [`Preview::Exact`]).
    ///
    /// # Errors
    /// [`BenchError::Controller`] naming `horizon.stages` or `horizon.hold` if they are 0 or the search would be too large.
    pub fn new(
        task: &'a Task,
        config: &RhcConfig,
        reference: &'a Reference,
    ) -> Result<Self, BenchError> {
        let horizon = Horizon {
            stages: config.stages,
            hold: config.hold,
        };
        let model = task.control().plant().clone();
        let search = RecedingHorizon::new(model, task.voltages().to_vec(), horizon)
            .map_err(ArmError::from)?;
        Ok(Self {
            task,
            reference,
            search,
            preview: config.preview,
            targets: Vec::with_capacity(horizon.periods()),
            simulated_periods: 0,
        })
    }

    /// Control periods simulated on the model so far.
    pub fn simulated_periods(&self) -> u64 {
        self.simulated_periods
    }
}

impl Controller<Sample> for RhcController<'_> {
    type Action = f64;
    type Error = BenchError;

    /// The first action of the best sequence from the sample's state.
    fn act(&mut self, sample: &Sample) -> Result<f64, BenchError> {
        let ts = self.task.config().control_period;
        let periods = self.search.horizon().periods();
        self.targets.clear();
        self.targets
            .extend((1..=periods).map(|j| match self.preview {
                Preview::Held => sample.reference,
                Preview::Extrapolated => RefPoint {
                    theta: sample.reference.theta + sample.reference.omega * j as f64 * ts,
                    omega: sample.reference.omega,
                },
                Preview::Exact => self.reference.at((sample.index + j) as f64 * ts),
            }));
        let (task, targets) = (self.task, &self.targets);
        let plan = self
            .search
            .plan(&sample.state, |j, s| {
                let e = task.position_error(targets[j - 1], s.theta);
                e * e
            })
            .map_err(ArmError::from)?;
        self.simulated_periods += plan.simulated_periods;
        Ok(self.search.actions()[plan.action])
    }
}

/// One evaluation of the receding-horizon controller on a reference, with its search effort.
#[derive(Clone, Debug, PartialEq)]
pub struct RhcEvaluation {
    /// The evaluation (MSE, trace), as for any controller.
    pub evaluation: Evaluation,
    /// Control periods simulated on the model over the whole reference.
    pub simulated_periods: u64,
}

/// Runs the controller of `config` over `reference`.
///
/// # Errors
/// As [`RhcController::new`]; [`BenchError::Controller`] if no sequence can be simulated; [`BenchError::Simulation`] if the arm diverges.
pub fn evaluate_on(
    task: &Task,
    config: &RhcConfig,
    reference: &Reference,
) -> Result<RhcEvaluation, BenchError> {
    let mut controller = RhcController::new(task, config, reference)?;
    let evaluation = task.evaluate_samples_on(reference, &mut controller)?;
    Ok(RhcEvaluation {
        evaluation,
        simulated_periods: controller.simulated_periods(),
    })
}

/// The MSE of the controller of `config` on each reference of `set`, in seed order (references in parallel; the result does not depend on the thread count).
///
/// # Errors
/// As [`evaluate_on`].
pub fn set_mse(task: &Task, config: &RhcConfig, set: SetName) -> Result<Vec<f64>, BenchError> {
    task.set(set)
        .par_iter()
        .map(|r| Ok(evaluate_on(task, config, r)?.evaluation.mse))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::TaskConfig;
    use crate::pid_baseline;
    use crate::reference::Segment;

    fn task() -> Task {
        Task::new(TaskConfig::paper()).unwrap()
    }

    /// The first `n` segments of the first tuning reference: a short reference for fast tests.
    fn short(task: &Task, n: usize) -> Reference {
        Reference::from_segments(task.set(SetName::Tuning)[0].segments()[..n].to_vec())
    }

    #[test]
    fn the_exact_preview_beats_the_zn_pid_and_the_held_one_on_a_moving_reference() {
        let task = task();
        let reference = short(&task, 3);
        let gains = pid_baseline::tune(&task, &Default::default())
            .unwrap()
            .gains;
        let mut pid = crate::tuned_pid::PidSetup::new(gains, ctrl_pid::AntiWindup::None)
            .controller(&task)
            .unwrap();
        let pid_mse = task.evaluate_on(&reference, &mut pid).unwrap().mse;
        let mse = |preview| {
            evaluate_on(&task, &RhcConfig::recommended(preview), &reference)
                .unwrap()
                .evaluation
                .mse
        };
        let (held, exact) = (mse(Preview::Held), mse(Preview::Exact));
        assert!(exact < 0.1 * pid_mse, "exact {exact} vs PID {pid_mse}");
        assert!(exact < held, "exact {exact} vs held {held}");
    }

    #[test]
    fn on_a_constant_reference_every_preview_plans_alike() {
        let task = task();
        let still = Reference::from_segments(vec![Segment {
            start_time: 0.0,
            duration: 3.0,
            from: 0.4,
            to: 0.4,
            steepness: 23.0,
        }]);
        let run = |preview| {
            let config = RhcConfig {
                stages: 2,
                hold: 2,
                preview,
            };
            evaluate_on(&task, &config, &still).unwrap()
        };
        let held = run(Preview::Held);
        assert_eq!(held, run(Preview::Extrapolated));
        assert_eq!(held, run(Preview::Exact));
        assert!(held.simulated_periods > 0);
    }

    #[test]
    fn set_figures_do_not_depend_on_the_thread_count() {
        let mut config = TaskConfig::paper();
        config.reference.eval_segments = 2;
        let task = Task::new(config).unwrap();
        let rhc = RhcConfig::recommended(Preview::Extrapolated);
        let in_pool = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| set_mse(&task, &rhc, SetName::Tuning).unwrap())
        };
        let one = in_pool(1);
        assert_eq!(one.len(), task.set(SetName::Tuning).len());
        assert_eq!(one, in_pool(2));
    }

    #[test]
    fn a_bad_horizon_is_a_typed_error_naming_the_field() {
        let task = task();
        let reference = short(&task, 1);
        let config = RhcConfig {
            stages: 0,
            hold: 1,
            preview: Preview::Held,
        };
        let err = evaluate_on(&task, &config, &reference).unwrap_err();
        assert!(
            matches!(
                err.source_as::<ctrl_rhc::RhcError>(),
                Some(ctrl_rhc::RhcError::OutOfRange {
                    field: "horizon.stages",
                    ..
                })
            ),
            "{err:?}"
        );
    }
}
