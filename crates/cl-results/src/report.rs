//! The report of a protocol run: its types (the schema of `report.json`, documented in `docs/report-schema.md`) and how they are summarized from the runs.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use cl_core::{Counters, LearnerConfig};

use crate::checkpoint_bands::CurvePoint;
use crate::held_out::{BootstrapRecord, HeldOutRun, SetReport};
use crate::memory::Memory;
use crate::stats::Spread;
use arm_task::config::TaskConfig;
use arm_task::reference::SetName;
use bench_base::rng::RunSeeds;

/// Identifies the report format.
pub const REPORT_FORMAT: &str = "cl-bench/report";
/// Version of the report format; bumped on any incompatible change of the schema.
pub const REPORT_VERSION: u32 = 4;

/// The paper's published figures, printed beside ours.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PaperFigures {
    /// MSE of the Ziegler–Nichols PID on the reference, rad² (section 4).
    pub pid_mse: f64,
    /// Mean MSE of CL over the 10 runs, rad².
    pub cl_mse_mean: f64,
    /// MSE of the best CL run, rad² (Figure 2).
    pub cl_mse_best: f64,
    /// Mean number of rules (Table 2, printed total).
    pub rules_total: f64,
    /// Mean number of rules by detector combination (Table 2; order-1 as printed).
    pub rules_by_detectors: BTreeMap<String, f64>,
    /// Total number of possible situations ("about 362E3").
    pub situations_total: f64,
    /// Iterations after which control is acceptable (Figure 3: about 15 000).
    pub acceptable_iteration: u64,
}

impl PaperFigures {
    /// Table 2's rows as printed, in the paper's order, keyed with this harness's detector names (order 1 summed).
    pub const TABLE_2: [(&'static str, f64); 8] = [
        ("order 1", 1469.0),
        ("e_theta0+e_theta_dot", 2085.0),
        ("e_theta+e_theta_dot", 388.0),
        ("e_theta0+e_theta_int", 269.0),
        ("e_theta+e_theta_int", 444.0),
        ("e_theta_dot+e_theta_int", 58.0),
        ("e_theta0+e_theta_dot+e_theta_int", 2485.0),
        ("e_theta+e_theta_dot+e_theta_int", 232.0),
    ];

    /// The figures of Agostini & Celaya (2005), keyed with this harness's detector names.
    pub fn agostini_celaya_2005() -> Self {
        Self {
            pid_mse: 3.226e-3,
            cl_mse_mean: 2.704e-3,
            cl_mse_best: 1.488e-3,
            rules_total: 7457.0,
            rules_by_detectors: Self::TABLE_2
                .iter()
                .map(|(k, v)| ((*k).to_string(), *v))
                .collect(),
            situations_total: 362e3,
            acceptable_iteration: 15_000,
        }
    }
}

pub use arm_task::pid_baseline::{PidReport, PidTuningRecord};

/// One evaluation of a learner during training.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Training iterations done when the evaluation ran.
    pub iteration: u64,
    /// The task's score (the arm: the MSE, rad²) of the greedy policy on the fixed case.
    pub mse: f64,
    /// The agent's size at that point (`cl_experiment::protocol::ProtocolAgent::size`; CL: its rules).
    pub rules_total: usize,
}

/// What the report keeps of the CL learner at the end of a run: its rule census and its counters (the
/// `cl_experiment::protocol::ProtocolAgent::Census` of the CL agent).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ClCensus {
    /// Number of rules at the end.
    pub rules_total: usize,
    /// Number of rules by detector combination (names joined with `+`) at the end.
    pub rules_by_detectors: BTreeMap<String, usize>,
    /// Number of rules by order at the end (`"1"`, `"2"`, ...).
    pub rules_by_order: BTreeMap<String, usize>,
    /// The learner's counters at the end (generations, eliminations, ...).
    pub counters: Counters,
}

