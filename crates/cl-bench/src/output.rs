//! The outputs of a reproduction: `report.json`, `REPORT.md`, the figures (SVG and PNG) and the CSV files, each written atomically.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::config::{Signal, TaskConfig};
use crate::error::BenchError;
use crate::figures::{self, Curve, Figure2Data};
use crate::io::{write_atomic, write_json};
use crate::protocol::RunResult;
use crate::report::{LearnerReport, Report};
use crate::reproduce::{CL, CL_PAPER, Reproduction};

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
        w.write_record(&r).map_err(|e| BenchError::Format {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    }
    w.into_inner().map_err(|e| BenchError::Format {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

fn write_csvs(out: &Path, rep: &Reproduction) -> Result<Vec<PathBuf>, BenchError> {
    let r = &rep.report;
    let mut files = Vec::new();
    // Learning curves: mean reward per window, one row per (configuration, run, window).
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
    files.push(path);
    // Checkpoints: evaluation MSE of each run at each checkpoint.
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
    files.push(path);
    // Evaluation traces: the reference, the PID and the best run of each configuration.
    let path = out.join("eval_traces.csv");
    let (b0, b1) = (best_run(rep, CL), best_run(rep, CL_PAPER));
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
    files.push(path);
    Ok(files)
}

/// The reproduction's two learner reports: the recommended configuration and the literal reading.
fn headline(r: &Report) -> Result<[&LearnerReport; 2], BenchError> {
    let get = |name: &str| {
        r.learner(name)
            .ok_or_else(|| BenchError::MissingLearner(name.into()))
    };
    Ok([get(CL)?, get(CL_PAPER)?])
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
    let [cl, cl_paper] = headline(r)?;
    let best = best_run(rep, CL);
    let data = Figure2Data {
        time: trace.iter().map(|t| t.time).collect(),
        reference: trace.iter().map(|t| t.reference).collect(),
        pid_error: trace.iter().map(|t| t.error).collect(),
        pid_mse: rep.pid_evaluation.mse,
        cl_error: best
            .map(|b| b.evaluation.trace.iter().map(|t| t.error).collect())
            .unwrap_or_default(),
        cl_mse: best.map_or(f64::NAN, |b| b.evaluation.mse),
        cl_label: format!("CL (recommended), best of {} runs", cl.runs.len()),
    };
    files.extend(figures::figure2(&out.join("figure2"), &data)?);
    let curves = [
        Curve {
            label: "CL (recommended)".into(),
            points: &cl.reward_curve[..],
        },
        Curve {
            label: "CL (paper, literal)".into(),
            points: &cl_paper.reward_curve[..],
        },
    ];
    files.extend(figures::figure3(
        &out.join("figure3"),
        r.protocol.reward_window,
        &curves,
    )?);
    let curves = [
        Curve {
            label: "CL (recommended)".into(),
            points: &cl.checkpoints[..],
        },
        Curve {
            label: "CL (paper, literal)".into(),
            points: &cl_paper.checkpoints[..],
        },
    ];
    files.extend(figures::checkpoint_figure(
        &out.join("checkpoints"),
        &curves,
        r.pid.mse,
    )?);
    Ok(files)
}

fn e(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.3e}")
    } else {
        "–".into()
    }
}

fn x(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.2}")
    } else {
        "–".into()
    }
}

fn opt(v: Option<u64>) -> String {
    v.map_or_else(|| "never".into(), |i| i.to_string())
}

/// Table 2's rows: order 1 summed, then every combination of order ≥ 2 found in either report, in the paper's order first.
fn table2_rows(reports: &[&LearnerReport], paper_keys: &[String]) -> Vec<String> {
    let mut keys: Vec<String> = paper_keys
        .iter()
        .filter(|k| k.as_str() != "order 1")
        .cloned()
        .collect();
    let mut extra = BTreeSet::new();
    for r in reports {
        for k in r.rules_by_detectors.keys() {
            if k.contains('+') && !keys.contains(k) {
                extra.insert(k.clone());
            }
        }
    }
    keys.extend(extra);
    keys
}

fn order1(r: &LearnerReport) -> f64 {
    r.rules_by_detectors
        .iter()
        .filter(|(k, _)| !k.contains('+'))
        .map(|(_, v)| v)
        .sum()
}

