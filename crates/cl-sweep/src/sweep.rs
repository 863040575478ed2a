//! Sweeps: a grid of learner configurations × master seeds, one result file per cell, spread over shards and merged.
//!
//! A [`SweepSpec`] (TOML) names a protocol preset, the master seeds and the learners (a named [`Preset`]
//! with optional overrides, a TOML table laid over the preset's configuration). The cells are learner-major:
//! cell `c` is learner `c / seeds` under master seed `first + c % seeds`. Shard `i` of `n` runs the cells with
//! `c % n == i` ([`Shard`]), so any number of machines can share a sweep with nothing to coordinate.
//! Each cell writes `cells/<learner>-seed<seed>.json` ([`CellResult`]); [`merge`] pools the cells of one or several
//! output directories into a [`SweepReport`], the same bytes whichever shards ran them.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use cl_core::LearnerConfig;
use serde::{Deserialize, Serialize};

use arm_task::config::{TaskConfig, validate_learner};
use arm_task::limits::{MAX_ITERATIONS, MAX_MASTER_SEEDS, MAX_NAME_LEN, MAX_RUNS, count_in};
use arm_task::reference::{SeedSequence, SetName};
use bench_base::ProtocolConfig;
use bench_base::error::BenchError;
use cl_results::held_out::{self, BootstrapRecord, HeldOutRun, SetReport};

/// The `format` of a cell file.
pub const CELL_FORMAT: &str = "cl-bench/sweep-cell";
/// The `format` of a sweep report.
pub const SWEEP_FORMAT: &str = "cl-bench/sweep-report";
/// Version of the cell and sweep report formats.
pub const SWEEP_VERSION: u32 = 1;
/// Most learners of one sweep.
pub const MAX_SWEEP_LEARNERS: usize = 1_000;
/// Most cells (learners × master seeds) of one sweep: the cell list and the merged report are held in memory.
pub const MAX_SWEEP_CELLS: usize = 100_000;
/// The copy of the specification every sweep output directory holds, which [`merge`] checks.
pub const SPEC_FILE: &str = "sweep-spec.json";
/// The directory of the cell files.
pub const CELLS_DIR: &str = "cells";

/// The protocol a sweep starts from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProtocolPreset {
    /// [`ProtocolConfig::paper`].
    Paper,
    /// [`ProtocolConfig::quick`].
    Quick,
}

pub use crate::grid::Shard;
pub use arm_task::preset::Preset;

/// One learner of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearnerSpec {
    /// Its name in the cell files and the report (letters, digits, `_` and `-`).
    pub name: String,
    /// The preset it starts from.
    pub preset: Preset,
    /// Fields laid over the preset's configuration, as in a `[learner]` table of `cl-bench train`.
    #[serde(default)]
    pub overrides: toml::Table,
}

/// A sweep: learners × master seeds under one protocol on the paper's task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// The protocol preset.
    pub protocol: ProtocolPreset,
    /// Training runs per cell (default: the preset's).
    #[serde(default)]
    pub runs: Option<usize>,
    /// Iterations per run (default: the preset's).
    #[serde(default)]
    pub iterations: Option<u64>,
    /// The master seeds: `first`, `first + 1`, …
    pub seeds: SeedSequence,
    /// The learners.
    pub learners: Vec<LearnerSpec>,
    /// Fields laid over the paper's task ([`TaskConfig::paper`]) as in a `[task]` table of `cl-bench train`
    /// (for example other detectors); every learner of the sweep runs on this one task. Empty: the paper's task.
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    pub task: toml::Table,
}

/// One cell of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// The cell's index (learner-major).
    pub index: usize,
    /// The learner's name.
    pub name: String,
    /// Its configuration.
    pub learner: LearnerConfig,
    /// The master seed.
    pub master_seed: u64,
}

impl Cell {
    /// The cell's file name: `<name>-seed<seed>.json`.
    pub fn file_name(&self) -> String {
        format!("{}-seed{}.json", self.name, self.master_seed)
    }
}

impl SweepSpec {
    /// Parses and validates a specification.
    ///
    /// # Errors
    /// [`BenchError::ConfigParse`] for malformed TOML or an unknown field; [`BenchError::Config`] naming the field out of range.
    pub fn from_toml(text: &str) -> Result<Self, BenchError> {
        let spec: Self = toml::from_str(text)?;
        spec.cells()?;
        Ok(spec)
    }

