//! Sweeps of any agents on any task: a [`Grid`] of named agent factories × master seeds (its cells), run by shards
//! into output directories and merged into one [`GridReport`]; and the machinery every sweep runs on (`cells`: the
//! cells, a shard's run into its locked directory, the collection of the shards' files), whatever its cells hold
//! (the arm's sweep of learner configurations, `crate::sweep_run`, is the other).
//!
//! A cell is one training run of one agent under one master seed ([`run_seeds`] of it, run 0), trained through the
//! one training loop and scored on every case of the task's test set at each of the grid's checkpoints, then on its
//! tuning set. A shard ([`Shard`]: cell `i` is shard `i mod N`'s) runs its cells into
//! `<dir>/cells/`:
//!
//! - `<agent>-seed<seed>.cell.json`, the finished cell ([`CellFile`]), sealed with `bench_base::checksum`, written
//!   atomically when the cell is done; a shard run again keeps it;
//! - `<agent>-seed<seed>.partial.json`, the running cell at its last checkpoint (the curve so far and the run's
//!   [`run_file`] state), sealed; a stopped cell resumes from it exactly, and it is removed once the cell is done.
//!
//! A shard's directory is locked while it runs (as `outdir::OutputDir` locks one): a second process writing into it
//! fails at once, naming the holder. Cell files hold no timing, so the same grid gives the same bytes whatever the
//! shards and their order.
//! [`Grid::merge`] reads the cell files of shard directories, refuses cells of another grid, two copies of a cell
//! that differ and missing cells (naming the files), and summarizes each agent over its cells: the mean and the
//! interquartile mean of the ratios of its final test scores to the task's baseline, with bootstrap intervals.

use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use learning_task::{Case, LearningTask, Run, SetName, TaskAgent};
use serde::{Deserialize, Serialize};

use bench_base::error::BenchError;
use bench_base::rng::{RunSeeds, run_seeds};
use cl_experiment::agent_state::Resumable;
use cl_experiment::agents::{AgentMemory, iterate};
use cl_experiment::outdir::DirLock;
use cl_experiment::run_file::{self, ResumableTask, SavedRun, read_sealed, write_sealed};
use cl_results::report::RunScores;

/// Identifies a grid's cell file.
pub const GRID_CELL_FORMAT: &str = "cl-bench/grid-cell";
/// Identifies a running cell's file.
pub const GRID_PARTIAL_FORMAT: &str = "cl-bench/grid-partial";
/// Identifies a grid's merged report.
pub const GRID_REPORT_FORMAT: &str = "cl-bench/grid-report";
/// Version of the grid's file formats.
pub const GRID_VERSION: u64 = 1;
/// The directory of the cell files in a shard's output directory.
pub const GRID_CELLS_DIR: &str = "cells";

/// What names a grid in each of its files: the task's identity, the agents' names, the master seeds, the checkpoints.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridId {
    /// The task's identity ([`ResumableTask::identity`]).
    pub task: serde_json::Value,
    /// The agents, in the grid's order.
    pub agents: Vec<String>,
    /// The master seeds, in the grid's order.
    pub seeds: Vec<u64>,
    /// The iterations at which every cell is scored (increasing; the last is its training length).
    pub at: Vec<u64>,
}

/// One cell of a grid.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GridCell {
    /// Its index: agent-major, `agent × seeds + seed`.
    pub index: usize,
    /// Its agent's name.
    pub agent: String,
    /// Its master seed.
    pub master_seed: u64,
}

impl GridCell {
    /// The file of the finished cell in a shard's `dir`.
    pub fn path(&self, dir: &Path) -> PathBuf {
        dir.join(GRID_CELLS_DIR)
            .join(format!("{}-seed{}.cell.json", self.agent, self.master_seed))
    }

    /// The file of the running cell in a shard's `dir`.
    pub fn partial_path(&self, dir: &Path) -> PathBuf {
        dir.join(GRID_CELLS_DIR).join(format!(
            "{}-seed{}.partial.json",
            self.agent, self.master_seed
        ))
    }
}

/// A finished cell's file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellFile {
    /// Always [`GRID_CELL_FORMAT`].
    pub format: String,
    /// [`GRID_VERSION`].
    pub version: u64,
    /// The grid it belongs to.
    pub grid: GridId,
    /// The agent's name.
    pub agent: String,
    /// The master seed.
    pub master_seed: u64,
    /// Its scores (the learner's run record the comparison's run files share).
    pub scores: RunScores,
}

