//! The comparison's results (the schema of `comparison.json`) and how they are assembled from the runs.

use eval_stats::{Bootstrap, Estimate, Interval, Scores, Statistic};
use serde::{Deserialize, Serialize};

use arm_task::reference::SetName;
use arm_task::task::Evaluation;
use cl_results::checkpoint_bands::CurvePoint;
use cl_results::held_out::{BootstrapRecord, ScoredRun, SetReport, SetRow};
use cl_results::report::FailedRun;

use super::external::ExternalMethod;
use super::headline::{against_text, corrected_text, corrected_verdict};
use super::method::{FixedEvaluation, FixedMethod, LearnerMethod, Memory, MemoryKind, PlantSteps};
use super::train::{LearnerRun, checkpoints};
use super::{CL, CompareOutcome, CompareSpec, TUNED_PID, TUNED_PID_FEEDFORWARD};

/// Identifies the comparison's format.
pub const COMPARE_FORMAT: &str = "cl-bench/comparison";
/// Version of the comparison's format.
pub const COMPARE_VERSION: u32 = 3;

/// Where a method's runs come from.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Origin {
    /// Trained or evaluated by this harness in this comparison.
    Harness,
    /// Trained outside the harness; its per-run MSEs were read from this file.
    External(String),
}

/// One method's row of the comparison.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MethodResult {
    /// Short name.
    pub name: String,
    /// Legend.
    pub label: String,
    /// Where its runs come from.
    pub origin: Origin,
    /// Training iterations per run (`None` for a fixed controller).
    pub iterations: Option<u64>,
    /// What it keeps to act.
    pub memory: Memory,
    /// The plant steps it consumed: per run, and choosing its parameters.
    pub plant_steps: PlantSteps,
    /// Its final MSE on each test reference per run, and the statistics of the ratios to the ZN PID.
    pub test: SetReport,
    /// The mean ratio of its runs on the tuning references (what its parameters were chosen on).
    pub tuning_mean_ratio: Option<f64>,
    /// Its test-set curve (learners): at each checkpoint, the IQM of the run–reference ratios to the ZN PID with its
    /// interval and their mean (the shape of the reproduction's bands, the mean without an interval).
    pub curve: Option<Vec<CurvePoint<f64>>>,
    /// The first checkpoint whose mean test-set ratio is at most the acceptable factor.
    pub acceptable_iteration: Option<u64>,
    /// The failed runs, in run order (the reproduction's failure record).
    pub failures: Vec<FailedRun>,
    /// CPU seconds of all its runs (each run on one thread; the wall clock where the thread's CPU time cannot be read), s.
    pub cpu_seconds: f64,
}

/// The headline: where CL stands between the ZN PID and the model-based bound.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Headline {
    /// The sentence.
    pub text: String,
    /// The fraction of the gap between the ZN PID (ratio 1) and the bound's IQM ratio that CL's IQM closes,
    /// with the interval from CL's IQM interval (`None` without a bound).
    pub gap_closed: Option<Estimate>,
    /// The best CL row against the PID tuned on the tuning set, then against that PID with feedforward (each
    /// only if the comparison has the row).
    pub against_pids: Vec<AgainstPid>,
    /// Each CL corrector against the controller it corrects ([`super::LearnerMethod::corrects`]): what its
    /// learned part adds to that controller, in table order.
    #[serde(default)]
    pub corrected: Vec<AgainstPid>,
}

/// A CL row — the best one (the lowest mean tuning-set ratio among the CL learners: chosen on the tuning set), or a
/// corrector set against the controller it corrects — against a fixed controller, on the test set: the ratios of its
/// MSE to the controller's, reference by reference.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AgainstPid {
    /// The CL row.
    pub method: String,
    /// The fixed controller's row.
    pub pid: String,
    /// IQM of the ratios CL / controller over runs × test references, with its interval.
    pub iqm: Estimate,
    /// Their mean, with its interval.
    pub mean: Estimate,
    /// The fraction of run–reference pairs below the controller, with its interval.
    pub below: Estimate,
    /// The CL row's plant steps per run and choosing its parameters.
    pub cl_steps: PlantSteps,
    /// The controller's plant steps choosing its parameters.
    pub pid_steps: PlantSteps,
}