    /// The protocol of every cell (its seed is the cell's).
    ///
    /// # Errors
    /// [`BenchError::Config`] naming `runs` or `iterations` out of range.
    pub fn protocol(&self) -> Result<ProtocolConfig, BenchError> {
        let mut p = match self.protocol {
            ProtocolPreset::Paper => ProtocolConfig::paper(),
            ProtocolPreset::Quick => ProtocolConfig::quick(),
        };
        if let Some(r) = self.runs {
            count_in("runs", r as u64, 1, MAX_RUNS as u64)?;
            p.runs = r;
        }
        if let Some(i) = self.iterations {
            count_in("iterations", i, 1, MAX_ITERATIONS)?;
            p.iterations = i;
            p.checkpoint_every = p.checkpoint_every.min(i);
            p.reward_window = p.reward_window.min(i);
        }
        p.seed = self.seeds.first;
        // The preset's other fields are not the specification's: what they refuse, its `iterations` set.
        p.validate().map_err(|e| match e {
            BenchError::Config { field, allowed, .. } if field.starts_with("protocol.") => {
                BenchError::config(
                    "iterations",
                    p.iterations,
                    format!("{allowed} (`{field}` of the preset, with these iterations)"),
                )
            }
            e => e,
        })?;
        Ok(p)
    }

    /// The task of every cell: the paper's with the `task` fields laid over it, validated.
    ///
    /// # Errors
    /// [`BenchError::Config`] naming the bad field of `task`.
    pub fn task(&self) -> Result<TaskConfig, BenchError> {
        let bad = |e: &dyn std::fmt::Display| BenchError::config("task", "(table)", e.to_string());
        let mut base = toml::Table::try_from(TaskConfig::paper()).map_err(|e| bad(&e))?;
        merge_tables(&mut base, &self.task);
        let task: TaskConfig = toml::Value::Table(base).try_into().map_err(|e| bad(&e))?;
        task.validate()?;
        Ok(task)
    }

    /// Every cell, validated: names, learner configurations with their overrides, seeds.
    ///
    /// # Errors
    /// [`BenchError::Config`] naming the first bad field (`learners[i].name`, `learners[i].overrides.<field>`, `seeds.count`, …).
    pub fn cells(&self) -> Result<Vec<Cell>, BenchError> {
        self.protocol()?;
        self.task()?;
        let s = self.seeds;
        count_in("seeds.count", s.count as u64, 1, MAX_MASTER_SEEDS as u64)?;
        if s.first.checked_add(s.count as u64).is_none() {
            return Err(BenchError::config(
                "seeds.first",
                s.first,
                format!("at most {}", u64::MAX - s.count as u64),
            ));
        }
        let n = self.learners.len() as u64;
        count_in("learners", n, 1, MAX_SWEEP_LEARNERS as u64)?;
        if self.learners.len() * s.count > MAX_SWEEP_CELLS {
            return Err(BenchError::config(
                "learners × seeds.count",
                format!("{n} × {} = {} cells", s.count, n * s.count as u64),
                format!(
                    "at most {MAX_SWEEP_CELLS} cells; run fewer learners or master seeds, or split the sweep into several specifications"
                ),
            ));
        }
        let mut cells = Vec::with_capacity(self.learners.len() * s.count);
        for (i, l) in self.learners.iter().enumerate() {
            check_name(&format!("learners[{i}].name"), &l.name)?;
            if self.learners[..i].iter().any(|o| o.name == l.name) {
                return Err(BenchError::config(
                    format!("learners[{i}].name"),
                    &l.name,
                    "a name no other learner of the sweep has",
                ));
            }
            let learner = with_overrides(i, l)?;
            for seed in s.seeds() {
                cells.push(Cell {
                    index: cells.len(),
                    name: l.name.clone(),
                    learner: learner.clone(),
                    master_seed: seed,
                });
            }
        }
        Ok(cells)
    }
}

fn check_name(field: &str, name: &str) -> Result<(), BenchError> {
    let ok = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
    if name.is_empty() || name.len() > MAX_NAME_LEN || !name.chars().all(ok) {
        return Err(BenchError::config(
            field,
            format!("{name:?}"),
            format!("1 to {MAX_NAME_LEN} letters, digits, `_` or `-`"),
        ));
    }
    Ok(())
}

/// The preset's configuration with the overrides laid over it (tables merged, other values replaced), validated.
fn with_overrides(i: usize, l: &LearnerSpec) -> Result<LearnerConfig, BenchError> {
    let prefix = format!("learners[{i}].overrides");
    let bad = |e: &dyn std::fmt::Display| BenchError::config(&prefix, "(table)", e.to_string());
    let mut base = toml::Table::try_from(l.preset.learner()).map_err(|e| bad(&e))?;
    merge_tables(&mut base, &l.overrides);
    let config: LearnerConfig = toml::Value::Table(base).try_into().map_err(|e| bad(&e))?;
    validate_learner(&prefix, &config)?;
    Ok(config)
}