/// One run's scores on the held-out sets and what the agent keeps at its end: the one run record of the
/// reproduction's runs ([`RunSummary::scores`]), the comparison's runs (`cl_compare::LearnerRun`) and the grid's
/// cells (`cl_sweep::grid::CellFile`). `M` is what the agent reports of itself at the end: the comparison and the grid
/// keep its [`Memory`]; the reproduction its census (`cl_experiment::protocol::ProtocolAgent::Census`: CL's
/// [`ClCensus`], a baseline's [`Memory`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunScores<M = Memory> {
    /// The task's score of each test reference, in seed order, at each checkpoint that scores the test set
    /// (checkpoint-major: `curve[c][j]` is reference j at checkpoint c); the last row is the end of the run. The
    /// comparison and the grid score the test set at every checkpoint, the reproduction at the end only (its
    /// curve is on the task's fixed case, [`RunSummary::checkpoints`]). The arm's score is the MSE, rad².
    pub curve: Vec<Vec<f64>>,
    /// The task's score of each tuning reference at the end, in seed order.
    pub tuning: Vec<f64>,
    /// What the agent keeps at the end.
    pub memory: M,
}

impl<M> RunScores<M> {
    /// Its final score on each test reference (the last row of the curve; empty without one).
    pub fn test(&self) -> &[f64] {
        self.curve.last().map_or(&[], Vec::as_slice)
    }

    /// Its final scores on `set`.
    pub fn set(&self, set: SetName) -> &[f64] {
        match set {
            SetName::Test => self.test(),
            SetName::Tuning => &self.tuning,
        }
    }
}

/// The result of one training run, as kept in the report: its curve on the task's fixed case, its scores on the
/// held-out sets with the agent's census `C` (CL's: [`ClCensus`]), and its reward curve.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSummary<C = ClCensus> {
    /// Index of the run (0-based).
    pub run: usize,
    /// The run's seed, derived from the master seed.
    pub seed: u64,
    /// The seeds of the run's reference stream and learner generator.
    pub seeds: RunSeeds,
    /// The task's score (the arm: the MSE, rad²) of the greedy policy on the fixed case after the last iteration.
    pub mse: f64,
    /// Evaluations on the fixed case during training, the last one at the final iteration.
    pub checkpoints: Vec<Checkpoint>,
    /// The final policy's scores on the test and tuning sets, and the agent's census at the end.
    pub scores: RunScores<C>,
    /// Mean reward per iteration in consecutive windows of training (Figure 3).
    pub reward_curve: Vec<f64>,
    /// Time the run took, s (a timing field: ignored by `--check`).
    pub wall_seconds: f64,
}

/// A run that stopped with an error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FailedRun {
    /// Index of the run (0-based).
    pub run: usize,
    /// The run's seed.
    pub seed: u64,
    /// The error, naming the iteration and the state.
    pub error: String,
}

/// The spread across runs at one checkpoint.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CheckpointSummary {
    /// Training iterations.
    pub iteration: u64,
    /// Evaluation MSE across runs, rad².
    pub mse: Spread,
    /// Mean number of rules across runs.
    pub rules_mean: f64,
}

/// Everything about one learner configuration's runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LearnerReport {
    /// Name of the configuration (`cl`, `cl_paper`).
    pub name: String,
    /// The learner configuration, as given to `cl-core`.
    pub learner: LearnerConfig,
    /// The finished runs, in run order.
    pub runs: Vec<RunSummary>,
    /// The runs that stopped with an error.
    pub failed: Vec<FailedRun>,
    /// Mean final MSE over the runs, rad².
    pub mse_mean: f64,
    /// Median final MSE, rad².
    pub mse_median: f64,
    /// Lowest final MSE, rad².
    pub mse_best: f64,
    /// Highest final MSE, rad².
    pub mse_worst: f64,
    /// Sample standard deviation of the final MSE, rad².
    pub mse_std: f64,
    /// Mean of the evaluation MSE over the last three checkpoints and all runs, rad² (steadier than the final one).
    pub mse_last3_mean: f64,
    /// `mse_mean` / PID MSE.
    pub ratio_mean: f64,
    /// `mse_median` / PID MSE.
    pub ratio_median: f64,
    /// `mse_best` / PID MSE.
    pub ratio_best: f64,
    /// `mse_worst` / PID MSE.
    pub ratio_worst: f64,
    /// `mse_last3_mean` / PID MSE.
    pub ratio_last3: f64,
    /// Mean number of rules at the end.
    pub rules_mean: f64,
    /// Mean number of rules by detector combination at the end (Table 2).
    pub rules_by_detectors: BTreeMap<String, f64>,
    /// Mean number of rules by order at the end.
    pub rules_by_order: BTreeMap<String, f64>,
    /// The checkpoint curve: evaluation MSE across runs at each checkpoint.
    pub checkpoints: Vec<CheckpointSummary>,
    /// The checkpoint curve over every master seed's runs: IQM and mean of the ratio to the PID with their intervals.
    #[serde(default)]
    pub checkpoint_bands: Vec<CurvePoint>,
    /// The first checkpoint from which on the mean evaluation MSE stays at or below `acceptable_factor` × the PID's (`None` if never).
    pub acceptable_iteration: Option<u64>,
    /// Mean reward per window of training across runs (Figure 3).
    pub reward_curve: Vec<Spread>,
    /// Index of the best run (lowest final MSE), if any finished.
    pub best_run: Option<usize>,
    /// The figures on the held-out sets (the test set, then the tuning set), over every master seed.
    pub sets: Vec<SetReport>,
}

