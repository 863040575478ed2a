//! The Markdown tables of the held-out figures, shared by `REPORT.md` and the sweep report:
//! one column per learner, one row per statistic, each with its 95 % interval.

use std::fmt::Write as _;

use eval_stats::Estimate;

use cl_experiment::held_out::{BootstrapRecord, SetReport};

/// One column of a table: a learner's name and its figures on the set.
pub(crate) struct Column<'a> {
    /// The learner's name.
    pub name: &'a str,
    /// Its figures.
    pub set: &'a SetReport,
}

/// `point [lower, upper]`, two decimals; `–` for a non-finite point.
pub(crate) fn with_interval(e: &Estimate) -> String {
    if e.point.is_finite() {
        format!(
            "{:.2} [{:.2}, {:.2}]",
            e.point, e.interval.lower, e.interval.upper
        )
    } else {
        "–".into()
    }
}

/// The table of `columns`, with the paper's figure in the first column where it has one (`paper_mean`: its mean ratio).
pub(crate) fn set_table(s: &mut String, columns: &[Column<'_>], paper_mean: Option<f64>) {
    let paper = paper_mean.is_some();
    let _ = write!(s, "| ratio to the PID (lower is better) |");
    if paper {
        let _ = write!(s, " paper (its one reference) |");
    }
    for c in columns {
        let _ = write!(s, " `{}` |", c.name);
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "|---|{}{}",
        if paper { "---|" } else { "" },
        "---|".repeat(columns.len())
    );
    type Pick = fn(&SetReport) -> Option<String>;
    let rows: [(&str, Option<f64>, Pick); 6] = [
        ("IQM", None, |r| r.summary.map(|s| with_interval(&s.iqm))),
        ("mean", paper_mean, |r| {
            r.summary.map(|s| with_interval(&s.mean))
        }),
        ("median", None, |r| {
            r.summary.map(|s| with_interval(&s.median))
        }),
        ("probability of improvement (ratio < 1)", None, |r| {
            r.summary
                .map(|s| with_interval(&s.probability_of_improvement))
        }),
        ("worst run–reference pair", None, |r| {
            let (s, w) = (r.summary?, r.worst_run?);
            Some(format!(
                "{:.2} (master seed {}, run {}, reference seed {})",
                s.worst.value,
                w.master_seed,
                w.run,
                r.reference_seeds.get(s.worst.cell.reference)?
            ))
        }),
        ("runs scored (failed)", None, |r| {
            Some(format!("{} ({})", r.rows.len(), r.failed))
        }),
    ];
    for (label, paper_value, pick) in rows {
        let _ = write!(s, "| {label} |");
        if paper {
            let _ = write!(
                s,
                " {} |",
                paper_value.map_or_else(|| "–".into(), |v| format!("{v:.2}"))
            );
        }
        for c in columns {
            let _ = write!(s, " {} |", pick(c.set).unwrap_or_else(|| "–".into()));
        }
        let _ = writeln!(s);
    }
    s.push('\n');
}

/// The sentence that says where a set's figures come from and how their intervals were computed.
pub(crate) fn provenance(s: &mut String, set: &SetReport, bootstrap: &BootstrapRecord) {
    let first = set.reference_seeds.first().copied().unwrap_or(0);
    let last = set.reference_seeds.last().copied().unwrap_or(0);
    let _ = writeln!(
        s,
        "The {} set: {} references (seeds {first}–{last}), each drawn as the Figure 2 reference is. Each cell is a run's final MSE on reference j divided by the PID's MSE on reference j; intervals are 95 % stratified bootstrap intervals (runs resampled within each reference; {} resamples, seed {}).\n",
        set.set.as_str(),
        set.reference_seeds.len(),
        bootstrap.resamples,
        bootstrap.seed
    );
}
