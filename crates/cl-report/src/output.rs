//! The outputs of a reproduction: `report.json`, `REPORT.md`, the figures (SVG and PNG) and the CSV files, each written atomically.

use std::path::{Path, PathBuf};

use crate::figures::{self, Curve, Figure2Data};
use crate::markdown::markdown;
use crate::opening::headline;
use arm_task::reference::SetName;
use bench_base::error::BenchError;
use bench_base::{write_atomic, write_json};
use cl_experiment::held_out::SetReport;
use cl_experiment::protocol::RunResult;
use cl_experiment::report::LearnerReport;
use cl_experiment::reproduce::Reproduction;

/// Writes every output of `rep` into `out`; returns the files written.
///
/// # Errors
/// [`BenchError::Io`], [`BenchError::Format`] or [`BenchError::Figure`] if a file cannot be written.
pub fn write_outputs(out: &Path, rep: &Reproduction) -> Result<Vec<PathBuf>, BenchError> {
    let mut files = Vec::new();
    let p = out.join("report.json");
    write_json(&p, &rep.report)?;
    files.push(p);
    let p = out.join("REPORT.md");
    write_atomic(&p, markdown(&rep.report)?.as_bytes())?;
    files.push(p);
    files.extend(write_csvs(out, rep)?);
    files.extend(write_figures(out, rep)?);
    Ok(files)
}

fn csv_bytes(rows: Vec<Vec<String>>, path: &Path) -> Result<Vec<u8>, BenchError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.write_record(&r)
            .map_err(|e| BenchError::format(path, "cannot write the CSV", e))?;
    }
    w.into_inner().map_err(|e| {
        BenchError::format(
            path,
            "cannot write the CSV",
            csv::Error::from(e.into_error()),
        )
    })
}

fn write_csvs(out: &Path, rep: &Reproduction) -> Result<Vec<PathBuf>, BenchError> {
    Ok(vec![
        learning_curves_csv(out, rep)?,
        checkpoints_csv(out, rep)?,
        eval_traces_csv(out, rep)?,
    ])
}

/// `learning_curves.csv`: mean reward per window, one row per (configuration, run, window).
fn learning_curves_csv(out: &Path, rep: &Reproduction) -> Result<PathBuf, BenchError> {
    let r = &rep.report;
    let path = out.join("learning_curves.csv");
    let mut rows = vec![vec![
        "config".into(),
        "run".into(),
        "seed".into(),
        "iteration_start".into(),
        "iteration_end".into(),
        "mean_reward".into(),
    ]];
    for lr in &r.learners {
        for run in &lr.runs {
            for (i, v) in run.reward_curve.iter().enumerate() {
                let w = r.protocol.reward_window;
                rows.push(vec![
                    lr.name.clone(),
                    run.run.to_string(),
                    run.seed.to_string(),
                    (i as u64 * w).to_string(),
                    ((i as u64 + 1) * w).to_string(),
                    v.to_string(),
                ]);
            }
        }
    }
    write_atomic(&path, &csv_bytes(rows, &path)?)?;
    Ok(path)
}

/// `checkpoints.csv`: the evaluation MSE of each run at each checkpoint.
fn checkpoints_csv(out: &Path, rep: &Reproduction) -> Result<PathBuf, BenchError> {
    let r = &rep.report;
    let path = out.join("checkpoints.csv");
    let mut rows = vec![vec![
        "config".into(),
        "run".into(),
        "seed".into(),
        "iteration".into(),
        "mse".into(),
        "ratio_to_pid".into(),
        "rules_total".into(),
    ]];
    for lr in &r.learners {
        for run in &lr.runs {
            for c in &run.checkpoints {
                rows.push(vec![
                    lr.name.clone(),
                    run.run.to_string(),
                    run.seed.to_string(),
                    c.iteration.to_string(),
                    c.mse.to_string(),
                    (c.mse / r.pid.mse).to_string(),
                    c.rules_total.to_string(),
                ]);
            }
        }
    }
    write_atomic(&path, &csv_bytes(rows, &path)?)?;
    Ok(path)
}

