//! cl-report: the written outputs of the experiments of `cl-experiment` — Markdown reports, figures, CSV files and
//! the golden-copy checks.
//!
//! `plotters` and the embedded font (DejaVu Sans, `assets/`) live here and nowhere else, so the task and the
//! experiments build without them.
//!
//! - [`write_outputs`]: a reproduction's `report.json`, `REPORT.md`, figures and CSV files; [`bless`] and [`check`]:
//!   the golden copy (`--bless`, `--check`).
//! - [`write_comparison`]: the comparison's `comparison.json`, `COMPARISON.md` and figures.
//! - [`write_sweep_report`]: a merged sweep's `report.json`, `REPORT.md` and profile figure.
//! - [`draw_pareto`]: the rule-economy figure from its committed data.
//! - [`draw_suite`]: the benchmark suite's figure across tasks ([`SuiteFigure`]).

mod compare_figures;
mod compare_markdown;
mod figures;
mod golden;
mod markdown;
mod opening;
mod output;
mod pareto_figure;
mod set_tables;
mod suite_figure;
mod sweep_markdown;

use std::path::{Path, PathBuf};

use bench_base::error::BenchError;
use bench_base::{write_atomic, write_json};
use cl_compare::CompareOutcome;
use cl_sweep::pareto::ParetoData;
use cl_sweep::sweep::SweepReport;

pub use golden::{bless, check};
pub use output::write_outputs;
pub use suite_figure::SuiteFigure;

/// Writes `comparison.json`, `COMPARISON.md` and the figures (`curves`, `reference`, as SVG and PNG) into `dir`,
/// each file atomically.
///
/// # Errors
/// [`BenchError::Io`] or [`BenchError::Figure`] naming the file.
pub fn write_comparison(dir: &Path, outcome: &CompareOutcome) -> Result<(), BenchError> {
    std::fs::create_dir_all(dir).map_err(|e| BenchError::io(dir, e))?;
    write_json(&dir.join("comparison.json"), &outcome.comparison)?;
    write_atomic(
        &dir.join("COMPARISON.md"),
        compare_markdown::comparison_markdown(&outcome.comparison).as_bytes(),
    )?;
    compare_figures::curves_figure(&dir.join("curves"), &outcome.comparison)?;
    compare_figures::reference_figure(
        &dir.join("reference"),
        &outcome.comparison,
        &outcome.traces,
    )?;
    Ok(())
}

/// Writes the sweep report into `out`: `report.json`, `REPORT.md` and the test set's performance profile.
///
/// # Errors
/// I/O or figure errors.
pub fn write_sweep_report(out: &Path, report: &SweepReport) -> Result<Vec<PathBuf>, BenchError> {
    let json = out.join("report.json");
    write_json(&json, report)?;
    let md = out.join("REPORT.md");
    write_atomic(&md, sweep_markdown::markdown(report).as_bytes())?;
    let mut files = vec![json, md];
    files.extend(sweep_markdown::profile(out, report)?);
    Ok(files)
}

/// Draws the rule-economy figure from `data` into `<base>.svg` and `<base>.png`: the test set's IQM (left) and mean
/// (right) ratio against the mean rules, every point with its interval, the front of each panel joined, and the
/// paper's point.
///
/// # Errors
/// [`BenchError::Figure`] if drawing fails, [`BenchError::Io`] if a file cannot be written.
pub fn draw_pareto(base: &Path, data: &ParetoData) -> Result<Vec<PathBuf>, BenchError> {
    pareto_figure::render_front(base, data)
}

/// Draws the benchmark suite's figure into `<base>.svg` and `<base>.png`: each method's IQM of the normalised score
/// with its interval, the probability-of-improvement matrix, and the score distributions with their bands.
///
/// # Errors
/// [`BenchError::Figure`] if drawing fails, [`BenchError::Io`] if a file cannot be written.
pub fn draw_suite(base: &Path, figure: &SuiteFigure) -> Result<Vec<PathBuf>, BenchError> {
    suite_figure::render_suite(base, figure)
}
