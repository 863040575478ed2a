//! Merging the shard directories of a [`Grid`] into its [`GridReport`].

use std::path::PathBuf;

use eval_stats::{Bootstrap, Estimate, Scores, Statistic};
use learning_task::SetName;
use serde::{Deserialize, Serialize};

use super::{CellFile, GRID_REPORT_FORMAT, GRID_VERSION, Grid, GridId, collect};
use bench_base::error::BenchError;
use cl_experiment::run_file::ResumableTask;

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
        let cells = collect(self, &self.cells(), dirs)?;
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
