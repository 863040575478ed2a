//! The figures on the held-out reference sets: per-reference ratios to the PID and their statistics with intervals.
//!
//! Every finished run of a learner (over one or several master seeds) is a row, every reference of the set a column;
//! each cell is the run's final MSE on that reference divided by the PID's MSE on the same reference.
//! Over that matrix `eval-stats` gives the IQM, mean, median and probability of improvement with 95 % stratified bootstrap
//! intervals (runs resampled within each reference), the worst run and the performance profile.
//! A run that failed in training has no row: it is counted in [`SetReport::failed`].

use eval_stats::{Bootstrap, Profile, Scores, Summary, log_grid};
use serde::{Deserialize, Serialize};

use arm_task::config::TaskConfig;
use arm_task::reference::SetName;
use bench_base::error::BenchError;

/// Resamples of every bootstrap interval of a report.
pub const RESAMPLES: usize = eval_stats::DEFAULT_RESAMPLES;

/// Smallest threshold τ of the performance profile (a ratio to the PID).
pub const PROFILE_LOW: f64 = 0.125;
/// Largest threshold τ of the performance profile.
pub const PROFILE_HIGH: f64 = 8.0;
/// Thresholds of the performance profile, evenly spaced in log scale (six per factor of two).
pub const PROFILE_POINTS: usize = 37;

/// How the intervals of a report were computed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BootstrapRecord {
    /// The bootstrap's seed (the first master seed).
    pub seed: u64,
    /// Resamples per interval.
    pub resamples: usize,
    /// Nominal coverage of every interval.
    pub confidence: f64,
}

impl BootstrapRecord {
    /// The record of the report's bootstrap: [`RESAMPLES`] resamples, 95 % intervals, seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            seed,
            resamples: RESAMPLES,
            confidence: eval_stats::DEFAULT_CONFIDENCE,
        }
    }

    /// The bootstrap this record describes.
    ///
    /// # Errors
    /// [`BenchError::Statistics`] for a number of resamples or a confidence `eval-stats` refuses.
    pub fn bootstrap(&self) -> Result<Bootstrap, BenchError> {
        Ok(Bootstrap::new(self.seed)
            .with_resamples(self.resamples)?
            .with_confidence(self.confidence)?)
    }
}

/// One row of a set's matrix: which run of which master seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ScoredRun {
    /// The master seed.
    pub master_seed: u64,
    /// The run's index under that master seed.
    pub run: usize,
}

/// One finished run's final MSE on every reference of a set, with where it comes from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SetRow {
    /// The run.
    pub source: ScoredRun,
    /// Its MSE on each reference of the set, in seed order, rad².
    pub mse: Vec<f64>,
}

/// One learner's figures on one held-out set.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SetReport {
    /// The set (`tuning` or `test`).
    pub set: SetName,
    /// The seeds of its references, in order.
    pub reference_seeds: Vec<u64>,
    /// The PID's MSE on each reference, rad².
    pub pid_mse: Vec<f64>,
    /// Each finished run's MSE on each reference.
    pub rows: Vec<SetRow>,
    /// Runs that failed in training (no row).
    pub failed: usize,
    /// IQM, mean, median, probability of improvement of the ratios with their intervals, and the worst ratio (`None` without rows).
    pub summary: Option<Summary>,
    /// The run of the worst ratio.
    pub worst_run: Option<ScoredRun>,
    /// The fraction of run–reference ratios ≤ τ, with its interval band.
    pub profile: Option<Profile>,
}

/// A finished run as a source of held-out figures: its index and its final MSE on each reference of a set.
pub trait HeldOutRun {
    /// The run's index under its master seed.
    fn index(&self) -> usize;
    /// Its final MSE on each reference of `set`, in seed order, rad².
    fn held_out_mse(&self, set: SetName) -> &[f64];
}

