//! cl-compare: the comparison of methods on the test references: the Ziegler–Nichols PID, the CL learner, tabular Q-learning,
//! SARSA(λ), any fixed controller (tuned PIDs, a model-based bound) and methods trained outside the harness.
//!
//! Every learner is trained `runs` times on the same training streams (run `k` of every learner has the seeds of
//! run `k` of the master seed) and evaluated on the test references at evenly spaced checkpoints; its final MSE
//! on reference j divided by the ZN PID's MSE on reference j is one ratio. Over the runs × references matrix of
//! ratios `eval-stats` gives the IQM, mean and probability of beating the PID with stratified bootstrap intervals,
//! and the worst run ([`cl_results::held_out::SetReport`]). A fixed controller is one row.
//! Runs execute in parallel with rayon and are collected in order: the results do not depend on the thread count.

mod external;
mod fixed;
mod headline;
mod method;
mod outcome;
mod residual;
mod saved;
mod train;
pub mod tuning;

use std::time::Instant;

use cl_core::LearnerConfig;
use rayon::prelude::*;

use arm_task::config::TaskConfig;
use arm_task::feedforward::Feedforward;
use arm_task::preset::Preset;
use arm_task::reference::SetName;
use arm_task::residual::{FEEDFORWARD_SCREEN_STEPS, ResidualSpec, SCREEN_STEPS, TUNED_STEPS};
use arm_task::task::{Evaluation, Task};
use bench_base::error::BenchError;
use cl_experiment::baseline_agents::{QTuning, SarsaTuning};
use cl_results::held_out::BootstrapRecord;
use cl_results::report::FailedRun;

pub use cl_experiment::agents::iterate;
pub use cl_results::checkpoint_bands::CurvePoint;
pub use cl_results::report::RunScores;
pub use external::{EXTERNAL_FORMAT, ExternalMethod};
pub use fixed::{Fixed, FixedKind, RHC_EXACT, TUNED_PID, TUNED_PID_50K, TUNED_PID_FEEDFORWARD};
pub use method::{
    FixedEvaluation, FixedMethod, LearnerMethod, Learning, Memory, MemoryKind, PlantSteps, ZN_PID,
    ZnPid,
};
pub use outcome::{
    AgainstPid, COMPARE_FORMAT, COMPARE_VERSION, Comparison, Headline, MethodResult, Origin,
};
pub use saved::{
    COMPARE_PARTIAL_FORMAT, COMPARE_PARTIAL_VERSION, COMPARE_RUN_FORMAT, COMPARE_RUN_VERSION,
    Continue, RunId, RunOutcome, RunResultFile, Saving, run_paths,
};
pub use train::{
    LearnerRun, checkpoints, cl_agent, drive, process_cpu_seconds, thread_cpu_seconds, train,
};

/// What to compare, and how.
#[derive(Clone, Debug, PartialEq)]
pub struct CompareSpec {
    /// The task (its test references are the comparison's).
    pub task: TaskConfig,
    /// Training runs per learner.
    pub runs: usize,
    /// The protocol's iteration budget (each learner trains `budget_factor` times it).
    pub iterations: u64,
    /// Checkpoints per run, evenly spaced.
    pub checkpoints: u64,
    /// The master seed of every run's seeds.
    pub seed: u64,
    /// A checkpoint is acceptable when the mean of the test-set ratios to the ZN PID is at most this factor.
    pub acceptable_factor: f64,
    /// Whether this is the reduced comparison of `--quick`.
    pub quick: bool,
    /// The CL learner whose reward and γ the baselines share (their ε is their own).
    pub shared: LearnerConfig,
    /// The learners.
    pub learners: Vec<LearnerMethod>,
    /// The fixed controllers beside the ZN PID.
    pub fixed: Vec<Fixed>,
    /// Name of the method the headline measures the gap to (the model-based bound), if any.
    pub bound: Option<String>,
}

/// Name of the recommended CL learner in the comparison.
pub const CL: &str = "cl";

/// Name of the CL learner correcting the tuned PID ([`ResidualSpec::corrector`]).
pub const CL_PID_CORRECTOR: &str = "cl_pid_corrector";

/// Name of the CL learner correcting the tuned PID with feedforward ([`ResidualSpec::feedforward_corrector`]).
pub const CL_PID_FEEDFORWARD_CORRECTOR: &str = "cl_pid_ff_corrector";

