//! Running the suite by shards, merging the shards into its report, writing the report, checking it against a golden
//! copy.
//!
//! A shard's output directory holds one directory per task, `<out>/<task>/cells/`, each the shard's cells of that
//! task's grid (cell `i` of every task's grid is shard `i mod N`'s). The merged report is written as `suite.json`,
//! `SUITE.md` and the figure `suite.svg` / `suite.png`. None of them holds a timing, so the same plan gives the same
//! bytes however it was sharded.

use std::path::{Path, PathBuf};

use bench_base::BenchError;
use cl_report::{SuiteFigure, draw_suite};
use cl_sweep::grid::Shard;
use serde_json::Value;

use crate::entry::{Plan, SuiteTask};
use crate::markdown::markdown;
use crate::report::SuiteReport;

/// Runs the cells of `shard` of every task of `tasks` into `out`; returns the cell files, task after task.
///
/// # Errors
/// As [`SuiteTask::run_shard`].
pub fn run_shard(
    tasks: &[Box<dyn SuiteTask>],
    plan: &Plan,
    shard: Shard,
    out: &Path,
) -> Result<Vec<PathBuf>, BenchError> {
    let mut files = Vec::new();
    for task in tasks {
        files.extend(task.run_shard(plan, shard, out)?);
    }
    Ok(files)
}

/// Merges the shard directories `dirs` into the suite's report.
///
/// # Errors
/// As [`SuiteTask::merge`] and [`SuiteReport::new`].
pub fn merge(
    tasks: &[Box<dyn SuiteTask>],
    plan: &Plan,
    dirs: &[PathBuf],
) -> Result<SuiteReport, BenchError> {
    let results = tasks
        .iter()
        .map(|t| t.merge(plan, dirs))
        .collect::<Result<Vec<_>, _>>()?;
    SuiteReport::new(plan, results)
}

/// Writes `suite.json`, `SUITE.md` and the figure `suite.{svg,png}` into `out`; returns the files.
///
/// # Errors
/// I/O and figure errors, naming the file.
pub fn write(out: &Path, report: &SuiteReport) -> Result<Vec<PathBuf>, BenchError> {
    std::fs::create_dir_all(out).map_err(|e| BenchError::io(out, e))?;
    let json = out.join("suite.json");
    bench_base::write_json(&json, report)?;
    let md = out.join("SUITE.md");
    bench_base::write_atomic(&md, markdown(report).as_bytes())?;
    let c = &report.cross;
    let figure = SuiteFigure {
        title: format!(
            "The suite's {} tasks ({}), normalised score: 0 = simple baseline, 1 = model-based reference",
            c.tasks.len(),
            if report.plan.quick { "quick" } else { "full" }
        ),
        methods: c.methods.iter().map(|m| m.name.clone()).collect(),
        iqm: c.methods.iter().map(|m| m.iqm).collect(),
        improvement: c.improvement.clone(),
        distributions: c
            .methods
            .iter()
            .map(|m| m.score_distribution.clone())
            .collect(),
    };
    let mut files = vec![json, md];
    files.extend(draw_suite(&out.join("suite"), &figure)?);
    Ok(files)
}

/// Copies `files` into `golden`.
///
/// # Errors
/// I/O errors, naming the file.
pub fn bless(files: &[PathBuf], golden: &Path) -> Result<(), BenchError> {
    std::fs::create_dir_all(golden).map_err(|e| BenchError::io(golden, e))?;
    for file in files {
        let name = file.file_name().unwrap_or_default();
        let to = golden.join(name);
        let bytes = std::fs::read(file).map_err(|e| BenchError::io(file, e))?;
        bench_base::write_atomic(&to, &bytes)?;
    }
    Ok(())
}

/// The relative difference two numbers of a golden check may have (floating-point noise, not a changed result).
pub const TOLERANCE: f64 = 1e-9;

/// Compares the report `produced` (a `suite.json`) with `golden/suite.json`: the same fields, strings and numbers
/// within [`TOLERANCE`].
///
/// # Errors
/// [`BenchError::Format`] listing the first differences, with the command that blesses a new golden copy.
pub fn check(produced: &Path, golden: &Path) -> Result<(), BenchError> {
    check_file(produced, &golden.join("suite.json"))
}

/// Compares the JSON file `produced` with the JSON file `golden` as [`check`] does.
///
/// # Errors
/// As [`check`].
pub fn check_file(produced: &Path, golden: &Path) -> Result<(), BenchError> {
    let golden = golden.to_path_buf();
    let read = |p: &Path| -> Result<Value, BenchError> {
        serde_json::from_str(&bench_base::read_text(p)?)
            .map_err(|e| BenchError::format(p, "not JSON", e))
    };
    check_value(&read(produced)?, &read(&golden)?, &golden)
}

/// Compares the JSON value `produced` with `golden` (read from `path`) as [`check`] does.
///
/// # Errors
/// As [`check`], naming `path`.
pub fn check_value(produced: &Value, golden: &Value, path: &Path) -> Result<(), BenchError> {
    let mut differences = Vec::new();
    compare("", produced, golden, &mut differences);
    if differences.is_empty() {
        return Ok(());
    }
    let shown: Vec<String> = differences.iter().take(12).cloned().collect();
    Err(BenchError::invalid(
        path,
        format!(
            "{} difference(s) from the golden copy: {}; if the change is intended, run `cargo xtask suite --quick --bless` (or without --quick for the full one, with --tune for the tuning pass)",
            differences.len(),
            shown.join("; ")
        ),
    ))
}

fn compare(at: &str, a: &Value, b: &Value, out: &mut Vec<String>) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (
                x.as_f64().unwrap_or(f64::NAN),
                y.as_f64().unwrap_or(f64::NAN),
            );
            if (x - y).abs() > TOLERANCE * x.abs().max(y.abs()).max(1e-300) {
                out.push(format!("{at}: {x} (golden {y})"));
            }
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                compare(&format!("{at}[{i}]"), p, q, out);
            }
        }
        (Value::Object(x), Value::Object(y)) if x.len() == y.len() => {
            for (k, p) in x {
                match y.get(k) {
                    Some(q) => compare(&format!("{at}.{k}"), p, q, out),
                    None => out.push(format!("{at}.{k}: not in the golden copy")),
                }
            }
        }
        _ if a == b => {}
        _ => out.push(format!("{at}: {} (golden {})", short(a), short(b))),
    }
}

/// `value` as JSON, cut to 80 characters (an array or object of another length than the golden one's).
fn short(value: &Value) -> String {
    let text = value.to_string();
    match text.char_indices().nth(80) {
        Some((cut, _)) => format!("{}…", &text[..cut]),
        None => text,
    }
}
