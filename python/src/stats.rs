//! The evaluation statistics of `eval-stats` and the held-out set figures of `cl-experiment`, for scores computed in
//! Python: the same code, defaults and seeds as the harness's reports. Every result is returned as the JSON text of
//! its serde form (the form the reports hold); `cl_control/stats.py` turns it into Python objects.

use arm_task::reference::SetName;
use cl_experiment::held_out::{self, BootstrapRecord, ScoredRun, SetReport, SetRow};
use eval_stats::{Bootstrap, EvalStatsError, Scores, Statistic};
use pyo3::prelude::*;

use crate::errors::StatsError;

/// The Python exception of a statistics error, with its message.
fn error(e: impl std::fmt::Display) -> PyErr {
    StatsError::new_err(e.to_string())
}

/// The serde JSON of `value`.
fn json(value: &impl serde::Serialize) -> PyResult<String> {
    serde_json::to_string(value).map_err(error)
}

/// The most resamples of one bootstrap (500 times the default), so that no call allocates without bound.
const MAX_RESAMPLES: usize = 1_000_000;

/// A bootstrap of `resamples` resamples, intervals of coverage `confidence`, seeded with `seed`.
fn bootstrap(seed: u64, resamples: usize, confidence: f64) -> PyResult<Bootstrap> {
    if resamples > MAX_RESAMPLES {
        return Err(StatsError::new_err(format!(
            "resamples = {resamples} is out of range: must be in 1..={MAX_RESAMPLES}"
        )));
    }
    Bootstrap::new(seed)
        .with_resamples(resamples)
        .and_then(|b| b.with_confidence(confidence))
        .map_err(error)
}

/// The runs × references matrix `rows`, divided reference by reference by `baseline` when it is given.
fn scores(rows: &[Vec<f64>], baseline: Option<&[f64]>) -> Result<Scores, EvalStatsError> {
    let scores = Scores::from_runs(rows)?;
    match baseline {
        Some(b) => scores.ratios_to(b),
        None => Ok(scores),
    }
}

/// The statistic named `name` (`fraction_below` with `threshold`).
fn statistic(name: &str, threshold: Option<f64>) -> PyResult<Statistic> {
    let s = match (name, threshold) {
        ("mean", None) => Statistic::Mean,
        ("median", None) => Statistic::Median,
        ("median_of_reference_means", None) => Statistic::MedianOfReferenceMeans,
        ("iqm", None) => Statistic::Iqm,
        ("probability_of_improvement", None) => Statistic::ProbabilityOfImprovement,
        ("fraction_below", Some(t)) => Statistic::FractionBelow(t),
        ("fraction_below", None) => {
            return Err(error("statistic 'fraction_below' needs a threshold"));
        }
        (other, Some(_)) if STATISTICS.contains(&other) => {
            return Err(error(format!(
                "statistic {other:?} takes no threshold: only 'fraction_below' does"
            )));
        }
        (other, _) => {
            return Err(error(format!(
                "unknown statistic {other:?}: must be one of {}",
                STATISTICS.join(", ")
            )));
        }
    };
    Ok(s)
}

/// The names of the statistics.
pub const STATISTICS: [&str; 6] = [
    "mean",
    "median",
    "median_of_reference_means",
    "iqm",
    "probability_of_improvement",
    "fraction_below",
];

/// IQM, mean, median and probability of improvement with their intervals and the worst cell, as JSON.
#[pyfunction]
#[pyo3(signature = (rows, baseline, seed, resamples, confidence))]
pub fn stats_summary(
    rows: Vec<Vec<f64>>,
    baseline: Option<Vec<f64>>,
    seed: u64,
    resamples: usize,
    confidence: f64,
) -> PyResult<String> {
    let s = scores(&rows, baseline.as_deref()).map_err(error)?;
    json(&bootstrap(seed, resamples, confidence)?.summary(&s))
}

