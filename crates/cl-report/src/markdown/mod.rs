//! The Markdown report, `REPORT.md`: the paper's figures and ours side by side, one function per section.

use std::fmt::Write as _;

mod paper;

use crate::opening::{Named, headline, opening};
use crate::set_tables::{Column, provenance, set_table, with_interval};
use arm_task::config::{Signal, TaskConfig};
use arm_task::reference::SetName;
use bench_base::error::BenchError;
use cl_experiment::report::{LearnerReport, PaperFigures, Report};
use paper::{paper_and_ours, pid_baseline, table2};

/// The best result of an independent prototype of the algorithm, run on a similar task before this implementation:
/// the goal the recommended configuration is held against.
struct Prototype {
    /// Mean MSE over the runs at 50 000 iterations, as a ratio to the PID's.
    ratio_mean: f64,
    /// Mean MSE over the last three checkpoints, as a ratio to the PID's.
    ratio_last3: f64,
    /// Rules at the end of a run, about.
    rules: f64,
}

const PROTOTYPE: Prototype = Prototype {
    ratio_mean: 0.83,
    ratio_last3: 0.94,
    rules: 40_000.0,
};

/// `v` rounded, with a space between groups of three digits (7 457, 40 000).
fn grouped(v: f64) -> String {
    let digits = format!("{:.0}", v.abs());
    let mut out = String::new();
    for (i, ch) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(ch);
    }
    if v < 0.0 { format!("-{out}") } else { out }
}

/// What every section reads: the report, the paper's figures and the two headline learner reports
/// ([`headline`]: `main` the one the report is about, `other` the one it is set against; whatever their names).
#[derive(Clone, Copy)]
struct Sections<'a> {
    r: &'a Report,
    p: &'a PaperFigures,
    main: &'a LearnerReport,
    other: &'a LearnerReport,
    names: [Named<'a>; 2],
}

/// The Markdown report: the paper's numbers and ours side by side.
///
/// # Errors
/// [`BenchError::MissingLearner`] if the report holds fewer than two learners.
pub fn markdown(r: &Report) -> Result<String, BenchError> {
    let names = headline(r)?;
    let c = Sections {
        r,
        p: &r.paper,
        main: names[0].report,
        other: names[1].report,
        names,
    };
    let mut s = String::new();
    header(&mut s, &c);
    held_out(&mut s, &c);
    verdict(&mut s, &c);
    paper_and_ours(&mut s, &c);
    pid_baseline(&mut s, &c);
    table2(&mut s, &c);
    checkpoint_curve(&mut s, &c);
    runs(&mut s, &c);
    figures(&mut s, &c);
    Ok(s)
}

/// The title, the protocol and the evaluation.
fn header(s: &mut String, c: &Sections<'_>) {
    let Sections { r, .. } = *c;
    let _ = writeln!(s, "# Reproduction of Agostini & Celaya (2005): results\n");
    opening(s, c.names);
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
        "Figure 2 reference: one fixed reference of {:.1} s ({} control periods), the same for every run and for the PID; every section after the held-out figures comes from it.",
        r.protocol.eval_duration, r.protocol.eval_steps
    );
    let _ = writeln!(s, "Wall time: {:.1} s.", r.wall_seconds);
    let _ = writeln!(
        s,
        "How the experiment is set up and why: `docs/reproduction.md`; the fields of `report.json`: `docs/report-schema.md`.\n"
    );
}

/// The held-out figures: the test set first, with the paper's figure beside them, then the tuning set.
fn held_out(s: &mut String, c: &Sections<'_>) {
    let Sections { r, .. } = *c;
    for (set, title) in [
        (
            SetName::Test,
            "## Test set (held out: no choice looks at it)",
        ),
        (
            SetName::Tuning,
            "## Tuning set (what parameter choices look at)",
        ),
    ] {
        let columns: Vec<Column<'_>> = r
            .learners
            .iter()
            .filter_map(|lr| {
                Some(Column {
                    name: &lr.name,
                    set: lr.sets.iter().find(|x| x.set == set)?,
                })
            })
            .collect();
        let Some(first) = columns.first() else {
            continue;
        };
        let _ = writeln!(
            s,
            "{title}
"
        );
        provenance(s, first.set, &r.bootstrap);
        if r.master_seeds.len() > 1 {
            let _ = writeln!(
                s,
                "Runs of {} master seeds ({}–{}) are pooled; the sections after this one show the first master seed's runs.\n",
                r.master_seeds.len(),
                r.master_seeds[0],
                r.master_seeds[r.master_seeds.len() - 1]
            );
        }
        set_table(s, &columns, None);
        if set == SetName::Test {
            let _ = writeln!(
                s,
                "The paper has no figures on these references (its figures are for its one reference, set beside ours from the verdict on); the performance profile of the test set: ![Performance profile](profile.svg)\n"
            );
        }
    }
}