/// The comparison.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// [`COMPARE_FORMAT`].
    pub format: String,
    /// [`COMPARE_VERSION`].
    pub version: u32,
    /// Whether this is the reduced comparison.
    pub quick: bool,
    /// Training runs per learner.
    pub runs: usize,
    /// The protocol's iteration budget.
    pub iterations: u64,
    /// The master seed.
    pub seed: u64,
    /// Checkpoints per learner run, evenly spaced.
    pub checkpoints: u64,
    /// The acceptable factor of [`MethodResult::acceptable_iteration`].
    pub acceptable_factor: f64,
    /// The test references' seeds.
    pub test_reference_seeds: Vec<u64>,
    /// The ZN PID's MSE on each, rad².
    pub pid_test_mse: Vec<f64>,
    /// The bootstrap of every interval.
    pub bootstrap: BootstrapRecord,
    /// The methods, in table order.
    pub methods: Vec<MethodResult>,
    /// The name of the model-based bound the headline measures against, if any.
    pub bound: Option<String>,
    /// The headline.
    pub headline: Headline,
    /// Wall-clock seconds of the whole comparison, s.
    pub wall_seconds: f64,
}

impl Comparison {
    /// The method named `name`.
    pub fn method(&self, name: &str) -> Option<&MethodResult> {
        self.methods.iter().find(|m| m.name == name)
    }
}

/// The comparison being assembled, method by method.
pub(super) struct Assembly<'a> {
    spec: &'a CompareSpec,
    pid_mse: Vec<f64>,
    tuning_pid: Vec<f64>,
    bootstrap: &'a Bootstrap,
    methods: Vec<MethodResult>,
    traces: Vec<(String, Evaluation)>,
    cl_rows: Vec<String>,
}

impl<'a> Assembly<'a> {
    /// `pid_mse` and `tuning_pid`: the ZN PID's MSE on each test and tuning reference.
    pub(super) fn new(
        spec: &'a CompareSpec,
        pid_mse: Vec<f64>,
        tuning_pid: Vec<f64>,
        bootstrap: &'a Bootstrap,
    ) -> Self {
        Self {
            spec,
            pid_mse,
            tuning_pid,
            bootstrap,
            methods: Vec::new(),
            traces: Vec::new(),
            cl_rows: Vec::new(),
        }
    }

    fn report(
        &self,
        rows: Vec<SetRow>,
        failed: usize,
    ) -> Result<SetReport, bench_base::error::BenchError> {
        let seeds = self
            .spec
            .task
            .reference_sets
            .seeds(SetName::Test)
            .seeds()
            .collect();
        SetReport::summarize(
            SetName::Test,
            seeds,
            self.pid_mse.clone(),
            rows,
            failed,
            self.bootstrap,
        )
    }

    /// A fixed controller's row from its test-set evaluations.
    pub(super) fn fixed(
        &mut self,
        m: &dyn FixedMethod,
        evaluated: FixedEvaluation,
        seconds: f64,
    ) -> Result<(), bench_base::error::BenchError> {
        let FixedEvaluation {
            evaluations,
            choosing_steps,
        } = evaluated;
        let row = SetRow {
            source: ScoredRun {
                master_seed: self.spec.seed,
                run: 0,
            },
            mse: evaluations.iter().map(|e| e.mse).collect(),
        };
        let test = self.report(vec![row], 0)?;
        if let Some(first) = evaluations.into_iter().next() {
            self.traces.push((m.name().to_string(), first));
        }
        self.methods.push(MethodResult {
            name: m.name().to_string(),
            label: m.label(),
            origin: Origin::Harness,
            iterations: None,
            memory: m.memory(),
            plant_steps: PlantSteps {
                per_run: 0,
                choosing: choosing_steps,
            },
            test,
            tuning_mean_ratio: None,
            curve: None,
            acceptable_iteration: None,
            failures: Vec::new(),
            cpu_seconds: seconds,
        });
        Ok(())
    }

