//! The sweep report as Markdown (`REPORT.md` of `cl-bench merge`) and its performance-profile figure.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::set_tables::{Column, provenance, set_table};
use arm_task::reference::SetName;
use bench_base::error::BenchError;
use cl_experiment::report::PaperFigures;
use cl_experiment::stats::Spread;
use cl_sweep::sweep::SweepReport;

/// The Markdown sweep report: the test-set table with the paper's figure beside it, the tuning-set table, the Figure 2 reference.
pub fn markdown(r: &SweepReport) -> String {
    let mut s = String::new();
    let seeds = r.spec.seeds;
    let _ = writeln!(s, "# Sweep report\n");
    let _ = writeln!(
        s,
        "{} learner configuration(s) × {} master seeds ({}–{}), {} runs × {} iterations per cell; every cell's runs are pooled per learner.\n",
        r.learners.len(),
        seeds.count,
        seeds.first,
        seeds.first + seeds.count as u64 - 1,
        r.protocol.runs,
        r.protocol.iterations
    );
    let p = PaperFigures::agostini_celaya_2005();
    for (set, title, paper) in [
        (
            SetName::Test,
            "## Test set (held out: no choice looks at it)",
            true,
        ),
        (SetName::Tuning, "## Tuning set", false),
    ] {
        let columns: Vec<Column<'_>> = r
            .learners
            .iter()
            .filter_map(|l| {
                Some(Column {
                    name: &l.name,
                    set: l.sets.iter().find(|x| x.set == set)?,
                })
            })
            .collect();
        let Some(first) = columns.first() else {
            continue;
        };
        let _ = writeln!(s, "{title}\n");
        provenance(&mut s, first.set, &r.bootstrap);
        set_table(&mut s, &columns, paper.then_some(p.cl_mse_mean / p.pid_mse));
        if set == SetName::Test {
            let _ = writeln!(s, "![Performance profile](profile.svg)\n");
        }
    }
    let _ = writeln!(s, "## Figure 2 reference\n");
    let _ = writeln!(
        s,
        "PID MSE {:.3e} rad² (the paper: {:.3e}). Final MSE of every run as a ratio to it (no intervals: one reference):\n",
        r.pid.mse, p.pid_mse
    );
    let _ = writeln!(s, "| learner | runs | mean | median | min | max |");
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for l in &r.learners {
        let ratios: Vec<f64> = l.figure2_mse.iter().map(|m| m / r.pid.mse).collect();
        match Spread::of(&ratios) {
            Some(sp) => {
                let _ = writeln!(
                    s,
                    "| `{}` | {} | {:.2} | {:.2} | {:.2} | {:.2} |",
                    l.name,
                    ratios.len(),
                    sp.mean,
                    sp.median,
                    sp.min,
                    sp.max
                );
            }
            None => {
                let _ = writeln!(s, "| `{}` | 0 | – | – | – | – |", l.name);
            }
        }
    }
    let _ = writeln!(
        s,
        "\nThe fields of `report.json` are described in `docs/report-schema.md` (the sweep report)."
    );
    s
}

/// Draws the test set's performance profile of every learner to `profile.svg` and `profile.png` in `out`.
///
/// # Errors
/// As [`crate::figures::profile_figure`].
pub fn profile(out: &Path, r: &SweepReport) -> Result<Vec<PathBuf>, BenchError> {
    crate::output::test_set_profile(
        out,
        r.learners
            .iter()
            .map(|l| (l.name.as_str(), l.sets.as_slice())),
    )
}