/// A running cell's file: the curve so far and the run's state at the last checkpoint reached.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PartialFile<R> {
    format: String,
    version: u64,
    grid: GridId,
    agent: String,
    master_seed: u64,
    curve: Vec<Vec<f64>>,
    run: R,
}

/// An agent of a grid: its name and how it trains one cell.
pub trait GridAgent<T>: Sync {
    /// Its name (a file-name component: letters, digits, `-`, `_`, `.`).
    fn name(&self) -> &str;

    /// Trains `cell` of `grid` on `task` to the last of the grid's checkpoints, resuming from `partial` when it holds
    /// the running cell, and writing it there after each checkpoint but the last. With `stop = Some(k)` it stops
    /// after reaching `k` checkpoints in this call and returns `None` (the cell then resumes from `partial`).
    ///
    /// # Errors
    /// The run's, the agent's, the evaluations' errors; [`BenchError::Format`] naming a `partial` file of another
    /// cell or grid, or corrupt; I/O errors.
    fn train(
        &self,
        task: &T,
        grid: &GridId,
        cell: &GridCell,
        partial: &Path,
        stop: Option<usize>,
    ) -> Result<Option<RunScores>, BenchError>;
}

/// A named agent factory: `make(task, seeds)` is the agent of a cell whose run has `seeds`.
pub struct Factory<A, F> {
    name: String,
    make: F,
    agent: PhantomData<fn() -> A>,
}

/// The grid agent `name` whose cells train the agents `make` builds.
pub fn agent<T, A, F>(name: &str, make: F) -> Box<dyn GridAgent<T>>
where
    T: ResumableTask,
    A: TaskAgent + Resumable<T> + AgentMemory + 'static,
    BenchError: From<A::Error> + From<T::EvalError>,
    T::EvalError: From<A::PolicyError>,
    F: Fn(&T, RunSeeds) -> Result<A, BenchError> + Sync + 'static,
{
    Box::new(Factory {
        name: name.to_string(),
        make,
        agent: PhantomData,
    })
}

impl<T, A, F> GridAgent<T> for Factory<A, F>
where
    T: ResumableTask,
    A: TaskAgent + Resumable<T> + AgentMemory,
    BenchError: From<A::Error> + From<T::EvalError>,
    T::EvalError: From<A::PolicyError>,
    F: Fn(&T, RunSeeds) -> Result<A, BenchError> + Sync,
{
    fn name(&self) -> &str {
        &self.name
    }

    fn train(
        &self,
        task: &T,
        grid: &GridId,
        cell: &GridCell,
        partial: &Path,
        stop: Option<usize>,
    ) -> Result<Option<RunScores>, BenchError> {
        let seeds = run_seeds(cell.master_seed, 0);
        let (mut run, mut curve) = if partial.exists() {
            let p: PartialFile<SavedRun<T, A>> =
                read_sealed(partial, GRID_PARTIAL_FORMAT, GRID_VERSION)?;
            if p.grid != *grid || p.agent != cell.agent || p.master_seed != cell.master_seed {
                return Err(BenchError::invalid(
                    partial,
                    "the running cell of another cell or grid; remove it",
                ));
            }
            let at = p.curve.len().checked_sub(1).and_then(|k| grid.at.get(k));
            if at != Some(&p.run.done) {
                return Err(BenchError::invalid(
                    partial,
                    "a running cell whose curve and iterations disagree; remove it",
                ));
            }
            (run_file::resume(task, p.run)?, p.curve)
        } else {
            let agent = (self.make)(task, seeds)?;
            (Run::new(task, agent, seeds.reference_seed)?, Vec::new())
        };
        let cases =
            |s: SetName| -> Vec<Case> { (0..task.cases(s)).map(|i| Case::Held(s, i)).collect() };
        let label = (cell.agent.as_str(), 0);
        for (reached, &until) in grid.at[curve.len()..].iter().enumerate() {
            while run.done() < until {
                iterate(&mut run, label)?;
            }
            curve.push(scores(&mut run, &cases(SetName::Test))?);
            if curve.len() == grid.at.len() {
                break;
            }
            let file = PartialFile {
                format: GRID_PARTIAL_FORMAT.into(),
                version: GRID_VERSION,
                grid: grid.clone(),
                agent: cell.agent.clone(),
                master_seed: cell.master_seed,
                curve: curve.clone(),
                run: run_file::save(&run),
            };
            write_sealed(partial, &file)?;
            if stop.is_some_and(|k| reached + 1 >= k) {
                return Ok(None);
            }
        }
        let tuning = scores(&mut run, &cases(SetName::Tuning))?;
        Ok(Some(RunScores {
            curve,
            tuning,
            memory: run.agent().memory(),
        }))
    }
}