/// The Markdown report: the paper's numbers and ours side by side.
///
/// # Errors
/// [`BenchError::MissingLearner`] if the report lacks `cl` or `cl_paper`.
pub fn markdown(r: &Report) -> Result<String, BenchError> {
    let [cl, cl_paper] = headline(r)?;
    let p = &r.paper;
    let mut s = String::new();
    let _ = writeln!(s, "# Reproduction of Agostini & Celaya (2005): results\n");
    let _ = writeln!(
        s,
        "Protocol: {} runs × {} iterations per configuration{}, checkpoints every {} iterations, master seed {} ({}).",
        r.protocol.runs,
        r.protocol.iterations,
        if r.protocol.quick {
            " (the reduced `--quick` protocol, not the paper's)"
        } else {
            ""
        },
        r.protocol.checkpoint_every,
        r.seed,
        r.generator
    );
    let _ = writeln!(
        s,
        "Evaluation: one fixed reference of {:.1} s ({} control periods), the same for every run and for the PID.",
        r.protocol.eval_duration, r.protocol.eval_steps
    );
    let _ = writeln!(s, "Wall time: {:.1} s.", r.wall_seconds);
    let _ = writeln!(
        s,
        "How the experiment is set up and why: `docs/reproduction.md`; the fields of `report.json`: `docs/report-schema.md`.\n"
    );

    let _ = writeln!(s, "## Verdict\n");
    let verdict = |lr: &LearnerReport, label: &str| -> String {
        if lr.runs.is_empty() {
            return format!("- {label}: no run finished.");
        }
        let rel = if lr.ratio_mean < 1.0 {
            "below"
        } else {
            "above"
        };
        format!(
            "- {label}: mean MSE {} × the PID's ({rel} it; the paper: 0.84 ×), best {} ×, median {} ×, worst {} ×; over the last three checkpoints {} ×; {:.0} rules on average (the paper: 7 457).",
            x(lr.ratio_mean),
            x(lr.ratio_best),
            x(lr.ratio_median),
            x(lr.ratio_worst),
            x(lr.ratio_last3),
            lr.rules_mean
        )
    };
    let _ = writeln!(s, "{}", verdict(cl, "Recommended configuration (`cl`)"));
    let _ = writeln!(s, "{}", verdict(cl_paper, "Literal reading (`cl_paper`)"));
    let _ = writeln!(
        s,
        "- The independent prototype's best (READING.md): mean 0.83 × at 50 000 iterations, 0.94 × over the last three checkpoints, about 40 000 rules."
    );
    if !cl.runs.is_empty() {
        let yes_no = |b: bool| if b { "yes" } else { "no" };
        let _ = writeln!(
            s,
            "- Against the goal, for `cl`: mean below the PID's: {}; mean below the prototype's 0.83 ×: {}; last three checkpoints below its 0.94 ×: {}; fewer rules than its 40 000: {}.",
            yes_no(cl.ratio_mean < 1.0),
            yes_no(cl.ratio_mean < 0.83),
            yes_no(cl.ratio_last3 < 0.94),
            yes_no(cl.rules_mean < 40_000.0)
        );
    }
    let _ = writeln!(
        s,
        "- These are the runs of one master seed ({}); the mean of ten runs varies a lot from one master seed to another, the median run much less (`docs/reproduction.md`); `cargo xtask reproduce --seed S` runs another.",
        r.seed
    );
    for lr in &r.learners {
        for f in &lr.failed {
            let _ = writeln!(
                s,
                "- **{} run {} failed** (seed {}): {}",
                lr.name, f.run, f.seed, f.error
            );
        }
    }
    s.push('\n');

    let _ = writeln!(s, "## Paper and ours\n");
    let _ = writeln!(
        s,
        "| quantity | paper | ours, recommended (`cl`) | ours, literal (`cl_paper`) |"
    );
    let _ = writeln!(s, "|---|---|---|---|");
    let _ = writeln!(
        s,
        "| PID MSE (rad²) | {} | {} | same PID |",
        e(p.pid_mse),
        e(r.pid.mse)
    );
    let _ = writeln!(
        s,
        "| CL mean MSE (rad²) | {} | {} | {} |",
        e(p.cl_mse_mean),
        e(cl.mse_mean),
        e(cl_paper.mse_mean)
    );
    let _ = writeln!(
        s,
        "| CL best MSE (rad²) | {} | {} | {} |",
        e(p.cl_mse_best),
        e(cl.mse_best),
        e(cl_paper.mse_best)
    );
    let _ = writeln!(
        s,
        "| CL median MSE (rad²) | – | {} | {} |",
        e(cl.mse_median),
        e(cl_paper.mse_median)
    );
    let _ = writeln!(
        s,
        "| CL worst MSE (rad²) | – | {} | {} |",
        e(cl.mse_worst),
        e(cl_paper.mse_worst)
    );
    let _ = writeln!(
        s,
        "| mean CL / PID | {} | {} | {} |",
        x(p.cl_mse_mean / p.pid_mse),
        x(cl.ratio_mean),
        x(cl_paper.ratio_mean)
    );
    let _ = writeln!(
        s,
        "| best CL / PID | {} | {} | {} |",
        x(p.cl_mse_best / p.pid_mse),
        x(cl.ratio_best),
        x(cl_paper.ratio_best)
    );
    let _ = writeln!(
        s,
        "| mean of the last 3 checkpoints / PID | – | {} | {} |",
        x(cl.ratio_last3),
        x(cl_paper.ratio_last3)
    );
    let _ = writeln!(
        s,
        "| mean number of rules | {:.0} | {:.0} | {:.0} |",
        p.rules_total, cl.rules_mean, cl_paper.rules_mean
    );
    let _ = writeln!(
        s,
        "| possible situations × actions | about {:.0}E3 | {} (computed) | same |",
        p.situations_total / 1e3,
        r.situations_total
    );
    let _ = writeln!(
        s,
        "| first acceptable iteration | about {} (Figure 3) | {} | {} |",
        p.acceptable_iteration,
        opt(cl.acceptable_iteration),
        opt(cl_paper.acceptable_iteration)
    );
    let _ = writeln!(
        s,
        "\n\"First acceptable iteration\": the first checkpoint from which on the mean evaluation MSE over the runs stays at or below {} × the PID's.\n",
        r.protocol.acceptable_factor
    );

    let _ = writeln!(
        s,
        "## PID baseline (Ziegler–Nichols, second method, on the arm)\n"
    );
    let _ = writeln!(
        s,
        "| K_u (V/rad) | T_u (s) | K_p (V/rad) | T_i (s) | T_d (s) | MSE (rad²) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    let _ = writeln!(
        s,
        "| {:.2} | {:.4} | {:.2} | {:.4} | {:.4} | {} |\n",
        r.pid.ku,
        r.pid.tu,
        r.pid.kp,
        r.pid.ti,
        r.pid.td,
        e(r.pid.mse)
    );

    let _ = writeln!(
        s,
        "## Table 2: mean number of rules by detector combination\n"
    );
    let _ = writeln!(s, "| detectors | paper | ours, `cl` | ours, `cl_paper` |");
    let _ = writeln!(s, "|---|---|---|---|");
    let paper_keys: Vec<String> = {
        let mut k: Vec<String> = vec!["order 1".into()];
        for key in [
            "e_theta0+e_theta_dot",
            "e_theta+e_theta_dot",
            "e_theta0+e_theta_int",
            "e_theta+e_theta_int",
            "e_theta_dot+e_theta_int",
            "e_theta0+e_theta_dot+e_theta_int",
            "e_theta+e_theta_dot+e_theta_int",
        ] {
            k.push(key.into());
        }
        k
    };
    let _ = writeln!(
        s,
        "| order 1 | {:.0} | {:.0} | {:.0} |",
        p.rules_by_detectors.get("order 1").copied().unwrap_or(0.0),
        order1(cl),
        order1(cl_paper)
    );
    for key in table2_rows(&[cl, cl_paper], &paper_keys) {
        let pv = p
            .rules_by_detectors
            .get(&key)
            .map_or("–".into(), |v| format!("{v:.0}"));
        let a = cl.rules_by_detectors.get(&key).copied().unwrap_or(0.0);
        let b = cl_paper
            .rules_by_detectors
            .get(&key)
            .copied()
            .unwrap_or(0.0);
        let _ = writeln!(
            s,
            "| {{{}}} | {pv} | {a:.0} | {b:.0} |",
            key.replace('+', ", ")
        );
    }
    let _ = writeln!(
        s,
        "| total | {:.0} | {:.0} | {:.0} |\n",
        p.rules_total, cl.rules_mean, cl_paper.rules_mean
    );

    let _ = writeln!(s, "## Checkpoint curve: evaluation MSE during training\n");
    let _ = writeln!(
        s,
        "Greedy policy on the evaluation reference; MSE in rad², ratio to the PID's in parentheses.\n"
    );
    let _ = writeln!(
        s,
        "| iteration | `cl` mean | `cl` median | `cl` min–max | `cl` rules | `cl_paper` mean | `cl_paper` median | `cl_paper` rules |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    let n = cl.checkpoints.len().max(cl_paper.checkpoints.len());
    for i in 0..n {
        let a = cl.checkpoints.get(i);
        let b = cl_paper.checkpoints.get(i);
        let it = a.or(b).map_or(0, |c| c.iteration);
        let cell =
            |c: Option<f64>| c.map_or("–".into(), |v| format!("{} ({})", e(v), x(v / r.pid.mse)));
        let _ = writeln!(
            s,
            "| {it} | {} | {} | {} | {} | {} | {} | {} |",
            cell(a.map(|c| c.mse.mean)),
            cell(a.map(|c| c.mse.median)),
            a.map_or("–".into(), |c| format!(
                "{}–{}",
                e(c.mse.min),
                e(c.mse.max)
            )),
            a.map_or("–".into(), |c| format!("{:.0}", c.rules_mean)),
            cell(b.map(|c| c.mse.mean)),
            cell(b.map(|c| c.mse.median)),
            b.map_or("–".into(), |c| format!("{:.0}", c.rules_mean)),
        );
    }
    s.push('\n');

    let _ = writeln!(s, "## Runs\n");
    let _ = writeln!(
        s,
        "| configuration | run | seed | final MSE (rad²) | / PID | rules |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for lr in &r.learners {
        for run in &lr.runs {
            let _ = writeln!(
                s,
                "| `{}` | {} | {} | {} | {} | {} |",
                lr.name,
                run.run,
                run.seed,
                e(run.mse),
                x(run.mse / r.pid.mse),
                run.rules_total
            );
        }
    }
    s.push('\n');

    let _ = writeln!(s, "## Figures\n");
    let _ = writeln!(
        s,
        "- Figure 2, the reference and the position errors of the PID and of the best `cl` run: ![Figure 2](figure2.svg)"
    );
    let _ = writeln!(
        s,
        "- Figure 3, the average reward per iteration during training: ![Figure 3](figure3.svg)"
    );
    let _ = writeln!(s, "- The checkpoint curve: ![Checkpoints](checkpoints.svg)");
    let _ = writeln!(
        s,
        "\nCSV: `learning_curves.csv`, `checkpoints.csv`, `eval_traces.csv`; each run's result: `runs/<config>-<k>.json`.\n"
    );

    decisions(&mut s, &r.task);
    let _ = writeln!(
        s,
        "- Reward r = −|e_θ| (equation 7) with the wrapped error after each action; one endless training episode per run, no resets."
    );
    let _ = writeln!(
        s,
        "- The learner configurations are recorded in full in `report.json` (each entry of `learners`, field `learner`); their completions are explained in `docs/algorithm.md`."
    );
    Ok(s)
}

/// A configuration value as `report.json` writes it.
fn json<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_string(v).unwrap_or_else(|_| "?".into())
}

