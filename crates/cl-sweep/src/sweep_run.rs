//! Running a sweep's shard into an output directory, and merging output directories into one sweep report, on the
//! grid's machinery ([`crate::grid`]: the cells, the shards, the locked directory, kept and resumed cells, the
//! collection of the shards' cell files), whose cells here are the protocols of learner configurations on the arm.
//!
//! The output directory is claimed as `reproduce` claims its own (locked, [`OutputDir`]); it holds the specification
//! ([`SPEC_FILE`]) and one file per finished cell (`cells/<learner>-seed<seed>.json`), each written atomically as
//! soon as the cell is done. The running cell's runs save their state at each of the protocol's checkpoints in
//! `cells/<learner>-seed<seed>.runs/` ([`RunFiles`]), so an interrupted shard loses only the iterations since the
//! last checkpoint: running it again keeps the cells already written and resumes the running one exactly.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::grid::{
    CellWork, GridCell, Shard, collect, grid_cells, run_cell_locked, run_shard_locked,
};
use crate::sweep::{
    CELL_FORMAT, CELLS_DIR, Cell, CellPid, CellResult, CellRun, SPEC_FILE, SWEEP_VERSION,
    SweepReport, SweepSpec, belongs, summarize,
};
use arm_task::config::TaskConfig;
use arm_task::pid_baseline::{self, PidTuningConfig};
use arm_task::reference::SetName;
use arm_task::task::Task;
use bench_base::ProtocolConfig;
use bench_base::error::BenchError;
use bench_base::{read_text, write_json};
use cl_experiment::outdir::{Invocation, OpenMode, OutputDir};
use cl_experiment::protocol::{
    CheckpointInterval, Events, Observer, RunOptions, RunResult, RunStore, Saved, run_protocol,
};
use cl_experiment::run_files::RunFiles;
use cl_results::report::{Checkpoint, FailedRun};

/// Runs the cells of `shard` of `spec` into `out`, keeping the cells an earlier invocation finished there and
/// resuming the running ones from their runs' checkpoints.
///
/// Returns the cell files, of this shard, in cell order.
///
/// # Errors
/// [`BenchError::Config`] for an invalid specification (nothing is written); [`BenchError::Output`] if `out` holds
/// another sweep or is locked; [`BenchError::Controller`] or [`BenchError::Simulation`] if the PID fails; I/O errors.
pub fn run_shard(
    spec: &SweepSpec,
    shard: Shard,
    out: &Path,
    force: bool,
    observer: &dyn Observer,
) -> Result<Vec<PathBuf>, BenchError> {
    let (_dir, work) = open(spec, out, force, observer)?;
    run_shard_locked(&work, &work.grid, shard, out)
}

/// Runs cell `cell` of `spec` into `out` (resuming it there), stopping its runs after `stop` checkpoints if given.
///
/// Returns its cell file once it is finished (`None` when it stopped first, its runs' checkpoints saved); a whole cell
/// file already in `out` is kept.
///
/// # Errors
/// As [`run_shard`]; [`BenchError::Config`] for an index out of range.
pub fn run_cell(
    spec: &SweepSpec,
    cell: usize,
    out: &Path,
    stop: Option<usize>,
    observer: &dyn Observer,
) -> Result<Option<PathBuf>, BenchError> {
    let (_dir, work) = open(spec, out, false, observer)?;
    let Some(c) = work.grid.get(cell) else {
        return Err(BenchError::config(
            "cell",
            cell,
            format!("below {}", work.grid.len()),
        ));
    };
    run_cell_locked(&work, c, out, stop)
}

