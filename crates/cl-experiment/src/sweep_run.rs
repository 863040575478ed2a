//! Running a sweep's shard into an output directory, and merging output directories into one sweep report.
//!
//! The output directory is claimed as `reproduce` claims its own (locked, [`OutputDir`]); it holds the specification
//! ([`SPEC_FILE`]) and one file per finished cell (`cells/`), each written atomically as soon as the cell is done,
//! so an interrupted shard loses only its running cell, and running it again keeps the cells already written.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::outdir::{Invocation, OpenMode, OutputDir};
use crate::protocol::{Observer, RunOptions, run_protocol};
use crate::sweep::{
    CELL_FORMAT, CELLS_DIR, Cell, CellPid, CellResult, CellRun, SPEC_FILE, SWEEP_VERSION, Shard,
    SweepReport, SweepSpec, cell_path, merge,
};
use arm_task::error::BenchError;
use arm_task::pid_baseline::{self, PidTuningConfig};
use arm_task::reference::SetName;
use arm_task::task::Task;
use arm_task::{read_text, write_json};

/// Runs the cells of `shard` of `spec` into `out`, keeping the cells an earlier invocation finished there.
///
/// Returns the cell files, of this shard, in cell order.
///
/// # Errors
/// [`BenchError::Config`] for an invalid specification (nothing is written); [`BenchError::Output`] if `out` holds
/// another sweep or is locked; [`BenchError::Tuning`] or [`BenchError::Simulation`] if the PID fails; I/O errors.
pub fn run_shard(
    spec: &SweepSpec,
    shard: Shard,
    out: &Path,
    force: bool,
    observer: &dyn Observer,
) -> Result<Vec<PathBuf>, BenchError> {
    let cells = spec.cells()?;
    let protocol = spec.protocol()?;
    let spec_json = serde_json::to_value(spec).map_err(|e| json_error(out, e))?;
    let invocation = Invocation::new(
        "sweep",
        Vec::new(),
        0,
        serde_json::json!({ "sweep": spec_json }),
    );
    let _dir = OutputDir::open(
        out,
        OpenMode {
            resume: false,
            force,
        },
        &invocation,
    )?;
    claim_spec(out, spec)?;
    let task = Task::new(spec.task()?)?;
    let pid = pid_figures(&task)?;
    let mut files = Vec::new();
    for cell in cells.iter().filter(|c| shard.runs(c.index)) {
        let path = cell_path(out, cell);
        if kept(&path, cell, &protocol.runs)? {
            files.push(path);
            continue;
        }
        let result = run_cell(&task, &pid, cell, &protocol, observer);
        write_json(&path, &result)?;
        files.push(path);
    }
    Ok(files)
}

/// Writes the specification into `out`, or checks that the one there is the same.
fn claim_spec(out: &Path, spec: &SweepSpec) -> Result<(), BenchError> {
    let path = out.join(SPEC_FILE);
    if path.exists() {
        let theirs = read_spec(&path)?;
        if &theirs != spec {
            return Err(BenchError::output(
                out,
                format!(
                    "it holds the cells of another sweep ({SPEC_FILE} differs); use another directory"
                ),
            ));
        }
        return Ok(());
    }
    write_json(&path, spec)
}

fn read_spec(path: &Path) -> Result<SweepSpec, BenchError> {
    serde_json::from_str(&read_text(path)?).map_err(|e| json_error(path, e))
}

fn format_error(path: &Path, message: impl Into<String>) -> BenchError {
    BenchError::invalid(path, message)
}

fn json_error(path: &Path, e: serde_json::Error) -> BenchError {
    BenchError::format(path, "not valid JSON of this sweep", e)
}

/// Whether a finished cell file of this cell is already there (a file of another cell, or corrupt, is an error).
fn kept(path: &Path, cell: &Cell, runs: &usize) -> Result<bool, BenchError> {
    if !path.exists() {
        return Ok(false);
    }
    let r = read_cell(path)?;
    if r.name != cell.name || r.master_seed != cell.master_seed || r.learner != cell.learner {
        return Err(format_error(
            path,
            "this cell file belongs to another cell; remove it",
        ));
    }
    Ok(r.runs.len() + r.failed.len() == *runs)
}