impl CompareSpec {
    /// The comparison of the paper's task: 10 runs of 50 000 iterations (or 3 of 10 000 with `quick`), the CL
    /// learner (recommended, compact, the paper's literal reading, and sample-efficient on its own task), Q-learning at 1, 5 and 20 times the budget and SARSA(λ), each with its chosen parameters.
    pub fn new(quick: bool) -> Self {
        let (runs, iterations, checkpoints) = if quick {
            (3, 10_000, 5)
        } else {
            (10, 50_000, 10)
        };
        let task = TaskConfig::paper();
        let cl = |name: &str, label: &str, preset| {
            LearnerMethod::new(name, label, Learning::preset(preset, &task), 1)
        };
        let q_grid = tuning::grid_steps(&task, |l| matches!(l, Learning::Q(_)));
        let q = |factor: u64| {
            LearnerMethod::new(
                &format!("q_{factor}x"),
                &format!("tabular Q-learning, {factor}× budget"),
                Learning::Q(QTuning::CHOSEN),
                factor,
            )
            .with_choosing_steps(q_grid)
        };
        let cl_budget = |factor: u64| {
            LearnerMethod::new(
                &format!("cl_{factor}x"),
                &format!("CL, recommended, {factor}× budget"),
                Learning::preset(Preset::Recommended, &task),
                factor,
            )
        };
        Self {
            task: task.clone(),
            runs,
            iterations,
            checkpoints,
            seed: 2005,
            acceptable_factor: 2.0,
            quick,
            shared: LearnerConfig::recommended(),
            learners: [
                cl(CL, "CL, recommended", Preset::Recommended),
                cl("cl_compact", "CL, compact", Preset::Compact),
                cl("cl_paper", "CL, the paper's literal reading", Preset::Paper),
                cl(
                    "cl_sample_efficient",
                    "CL, sample-efficient (replay, finer position features)",
                    Preset::SampleEfficient,
                ),
            ]
            .into_iter()
            .chain(correctors())
            .chain([
                cl_budget(5),
                q(1),
                q(5),
                q(20),
                LearnerMethod::new(
                    "sarsa",
                    "SARSA(λ), tile coding",
                    Learning::Sarsa(SarsaTuning::CHOSEN),
                    1,
                )
                .with_choosing_steps(tuning::grid_steps(&task, |l| {
                    matches!(l, Learning::Sarsa(_))
                })),
            ])
            .collect(),
            fixed: Fixed::standard(),
            bound: Some(RHC_EXACT.into()),
        }
    }
}

/// The CL learners correcting the tuned PID, without and with its feedforward, with the plant steps of their choice:
/// the PID's tuning, the feedforward's grid and the screens of docs/experiments.md.
fn correctors() -> [LearnerMethod; 2] {
    let corrector = |name: &str, label: &str, spec| {
        LearnerMethod::new(
            name,
            label,
            Learning::ClResidual(LearnerConfig::recommended(), Box::new(spec)),
            1,
        )
    };
    [
        corrector(
            CL_PID_CORRECTOR,
            "CL correcting the tuned PID (offsets 0, ±0.25 … ±2 V)",
            ResidualSpec::corrector(),
        )
        .correcting(TUNED_PID)
        .with_choosing_steps(TUNED_STEPS + SCREEN_STEPS),
        corrector(
            CL_PID_FEEDFORWARD_CORRECTOR,
            "CL correcting the tuned PID + reference feedforward (offsets 0, ±0.25 … ±2 V)",
            ResidualSpec::feedforward_corrector(),
        )
        .correcting(TUNED_PID_FEEDFORWARD)
        .with_choosing_steps(
            TUNED_STEPS + Feedforward::TUNED_STEPS + SCREEN_STEPS + FEEDFORWARD_SCREEN_STEPS,
        ),
    ]
}

impl CompareSpec {
    /// What names the comparison in its output directory's record (`runs/invocation.json`), which a resumed
    /// comparison must match: the task, the protocol, the fixed methods and each learner with its budget factor and
    /// its learning in Rust's debug form (every number of its configuration, exactly).
    pub fn identity(&self) -> serde_json::Value {
        let learners: Vec<_> = self
            .learners
            .iter()
            .map(|m| {
                serde_json::json!({
                    "name": m.name,
                    "budget_factor": m.budget_factor,
                    "learning": format!("{:?}", m.learning),
                })
            })
            .collect();
        let fixed: Vec<&str> = self.fixed.iter().map(|f| f.name()).collect();
        serde_json::json!({
            "compare": self.quick,
            "task": self.task,
            "runs": self.runs,
            "iterations": self.iterations,
            "checkpoints": self.checkpoints,
            "seed": self.seed,
            "acceptable_factor": self.acceptable_factor,
            "shared": format!("{:?}", self.shared),
            "learners": learners,
            "fixed": fixed,
            "bound": self.bound,
        })
    }