    /// A learner's row from its runs.
    pub(super) fn learner(
        &mut self,
        method: &LearnerMethod,
        runs: Vec<Result<LearnerRun, FailedRun>>,
    ) -> Result<(), bench_base::error::BenchError> {
        let (ok, failures): (Vec<_>, Vec<_>) = runs.into_iter().partition(Result::is_ok);
        let ok: Vec<LearnerRun> = ok.into_iter().filter_map(Result::ok).collect();
        let failures: Vec<FailedRun> = failures.into_iter().filter_map(Result::err).collect();
        let rows = ok
            .iter()
            .map(|r| SetRow {
                source: ScoredRun {
                    master_seed: self.spec.seed,
                    run: r.run,
                },
                mse: r.test_mse().to_vec(),
            })
            .collect();
        let test = self.report(rows, failures.len())?;
        let iterations = self.spec.iterations * method.budget_factor;
        let at = checkpoints(iterations, self.spec.checkpoints);
        let per_checkpoint: Vec<Vec<Vec<f64>>> = (0..at.len())
            .map(|c| ok.iter().map(|r| r.scores.curve[c].clone()).collect())
            .collect();
        let curve = self.curve(&at, &per_checkpoint)?;
        let acceptable_iteration = acceptable(&curve, self.spec.acceptable_factor);
        let tuning_mean_ratio = mean_ratio(
            ok.iter().map(|r| r.scores.tuning.as_slice()),
            &self.tuning_pid,
        );
        if let Some(best) = ok
            .iter()
            .min_by(|a, b| a.figure.mse.total_cmp(&b.figure.mse))
        {
            self.traces.push((method.name.clone(), best.figure.clone()));
        }
        if method.learning.is_cl() {
            self.cl_rows.push(method.name.clone());
        }
        let n = ok.len().max(1) as f64;
        let memory = ok.first().map_or(
            Memory {
                kind: MemoryKind::Parameters,
                count: 0,
                bytes: 0,
            },
            |first| Memory {
                kind: first.scores.memory.kind,
                count: (ok.iter().map(|r| r.scores.memory.count as f64).sum::<f64>() / n).round()
                    as u64,
                bytes: (ok.iter().map(|r| r.scores.memory.bytes as f64).sum::<f64>() / n).round()
                    as u64,
            },
        );
        self.methods.push(MethodResult {
            name: method.name.clone(),
            label: method.label.clone(),
            origin: Origin::Harness,
            iterations: Some(iterations),
            memory,
            plant_steps: PlantSteps {
                per_run: iterations,
                choosing: method.choosing_steps,
            },
            test,
            tuning_mean_ratio,
            curve,
            acceptable_iteration,
            failures,
            cpu_seconds: ok.iter().map(|r| r.seconds).sum(),
        });
        Ok(())
    }

    /// An external method's row, after checking its references and PID figures against this comparison's.
    pub(super) fn external(
        &mut self,
        e: &ExternalMethod,
    ) -> Result<(), bench_base::error::BenchError> {
        // Checked against the comparison before anything was trained (`compare`).
        let rows = e
            .test
            .runs
            .iter()
            .enumerate()
            .map(|(k, r)| SetRow {
                source: ScoredRun {
                    master_seed: r.seed,
                    run: k,
                },
                mse: r.mse.clone(),
            })
            .collect();
        let test = self.report(rows, 0)?;
        let at: Vec<u64> = e.curve.iter().map(|c| c.steps).collect();
        let per_checkpoint: Vec<Vec<Vec<f64>>> = e
            .curve
            .iter()
            .map(|c| c.runs.iter().map(|r| r.mse.clone()).collect())
            .collect();
        let curve = if at.is_empty() {
            None
        } else {
            self.curve(&at, &per_checkpoint)?
        };
        let acceptable_iteration = acceptable(&curve, self.spec.acceptable_factor);
        let tuning_mean_ratio = e
            .tuning
            .as_ref()
            .and_then(|t| mean_ratio(t.runs.iter().map(|r| r.mse.as_slice()), &t.pid_mse));
        self.methods.push(MethodResult {
            name: e.method.clone(),
            label: format!("{} (trained outside the harness)", e.label),
            origin: Origin::External(e.file.clone()),
            iterations: Some(e.steps),
            memory: e.memory,
            plant_steps: PlantSteps {
                per_run: e.steps,
                choosing: None,
            },
            test,
            tuning_mean_ratio,
            curve,
            acceptable_iteration,
            failures: Vec::new(),
            cpu_seconds: e.cpu_seconds_per_run * e.test.runs.len() as f64,
        });
        Ok(())
    }