/// Claims `out` for `spec` (locked, its specification written or checked, stale temporaries removed) and tunes the
/// PID on the specification's task.
fn open<'a>(
    spec: &'a SweepSpec,
    out: &Path,
    force: bool,
    observer: &'a dyn Observer,
) -> Result<(OutputDir, ArmCells<'a>), BenchError> {
    let mut work = ArmCells::new(spec)?;
    let spec_json = serde_json::to_value(spec).map_err(|e| json_error(out, e))?;
    let invocation = Invocation::new(
        "sweep",
        Vec::new(),
        0,
        serde_json::json!({ "sweep": spec_json }),
    );
    let dir = OutputDir::open(
        out,
        OpenMode {
            resume: false,
            force,
        },
        &invocation,
    )?;
    cl_experiment::outdir::remove_stale_temporaries(&out.join(CELLS_DIR))?;
    claim_spec(out, spec)?;
    let task = Task::new(work.task.clone())?;
    let pid = pid_figures(&task)?;
    work.runner = Some(Runner {
        task,
        pid,
        observer,
    });
    Ok((dir, work))
}

/// The arm sweep's cells, as the grid's machinery runs and collects them: each is the protocol of one learner
/// configuration under one master seed, beside the PID's figures.
struct ArmCells<'a> {
    cells: Vec<Cell>,
    grid: Vec<GridCell>,
    protocol: ProtocolConfig,
    task: TaskConfig,
    /// What running a cell needs (collecting cells needs none of it).
    runner: Option<Runner<'a>>,
}

/// The task, the PID's figures on it and the observer of the cells' runs.
struct Runner<'a> {
    task: Task,
    pid: CellPid,
    observer: &'a dyn Observer,
}

impl ArmCells<'_> {
    fn new(spec: &SweepSpec) -> Result<Self, BenchError> {
        let cells = spec.cells()?;
        let names: Vec<String> = spec.learners.iter().map(|l| l.name.clone()).collect();
        let seeds: Vec<u64> = spec.seeds.seeds().collect();
        Ok(Self {
            grid: grid_cells(&names, &seeds),
            cells,
            protocol: spec.protocol()?,
            task: spec.task()?,
            runner: None,
        })
    }

    /// The directory of the run files of `cell` while it runs.
    fn runs_dir(out: &Path, cell: &GridCell) -> PathBuf {
        out.join(CELLS_DIR)
            .join(format!("{}-seed{}.runs", cell.agent, cell.master_seed))
    }
}

impl CellWork for ArmCells<'_> {
    type File = CellResult;

    fn cell_path(&self, dir: &Path, cell: &GridCell) -> PathBuf {
        dir.join(CELLS_DIR)
            .join(format!("{}-seed{}.json", cell.agent, cell.master_seed))
    }

    fn is_cell_file(&self, name: &str) -> bool {
        Path::new(name).extension().is_some_and(|x| x == "json")
    }

    fn read(&self, path: &Path) -> Result<CellResult, BenchError> {
        read_cell(path)
    }

    fn key<'f>(&self, file: &'f CellResult) -> (&'f str, u64) {
        (&file.name, file.master_seed)
    }

    fn check(&self, path: &Path, cell: &GridCell, file: &CellResult) -> Result<(), BenchError> {
        check_cell(path, file, &self.protocol, &self.task)?;
        let c = &self.cells[cell.index];
        if !belongs(c, file, &self.protocol) {
            return Err(format_error(
                path,
                format!(
                    "cell {} ({} under master seed {}) written for another specification",
                    c.index, c.name, c.master_seed
                ),
            ));
        }
        Ok(())
    }

    fn is_whole(&self, file: &CellResult) -> bool {
        file.runs.len() + file.failed.len() == self.protocol.runs
    }

    fn same(&self, a: &CellResult, b: &CellResult) -> bool {
        a == &CellResult {
            wall_seconds: a.wall_seconds,
            ..b.clone()
        }
    }

    fn run(
        &self,
        cell: &GridCell,
        out: &Path,
        stop: Option<usize>,
    ) -> Result<Option<CellResult>, BenchError> {
        let Some(runner) = &self.runner else {
            return Err(BenchError::config(
                "cell",
                cell.index,
                "a cell of a sweep opened to run",
            ));
        };
        let store = CellRuns {
            events: runner.observer,
            files: RunFiles::new(Some(Self::runs_dir(out, cell))),
        };
        let dir = Self::runs_dir(out, cell);
        std::fs::create_dir_all(&dir).map_err(|e| BenchError::io(&dir, e))?;
        cl_experiment::outdir::remove_stale_temporaries(&dir)?;
        let stop_after = stop.map(|k| k as u64 * self.protocol.checkpoint_every);
        Ok(run_arm_cell(
            runner,
            &self.cells[cell.index],
            &self.protocol,
            stop_after,
            &store,
        ))
    }

    fn write(&self, path: &Path, file: &CellResult) -> Result<(), BenchError> {
        write_json(path, file)
    }

    fn finish(&self, cell: &GridCell, out: &Path) -> Result<(), BenchError> {
        let dir = Self::runs_dir(out, cell);
        if dir.exists() {
            std::fs::remove_dir_all(&dir).map_err(|e| BenchError::io(&dir, e))?;
        }
        Ok(())
    }
}