    /// The comparison with the long row too: CL at 20 × the budget (ten runs of a million iterations, some
    /// minutes of CPU; `cl-bench compare --long`).
    pub fn with_long(mut self) -> Self {
        let at = self
            .learners
            .iter()
            .position(|m| m.name == "cl_5x")
            .map_or(self.learners.len(), |i| i + 1);
        self.learners.insert(
            at,
            LearnerMethod::new(
                "cl_20x",
                "CL, recommended, 20× budget",
                Learning::preset(Preset::Recommended, &self.task),
                20,
            ),
        );
        self
    }
}

/// A comparison and the evaluations behind its figure of one reference.
#[derive(Clone, Debug)]
pub struct CompareOutcome {
    /// The comparison.
    pub comparison: Comparison,
    /// Each harness method's evaluation on the first test reference (a learner's best run there), by name.
    pub traces: Vec<(String, Evaluation)>,
}

/// Runs the comparison: the ZN PID, the fixed methods of `spec` and `fixed`, every learner of `spec`, then the
/// external methods.
///
/// # Errors
/// [`BenchError::Controller`] if the ZN PID cannot be tuned; a fixed method's error; [`BenchError::Format`] if an
/// external method's references, PID figures or MSEs are refused, or its name is taken (checked before any
/// learner is trained). A learner's failed run is recorded,
/// not an error.
pub fn compare(
    spec: &CompareSpec,
    fixed: &[&dyn FixedMethod],
    externals: &[ExternalMethod],
) -> Result<CompareOutcome, BenchError> {
    compare_in(spec, fixed, externals, None)
}

/// [`compare`], keeping every learner run in `saving`'s directory ([`Saving`]): a finished run found there is read,
/// not trained again, and a running one continues from its checkpoint, so an interrupted comparison resumed gives
/// the same results as an uninterrupted one (the CPU seconds aside).
///
/// # Errors
/// As [`compare`]; [`BenchError::Stopped`] (the first in run order) when runs stopped at `saving`'s stop, their
/// checkpoints saved; [`BenchError::Format`] naming a run file that is corrupt or of another run.
pub fn compare_in(
    spec: &CompareSpec,
    fixed: &[&dyn FixedMethod],
    externals: &[ExternalMethod],
    saving: Option<&Saving>,
) -> Result<CompareOutcome, BenchError> {
    let started = Instant::now();
    let task = Task::new(spec.task.clone())?;
    // Everything but the PID's figures first, so a bad file is refused at once; those figures after the PID.
    check_externals(spec, &[], externals, None)?;
    for method in &spec.learners {
        train::check_own_task(&task, method)?;
    }
    let zn = ZnPid::tune(&task)?;
    let mut all_fixed: Vec<&dyn FixedMethod> = vec![&zn];
    all_fixed.extend(spec.fixed.iter().map(|f| f as &dyn FixedMethod));
    all_fixed.extend_from_slice(fixed);
    // One method at a time, each parallel over its references inside: the process's CPU time is the method's.
    let fixed_runs = all_fixed
        .iter()
        .map(|m| {
            let clock = train::CpuClock::process();
            let evaluated = m.evaluate(&task, SetName::Test)?;
            Ok((evaluated, clock.seconds()))
        })
        .collect::<Result<Vec<_>, BenchError>>()?;
    let pid_mse: Vec<f64> = fixed_runs[0].0.evaluations.iter().map(|e| e.mse).collect();
    let tuning_pid: Vec<f64> = zn
        .evaluate(&task, SetName::Tuning)?
        .evaluations
        .iter()
        .map(|e| e.mse)
        .collect();
    check_externals(spec, &all_fixed, externals, Some((&pid_mse, &tuning_pid)))?;
    let jobs: Vec<(usize, usize)> = (0..spec.learners.len())
        .flat_map(|m| (0..spec.runs).map(move |k| (m, k)))
        .collect();
    let learner_runs = jobs
        .par_iter()
        .map(|&job| saved::learner_run(spec, &task, job, saving))
        .collect::<Vec<_>>();
    let learner_runs = finished(learner_runs)?;
    let bootstrap = BootstrapRecord::new(spec.seed);
    let b = bootstrap.bootstrap()?;
    let mut assembly = outcome::Assembly::new(spec, pid_mse, tuning_pid, &b);
    for (m, (evaluated, seconds)) in all_fixed.iter().zip(fixed_runs) {
        assembly.fixed(*m, evaluated, seconds)?;
    }
    let mut learner_runs = learner_runs.into_iter();
    for method in &spec.learners {
        let runs: Vec<_> = learner_runs.by_ref().take(spec.runs).collect();
        assembly.learner(method, runs)?;
    }
    for e in externals {
        assembly.external(e)?;
    }
    Ok(assembly.finish(bootstrap, started.elapsed().as_secs_f64()))
}