/// The task's score of each of `cases` under `run`'s greedy policy.
fn scores<T, A>(run: &mut Run<'_, T, A>, cases: &[Case]) -> Result<Vec<f64>, BenchError>
where
    T: LearningTask,
    A: TaskAgent,
    BenchError: From<T::EvalError>,
    T::EvalError: From<A::PolicyError>,
{
    let task = run.task();
    Ok(run.evaluate(cases)?.iter().map(|e| task.score(e)).collect())
}

/// Takes the lock of a shard's directory `out` (as [`cl_experiment::outdir::OutputDir`] does: a second process writing it
/// fails at once, naming the holder) and removes the temporaries a killed process left in its cells' directory.
fn lock(out: &Path) -> Result<DirLock, BenchError> {
    let lock = DirLock::take(out)?;
    cl_experiment::outdir::remove_stale_temporaries(&out.join(GRID_CELLS_DIR))?;
    Ok(lock)
}

mod cells;
mod merge;
mod shard;
pub(crate) use cells::{CellWork, collect, grid_cells, run_cell_locked, run_shard_locked};
pub use merge::{AgentSummary, GridReport};
pub use shard::Shard;

/// A grid: a task, named agents and master seeds (its cells, agent-major), scored at checkpoints.
pub struct Grid<'t, T> {
    task: &'t T,
    agents: Vec<Box<dyn GridAgent<T>>>,
    id: GridId,
}

impl<'t, T: ResumableTask> Grid<'t, T> {
    /// The grid of `agents` × `seeds` on `task`, each cell scored at each of `at`.
    ///
    /// # Errors
    /// [`BenchError::Config`] naming `agents` (none, a name repeated or not a file-name component), `seeds` (none or
    /// repeated) or `at` (empty or not increasing); [`BenchError::Format`] if the task's identity is not JSON.
    pub fn new(
        task: &'t T,
        agents: Vec<Box<dyn GridAgent<T>>>,
        seeds: Vec<u64>,
        at: Vec<u64>,
    ) -> Result<Self, BenchError> {
        let names: Vec<String> = agents.iter().map(|a| a.name().to_string()).collect();
        let word = |n: &String| {
            !n.is_empty()
                && n.chars()
                    .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
        };
        let distinct = |n: usize, k: usize| n == k && k > 0;
        let unique_names: std::collections::BTreeSet<_> = names.iter().collect();
        if !distinct(unique_names.len(), names.len()) || !names.iter().all(word) {
            return Err(BenchError::config(
                "agents",
                names.join(", "),
                "at least one agent, distinct names of letters, digits, `-`, `_`, `.`",
            ));
        }
        let unique_seeds: std::collections::BTreeSet<_> = seeds.iter().collect();
        if !distinct(unique_seeds.len(), seeds.len()) {
            return Err(BenchError::config(
                "seeds",
                format!("{seeds:?}"),
                "at least one seed, distinct",
            ));
        }
        if at.is_empty() || at.windows(2).any(|w| w[0] >= w[1]) {
            return Err(BenchError::config(
                "at",
                format!("{at:?}"),
                "increasing checkpoints, at least one",
            ));
        }
        let task_id = serde_json::to_value(task.identity())
            .map_err(|e| BenchError::format("(task)", "the task's identity is not JSON", e))?;
        let id = GridId {
            task: task_id,
            agents: names,
            seeds,
            at,
        };
        Ok(Self { task, agents, id })
    }

    /// The grid's identity.
    pub fn id(&self) -> &GridId {
        &self.id
    }

    /// Every cell, agent-major.
    pub fn cells(&self) -> Vec<GridCell> {
        grid_cells(&self.id.agents, &self.id.seeds)
    }

    /// Runs cell `cell` into `out` (resuming its running cell there), stopping after `stop` checkpoints if given.
    ///
    /// Returns its cell file, once it is finished (`None` when it stopped first); a finished cell file of this cell
    /// already in `out` is kept. `out` is locked while the cell runs, as a shard's directory is ([`Grid::run_shard`]).
    ///
    /// # Errors
    /// [`BenchError::Output`] if another process holds `out`'s lock; [`BenchError::Config`] for an index out of
    /// range; as [`GridAgent::train`]; [`BenchError::Format`] naming a cell file in `out` of another cell or grid, or
    /// corrupt.
    pub fn run_cell(
        &self,
        cell: usize,
        out: &Path,
        stop: Option<usize>,
    ) -> Result<Option<PathBuf>, BenchError> {
        let _lock = lock(out)?;
        self.run_cell_locked(cell, out, stop)
    }