/// The section "Decisions that shape these numbers": the task's reference, training reference, wrapping and integral.
fn decisions(s: &mut String, t: &TaskConfig) {
    let _ = writeln!(s, "## Decisions that shape these numbers\n");
    let r = &t.reference;
    let _ = writeln!(
        s,
        "- Reference: logistic transitions of steepness {} 1/s centred in segments of {}–{} s, targets uniform in [{}, {}] rad; calibrated so that the PID's MSE is of the paper's order.",
        json(&r.steepness),
        json(&r.duration_min),
        json(&r.duration_max),
        json(&r.target_min),
        json(&r.target_max)
    );
    let training = match &t.training_reference {
        Some(tr) => format!(
            "the same shape with targets uniform in [{}, {}] rad and segments of {}–{} s (the evaluation reference stays as above)",
            json(&tr.target_min),
            json(&tr.target_max),
            json(&tr.duration_min),
            json(&tr.duration_max)
        ),
        None => "the same distribution as the evaluation reference".into(),
    };
    let _ = writeln!(s, "- Training reference: {training}.");
    let _ = writeln!(
        s,
        "- Position error wrapped to (−π, π]: {}.",
        json(&t.wrap_position_error)
    );
    let integral_max = t
        .detectors
        .iter()
        .find(|d| d.signal == Signal::IntegralError)
        .map_or("?".into(), |d| json(&d.max));
    let _ = writeln!(
        s,
        "- Integral of the position error: integrator clamp {} rad·s, leak {} 1/s; detector range ±{integral_max} rad·s.",
        json(&t.integral.clamp),
        json(&t.integral.leak),
    );
}