/// One statistic with its interval, as JSON.
#[pyfunction]
#[pyo3(signature = (rows, baseline, name, threshold, seed, resamples, confidence))]
#[allow(clippy::too_many_arguments)]
pub fn stats_estimate(
    rows: Vec<Vec<f64>>,
    baseline: Option<Vec<f64>>,
    name: &str,
    threshold: Option<f64>,
    seed: u64,
    resamples: usize,
    confidence: f64,
) -> PyResult<String> {
    let s = scores(&rows, baseline.as_deref()).map_err(error)?;
    let b = bootstrap(seed, resamples, confidence)?;
    json(&b.estimate(&s, statistic(name, threshold)?).map_err(error)?)
}

/// The performance profile at `taus` (default: the harness's grid), as JSON.
#[pyfunction]
#[pyo3(signature = (rows, baseline, taus, seed, resamples, confidence))]
pub fn stats_profile(
    rows: Vec<Vec<f64>>,
    baseline: Option<Vec<f64>>,
    taus: Option<Vec<f64>>,
    seed: u64,
    resamples: usize,
    confidence: f64,
) -> PyResult<String> {
    let s = scores(&rows, baseline.as_deref()).map_err(error)?;
    let taus = match taus {
        Some(t) => t,
        None => eval_stats::log_grid(
            held_out::PROFILE_LOW,
            held_out::PROFILE_HIGH,
            held_out::PROFILE_POINTS,
        )
        .map_err(error)?,
    };
    let b = bootstrap(seed, resamples, confidence)?;
    json(&b.profile(&s, &taus).map_err(error)?)
}

/// One statistic at each checkpoint (`checkpoints[c]` runs × references), with its band, as JSON.
#[pyfunction]
#[pyo3(signature = (checkpoints, baseline, name, threshold, seed, resamples, confidence))]
#[allow(clippy::too_many_arguments)]
pub fn stats_curve(
    checkpoints: Vec<Vec<Vec<f64>>>,
    baseline: Option<Vec<f64>>,
    name: &str,
    threshold: Option<f64>,
    seed: u64,
    resamples: usize,
    confidence: f64,
) -> PyResult<String> {
    let matrices = checkpoints
        .iter()
        .enumerate()
        .map(|(c, rows)| {
            scores(rows, baseline.as_deref()).map_err(|e| error(format!("checkpoints[{c}]: {e}")))
        })
        .collect::<PyResult<Vec<_>>>()?;
    let b = bootstrap(seed, resamples, confidence)?;
    json(
        &b.curve(&matrices, statistic(name, threshold)?)
            .map_err(error)?,
    )
}

/// One method's figures on a held-out set exactly as the harness's report computes them (`sets[]` of a learner):
/// `rows` are `(master seed, run, MSE per reference)`, the bootstrap is the report's, seeded with `seed`.
#[pyfunction]
#[pyo3(signature = (set, reference_seeds, pid_mse, rows, seed))]
pub fn stats_set_report(
    set: &str,
    reference_seeds: Vec<u64>,
    pid_mse: Vec<f64>,
    rows: Vec<(u64, usize, Vec<f64>)>,
    seed: u64,
) -> PyResult<String> {
    let set = match set {
        "test" => SetName::Test,
        "tuning" => SetName::Tuning,
        other => {
            return Err(error(format!(
                "set = {other:?} is invalid: must be 'test' or 'tuning'"
            )));
        }
    };
    check_rows(reference_seeds.len(), &pid_mse, &rows)?;
    let rows = rows
        .into_iter()
        .map(|(master_seed, run, mse)| SetRow {
            source: ScoredRun { master_seed, run },
            mse,
        })
        .collect();
    let b = BootstrapRecord::new(seed).bootstrap().map_err(error)?;
    let report = SetReport::summarize(set, reference_seeds, pid_mse, rows, 0, &b).map_err(error)?;
    json(&report)
}

/// Every row and the PID's MSEs have one entry per reference seed.
fn check_rows(references: usize, pid_mse: &[f64], rows: &[(u64, usize, Vec<f64>)]) -> PyResult<()> {
    let shape = |what: String, found: usize| {
        error(EvalStatsError::Shape {
            what,
            expected: references,
            found,
        })
    };
    if pid_mse.len() != references {
        return Err(shape("pid_mse: references".into(), pid_mse.len()));
    }
    match rows.iter().position(|r| r.2.len() != references) {
        Some(i) => Err(shape(format!("rows[{i}]: references"), rows[i].2.len())),
        None => Ok(()),
    }
}
