//! The rule-economy Pareto front: each sweep learner's ratio to the PID on the held-out sets (IQM and mean, with
//! their intervals) against its mean number of rules, beside the paper's point.
//!
//! [`collect`] reads sweep output directories into a small [`ParetoData`] (summaries, no per-run data), which
//! [`write_data`] stores as JSON; `cl_report::draw_pareto` renders the figure from it, so the figure regenerates from the committed
//! data alone.

use std::path::{Path, PathBuf};

use cl_core::LearnerConfig;
use eval_stats::Estimate;
use serde::{Deserialize, Serialize};

use crate::sweep::{CELLS_DIR, SweepReport};
use crate::sweep_run::{merge_dirs, read_cell};
use arm_task::reference::SetName;
use bench_base::error::BenchError;
use bench_base::{read_text, write_json};
use cl_results::held_out::SetReport;

/// The `format` of a Pareto data file.
pub const PARETO_FORMAT: &str = "cl-bench/pareto";
/// Version of the Pareto data format.
pub const PARETO_VERSION: u32 = 1;
/// The paper's rules after learning (section 3).
pub const PAPER_RULES: f64 = 7457.0;
/// The paper's ratio of the learner's MSE to the PID's on its one reference (section 3).
pub const PAPER_RATIO: f64 = 0.84;

/// A learner's IQM and mean ratio to the PID on one held-out set, with their intervals.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SetFigures {
    /// The interquartile mean of the run–reference ratios.
    pub iqm: Estimate,
    /// Their mean.
    pub mean: Estimate,
}

/// One learner of a sweep, summarized.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParetoPoint {
    /// The learner's name in its sweep.
    pub name: String,
    /// The master seeds its runs come from.
    pub master_seeds: Vec<u64>,
    /// Finished runs.
    pub runs: usize,
    /// Rules at the end of training: mean, min and max over the finished runs.
    pub rules_mean: f64,
    /// The fewest rules of a run.
    pub rules_min: usize,
    /// The most rules of a run.
    pub rules_max: usize,
    /// The test set's figures (held out: they report, no choice looks at them).
    pub test: SetFigures,
    /// The tuning set's figures (what choices look at).
    pub tuning: SetFigures,
    /// The learner's configuration.
    pub learner: LearnerConfig,
}

/// The data of the Pareto figure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParetoData {
    /// Always [`PARETO_FORMAT`].
    pub format: String,
    /// [`PARETO_VERSION`].
    pub version: u32,
    /// The paper's point: (rules, ratio).
    pub paper: (f64, f64),
    /// Every learner, in the order of the directories read and of their specifications.
    pub points: Vec<ParetoPoint>,
}

/// The summaries of every learner of the sweep output directories `dirs` (each one whole sweep); a learner name met
/// again in a later directory replaces the earlier one.
///
/// # Errors
/// As [`merge_dirs`] for a directory that is not a complete sweep, [`BenchError::Format`] for a learner without
/// held-out figures.
pub fn collect(dirs: &[PathBuf]) -> Result<ParetoData, BenchError> {
    let mut points: Vec<ParetoPoint> = Vec::new();
    for dir in dirs {
        let report = merge_dirs(std::slice::from_ref(dir))?;
        let rules = rules_by_learner(dir)?;
        for p in points_of(dir, &report, &rules)? {
            match points.iter_mut().find(|q| q.name == p.name) {
                Some(q) => *q = p,
                None => points.push(p),
            }
        }
    }
    Ok(ParetoData {
        format: PARETO_FORMAT.into(),
        version: PARETO_VERSION,
        paper: (PAPER_RULES, PAPER_RATIO),
        points,
    })
}

/// The final rule counts of every finished run in `dir`'s cells, by learner name.
fn rules_by_learner(dir: &Path) -> Result<Vec<(String, Vec<usize>)>, BenchError> {
    let cells = dir.join(CELLS_DIR);
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&cells)
        .map_err(|e| BenchError::io(&cells, e))?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    paths.sort();
    let mut out: Vec<(String, Vec<usize>)> = Vec::new();
    for p in paths {
        let cell = read_cell(&p)?;
        let counts = cell.runs.iter().map(|r| r.rules_total);
        match out.iter_mut().find(|(n, _)| *n == cell.name) {
            Some((_, v)) => v.extend(counts),
            None => out.push((cell.name, counts.collect())),
        }
    }
    Ok(out)
}

fn points_of(
    dir: &Path,
    report: &SweepReport,
    rules: &[(String, Vec<usize>)],
) -> Result<Vec<ParetoPoint>, BenchError> {
    let seeds = &report.spec.seeds;
    report
        .learners
        .iter()
        .map(|l| {
            let missing = |what: &str| {
                BenchError::invalid(dir, format!("learner `{}` has no {what}", l.name))
            };
            let counts = rules
                .iter()
                .find(|(n, _)| *n == l.name)
                .map(|(_, v)| v.as_slice())
                .filter(|v| !v.is_empty())
                .ok_or_else(|| missing("finished run"))?;
            let figures = |set: SetName| -> Result<SetFigures, BenchError> {
                let s = l
                    .sets
                    .iter()
                    .find(|s| s.set == set)
                    .and_then(|s: &SetReport| s.summary.as_ref())
                    .ok_or_else(|| missing("held-out summary"))?;
                Ok(SetFigures {
                    iqm: s.iqm,
                    mean: s.mean,
                })
            };
            Ok(ParetoPoint {
                name: l.name.clone(),
                master_seeds: (seeds.first..seeds.first + seeds.count as u64).collect(),
                runs: counts.len(),
                rules_mean: counts.iter().sum::<usize>() as f64 / counts.len() as f64,
                rules_min: counts.iter().copied().min().unwrap_or(0),
                rules_max: counts.iter().copied().max().unwrap_or(0),
                test: figures(SetName::Test)?,
                tuning: figures(SetName::Tuning)?,
                learner: l.learner.clone(),
            })
        })
        .collect()
}