/// A running cell's observer: the caller's progress events, its runs' files in the cell's runs directory.
struct CellRuns<'a> {
    events: &'a dyn Observer,
    files: RunFiles,
}

impl Events for CellRuns<'_> {
    fn started(&self, config: &str, run: usize, iterations: u64) {
        self.events.started(config, run, iterations);
    }
    fn progress(&self, config: &str, run: usize, done: u64) {
        self.events.progress(config, run, done);
    }
    fn checkpoint(&self, config: &str, run: usize, checkpoint: &Checkpoint) {
        self.events.checkpoint(config, run, checkpoint);
    }
    fn finished(&self, config: &str, result: &RunResult) {
        self.events.finished(config, result);
    }
    fn kept(&self, config: &str, result: &RunResult) {
        self.events.kept(config, result);
    }
    fn failed(&self, config: &str, failure: &FailedRun) {
        self.events.failed(config, failure);
    }
}

impl RunStore for CellRuns<'_> {
    fn save_result(&self, config: &str, result: &RunResult) -> Result<(), BenchError> {
        self.files.save_result(config, result)
    }
    fn save_state(&self, config: &str, run: usize, text: &str) -> Result<(), BenchError> {
        RunStore::<RunResult>::save_state(&self.files, config, run, text)
    }
    fn save_failure(&self, config: &str, failure: &FailedRun) {
        RunStore::<RunResult>::save_failure(&self.files, config, failure);
    }
    fn saved(&self, config: &str, run: usize) -> Result<Option<Saved>, BenchError> {
        self.files.saved(config, run)
    }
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

/// Runs one cell's protocol (`None` when `stop_after` stopped a run, its checkpoint saved in `store`).
fn run_arm_cell(
    runner: &Runner<'_>,
    cell: &Cell,
    protocol: &ProtocolConfig,
    stop_after: Option<u64>,
    store: &CellRuns<'_>,
) -> Option<CellResult> {
    let started = Instant::now();
    let protocol = ProtocolConfig {
        seed: cell.master_seed,
        ..protocol.clone()
    };
    let name = format!("{}.seed{}", cell.name, cell.master_seed);
    let options = RunOptions {
        checkpoints: CheckpointInterval::every(protocol.checkpoint_every),
        stop_after,
        resume: true,
        ..RunOptions::default()
    };
    let outcome = run_protocol(
        &runner.task,
        &name,
        &cell.learner,
        &protocol,
        options,
        store,
    );
    if !outcome.stopped.is_empty() {
        return None;
    }
    Some(CellResult {
        format: CELL_FORMAT.into(),
        version: SWEEP_VERSION,
        name: cell.name.clone(),
        learner: cell.learner.clone(),
        master_seed: cell.master_seed,
        protocol,
        pid: runner.pid.clone(),
        runs: outcome
            .runs
            .iter()
            .map(|r| CellRun {
                run: r.summary.run,
                mse: r.summary.mse,
                tuning_mse: r.summary.scores.tuning.clone(),
                test_mse: r.summary.scores.test().to_vec(),
                rules_total: r.summary.scores.memory.rules_total,
            })
            .collect(),
        failed: outcome.failed,
        wall_seconds: started.elapsed().as_secs_f64(),
    })
}

