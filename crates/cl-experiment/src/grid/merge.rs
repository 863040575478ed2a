//! Merging the shard directories of a [`Grid`] into its [`GridReport`].

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use eval_stats::{Bootstrap, Estimate, Scores, Statistic};
use learning_task::SetName;
use serde::{Deserialize, Serialize};

use super::{CellFile, GRID_CELLS_DIR, GRID_REPORT_FORMAT, GRID_VERSION, Grid, GridId};
use crate::run_file::ResumableTask;
use bench_base::error::BenchError;

/// One agent over every master seed of a grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentSummary {
    /// The agent's name.
    pub name: String,
    /// Its final score on each test case, by master seed (the grid's order).
    pub final_scores: Vec<Vec<f64>>,
    /// The mean of the ratios of its final test scores to the task's baseline, with its bootstrap interval.
    pub mean_ratio: Estimate,
    /// Their interquartile mean, with its bootstrap interval.
    pub iqm_ratio: Estimate,
}

/// A grid's merged report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridReport {
    /// Always [`GRID_REPORT_FORMAT`].
    pub format: String,
    /// [`GRID_VERSION`].
    pub version: u64,
    /// The grid.
    pub grid: GridId,
    /// The task's baseline score on each test case (the ratios' denominators).
    pub baseline: Vec<f64>,
    /// The seed of the bootstrap intervals (the first master seed).
    pub bootstrap_seed: u64,
    /// Every agent, in the grid's order.
    pub agents: Vec<AgentSummary>,
    /// Every cell, in cell order.
    pub cells: Vec<CellFile>,
}

impl<T> Grid<'_, T>
where
    T: ResumableTask,
    BenchError: From<T::EvalError>,
{
    /// Merges the cells of the shard directories `dirs` into the grid's report; the order of `dirs` does not matter.
    ///
    /// # Errors
    /// [`BenchError::Format`] naming a cell file of another grid, renamed, corrupt or of scores of another shape; a
    /// cell two directories hold in copies that differ (naming both); a cell no directory holds. The task's baseline's
    /// errors, and [`BenchError::Statistics`] if the statistics refuse the scores.
    pub fn merge(&self, dirs: &[PathBuf]) -> Result<GridReport, BenchError> {
        let mut seen: BTreeMap<(String, u64), (PathBuf, CellFile)> = BTreeMap::new();
        for dir in dirs {
            for path in cell_files(dir)? {
                let file = self.read_cell(&path, None)?;
                self.check_cell(dir, &path, &file)?;
                let key = (file.agent.clone(), file.master_seed);
                match seen.get(&key) {
                    Some((other, first)) if *first != file => {
                        return Err(BenchError::invalid(
                            &path,
                            format!(
                                "a different copy of the cell of {} ({} under master seed {}): the shards disagree; remove the wrong one",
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
        let mut cells = Vec::new();
        for cell in self.cells() {
            let Some((_, file)) = seen.remove(&(cell.agent.clone(), cell.master_seed)) else {
                return Err(BenchError::invalid(
                    cell.path(Path::new("")),
                    format!(
                        "cell {} ({} under master seed {}) is missing: no shard wrote it",
                        cell.index, cell.agent, cell.master_seed
                    ),
                ));
            };
            cells.push(file);
        }
        let baseline = self.task.baseline(SetName::Test)?;
        let bootstrap_seed = self.id.seeds[0];
        let bootstrap = Bootstrap::new(bootstrap_seed);
        let agents = cells
            .chunks(self.id.seeds.len())
            .map(|chunk| summary(chunk, &baseline, &bootstrap))
            .collect::<Result<_, _>>()?;
        Ok(GridReport {
            format: GRID_REPORT_FORMAT.into(),
            version: GRID_VERSION,
            grid: self.id.clone(),
            baseline,
            bootstrap_seed,
            agents,
            cells,
        })
    }

    /// Refuses a cell file not at its own cell's path in `dir` or whose scores have another shape than the grid's.
    fn check_cell(&self, dir: &Path, path: &Path, file: &CellFile) -> Result<(), BenchError> {
        let own = self
            .cells()
            .into_iter()
            .find(|c| c.agent == file.agent && c.master_seed == file.master_seed);
        if own.is_none_or(|c| c.path(dir) != path) {
            return Err(BenchError::invalid(
                path,
                format!(
                    "the cell of {} under master seed {}: a renamed or edited file",
                    file.agent, file.master_seed
                ),
            ));
        }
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
}

/// The finished cell files of the shard directory `dir`, sorted (none if it has no cell directory).
fn cell_files(dir: &Path) -> Result<Vec<PathBuf>, BenchError> {
    let cells = dir.join(GRID_CELLS_DIR);
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&cells) {
        Ok(entries) => entries
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.to_string_lossy().ends_with(".cell.json"))
            .collect(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => return Err(BenchError::io(&cells, e)),
    };
    files.sort();
    Ok(files)
}

/// One agent's cells (every master seed, in order) summarized against `baseline`.
fn summary(
    cells: &[CellFile],
    baseline: &[f64],
    bootstrap: &Bootstrap,
) -> Result<AgentSummary, BenchError> {
    let final_scores: Vec<Vec<f64>> = cells
        .iter()
        .map(|c| c.scores.curve.last().cloned().unwrap_or_default())
        .collect();
    let ratios = Scores::from_runs(&final_scores)?.ratios_to(baseline)?;
    let e = bootstrap.estimates(&ratios, &[Statistic::Mean, Statistic::Iqm])?;
    Ok(AgentSummary {
        name: cells[0].agent.clone(),
        final_scores,
        mean_ratio: e[0],
        iqm_ratio: e[1],
    })
}
