//! The one machinery of every sweep, whatever its cells hold: the cells (named agents × master seeds,
//! agent-major), a shard's run of its cells into a locked directory (a finished cell kept, a running one resumed),
//! and the collection of the shard directories' cell files (refusing cells of another grid, renamed files, two copies
//! of a cell that differ and missing cells, naming the files).
//!
//! What a cell computes, and how its file is named, written and checked, is the [`CellWork`]'s: the grid of agents on
//! any task ([`super::Grid`], cells of one run scored at checkpoints) and the arm's sweep of learner configurations
//! (`crate::sweep_run`, cells of a whole protocol beside the PID) are two.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::{GRID_CELLS_DIR, GridCell, Shard};
use bench_base::error::BenchError;

/// What the cells of one grid compute and how their files are named, read, checked and written.
pub(crate) trait CellWork {
    /// A finished cell's file.
    type File;

    /// The file of the finished `cell` in the shard directory `dir`.
    fn cell_path(&self, dir: &Path, cell: &GridCell) -> PathBuf;

    /// Whether `name`, a file name in a shard's cells' directory, is a finished cell's file.
    fn is_cell_file(&self, name: &str) -> bool;

    /// Reads the finished cell's file `path`, refusing a file of another format, or of another grid when the file
    /// names its grid.
    ///
    /// # Errors
    /// [`BenchError::Io`] or [`BenchError::Format`] naming the file.
    fn read(&self, path: &Path) -> Result<Self::File, BenchError>;

    /// The agent and the master seed the file says it is the cell of.
    fn key<'f>(&self, file: &'f Self::File) -> (&'f str, u64);

    /// Refuses the file `path` of `cell` when it does not hold what this grid's `cell` gives (another configuration,
    /// figures no run gives, scores of another shape).
    ///
    /// # Errors
    /// [`BenchError::Format`] naming the file and the field.
    fn check(&self, path: &Path, cell: &GridCell, file: &Self::File) -> Result<(), BenchError>;

    /// Whether a kept file holds the whole cell (a cell file of fewer runs is run again).
    fn is_whole(&self, _file: &Self::File) -> bool {
        true
    }

    /// Whether two copies of a cell hold the same results (what a cell records of its time aside).
    fn same(&self, a: &Self::File, b: &Self::File) -> bool;

    /// Runs `cell` in the shard directory `out`, resuming its running state there; `None` when `stop` (a number of
    /// checkpoints) stopped it first, its state saved.
    ///
    /// # Errors
    /// The cell's run's errors; I/O errors.
    fn run(
        &self,
        cell: &GridCell,
        out: &Path,
        stop: Option<usize>,
    ) -> Result<Option<Self::File>, BenchError>;

    /// Writes the finished cell's file to `path`, atomically.
    ///
    /// # Errors
    /// I/O errors.
    fn write(&self, path: &Path, file: &Self::File) -> Result<(), BenchError>;

    /// Removes the running state of `cell` in `out`, once its file is written.
    ///
    /// # Errors
    /// I/O errors.
    fn finish(&self, cell: &GridCell, out: &Path) -> Result<(), BenchError>;
}

/// The cells of `agents` × `seeds`, agent-major: cell `a × seeds + s` is agent `a` under master seed `s`.
pub(crate) fn grid_cells(agents: &[String], seeds: &[u64]) -> Vec<GridCell> {
    agents
        .iter()
        .flat_map(|a| seeds.iter().map(move |&s| (a.clone(), s)))
        .enumerate()
        .map(|(index, (agent, master_seed))| GridCell {
            index,
            agent,
            master_seed,
        })
        .collect()
}

/// Runs the cells of `shard` into `out`, whose lock this process holds, one after the other: a whole cell file
/// already there is kept, a running cell resumed. Returns the finished cells' files, in cell order.
///
/// # Errors
/// As [`run_cell_locked`].
pub(crate) fn run_shard_locked<W: CellWork>(
    work: &W,
    cells: &[GridCell],
    shard: Shard,
    out: &Path,
) -> Result<Vec<PathBuf>, BenchError> {
    let mut written = Vec::new();
    for cell in cells.iter().filter(|c| shard.runs(c.index)) {
        if let Some(path) = run_cell_locked(work, cell, out, None)? {
            written.push(path);
        }
    }
    Ok(written)
}