/// Merges the cells of the sweep output directories `dirs` (all of one specification) into the sweep report.
///
/// # Errors
/// [`BenchError::Format`] if the directories hold different specifications, a cell is missing or corrupt, a cell holds
/// figures no run gives (a negative or non-finite MSE, a set of another size, a run out of range), or two shards hold
/// different copies of a cell (naming both files); as [`crate::sweep::merge`].
pub fn merge_dirs(dirs: &[PathBuf]) -> Result<SweepReport, BenchError> {
    let Some(first) = dirs.first() else {
        return Err(BenchError::config(
            "DIR",
            "(none)",
            "at least one sweep output directory",
        ));
    };
    let spec = read_spec(&first.join(SPEC_FILE))?;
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
    }
    let work = ArmCells::new(&spec)?;
    let files = collect(&work, &work.grid, dirs)?;
    summarize(&spec, files)
}

/// Refuses a cell file whose figures no run can give: a non-finite or negative MSE, a set of another size than the specification's, run indices out of range or repeated, or more runs
/// than the protocol's.
fn check_cell(
    path: &Path,
    cell: &CellResult,
    protocol: &ProtocolConfig,
    task: &TaskConfig,
) -> Result<(), BenchError> {
    let sizes = [
        ("tuning_mse", task.reference_sets.tuning.count),
        ("test_mse", task.reference_sets.test.count),
    ];
    let bad = |field: String, why: String| Err(format_error(path, format!("{field}: {why}")));
    check_mses(
        path,
        "pid",
        cell.pid.mse,
        &cell.pid.tuning_mse,
        &cell.pid.test_mse,
        sizes,
    )?;
    let mut indices: Vec<usize> = cell.runs.iter().map(|r| r.run).collect();
    indices.extend(cell.failed.iter().map(|f| f.run));
    if indices.len() > protocol.runs {
        return bad(
            "runs".into(),
            format!("{} runs, the protocol has {}", indices.len(), protocol.runs),
        );
    }
    for (i, r) in cell.runs.iter().enumerate() {
        let field = format!("runs[{i}]");
        check_mses(path, &field, r.mse, &r.tuning_mse, &r.test_mse, sizes)?;
    }
    indices.sort_unstable();
    if let Some(k) = indices.iter().find(|&&k| k >= protocol.runs) {
        return bad(
            "run".into(),
            format!("run {k} of a protocol of {} runs", protocol.runs),
        );
    }
    if let Some(w) = indices.windows(2).find(|w| w[0] == w[1]) {
        return bad("run".into(), format!("run {} appears twice", w[0]));
    }
    Ok(())
}

/// Refuses a non-finite or negative MSE, or a set of another size than `sizes`, naming `<field>.<set>[j]`.
fn check_mses(
    path: &Path,
    field: &str,
    figure2: f64,
    tuning: &[f64],
    test: &[f64],
    sizes: [(&str, usize); 2],
) -> Result<(), BenchError> {
    let named = |what: String, why: String| format_error(path, format!("{field}.{what}: {why}"));
    let check = |what: String, v: f64| {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(named(what, format!("{v}, not a finite MSE ≥ 0")))
        }
    };
    check("mse".into(), figure2)?;
    for ((set, size), values) in sizes.into_iter().zip([tuning, test]) {
        if values.len() != size {
            return Err(named(
                set.into(),
                format!(
                    "{} values, the specification's set has {size}",
                    values.len()
                ),
            ));
        }
        for (j, &v) in values.iter().enumerate() {
            check(format!("{set}[{j}]"), v)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