fn merge_tables(base: &mut toml::Table, over: &toml::Table) {
    for (k, v) in over {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge_tables(b, o),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

/// One finished run of a cell: its Figure 2 MSE and its MSE on every held-out reference.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CellRun {
    /// The run's index.
    pub run: usize,
    /// Final MSE on the Figure 2 reference, rad².
    pub mse: f64,
    /// Final MSE on each tuning reference, rad².
    pub tuning_mse: Vec<f64>,
    /// Final MSE on each test reference, rad².
    pub test_mse: Vec<f64>,
    /// Rules at the end.
    pub rules_total: usize,
}

impl HeldOutRun for CellRun {
    fn index(&self) -> usize {
        self.run
    }

    fn held_out_mse(&self, set: SetName) -> &[f64] {
        match set {
            SetName::Test => &self.test_mse,
            SetName::Tuning => &self.tuning_mse,
        }
    }
}

/// The PID's figures on the task, which every cell computes and [`merge`] checks to agree.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CellPid {
    /// MSE on the Figure 2 reference, rad².
    pub mse: f64,
    /// MSE on each tuning reference, rad².
    pub tuning_mse: Vec<f64>,
    /// MSE on each test reference, rad².
    pub test_mse: Vec<f64>,
}

/// The result file of one cell.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CellResult {
    /// Always [`CELL_FORMAT`].
    pub format: String,
    /// [`SWEEP_VERSION`].
    pub version: u32,
    /// The learner's name.
    pub name: String,
    /// Its configuration.
    pub learner: LearnerConfig,
    /// The master seed.
    pub master_seed: u64,
    /// The protocol (with the cell's master seed).
    pub protocol: ProtocolConfig,
    /// The PID.
    pub pid: CellPid,
    /// The finished runs, in run order.
    pub runs: Vec<CellRun>,
    /// The failed runs: index and error.
    pub failed: Vec<cl_results::report::FailedRun>,
    /// Time the cell took, s (a timing field).
    pub wall_seconds: f64,
}

/// One learner's figures over all master seeds of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepLearner {
    /// The learner's name.
    pub name: String,
    /// Its configuration.
    pub learner: LearnerConfig,
    /// Final MSE on the Figure 2 reference of every finished run, by master seed then run, rad².
    pub figure2_mse: Vec<f64>,
    /// The held-out sets: test, then tuning.
    pub sets: Vec<SetReport>,
}

/// The merged report of a sweep (`report.json` of `cl-bench merge`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepReport {
    /// Always [`SWEEP_FORMAT`].
    pub format: String,
    /// [`SWEEP_VERSION`].
    pub version: u32,
    /// The specification.
    pub spec: SweepSpec,
    /// The protocol of every cell (the seed is the first master seed's).
    pub protocol: ProtocolConfig,
    /// The task.
    pub task: TaskConfig,
    /// The PID's figures.
    pub pid: CellPid,
    /// How the intervals were computed.
    pub bootstrap: BootstrapRecord,
    /// Every learner, in the specification's order.
    pub learners: Vec<SweepLearner>,
}

/// The cell file of `cell` in `dir`.
pub fn cell_path(dir: &Path, cell: &Cell) -> PathBuf {
    dir.join(CELLS_DIR).join(cell.file_name())
}

/// Pools the cells of `results` (one per cell of `spec`, in any order, duplicates equal but for timing) into the sweep report.
///
/// # Errors
/// [`BenchError::Format`] naming a missing cell, a cell of another specification, or PID figures that disagree;
/// [`BenchError::Statistics`] if the statistics refuse the matrix.
pub fn merge(spec: &SweepSpec, results: Vec<CellResult>) -> Result<SweepReport, BenchError> {
    let cells = spec.cells()?;
    let protocol = spec.protocol()?;
    let mut by_key: BTreeMap<(String, u64), CellResult> = BTreeMap::new();
    for r in results {
        by_key.entry((r.name.clone(), r.master_seed)).or_insert(r);
    }
    let mut ordered = Vec::with_capacity(cells.len());
    for c in &cells {
        let r = by_key
            .remove(&(c.name.clone(), c.master_seed))
            .ok_or_else(|| mismatch(c, "missing: no shard wrote it"))?;
        if !belongs(c, &r, &protocol) {
            return Err(mismatch(c, "written for another specification"));
        }
        ordered.push(r);
    }
    if let Some(((name, seed), _)) = by_key.into_iter().next() {
        return Err(BenchError::invalid(
            PathBuf::from(format!("{CELLS_DIR}/{name}-seed{seed}.json")),
            "a cell this specification does not have",
        ));
    }
    summarize(spec, ordered)
}

