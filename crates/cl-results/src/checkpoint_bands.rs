//! The checkpoint curve with interval bands: at each checkpoint, the IQM and the mean over runs of the ratio to the PID
//! on the Figure 2 reference, with 95 % bootstrap intervals (`eval-stats`' [`Bootstrap::curve`]).
//!
//! Every finished run of every master seed is one row; a resample draws runs once and keeps each run's whole curve,
//! so the band at one checkpoint is that checkpoint's own interval.

use eval_stats::{Bootstrap, Estimate, Scores, Statistic};
use serde::{Deserialize, Serialize};

use crate::report::RunSummary;
use bench_base::error::BenchError;

/// One checkpoint of a curve over runs: the IQM and the mean of the runs' ratios to a baseline there.
///
/// The one shape of the reproduction's bands (`checkpoint_bands` of `report.json`: the ratios to the PID on the
/// Figure 2 reference, the mean with its interval, `M` = [`Estimate`]) and of the comparison's curves (`curve` of
/// `comparison.json`: the ratios to the ZN PID on the test set, the mean as a number, `M` = `f64`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint<M = Estimate> {
    /// Training iterations.
    pub iteration: u64,
    /// The interquartile mean of the ratios over runs, with its interval.
    pub iqm: Estimate,
    /// The mean of the ratios over runs: with its interval in the reproduction's bands, the point in the
    /// comparison's curves.
    pub mean: M,
}

/// The bands of `runs` (every master seed's finished runs) at the checkpoints every run has, against the PID's `pid_mse`.
///
/// Empty without runs or checkpoints.
///
/// # Errors
/// [`BenchError::Statistics`] if a checkpoint's MSE is not finite or `pid_mse` is not finite and positive.
pub fn checkpoint_bands<'a>(
    runs: impl IntoIterator<Item = &'a RunSummary>,
    pid_mse: f64,
    bootstrap: &Bootstrap,
) -> Result<Vec<CurvePoint>, BenchError> {
    let runs: Vec<&RunSummary> = runs.into_iter().collect();
    let count = runs.iter().map(|r| r.checkpoints.len()).min().unwrap_or(0);
    if count == 0 {
        return Ok(Vec::new());
    }
    let per_checkpoint = (0..count)
        .map(|c| {
            let rows: Vec<[f64; 1]> = runs.iter().map(|r| [r.checkpoints[c].mse]).collect();
            Ok(Scores::from_runs(&rows)?.ratios_to(&[pid_mse])?)
        })
        .collect::<Result<Vec<_>, BenchError>>()?;
    let iqm = bootstrap.curve(&per_checkpoint, Statistic::Iqm)?;
    let mean = bootstrap.curve(&per_checkpoint, Statistic::Mean)?;
    Ok(iqm
        .points
        .into_iter()
        .zip(mean.points)
        .enumerate()
        .map(|(c, (iqm, mean))| CurvePoint {
            iteration: runs[0].checkpoints[c].iteration,
            iqm,
            mean,
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    use cl_core::Counters;

    use super::*;
    use crate::report::{Checkpoint, RunScores};
    use bench_base::rng::RunSeeds;

    fn run(mses: &[f64]) -> RunSummary {
        RunSummary {
            run: 0,
            seed: 1,
            seeds: RunSeeds {
                seed: 1,
                reference_seed: 2,
                learner_seed: 3,
            },
            mse: 1.0,
            checkpoints: mses
                .iter()
                .enumerate()
                .map(|(i, &mse)| Checkpoint {
                    iteration: 100 * (i as u64 + 1),
                    mse,
                    rules_total: 0,
                })
                .collect(),
            scores: RunScores {
                curve: Vec::new(),
                tuning: Vec::new(),
                memory: crate::report::ClCensus {
                    rules_total: 0,
                    rules_by_detectors: BTreeMap::new(),
                    rules_by_order: BTreeMap::new(),
                    counters: Counters::default(),
                },
            },
            reward_curve: Vec::new(),
            wall_seconds: 0.0,
        }
    }

    /// The reproduction's bands and the comparison's curves are one shape, the mean with or without its interval;
    /// both read back equal.
    #[test]
    fn both_curves_are_one_shape_and_round_trip() {
        let e = |point| Estimate {
            point,
            interval: eval_stats::Interval {
                lower: point - 0.5,
                upper: point + 0.5,
                confidence: 0.95,
            },
        };
        let band = CurvePoint {
            iteration: 10,
            iqm: e(1.0),
            mean: e(2.0),
        };
        let point = CurvePoint {
            iteration: 10,
            iqm: e(1.0),
            mean: 2.0,
        };
        let (b, p) = (
            serde_json::to_value(band).unwrap(),
            serde_json::to_value(point).unwrap(),
        );
        assert_eq!((&b["iteration"], &b["iqm"]), (&p["iteration"], &p["iqm"]));
        assert_eq!((&b["mean"]["point"], &p["mean"]), (&p["mean"], &2.0.into()));
        assert_eq!(serde_json::from_value::<CurvePoint>(b).unwrap(), band);
        assert_eq!(serde_json::from_value::<CurvePoint<f64>>(p).unwrap(), point);
    }

    #[test]
    fn bands_hold_the_point_estimates_of_the_ratios() {
        let runs = [
            run(&[4.0, 2.0]),
            run(&[8.0, 2.0]),
            run(&[6.0, 2.0]),
            run(&[2.0, 2.0]),
        ];
        let b = Bootstrap::new(7).with_resamples(200).unwrap();
        let bands = checkpoint_bands(&runs, 2.0, &b).unwrap();
        assert_eq!(bands.len(), 2);
        assert_eq!((bands[0].iteration, bands[1].iteration), (100, 200));
        // Ratios 2, 4, 3, 1: mean 2.5; IQM drops one at each end: (2 + 3) / 2.
        assert_eq!(bands[0].mean.point, 2.5);
        assert_eq!(bands[0].iqm.point, 2.5);
        assert!(bands[0].mean.interval.contains(2.5));
        assert!(bands[0].mean.interval.lower < bands[0].mean.interval.upper);
        // Every run equal: a degenerate interval at the point.
        assert_eq!(bands[1].mean.point, 1.0);
        assert_eq!(bands[1].mean.interval.lower, 1.0);
        assert_eq!(bands[1].mean.interval.upper, 1.0);
    }

    #[test]
    fn the_shortest_run_bounds_the_checkpoints_and_no_run_gives_none() {
        let b = Bootstrap::new(7).with_resamples(50).unwrap();
        let runs = [run(&[1.0, 1.0, 1.0]), run(&[1.0])];
        assert_eq!(checkpoint_bands(&runs, 1.0, &b).unwrap().len(), 1);
        assert!(checkpoint_bands(&[], 1.0, &b).unwrap().is_empty());
    }

    #[test]
    fn a_non_finite_mse_is_a_statistics_error() {
        let b = Bootstrap::new(7).with_resamples(50).unwrap();
        let runs = [run(&[f64::NAN]), run(&[1.0])];
        let err = checkpoint_bands(&runs, 1.0, &b).unwrap_err();
        assert!(matches!(err, BenchError::Statistics(_)), "{err}");
    }
}