    /// The IQM and mean curves of the ratios; `None` without complete runs.
    fn curve(
        &self,
        at: &[u64],
        per_checkpoint: &[Vec<Vec<f64>>],
    ) -> Result<Option<Vec<CurvePoint<f64>>>, bench_base::error::BenchError> {
        if per_checkpoint.iter().any(Vec::is_empty) || at.is_empty() {
            return Ok(None);
        }
        let scores = per_checkpoint
            .iter()
            .map(|runs| Scores::from_runs(runs)?.ratios_to(&self.pid_mse))
            .collect::<Result<Vec<_>, eval_stats::EvalStatsError>>()?;
        let iqm = self.bootstrap.curve(&scores, Statistic::Iqm)?.points;
        let mean: Vec<f64> = per_checkpoint
            .iter()
            .map(|runs| {
                mean_ratio(runs.iter().map(Vec::as_slice), &self.pid_mse).unwrap_or(f64::NAN)
            })
            .collect();
        Ok(Some(
            at.iter()
                .zip(iqm)
                .zip(mean)
                .map(|((&iteration, iqm), mean)| CurvePoint {
                    iteration,
                    iqm,
                    mean,
                })
                .collect(),
        ))
    }

    /// The comparison, with its headline.
    pub(super) fn finish(self, bootstrap: BootstrapRecord, wall_seconds: f64) -> CompareOutcome {
        let mut headline = headline(&self.methods, self.spec.bound.as_deref());
        for pid in [TUNED_PID, TUNED_PID_FEEDFORWARD] {
            if let Some(against) = self.best_row().and_then(|cl| self.against(cl, pid)) {
                headline.text.push(' ');
                headline.text.push_str(&against_text(&against));
                headline.against_pids.push(against);
            }
        }
        for m in &self.spec.learners {
            let row = self.methods.iter().find(|r| r.name == m.name);
            if let Some(against) = m
                .corrects
                .as_deref()
                .zip(row)
                .and_then(|(pid, row)| self.against(row, pid))
            {
                headline.text.push(' ');
                headline.text.push_str(&corrected_text(&against));
                headline.corrected.push(against);
            }
        }
        if !headline.corrected.is_empty() {
            headline.text.push(' ');
            headline
                .text
                .push_str(&corrected_verdict(&headline.corrected));
        }
        let comparison = Comparison {
            format: COMPARE_FORMAT.into(),
            version: COMPARE_VERSION,
            quick: self.spec.quick,
            runs: self.spec.runs,
            iterations: self.spec.iterations,
            seed: self.spec.seed,
            checkpoints: self.spec.checkpoints,
            acceptable_factor: self.spec.acceptable_factor,
            test_reference_seeds: self
                .spec
                .task
                .reference_sets
                .seeds(SetName::Test)
                .seeds()
                .collect(),
            pid_test_mse: self.pid_mse,
            bootstrap,
            methods: self.methods,
            bound: self.spec.bound.clone(),
            headline,
            wall_seconds,
        };
        CompareOutcome {
            comparison,
            traces: self.traces,
        }
    }
}

impl Assembly<'_> {
    /// The best CL row: the lowest mean tuning-set ratio among the CL rows with test-set runs.
    fn best_row(&self) -> Option<&MethodResult> {
        self.methods
            .iter()
            .filter(|m| self.cl_rows.contains(&m.name) && !m.test.rows.is_empty())
            .filter_map(|m| Some((m, m.tuning_mean_ratio?)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(m, _)| m)
    }

    /// The CL row `cl` against the fixed controller `pid`: `None` without `pid`, without runs, or if the
    /// statistics fail.
    fn against(&self, cl: &MethodResult, pid: &str) -> Option<AgainstPid> {
        let pid = self.methods.iter().find(|m| m.name == pid)?;
        let pid_mse = pid.test.rows.first()?.mse.clone();
        let report = SetReport::summarize(
            SetName::Test,
            cl.test.reference_seeds.clone(),
            pid_mse,
            cl.test.rows.clone(),
            cl.test.failed,
            self.bootstrap,
        )
        .ok()?;
        let summary = report.summary?;
        Some(AgainstPid {
            method: cl.name.clone(),
            pid: pid.name.clone(),
            iqm: summary.iqm,
            mean: summary.mean,
            below: summary.probability_of_improvement,
            cl_steps: cl.plant_steps,
            pid_steps: pid.plant_steps,
        })
    }
}