    /// [`Grid::run_cell`] in a directory whose lock this process holds.
    fn run_cell_locked(
        &self,
        cell: usize,
        out: &Path,
        stop: Option<usize>,
    ) -> Result<Option<PathBuf>, BenchError> {
        let cells = self.cells();
        let Some(cell) = cells.get(cell) else {
            return Err(BenchError::config(
                "cell",
                cell,
                format!("below {}", cells.len()),
            ));
        };
        run_cell_locked(self, cell, out, stop)
    }

    /// Runs the cells of `shard` into `out`, one after the other, keeping those finished there and resuming the
    /// running ones. Returns their cell files, in cell order.
    ///
    /// `out` is locked as [`cl_experiment::outdir::OutputDir`] locks an output directory (an exclusive lock on
    /// `<out>/.cl-bench.lock` holding this process's id, released when the shard returns), so a second process
    /// running into the same directory fails at once, naming the holder; the temporaries a killed process left in
    /// `<out>/cells/` are removed once the lock is held.
    ///
    /// # Errors
    /// As [`Grid::run_cell`].
    pub fn run_shard(&self, shard: Shard, out: &Path) -> Result<Vec<PathBuf>, BenchError> {
        let _lock = lock(out)?;
        run_shard_locked(self, &self.cells(), shard, out)
    }

    /// Reads the cell file `path`, refusing one of another grid, or (with `cell`) of another cell.
    ///
    /// # Errors
    /// [`BenchError::Io`] or [`BenchError::Format`] naming the file.
    pub fn read_cell(&self, path: &Path, cell: Option<&GridCell>) -> Result<CellFile, BenchError> {
        let file: CellFile = read_sealed(path, GRID_CELL_FORMAT, GRID_VERSION)?;
        if file.grid != self.id || file.version != GRID_VERSION {
            return Err(BenchError::invalid(path, "a cell of another grid"));
        }
        if cell.is_some_and(|c| c.agent != file.agent || c.master_seed != file.master_seed) {
            return Err(BenchError::invalid(
                path,
                "the file of another cell; remove it",
            ));
        }
        Ok(file)
    }
}

/// A grid's cells are one run of one agent, scored at the grid's checkpoints.
impl<T: ResumableTask> CellWork for Grid<'_, T> {
    type File = CellFile;

    fn cell_path(&self, dir: &Path, cell: &GridCell) -> PathBuf {
        cell.path(dir)
    }

    fn is_cell_file(&self, name: &str) -> bool {
        name.ends_with(".cell.json")
    }

    fn read(&self, path: &Path) -> Result<CellFile, BenchError> {
        self.read_cell(path, None)
    }

    fn key<'f>(&self, file: &'f CellFile) -> (&'f str, u64) {
        (&file.agent, file.master_seed)
    }

    fn check(&self, path: &Path, _cell: &GridCell, file: &CellFile) -> Result<(), BenchError> {
        let (test, tuning) = (
            self.task.cases(SetName::Test),
            self.task.cases(SetName::Tuning),
        );
        let s = &file.scores;
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if s.curve.len() != self.id.at.len()
            || s.curve.iter().any(|c| c.len() != test || !finite(c))
            || s.tuning.len() != tuning
            || !finite(&s.tuning)
        {
            return Err(BenchError::invalid(
                path,
                format!(
                    "scores of another shape than the grid's ({} checkpoints of {test} test cases, {tuning} tuning cases) or not finite",
                    self.id.at.len()
                ),
            ));
        }
        Ok(())
    }

    fn same(&self, a: &CellFile, b: &CellFile) -> bool {
        a == b
    }

    fn run(
        &self,
        cell: &GridCell,
        out: &Path,
        stop: Option<usize>,
    ) -> Result<Option<CellFile>, BenchError> {
        let agent = &self.agents[cell.index / self.id.seeds.len()];
        let partial = cell.partial_path(out);
        let scores = agent.train(self.task, &self.id, cell, &partial, stop)?;
        Ok(scores.map(|scores| CellFile {
            format: GRID_CELL_FORMAT.into(),
            version: GRID_VERSION,
            grid: self.id.clone(),
            agent: cell.agent.clone(),
            master_seed: cell.master_seed,
            scores,
        }))
    }

    fn write(&self, path: &Path, file: &CellFile) -> Result<(), BenchError> {
        write_sealed(path, file)
    }

    fn finish(&self, cell: &GridCell, out: &Path) -> Result<(), BenchError> {
        let partial = cell.partial_path(out);
        if partial.exists() {
            std::fs::remove_file(&partial).map_err(|e| BenchError::io(&partial, e))?;
        }
        Ok(())
    }
}