/// Reads one cell file.
///
/// # Errors
/// [`BenchError::Io`] or [`BenchError::Format`] naming the file.
pub fn read_cell(path: &Path) -> Result<CellResult, BenchError> {
    let r: CellResult = serde_json::from_str(&read_text(path)?).map_err(|e| json_error(path, e))?;
    if r.format != CELL_FORMAT {
        return Err(format_error(
            path,
            format!("format {:?}, not {CELL_FORMAT:?}", r.format),
        ));
    }
    Ok(r)
}

/// The PID's figures on the task: tuned once, evaluated on the Figure 2 reference and on both sets.
fn pid_figures(task: &Task) -> Result<CellPid, BenchError> {
    let pid = pid_baseline::tune(task, &PidTuningConfig::default())?;
    Ok(CellPid {
        mse: pid_baseline::evaluate(task, pid.gains)?.mse,
        tuning_mse: pid_baseline::evaluate_set(task, pid.gains, SetName::Tuning)?,
        test_mse: pid_baseline::evaluate_set(task, pid.gains, SetName::Test)?,
    })
}

/// Runs one cell's protocol.
fn run_cell(
    task: &Task,
    pid: &CellPid,
    cell: &Cell,
    protocol: &arm_task::config::ProtocolConfig,
    observer: &dyn Observer,
) -> CellResult {
    let started = Instant::now();
    let protocol = arm_task::config::ProtocolConfig {
        seed: cell.master_seed,
        ..protocol.clone()
    };
    let name = format!("{}.seed{}", cell.name, cell.master_seed);
    let outcome = run_protocol(
        task,
        &name,
        &cell.learner,
        &protocol,
        RunOptions::default(),
        observer,
    );
    CellResult {
        format: CELL_FORMAT.into(),
        version: SWEEP_VERSION,
        name: cell.name.clone(),
        learner: cell.learner.clone(),
        master_seed: cell.master_seed,
        protocol,
        pid: pid.clone(),
        runs: outcome
            .runs
            .iter()
            .map(|r| CellRun {
                run: r.summary.run,
                mse: r.summary.mse,
                tuning_mse: r.summary.tuning_mse.clone(),
                test_mse: r.summary.test_mse.clone(),
                rules_total: r.summary.rules_total,
            })
            .collect(),
        failed: outcome.failed,
        wall_seconds: started.elapsed().as_secs_f64(),
    }
}

/// Merges the cells of the sweep output directories `dirs` (all of one specification) into the sweep report.
///
/// # Errors
/// [`BenchError::Format`] if the directories hold different specifications, a cell is missing or corrupt; as [`merge`].
pub fn merge_dirs(dirs: &[PathBuf]) -> Result<SweepReport, BenchError> {
    let Some(first) = dirs.first() else {
        return Err(BenchError::config(
            "DIR",
            "(none)",
            "at least one sweep output directory",
        ));
    };
    let spec = read_spec(&first.join(SPEC_FILE))?;
    let mut results = Vec::new();
    for dir in dirs {
        let path = dir.join(SPEC_FILE);
        if read_spec(&path)? != spec {
            return Err(format_error(
                &path,
                format!(
                    "another sweep than the one of {}",
                    first.join(SPEC_FILE).display()
                ),
            ));
        }
        let cells = dir.join(CELLS_DIR);
        let mut names: Vec<PathBuf> = match std::fs::read_dir(&cells) {
            Ok(entries) => entries
                .filter_map(Result::ok)
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "json"))
                .collect(),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
            Err(e) => return Err(BenchError::io(&cells, e)),
        };
        names.sort();
        for p in names {
            results.push(read_cell(&p)?);
        }
    }
    merge(&spec, results)
}