/// The mean over runs and references of MSE / PID MSE; `None` without runs.
fn mean_ratio<'r>(runs: impl Iterator<Item = &'r [f64]>, pid: &[f64]) -> Option<f64> {
    let (mut sum, mut n) = (0.0, 0usize);
    for run in runs {
        for (m, p) in run.iter().zip(pid) {
            sum += m / p;
            n += 1;
        }
    }
    (n > 0).then(|| sum / n as f64)
}

/// The first checkpoint of `curve` whose mean ratio is at most `factor`.
fn acceptable(curve: &Option<Vec<CurvePoint<f64>>>, factor: f64) -> Option<u64> {
    curve
        .as_ref()?
        .iter()
        .find(|p| p.mean <= factor)
        .map(|p| p.iteration)
}

/// The headline sentence and the gap CL closes between the ZN PID and the bound `bound`.
fn headline(methods: &[MethodResult], bound: Option<&str>) -> Headline {
    let find = |name: &str| methods.iter().find(|m| m.name == name);
    let iqm = |m: &MethodResult| m.test.summary.as_ref().map(|s| s.iqm);
    let (Some(cl), Some(cl_iqm)) = (find(CL), find(CL).and_then(iqm)) else {
        return Headline {
            text: "The comparison has no CL run to summarise.".into(),
            gap_closed: None,
            against_pids: Vec::new(),
            corrected: Vec::new(),
        };
    };
    let q_cells = methods
        .iter()
        .find(|m| m.memory.kind == MemoryKind::Cells)
        .map_or(String::from("no tabular Q-learning"), |q| {
            format!("{} cells for tabular Q", q.memory.count)
        });
    let rules = cl.memory.count;
    let bound = bound.and_then(find).and_then(|b| Some((b, iqm(b)?)));
    match bound {
        Some((b, b_iqm)) if b_iqm.point < 1.0 => {
            let gap = 1.0 - b_iqm.point;
            let point = (1.0 - cl_iqm.point) / gap;
            let interval = Interval {
                lower: (1.0 - cl_iqm.interval.upper) / gap,
                upper: (1.0 - cl_iqm.interval.lower) / gap,
                confidence: cl_iqm.interval.confidence,
            };
            let text = if point >= 0.0 {
                format!(
                    "CL closes {:.0} % [{:.0}, {:.0}] of the gap between the ZN PID and the receding-horizon bound `{}` (test-set IQM of the MSE ratio to the ZN PID: CL {:.3}, bound {:.3}), with {rules} rules against {q_cells}.",
                    100.0 * point,
                    100.0 * interval.lower,
                    100.0 * interval.upper,
                    b.name,
                    cl_iqm.point,
                    b_iqm.point
                )
            } else {
                format!(
                    "CL is behind the ZN PID: its test-set IQM of the MSE ratio to the ZN PID is {:.3} [{:.3}, {:.3}] (1 is the ZN PID, lower is better), so it closes none of the gap to the receding-horizon bound `{}` ({:.3}); it keeps {rules} rules against {q_cells}.",
                    cl_iqm.point, cl_iqm.interval.lower, cl_iqm.interval.upper, b.name, b_iqm.point
                )
            };
            Headline {
                text,
                gap_closed: Some(Estimate { point, interval }),
                against_pids: Vec::new(),
                corrected: Vec::new(),
            }
        }
        _ => Headline {
            text: format!(
                "CL's test-set IQM of the MSE ratio to the ZN PID is {:.3} [{:.3}, {:.3}], with {rules} rules against {q_cells}; this comparison has no model-based bound to measure the remaining gap against.",
                cl_iqm.point, cl_iqm.interval.lower, cl_iqm.interval.upper
            ),
            gap_closed: None,
            against_pids: Vec::new(),
            corrected: Vec::new(),
        },
    }
}