impl LearnerReport {
    /// Summarizes `runs` (sorted by run index) against the PID's MSE.
    pub fn summarize(
        name: &str,
        learner: LearnerConfig,
        mut runs: Vec<RunSummary>,
        mut failed: Vec<FailedRun>,
        pid_mse: f64,
        acceptable_factor: f64,
    ) -> Self {
        runs.sort_by_key(|r| r.run);
        failed.sort_by_key(|r| r.run);
        let finals: Vec<f64> = runs.iter().map(|r| r.mse).collect();
        let nan = f64::NAN;
        let s = Spread::of(&finals).unwrap_or(Spread {
            mean: nan,
            median: nan,
            min: nan,
            max: nan,
            std: nan,
        });
        let last3: Vec<f64> = runs
            .iter()
            .flat_map(|r| r.checkpoints.iter().rev().take(3).map(|c| c.mse))
            .collect();
        let last3_mean = Spread::of(&last3).map_or(nan, |s| s.mean);
        let n = runs.len().max(1) as f64;
        let by_det = mean_rules_by(&runs, |r| &r.scores.memory.rules_by_detectors);
        let by_order = mean_rules_by(&runs, |r| &r.scores.memory.rules_by_order);
        let rules_mean = runs
            .iter()
            .map(|r| r.scores.memory.rules_total as f64)
            .sum::<f64>()
            / n;
        let checkpoints = checkpoint_summaries(&runs);
        let acceptable_iteration = acceptable_iteration(&checkpoints, acceptable_factor * pid_mse);
        let reward_curve = reward_curve_spread(&runs);
        let best_run = runs
            .iter()
            .min_by(|a, b| a.mse.total_cmp(&b.mse))
            .map(|r| r.run);
        Self {
            name: name.to_string(),
            learner,
            runs,
            failed,
            mse_mean: s.mean,
            mse_median: s.median,
            mse_best: s.min,
            mse_worst: s.max,
            mse_std: s.std,
            mse_last3_mean: last3_mean,
            ratio_mean: s.mean / pid_mse,
            ratio_median: s.median / pid_mse,
            ratio_best: s.min / pid_mse,
            ratio_worst: s.max / pid_mse,
            ratio_last3: last3_mean / pid_mse,
            rules_mean,
            rules_by_detectors: by_det,
            rules_by_order: by_order,
            checkpoints,
            checkpoint_bands: Vec::new(),
            acceptable_iteration,
            reward_curve,
            best_run,
            sets: Vec::new(),
        }
    }
}

/// The mean over `runs` of a count of rules by key (detector combination or order); `runs.len()` is at least 1 in the divisor.
fn mean_rules_by(
    runs: &[RunSummary],
    counts: impl Fn(&RunSummary) -> &BTreeMap<String, usize>,
) -> BTreeMap<String, f64> {
    let n = runs.len().max(1) as f64;
    let mut mean: BTreeMap<String, f64> = BTreeMap::new();
    for r in runs {
        for (k, v) in counts(r) {
            *mean.entry(k.clone()).or_default() += *v as f64 / n;
        }
    }
    mean
}