/// One learner's report on `set` from its finished runs, each with its master seed; `failed` runs have no row.
///
/// # Errors
/// As [`SetReport::summarize`].
pub fn set_report<'a, R: HeldOutRun + 'a>(
    set: SetName,
    task: &TaskConfig,
    pid_mse: Vec<f64>,
    runs: impl IntoIterator<Item = (u64, &'a R)>,
    failed: usize,
    bootstrap: &Bootstrap,
) -> Result<SetReport, BenchError> {
    let rows = runs
        .into_iter()
        .map(|(master_seed, r)| SetRow {
            source: ScoredRun {
                master_seed,
                run: r.index(),
            },
            mse: r.held_out_mse(set).to_vec(),
        })
        .collect();
    let seeds = task.reference_sets.seeds(set).seeds().collect();
    SetReport::summarize(set, seeds, pid_mse, rows, failed, bootstrap)
}

impl SetReport {
    /// Summarizes `rows` against the PID's MSE on the same references.
    ///
    /// # Errors
    /// [`BenchError::Statistics`] if a row has the wrong number of references, an MSE is not finite,
    /// or a PID MSE is not finite and positive.
    pub fn summarize(
        set: SetName,
        reference_seeds: Vec<u64>,
        pid_mse: Vec<f64>,
        rows: Vec<SetRow>,
        failed: usize,
        bootstrap: &Bootstrap,
    ) -> Result<Self, BenchError> {
        let mut report = Self {
            set,
            reference_seeds,
            pid_mse,
            rows,
            failed,
            summary: None,
            worst_run: None,
            profile: None,
        };
        if report.rows.is_empty() || report.pid_mse.is_empty() {
            return Ok(report);
        }
        let ratios = report.ratios()?;
        let summary = bootstrap.summary(&ratios);
        report.worst_run = Some(report.rows[summary.worst.cell.run].source);
        report.summary = Some(summary);
        let taus = log_grid(PROFILE_LOW, PROFILE_HIGH, PROFILE_POINTS)?;
        report.profile = Some(bootstrap.profile(&ratios, &taus)?);
        Ok(report)
    }

    /// The matrix of ratios, runs × references.
    ///
    /// # Errors
    /// As [`SetReport::summarize`].
    pub fn ratios(&self) -> Result<Scores, BenchError> {
        let mse: Vec<&[f64]> = self.rows.iter().map(|r| r.mse.as_slice()).collect();
        Ok(Scores::from_runs(&mse)?.ratios_to(&self.pid_mse)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(master_seed: u64, run: usize, mse: &[f64]) -> SetRow {
        SetRow {
            source: ScoredRun { master_seed, run },
            mse: mse.to_vec(),
        }
    }

    #[test]
    fn ratios_are_per_reference_and_the_worst_run_is_named() {
        let rows = vec![
            row(7, 0, &[1.0, 4.0]),
            row(7, 1, &[3.0, 2.0]),
            row(8, 0, &[1.5, 10.0]),
        ];
        let b = Bootstrap::new(1).with_resamples(200).unwrap();
        let r =
            SetReport::summarize(SetName::Test, vec![5, 6], vec![2.0, 4.0], rows, 1, &b).unwrap();
        let s = r.summary.unwrap();
        // Ratios: 0.5, 1.0 | 1.5, 0.5 | 0.75, 2.5.
        assert!((s.mean.point - (0.5 + 1.0 + 1.5 + 0.5 + 0.75 + 2.5) / 6.0).abs() < 1e-12);
        assert_eq!(s.worst.value, 2.5);
        assert_eq!(
            r.worst_run,
            Some(ScoredRun {
                master_seed: 8,
                run: 0
            })
        );
        // Below 1: 0.5, 0.5, 0.75; the tie at 1 counts one half.
        assert!((s.probability_of_improvement.point - 3.5 / 6.0).abs() < 1e-12);
        let p = r.profile.unwrap();
        assert_eq!(p.taus.len(), PROFILE_POINTS);
        assert_eq!(p.fractions.last().unwrap().point, 1.0);
        assert_eq!(r.failed, 1);
    }

    #[test]
    fn no_rows_give_no_figures_and_bad_input_is_a_typed_error() {
        let b = Bootstrap::new(1);
        let r = SetReport::summarize(SetName::Tuning, vec![1], vec![1.0], vec![], 3, &b).unwrap();
        assert!(r.summary.is_none() && r.profile.is_none());
        let bad = SetReport::summarize(
            SetName::Test,
            vec![1, 2],
            vec![1.0, 0.0],
            vec![row(1, 0, &[1.0, 1.0])],
            0,
            &b,
        );
        assert!(matches!(bad, Err(BenchError::Statistics(_))), "{bad:?}");
        let ragged = SetReport::summarize(
            SetName::Test,
            vec![1, 2],
            vec![1.0, 1.0],
            vec![row(1, 0, &[1.0, 1.0]), row(1, 1, &[1.0])],
            0,
            &b,
        );
        assert!(matches!(ragged, Err(BenchError::Statistics(_))));
    }
}
