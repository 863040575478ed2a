//! Evaluation statistics for learning and control experiments, in the manner of rliable
//! (Agarwal et al., "Deep reinforcement learning at the edge of the statistical precipice", NeurIPS 2021).
//!
//! The input is a matrix of scores, runs × references (tasks), optionally × master seeds ([`Scores`]).
//! Scores are costs: lower is better, as the MSE of a learner divided by a baseline's MSE on the same reference
//! ([`Scores::ratios_to`]).
//! Over it this crate computes
//!
//! - aggregates ([`Statistic`]): the mean, the median of all scores, rliable's median of the references' means,
//!   the interquartile mean (IQM, the mean of the middle 50 % of all scores pooled), and the fraction of scores
//!   below a threshold, whose value at 1 on ratios is the probability of improvement over the baseline;
//! - their 95 % stratified bootstrap confidence intervals ([`Bootstrap`]): runs are resampled within each
//!   reference, and the interval is the percentile interval of the resampled statistic;
//! - the worst run ([`Scores::worst`]);
//! - a performance profile with its interval band ([`Bootstrap::profile`], thresholds from [`log_grid`]);
//! - checkpoint curves with interval bands ([`Bootstrap::curve`]);
//! - all headline figures at once ([`Bootstrap::summary`]);
//! - across tasks, as rliable does for multi-task benchmarks (module `multitask`): scores normalised per task between
//!   a simple baseline (0) and a reference (1), **higher is better** ([`normalise`]), their IQM over tasks × runs
//!   ([`Statistic::Iqm`], stratified by task), the probability of improvement of one method over another
//!   ([`Bootstrap::improvement`], [`Bootstrap::improvement_matrix`]) and the score distribution over the normalised
//!   score ([`Bootstrap::score_distribution`]: the fraction above τ).
//!
//! The bootstrap is seeded and deterministic: the same seed, number of resamples and input give the same bits
//! on every platform (see [`Bootstrap`] for the generator).
//! Bad input is a typed [`EvalStatsError`] naming what and where, never a panic.
//!
//! # Cross-check against rliable
//!
//! `tests/eval-stats/rliable.rs` asserts agreement with rliable 1.2 on the fixed matrices of `tests/data/rliable.json`:
//! point estimates to relative 1e-12, interval end points to within four standard deviations of bootstrap noise
//! (the fixture records rliable's spread over 20 generator seeds). Python is needed only to regenerate the fixtures:
//!
//! ```sh
//! python3 -m venv .venv-rliable
//! .venv-rliable/bin/pip install "rliable==1.2.0" "pandas<3" numpy scipy
//! .venv-rliable/bin/python crates/eval-stats/tests/data/rliable_fixtures.py
//! ```
//!
//! `docs/evaluation.md` of the repository explains every statistic, the intervals and the tolerances.
//!
//! # Performance
//!
//! [`Bootstrap::summary`] with 2 000 resamples of a 10 × 8 matrix costs about 4 ms of CPU time on one thread, release build
//! (`cargo bench -p eval-stats` measured 14 ms wall for it, and 13 ms for a 33-point profile, on a 2-core machine at a load average of 12).
//!
//! # Example
//!
//! ```
//! use eval_stats::{Bootstrap, Scores, Statistic, log_grid};
//!
//! // Three runs of a learner on two references, and a baseline's score on each reference.
//! let mse = Scores::from_runs(&[[0.8, 2.4], [1.2, 1.8], [0.6, 3.3]]).unwrap();
//! let ratios = mse.ratios_to(&[1.0, 2.0]).unwrap();
//!
//! let bootstrap = Bootstrap::new(42); // 2 000 resamples, 95 % intervals
//! let summary = bootstrap.summary(&ratios);
//! assert_eq!(summary.probability_of_improvement.point, 3.0 / 6.0); // 0.8, 0.6 and 0.9 are below 1
//! assert_eq!(summary.worst.value, 1.65);
//! assert_eq!(summary.worst.cell.run, 2);
//!
//! let profile = bootstrap.profile(&ratios, &log_grid(0.5, 2.0, 5).unwrap()).unwrap();
//! assert_eq!(profile.fractions.last().unwrap().point, 1.0);
//! let same = bootstrap.estimate(&ratios, Statistic::Iqm).unwrap();
//! assert_eq!(same, summary.iqm);
//! ```
//!
//! # References
//!
//! R. Agarwal, M. Schwarzer, P. S. Castro, A. Courville and M. G. Bellemare (2021),
//! "Deep reinforcement learning at the edge of the statistical precipice", NeurIPS 34; the `rliable` library.

mod bootstrap;
mod curve;
mod error;
mod estimate;
mod multitask;
mod profile;
mod scores;
mod statistic;
mod summary;

pub use bootstrap::{Bootstrap, DEFAULT_CONFIDENCE, DEFAULT_RESAMPLES};
pub use curve::Curve;
pub use error::EvalStatsError;
pub use estimate::{Estimate, Interval};
pub use multitask::{ImprovementMatrix, normalise};
pub use profile::{Profile, log_grid};
pub use scores::{Cell, Scores, WorstRun};
pub use statistic::Statistic;
pub use summary::Summary;