/// Runs `cell` into `out`, whose lock this process holds, stopping after `stop` checkpoints if given. Returns its
/// finished file (`None` when it stopped first); a whole file of this cell already in `out` is kept.
///
/// # Errors
/// [`BenchError::Format`] naming a cell file in `out` of another cell or grid, or corrupt; as [`CellWork::run`] and
/// [`CellWork::write`].
pub(crate) fn run_cell_locked<W: CellWork>(
    work: &W,
    cell: &GridCell,
    out: &Path,
    stop: Option<usize>,
) -> Result<Option<PathBuf>, BenchError> {
    let path = work.cell_path(out, cell);
    if path.exists() {
        let file = work.read(&path)?;
        if work.key(&file) != (cell.agent.as_str(), cell.master_seed) {
            return Err(BenchError::invalid(
                &path,
                "the file of another cell; remove it",
            ));
        }
        work.check(&path, cell, &file)?;
        if work.is_whole(&file) {
            return Ok(Some(path));
        }
    }
    let dir = out.join(GRID_CELLS_DIR);
    std::fs::create_dir_all(&dir).map_err(|e| BenchError::io(&dir, e))?;
    let Some(file) = work.run(cell, out, stop)? else {
        return Ok(None);
    };
    work.write(&path, &file)?;
    work.finish(cell, out)?;
    Ok(Some(path))
}

/// The finished cells' files of the shard directories `dirs`, one per cell of `cells`, in cell order; the order of
/// `dirs` does not matter.
///
/// # Errors
/// [`BenchError::Format`] naming a cell file of another grid, renamed, corrupt or refused by [`CellWork::check`]; a
/// cell two directories hold in copies that differ (naming both); a cell no directory holds; I/O errors.
pub(crate) fn collect<W: CellWork>(
    work: &W,
    cells: &[GridCell],
    dirs: &[PathBuf],
) -> Result<Vec<W::File>, BenchError> {
    let mut seen: BTreeMap<(String, u64), (PathBuf, W::File)> = BTreeMap::new();
    for dir in dirs {
        for path in cell_files(work, dir)? {
            let file = work.read(&path)?;
            let (agent, seed) = work.key(&file);
            let key = (agent.to_string(), seed);
            let own = cells
                .iter()
                .find(|c| c.agent == key.0 && c.master_seed == key.1);
            let Some(own) = own.filter(|c| work.cell_path(dir, c) == path) else {
                return Err(BenchError::invalid(
                    &path,
                    format!(
                        "its name and master_seed say the cell of {} under master seed {}, {}: a renamed or edited file",
                        key.0,
                        key.1,
                        match own {
                            None => "a cell this grid does not have",
                            Some(_) => "whose file is another",
                        }
                    ),
                ));
            };
            work.check(&path, own, &file)?;
            match seen.get(&key) {
                Some((other, first)) if !work.same(first, &file) => {
                    return Err(BenchError::invalid(
                        &path,
                        format!(
                            "a different copy of the cell of {} ({} under master seed {}): the shards disagree, so the merge would depend on their order; remove the wrong one",
                            other.display(),
                            key.0,
                            key.1
                        ),
                    ));
                }
                Some(_) => {}
                None => {
                    seen.insert(key, (path, file));
                }
            }
        }
    }
    let mut files = Vec::with_capacity(cells.len());
    for cell in cells {
        let Some((_, file)) = seen.remove(&(cell.agent.clone(), cell.master_seed)) else {
            return Err(BenchError::invalid(
                work.cell_path(Path::new(""), cell),
                format!(
                    "cell {} ({} under master seed {}) is missing: no shard wrote it",
                    cell.index, cell.agent, cell.master_seed
                ),
            ));
        };
        files.push(file);
    }
    Ok(files)
}

/// The finished cells' files of the shard directory `dir`, sorted (none if it has no cells' directory).
fn cell_files<W: CellWork>(work: &W, dir: &Path) -> Result<Vec<PathBuf>, BenchError> {
    let cells = dir.join(GRID_CELLS_DIR);
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&cells) {
        Ok(entries) => entries
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| {
                p.file_name()
                    .is_some_and(|n| work.is_cell_file(&n.to_string_lossy()))
            })
            .collect(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => return Err(BenchError::io(&cells, e)),
    };
    files.sort();
    Ok(files)
}