/// The checkpoints summarized by position (the runs share one schedule), as far as every run has them.
fn checkpoint_summaries(runs: &[RunSummary]) -> Vec<CheckpointSummary> {
    let n_ck = runs.iter().map(|r| r.checkpoints.len()).min().unwrap_or(0);
    (0..n_ck)
        .filter_map(|i| {
            let mses: Vec<f64> = runs.iter().map(|r| r.checkpoints[i].mse).collect();
            let rules: Vec<f64> = runs
                .iter()
                .map(|r| r.checkpoints[i].rules_total as f64)
                .collect();
            Some(CheckpointSummary {
                iteration: runs[0].checkpoints[i].iteration,
                mse: Spread::of(&mses)?,
                rules_mean: Spread::of(&rules)?.mean,
            })
        })
        .collect()
}

/// The spread of the runs' reward curves, point by point, as far as every run has points.
fn reward_curve_spread(runs: &[RunSummary]) -> Vec<Spread> {
    let n_w = runs.iter().map(|r| r.reward_curve.len()).min().unwrap_or(0);
    (0..n_w)
        .filter_map(|i| Spread::of(&runs.iter().map(|r| r.reward_curve[i]).collect::<Vec<_>>()))
        .collect()
}

/// The first checkpoint from which on the mean MSE stays at or below `threshold`.
pub fn acceptable_iteration(checkpoints: &[CheckpointSummary], threshold: f64) -> Option<u64> {
    let mut first = None;
    for c in checkpoints {
        if c.mse.mean <= threshold {
            first.get_or_insert(c.iteration);
        } else {
            first = None;
        }
    }
    first
}

/// The protocol that produced a report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProtocolSummary {
    /// Whether this is the reduced `--quick` protocol.
    pub quick: bool,
    /// Training runs per configuration.
    pub runs: usize,
    /// Iterations (control periods) per run.
    pub iterations: u64,
    /// Iterations between evaluations.
    pub checkpoint_every: u64,
    /// Iterations per window of the reward curve.
    pub reward_window: u64,
    /// A checkpoint is "acceptable" when its mean MSE is at most this factor times the PID's.
    pub acceptable_factor: f64,
    /// Control periods of the evaluation reference.
    pub eval_steps: usize,
    /// Duration of the evaluation reference, s.
    pub eval_duration: f64,
}

/// The report of `cl-bench reproduce` (`report.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Always [`REPORT_FORMAT`].
    pub format: String,
    /// [`REPORT_VERSION`].
    pub version: u32,
    /// The master seed from which every run seed is derived (of the Figure 2 figures: the first of `master_seeds`).
    pub seed: u64,
    /// Every master seed whose runs the held-out figures pool (`seed`, `seed + 1`, …).
    pub master_seeds: Vec<u64>,
    /// How the intervals were computed.
    pub bootstrap: BootstrapRecord,
    /// The random generator used for every draw.
    pub generator: String,
    /// Wall-clock time of the whole reproduction, s (a timing field: ignored by `--check`).
    pub wall_seconds: f64,
    /// The protocol.
    pub protocol: ProtocolSummary,
    /// The task configuration (reference, integral detector, detectors, actions).
    pub task: TaskConfig,
    /// Number of possible situations × actions, computed from the discretization.
    pub situations_total: u64,
    /// The paper's figures.
    pub paper: PaperFigures,
    /// The PID baseline.
    pub pid: PidReport,
    /// The learner configurations, each with its name, configuration and results
    /// (the reproduction's: `cl`, the recommended configuration, then `cl_paper`, the literal reading).
    pub learners: Vec<LearnerReport>,
}

impl Report {
    /// The learner report named `name` (its figures from the Figure 2 reference, its `sets` from the held-out sets).
    pub fn learner(&self, name: &str) -> Option<&LearnerReport> {
        self.learners.iter().find(|l| l.name == name)
    }
}

impl HeldOutRun for RunSummary {
    fn index(&self) -> usize {
        self.run
    }

    fn held_out_mse(&self, set: SetName) -> &[f64] {
        self.scores.set(set)
    }
}