/// The verdict: each headline configuration against the PID, the paper and the prototype; failed runs.
fn verdict(s: &mut String, c: &Sections<'_>) {
    let Sections {
        r,
        p,
        main,
        other,
        names,
    } = *c;
    let _ = writeln!(
        s,
        "## Verdict on the Figure 2 reference (the paper's protocol: its one reference)\n"
    );
    let (paper_ratio, paper_rules) = (x(p.cl_mse_mean / p.pid_mse), grouped(p.rules_total));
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
            "- {label}: mean MSE {} × the PID's ({rel} it; the paper: {paper_ratio} ×), best {} ×, median {} ×, worst {} ×; over the last three checkpoints {} ×; {:.0} rules on average (the paper: {paper_rules}).",
            x(lr.ratio_mean),
            x(lr.ratio_best),
            x(lr.ratio_median),
            x(lr.ratio_worst),
            x(lr.ratio_last3),
            lr.rules_mean
        )
    };
    let _ = writeln!(s, "{}", verdict(main, &names[0].label()));
    let _ = writeln!(s, "{}", verdict(other, &names[1].label()));
    let q = &PROTOTYPE;
    let _ = writeln!(
        s,
        "- The best of an independent prototype of the algorithm (a similar task, before this implementation): mean {} × at 50 000 iterations, {} × over the last three checkpoints, about {} rules.",
        x(q.ratio_mean),
        x(q.ratio_last3),
        grouped(q.rules)
    );
    if !main.runs.is_empty() {
        let yes_no = |b: bool| if b { "yes" } else { "no" };
        let _ = writeln!(
            s,
            "- Against the goal, for `{}`: mean below the PID's: {}; mean below the prototype's {} ×: {}; last three checkpoints below its {} ×: {}; fewer rules than its {}: {}.",
            main.name,
            yes_no(main.ratio_mean < 1.0),
            x(q.ratio_mean),
            yes_no(main.ratio_mean < q.ratio_mean),
            x(q.ratio_last3),
            yes_no(main.ratio_last3 < q.ratio_last3),
            grouped(q.rules),
            yes_no(main.rules_mean < q.rules)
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
}

/// The evaluation MSE at each checkpoint.
fn checkpoint_curve(s: &mut String, c: &Sections<'_>) {
    let Sections { r, main, other, .. } = *c;
    let _ = writeln!(s, "## Checkpoint curve: evaluation MSE during training\n");
    let _ = writeln!(
        s,
        "Greedy policy on the Figure 2 reference; MSE in rad², ratio to the PID's in parentheses. Mean and median over the first master seed's runs; IQM of the ratio to the PID over every master seed's runs ({} in all for `{}`), with its 95 % bootstrap interval (runs resampled with their whole curves).\n",
        main.sets
            .first()
            .map_or(main.runs.len(), |set| set.rows.len()),
        main.name
    );
    let (a, b) = (&main.name, &other.name);
    let _ = writeln!(
        s,
        "| iteration | `{a}` mean | `{a}` median | `{a}` IQM / PID | `{a}` rules | `{b}` mean | `{b}` median | `{b}` IQM / PID | `{b}` rules |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    let n = main.checkpoints.len().max(other.checkpoints.len());
    for i in 0..n {
        let a = main.checkpoints.get(i);
        let b = other.checkpoints.get(i);
        let it = a.or(b).map_or(0, |c| c.iteration);
        let cell =
            |c: Option<f64>| c.map_or("–".into(), |v| format!("{} ({})", e(v), x(v / r.pid.mse)));
        let band = |l: &LearnerReport| {
            l.checkpoint_bands
                .iter()
                .find(|b| b.iteration == it)
                .map_or("–".into(), |b| with_interval(&b.iqm))
        };
        let _ = writeln!(
            s,
            "| {it} | {} | {} | {} | {} | {} | {} | {} | {} |",
            cell(a.map(|c| c.mse.mean)),
            cell(a.map(|c| c.mse.median)),
            band(main),
            a.map_or("–".into(), |c| format!("{:.0}", c.rules_mean)),
            cell(b.map(|c| c.mse.mean)),
            cell(b.map(|c| c.mse.median)),
            band(other),
            b.map_or("–".into(), |c| format!("{:.0}", c.rules_mean)),
        );
    }
    s.push('\n');
}

/// Every run's final MSE and rule count.
fn runs(s: &mut String, c: &Sections<'_>) {
    let Sections { r, .. } = *c;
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
                run.scores.memory.rules_total
            );
        }
    }
    s.push('\n');
}

/// The figures, the CSV files and the decisions behind the numbers.
fn figures(s: &mut String, c: &Sections<'_>) {
    let Sections { r, .. } = *c;
    let _ = writeln!(s, "## Figures\n");
    let _ = writeln!(
        s,
        "- Figure 2, the reference and the position errors of the PID and of the best `{}` run: ![Figure 2](figure2.svg)",
        c.main.name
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

    decisions(s, &r.task);
    let _ = writeln!(
        s,
        "- Reward r = −|e_θ| (equation 7) with the wrapped error after each action; one endless training episode per run, no resets."
    );
    let _ = writeln!(
        s,
        "- The learner configurations are recorded in full in `report.json` (each entry of `learners`, field `learner`); their completions are explained in `docs/algorithm.md`."
    );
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

#[cfg(test)]
mod tests {
    use super::markdown;
    use cl_experiment::report::Report;

    fn golden(file: &str) -> String {
        let path = format!(
            "{}/../../docs/results/quick/{file}",
            env!("CARGO_MANIFEST_DIR")
        );
        std::fs::read_to_string(&path).expect(&path)
    }

    /// The report names its configurations by their place and their preset, never by the names `cl` and `cl_paper`:
    /// renamed, the same runs give the same report with the new names.
    #[test]
    fn the_report_does_not_depend_on_the_configurations_names() {
        let mut r: Report = serde_json::from_str(&golden("report.json")).unwrap();
        let md = golden("REPORT.md");
        assert_eq!(markdown(&r).unwrap(), md);
        r.learners[0].name = "mine".into();
        r.learners[1].name = "theirs".into();
        let renamed = md
            .replace("`cl_paper`", "`theirs`")
            .replace("`cl`", "`mine`");
        assert_ne!(renamed, md);
        assert_eq!(markdown(&r).unwrap(), renamed);
    }
}