/// The runs' results in run order, or the first error that is not a stop, or else the first stop.
fn finished(
    runs: Vec<Result<Result<LearnerRun, FailedRun>, BenchError>>,
) -> Result<Vec<Result<LearnerRun, FailedRun>>, BenchError> {
    let mut stopped = None;
    let mut out = Vec::with_capacity(runs.len());
    for run in runs {
        match run {
            Ok(r) => out.push(r),
            Err(e @ BenchError::Stopped { .. }) => {
                stopped.get_or_insert(e);
            }
            Err(e) => return Err(e),
        }
    }
    stopped.map_or(Ok(out), Err)
}

/// Checks every external method against the comparison ([`ExternalMethod::check`]) before anything is trained: its
/// name must be none of the harness's methods (`fixed`, the learners of `spec`, [`CL`]) or of the external methods before it.
fn check_externals(
    spec: &CompareSpec,
    fixed: &[&dyn FixedMethod],
    externals: &[ExternalMethod],
    pid: Option<(&[f64], &[f64])>,
) -> Result<(), BenchError> {
    let sets = &spec.task.reference_sets;
    let test: Vec<u64> = sets.seeds(SetName::Test).seeds().collect();
    let tuning: Vec<u64> = sets.seeds(SetName::Tuning).seeds().collect();
    let mut taken: Vec<&str> = fixed.iter().map(|m| m.name()).collect();
    taken.push(ZN_PID);
    taken.extend(spec.fixed.iter().map(|m| m.name()));
    taken.extend(spec.learners.iter().map(|m| m.name.as_str()));
    taken.push(CL);
    for e in externals {
        e.check(
            (&test, pid.map(|p| p.0)),
            (&tuning, pid.map(|p| p.1)),
            &taken,
        )?;
        taken.push(&e.method);
    }
    Ok(())
}

/// `comparison` (the JSON of a [`Comparison`]) with its timing fields (`wall_seconds`, every `cpu_seconds`) set
/// to 0, for comparing two comparisons.
pub fn comparison_without_timing(mut comparison: serde_json::Value) -> serde_json::Value {
    if let Some(w) = comparison.get_mut("wall_seconds") {
        *w = 0.into();
    }
    if let Some(methods) = comparison.get_mut("methods").and_then(|m| m.as_array_mut()) {
        for m in methods {
            if let Some(c) = m.get_mut("cpu_seconds") {
                *c = 0.into();
            }
        }
    }
    comparison
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_comparison_trains_each_baseline_with_its_chosen_parameters_at_every_budget() {
        for quick in [false, true] {
            let spec = CompareSpec::new(quick);
            let q: Vec<_> = spec
                .learners
                .iter()
                .filter(|m| matches!(m.learning, Learning::Q(_)))
                .map(|m| (m.budget_factor, &m.learning))
                .collect();
            let chosen = Learning::Q(QTuning::CHOSEN);
            assert_eq!(q, [(1, &chosen), (5, &chosen), (20, &chosen)]);
            let sarsa = spec.learners.iter().find(|m| m.name == "sarsa").unwrap();
            assert_eq!(sarsa.learning, Learning::Sarsa(SarsaTuning::CHOSEN));
        }
    }

    #[test]
    fn the_long_row_follows_cl_at_5x_and_the_correctors_count_their_choice() {
        let spec = CompareSpec::new(false);
        assert!(spec.learners.iter().all(|m| m.name != "cl_20x"));
        let long = spec.clone().with_long();
        let names: Vec<&str> = long.learners.iter().map(|m| m.name.as_str()).collect();
        let at = names.iter().position(|n| *n == "cl_5x").unwrap();
        assert_eq!(names[at + 1], "cl_20x");
        assert_eq!(long.learners.len(), spec.learners.len() + 1);
        let steps = |name| {
            spec.learners
                .iter()
                .find(|m| m.name == name)
                .unwrap()
                .choosing_steps
                .unwrap()
        };
        assert!(steps(CL_PID_FEEDFORWARD_CORRECTOR) > steps(CL_PID_CORRECTOR));
        assert!(steps(CL_PID_CORRECTOR) > TUNED_STEPS);
        for m in &spec.learners {
            assert_eq!(m.learning.is_cl(), m.name.starts_with("cl"), "{}", m.name);
        }
    }
}