/// Names of the report fields that hold wall-clock timings; the golden comparison ignores them.
pub const TIMING_FIELDS: &[&str] = &["wall_seconds"];

/// A copy of `value` with every timing field removed (for byte-for-byte comparisons).
pub fn without_timing(value: &serde_json::Value) -> serde_json::Value {
    match value {
        serde_json::Value::Object(m) => serde_json::Value::Object(
            m.iter()
                .filter(|(k, _)| !TIMING_FIELDS.contains(&k.as_str()))
                .map(|(k, v)| (k.clone(), without_timing(v)))
                .collect(),
        ),
        serde_json::Value::Array(a) => {
            serde_json::Value::Array(a.iter().map(without_timing).collect())
        }
        other => other.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ck(iteration: u64, mean: f64) -> CheckpointSummary {
        CheckpointSummary {
            iteration,
            mse: Spread {
                mean,
                median: mean,
                min: mean,
                max: mean,
                std: 0.0,
            },
            rules_mean: 0.0,
        }
    }

    #[test]
    fn acceptable_iteration_needs_to_stay_below() {
        type Case<'a> = (&'a [(u64, f64)], Option<u64>);
        let table: [Case<'_>; 5] = [
            (&[], None),
            (&[(5, 3.0), (10, 1.0), (15, 1.5)], Some(10)),
            (&[(5, 1.0), (10, 3.0), (15, 1.0)], Some(15)),
            (&[(5, 1.0), (10, 1.0)], Some(5)),
            (&[(5, 1.0), (10, 3.0)], None),
        ];
        for (cks, want) in table {
            let cks: Vec<_> = cks.iter().map(|&(i, m)| ck(i, m)).collect();
            assert_eq!(acceptable_iteration(&cks, 2.0), want, "{cks:?}");
        }
    }

    /// A run's summary keeps its scores in the one run record, `scores` (no `tuning_mse`, `test_mse` or census beside
    /// it), and reads back equal; a failure record reads back equal.
    #[test]
    fn a_run_summary_and_a_failure_round_trip_with_the_scores_in_one_record() {
        let census = ClCensus {
            rules_total: 3,
            rules_by_detectors: BTreeMap::from([("e_theta".to_string(), 3)]),
            rules_by_order: BTreeMap::from([("1".to_string(), 3)]),
            counters: Counters::default(),
        };
        let run = RunSummary {
            run: 1,
            seed: 2,
            seeds: RunSeeds {
                seed: 2,
                reference_seed: 3,
                learner_seed: 4,
            },
            mse: 0.5,
            checkpoints: vec![Checkpoint {
                iteration: 10,
                mse: 0.5,
                rules_total: 3,
            }],
            scores: RunScores {
                curve: vec![vec![0.25, 0.75]],
                tuning: vec![0.125],
                memory: census,
            },
            reward_curve: vec![-0.1],
            wall_seconds: 0.0,
        };
        let v = serde_json::to_value(&run).unwrap();
        for gone in ["tuning_mse", "test_mse", "rules_total", "counters"] {
            assert!(v.get(gone).is_none(), "{gone}");
        }
        assert_eq!(v["scores"]["curve"][0][1], 0.75);
        assert_eq!(v["scores"]["memory"]["rules_total"], 3);
        assert_eq!(run.scores.set(SetName::Test), [0.25, 0.75]);
        assert_eq!(run.held_out_mse(SetName::Tuning), [0.125]);
        let back: RunSummary = serde_json::from_value(v).unwrap();
        assert_eq!(back, run);
        let failure = FailedRun {
            run: 4,
            seed: 5,
            error: "diverged at iteration 6".into(),
        };
        let text = serde_json::to_string(&failure).unwrap();
        assert_eq!(serde_json::from_str::<FailedRun>(&text).unwrap(), failure);
    }

    #[test]
    fn paper_table_2_rows() {
        let p = PaperFigures::agostini_celaya_2005();
        let sum: f64 = p.rules_by_detectors.values().sum();
        assert_eq!(
            sum, 7430.0,
            "the rows printed in Table 2 add up to 7430, not the printed total 7457"
        );
    }
}