/// `eval_traces.csv`: the reference, the PID and the best run of each headline configuration.
fn eval_traces_csv(out: &Path, rep: &Reproduction) -> Result<PathBuf, BenchError> {
    let path = out.join("eval_traces.csv");
    let [n0, n1] = headline(&rep.report)?;
    let (b0, b1) = (
        best_run(rep, &n0.report.name),
        best_run(rep, &n1.report.name),
    );
    let mut rows = vec![vec![
        "time_s".into(),
        "reference_rad".into(),
        "pid_theta_rad".into(),
        "pid_error_rad".into(),
        "pid_volt".into(),
        "cl_best_theta_rad".into(),
        "cl_best_error_rad".into(),
        "cl_best_volt".into(),
        "cl_paper_best_theta_rad".into(),
        "cl_paper_best_error_rad".into(),
        "cl_paper_best_volt".into(),
    ]];
    for (k, p) in rep.pid_evaluation.trace.iter().enumerate() {
        let mut row = vec![
            p.time.to_string(),
            p.reference.to_string(),
            p.theta.to_string(),
            p.error.to_string(),
            p.volt.to_string(),
        ];
        for b in [b0, b1] {
            match b.and_then(|b| b.evaluation.trace.get(k)) {
                Some(t) => {
                    row.extend([t.theta.to_string(), t.error.to_string(), t.volt.to_string()])
                }
                None => row.extend([String::new(), String::new(), String::new()]),
            }
        }
        rows.push(row);
    }
    write_atomic(&path, &csv_bytes(rows, &path)?)?;
    Ok(path)
}

/// The best run of the learner named `name`, with its evaluation trace.
fn best_run<'a>(rep: &'a Reproduction, name: &str) -> Option<&'a RunResult> {
    let (lr, outcome) = rep
        .report
        .learners
        .iter()
        .zip(&rep.outcomes)
        .find(|(lr, _)| lr.name == name)?;
    let best = lr.best_run?;
    outcome.runs.iter().find(|x| x.summary.run == best)
}

fn write_figures(out: &Path, rep: &Reproduction) -> Result<Vec<PathBuf>, BenchError> {
    let r = &rep.report;
    let mut files = Vec::new();
    let trace = &rep.pid_evaluation.trace;
    let [main, other] = headline(r)?;
    let best = best_run(rep, &main.report.name);
    let data = Figure2Data {
        time: trace.iter().map(|t| t.time).collect(),
        reference: trace.iter().map(|t| t.reference).collect(),
        pid_error: trace.iter().map(|t| t.error).collect(),
        pid_mse: rep.pid_evaluation.mse,
        cl_error: best
            .map(|b| b.evaluation.trace.iter().map(|t| t.error).collect())
            .unwrap_or_default(),
        cl_mse: best.map_or(f64::NAN, |b| b.evaluation.mse),
        cl_label: format!("{}, best of {} runs", main.legend(), main.report.runs.len()),
    };
    files.extend(figures::figure2(&out.join("figure2"), &data)?);
    let curves = [
        Curve {
            label: main.legend(),
            points: &main.report.reward_curve[..],
        },
        Curve {
            label: other.legend(),
            points: &other.report.reward_curve[..],
        },
    ];
    files.extend(figures::figure3(
        &out.join("figure3"),
        r.protocol.reward_window,
        &curves,
    )?);
    let curves = [
        Curve {
            label: main.legend(),
            points: &main.report.checkpoint_bands[..],
        },
        Curve {
            label: other.legend(),
            points: &other.report.checkpoint_bands[..],
        },
    ];
    files.extend(figures::checkpoint_figure(
        &out.join("checkpoints"),
        &curves,
        r.pid.mse,
    )?);
    files.extend(test_profile(out, &r.learners)?);
    Ok(files)
}

/// The performance profile of every learner on the test set, as `profile.svg` and `profile.png`.
///
/// # Errors
/// [`BenchError::Figure`] or [`BenchError::Io`] if drawing or writing fails.
pub fn test_profile(out: &Path, learners: &[LearnerReport]) -> Result<Vec<PathBuf>, BenchError> {
    test_set_profile(
        out,
        learners
            .iter()
            .map(|lr| (lr.name.as_str(), lr.sets.as_slice())),
    )
}

/// Draws the performance profile on the test set of each learner (its name and held-out sets) to `profile.svg` and `profile.png`.
///
/// # Errors
/// [`BenchError::Figure`] or [`BenchError::Io`] if drawing or writing fails.
pub(crate) fn test_set_profile<'a>(
    out: &Path,
    learners: impl IntoIterator<Item = (&'a str, &'a [SetReport])>,
) -> Result<Vec<PathBuf>, BenchError> {
    let curves: Vec<Curve<'_, eval_stats::Profile>> = learners
        .into_iter()
        .filter_map(|(name, sets)| {
            let set = sets.iter().find(|s| s.set == SetName::Test)?;
            Some(Curve {
                label: format!("{name} ({} runs)", set.rows.len()),
                points: std::slice::from_ref(set.profile.as_ref()?),
            })
        })
        .collect();
    figures::profile_figure(
        &out.join("profile"),
        "Performance profile on the test set (ratio to the PID per reference)",
        &curves,
    )
}