/// Whether `r` is the result of `c` under `protocol` (with the cell's master seed) in this version of the format.
pub(crate) fn belongs(c: &Cell, r: &CellResult, protocol: &ProtocolConfig) -> bool {
    let expected = ProtocolConfig {
        seed: c.master_seed,
        ..protocol.clone()
    };
    r.learner == c.learner && r.protocol == expected && r.version == SWEEP_VERSION
}

/// The sweep report of `ordered`, one result per cell of `spec` in cell order, each its cell's.
///
/// # Errors
/// [`BenchError::Format`] naming a cell whose PID figures differ from the first cell's;
/// [`BenchError::Statistics`] if the statistics refuse the matrix.
pub(crate) fn summarize(
    spec: &SweepSpec,
    ordered: Vec<CellResult>,
) -> Result<SweepReport, BenchError> {
    let cells = spec.cells()?;
    let protocol = spec.protocol()?;
    let pid = ordered[0].pid.clone();
    if let Some((c, _)) = cells.iter().zip(&ordered).find(|(_, r)| r.pid != pid) {
        let first = cells[0].file_name();
        return Err(mismatch(
            c,
            &format!(
                "its PID figures differ from those of {CELLS_DIR}/{first} (cell 0): one of the two files was changed"
            ),
        ));
    }
    let bootstrap = BootstrapRecord::new(spec.seeds.first);
    let b = bootstrap.bootstrap()?;
    let task = spec.task()?;
    let learners = ordered
        .chunks(spec.seeds.count)
        .map(|chunk| sweep_learner(chunk, &pid, &task, &b))
        .collect::<Result<_, _>>()?;
    Ok(SweepReport {
        format: SWEEP_FORMAT.into(),
        version: SWEEP_VERSION,
        spec: spec.clone(),
        protocol,
        task,
        pid,
        bootstrap,
        learners,
    })
}

fn mismatch(c: &Cell, message: &str) -> BenchError {
    BenchError::invalid(
        PathBuf::from(CELLS_DIR).join(c.file_name()),
        format!(
            "cell {} ({} under master seed {}) {message}",
            c.index, c.name, c.master_seed
        ),
    )
}

/// One learner's cells (every master seed, in order) summarized.
fn sweep_learner(
    cells: &[CellResult],
    pid: &CellPid,
    task: &TaskConfig,
    b: &eval_stats::Bootstrap,
) -> Result<SweepLearner, BenchError> {
    let first = &cells[0];
    let set = |name: SetName| {
        let runs = cells
            .iter()
            .flat_map(|c| c.runs.iter().map(move |r| (c.master_seed, r)));
        let pid_mse = match name {
            SetName::Test => pid.test_mse.clone(),
            SetName::Tuning => pid.tuning_mse.clone(),
        };
        let failed = cells.iter().map(|c| c.failed.len()).sum();
        held_out::set_report(name, task, pid_mse, runs, failed, b)
    };
    Ok(SweepLearner {
        name: first.name.clone(),
        learner: first.learner.clone(),
        figure2_mse: cells
            .iter()
            .flat_map(|c| c.runs.iter().map(|r| r.mse))
            .collect(),
        sets: vec![
            set(SetName::Test).map_err(|e| statistics_of(cells, SetName::Test, e))?,
            set(SetName::Tuning).map_err(|e| statistics_of(cells, SetName::Tuning, e))?,
        ],
    })
}

/// `source`, an error of the statistics of one learner's `set` over `cells`, naming the learner, the set and the
/// cells' files.
fn statistics_of(cells: &[CellResult], set: SetName, source: BenchError) -> BenchError {
    let files: Vec<String> = cells
        .iter()
        .map(|c| format!("{CELLS_DIR}/{}-seed{}.json", c.name, c.master_seed))
        .collect();
    BenchError::StatisticsOf {
        part: format!(
            "learner `{}` on the {} set (cells {})",
            cells[0].name,
            set.as_str(),
            files.join(", ")
        ),
        source: Box::new(source),
    }
}

#[cfg(test)]
mod tests;