/// Writes `data` as pretty JSON, atomically.
///
/// # Errors
/// As [`write_json`].
pub fn write_data(path: &Path, data: &ParetoData) -> Result<(), BenchError> {
    write_json(path, data)
}

/// Reads a Pareto data file.
///
/// # Errors
/// [`BenchError::Io`] if it cannot be read, [`BenchError::Format`] if it is not a Pareto data file of this version.
pub fn read_data(path: &Path) -> Result<ParetoData, BenchError> {
    let data: ParetoData = serde_json::from_str(&read_text(path)?)
        .map_err(|e| BenchError::format(path, "not a Pareto data file", e))?;
    if data.format != PARETO_FORMAT || data.version != PARETO_VERSION {
        return Err(BenchError::invalid(
            path,
            format!(
                "format {} version {}, expected {PARETO_FORMAT} version {PARETO_VERSION}",
                data.format, data.version
            ),
        ));
    }
    check_bounds(path, &data)?;
    Ok(data)
}

/// The range of every number the figure puts on its log axes (ratios, interval ends, rules): beyond it the axes
/// have no sensible ticks.
pub const AXIS_RANGE: (f64, f64) = (1e-9, 1e9);

/// Refuses a number outside [`AXIS_RANGE`] (or an interval whose ends are swapped), naming the point and the field.
fn check_bounds(path: &Path, data: &ParetoData) -> Result<(), BenchError> {
    let (lo, hi) = AXIS_RANGE;
    let check = |field: String, v: f64| {
        if (lo..=hi).contains(&v) {
            Ok(())
        } else {
            Err(BenchError::invalid(
                path,
                format!("{field} = {v:e}: the figure's log axes take {lo:e} to {hi:e}"),
            ))
        }
    };
    check("paper.0".into(), data.paper.0)?;
    check("paper.1".into(), data.paper.1)?;
    for (i, p) in data.points.iter().enumerate() {
        let at = format!("points[{i}] ({})", p.name);
        check(format!("{at}.rules_mean"), p.rules_mean)?;
        for (set, figures) in [("test", &p.test), ("tuning", &p.tuning)] {
            for (stat, e) in [("iqm", &figures.iqm), ("mean", &figures.mean)] {
                let field = format!("{at}.{set}.{stat}");
                check(format!("{field}.point"), e.point)?;
                check(format!("{field}.interval.lower"), e.interval.lower)?;
                check(format!("{field}.interval.upper"), e.interval.upper)?;
                if e.interval.lower > e.interval.upper {
                    return Err(BenchError::invalid(
                        path,
                        format!(
                            "{field}.interval: lower {:e} above upper {:e}",
                            e.interval.lower, e.interval.upper
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The points on the Pareto front of (rules, ratio), both to be minimized: the indices of the points no other point
/// matches or beats on both with a strict gain on one, by rules ascending.
pub fn front(points: &[(f64, f64)]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len()).collect();
    idx.sort_by(|&a, &b| {
        points[a]
            .0
            .total_cmp(&points[b].0)
            .then(points[a].1.total_cmp(&points[b].1))
    });
    let mut out = Vec::new();
    let mut best = f64::INFINITY;
    for i in idx {
        if points[i].1 < best {
            best = points[i].1;
            out.push(i);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_front_keeps_only_undominated_points() {
        let pts = [
            (10.0, 1.0),
            (5.0, 2.0),
            (7.0, 2.5),
            (20.0, 0.5),
            (5.0, 3.0),
            (12.0, 1.0),
        ];
        assert_eq!(front(&pts), vec![1, 0, 3]);
        assert_eq!(front(&[]), Vec::<usize>::new());
    }

    #[test]
    fn extreme_interval_bounds_are_refused_naming_the_point() {
        let committed = include_str!("../../../docs/results/pareto/pareto.json");
        let dir_guard = tempfile::Builder::new()
            .prefix("pareto-bounds-")
            .tempdir()
            .unwrap();
        let dir = dir_guard.path().join("scratch");
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("pareto.json");
        std::fs::write(&path, committed).unwrap();
        let data = read_data(&path).unwrap();
        let name = data.points[0].name.clone();
        for bad in [5e-324, 1.7e308, 0.0] {
            let mut v: serde_json::Value = serde_json::from_str(committed).unwrap();
            v["points"][0]["test"]["iqm"]["interval"]["lower"] = bad.into();
            std::fs::write(&path, v.to_string()).unwrap();
            let e = read_data(&path).unwrap_err().to_string();
            let field = format!("points[0] ({name}).test.iqm.interval.lower");
            assert!(e.contains(&field), "{bad}: {e}");
        }
        let mut v: serde_json::Value = serde_json::from_str(committed).unwrap();
        v["points"][0]["tuning"]["mean"]["interval"]["upper"] = 1e-8.into();
        std::fs::write(&path, v.to_string()).unwrap();
        let e = read_data(&path).unwrap_err().to_string();
        assert!(e.contains("tuning.mean.interval"), "{e}");
    }
}
