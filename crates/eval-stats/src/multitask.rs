//! Statistics across tasks, in the manner of rliable's multi-task benchmarks: scores normalised per task between a
//! simple baseline and a reference, their IQM over tasks × runs, the probability of improvement of one method over
//! another, and score distributions (performance profiles) over the normalised score.
//!
//! **Direction.** The rest of this crate takes costs (lower is better). A normalised score is the other way round,
//! as rliable's are: **higher is better**, 0 is the task's simple baseline and 1 its reference
//! ([`normalise`]). Every function of this module reads its scores that way:
//! [`Bootstrap::improvement`] is the probability that a run of X scores *higher* than a run of Y, and
//! [`Bootstrap::score_distribution`] the fraction of scores *above* τ. The IQM is the same in either direction,
//! so [`Bootstrap::estimate`] with [`Statistic::Iqm`](crate::Statistic::Iqm) serves normalised scores as they are.
//!
//! A method's scores are a [`Scores`] matrix, runs × tasks (the references of the other modules are the tasks
//! here); every method scores every task, but methods may have different numbers of runs (a fixed controller has
//! one). The bootstrap is stratified by task: each task's runs are resampled within that task, each method's
//! independently of the others' (rliable's `StratifiedIndependentBootstrap`).

use rand::rngs::ChaCha8Rng;
use rand::{Rng, SeedableRng};

use crate::bootstrap::Bootstrap;
use crate::error::{EvalStatsError, finite_parameter};
use crate::estimate::{Estimate, Interval};
use crate::profile::Profile;
use crate::scores::Scores;
use crate::statistic::quantile;

/// Costs normalised per task: `(simple[j] − cost) / (simple[j] − reference[j])` on task `j`.
///
/// Higher is better: a run scoring the simple baseline's cost scores 0, one scoring the reference's cost scores 1,
/// one better than the reference above 1, one worse than the simple baseline below 0.
///
/// # Errors
///
/// [`EvalStatsError::Shape`] unless `simple` and `reference` have one cost per task,
/// [`EvalStatsError::Baseline`] (with the difference `simple − reference`) for a task whose simple baseline does not
/// cost more than its reference (then 1 would not be better than 0) or whose costs are not finite,
/// [`EvalStatsError::NonFinite`] if a normalised score overflows.
///
/// # Examples
///
/// ```
/// use eval_stats::{Scores, normalise};
///
/// // Two runs on two tasks; the simple baseline costs 10 and 4, the reference 2 and 1.
/// let costs = Scores::from_runs(&[[2.0, 4.0], [6.0, 0.5]]).unwrap();
/// let n = normalise(&costs, &[10.0, 4.0], &[2.0, 1.0]).unwrap();
/// assert_eq!(n.reference(0), Some(&[1.0, 0.5][..]));
/// assert_eq!(n.reference(1), Some(&[0.0, 3.5 / 3.0][..]));
/// ```
pub fn normalise(
    costs: &Scores,
    simple: &[f64],
    reference: &[f64],
) -> Result<Scores, EvalStatsError> {
    for (what, given) in [("simple baseline", simple), ("reference", reference)] {
        if given.len() != costs.references() {
            return Err(EvalStatsError::Shape {
                what: format!("{what}: costs per task"),
                expected: costs.references(),
                found: given.len(),
            });
        }
    }
    let mut spans = Vec::with_capacity(simple.len());
    for (task, (&s, &r)) in simple.iter().zip(reference).enumerate() {
        let span = s - r;
        if !(s.is_finite() && r.is_finite() && span > 0.0 && span.is_finite()) {
            return Err(EvalStatsError::Baseline {
                reference: task,
                value: span,
            });
        }
        spans.push(span);
    }
    costs.map_by_reference(|task, cost| (simple[task] - cost) / spans[task])
}

/// The probability of improvement of every method over every other: `matrix[i][k]` is
/// [`Bootstrap::improvement`] of method `i` over method `k` (the diagonal is ½ with a degenerate interval).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ImprovementMatrix {
    /// Row `i`, column `k`: the probability that a run of method `i` scores higher than a run of method `k`.
    pub matrix: Vec<Vec<Estimate>>,
}

impl Bootstrap {
    /// The probability of improvement of `x` over `y` (normalised scores, higher is better), rliable's
    /// `probability_of_improvement`: on each task the Mann–Whitney probability that a run of `x` scores higher
    /// than a run of `y` over all pairs of their runs, ties counting ½, averaged over tasks; with its stratified
    /// bootstrap interval (each task's runs of `x` and of `y` resampled independently).
    ///
    /// # Errors
    ///
    /// [`EvalStatsError::Shape`] when `x` and `y` score different numbers of tasks.
    ///
    /// # Examples
    ///
    /// ```
    /// use eval_stats::{Bootstrap, Scores};
    ///
    /// let x = Scores::from_runs(&[[0.9, 0.2], [0.7, 0.4]]).unwrap();
    /// let y = Scores::from_runs(&[[0.8, 0.4]]).unwrap(); // one run: a fixed controller
    /// let p = Bootstrap::new(1).improvement(&x, &y).unwrap();
    /// // Task 0: 0.9 beats 0.8, 0.7 does not (1/2); task 1: 0.2 loses, 0.4 ties (1/4).
    /// assert_eq!(p.point, (0.5 + 0.25) / 2.0);
    /// ```
    pub fn improvement(&self, x: &Scores, y: &Scores) -> Result<Estimate, EvalStatsError> {
        if x.references() != y.references() {
            return Err(EvalStatsError::Shape {
                what: "y: tasks".into(),
                expected: x.references(),
                found: y.references(),
            });
        }
        let point = improvement_of(x, y, None);
        let key = ChaCha8Rng::seed_from_u64(self.seed()).get_seed();
        let mut replicates = Vec::with_capacity(self.resamples());
        let mut draws = Draws::default();
        for r in 0..self.resamples() {
            let mut rng = ChaCha8Rng::from_seed(key);
            rng.set_stream(r as u64);
            draws.draw(&mut rng, x);
            draws.draw_second(&mut rng, y);
            replicates.push(improvement_of(x, y, Some(&draws)));
        }
        Ok(self.percentile(point, &mut replicates))
    }

    /// [`Bootstrap::improvement`] of every method over every other, each pair from its own resamples.
    ///
    /// # Errors
    ///
    /// As [`Bootstrap::improvement`].
    pub fn improvement_matrix(
        &self,
        methods: &[Scores],
    ) -> Result<ImprovementMatrix, EvalStatsError> {
        let matrix = methods
            .iter()
            .map(|x| methods.iter().map(|y| self.improvement(x, y)).collect())
            .collect::<Result<_, _>>()?;
        Ok(ImprovementMatrix { matrix })
    }

    /// The score distribution of normalised scores (rliable's performance profile): for each τ the fraction of
    /// run–task pairs scoring **above** τ, with its stratified bootstrap band.
    ///
    /// Both it and its band are non-increasing in τ when `taus` ascend.
    ///
    /// # Errors
    ///
    /// [`EvalStatsError::Empty`] without thresholds, [`EvalStatsError::Parameter`] for a non-finite one.
    pub fn score_distribution(
        &self,
        scores: &Scores,
        taus: &[f64],
    ) -> Result<Profile, EvalStatsError> {
        if taus.is_empty() {
            return Err(EvalStatsError::Empty {
                what: "taus",
                item: "threshold",
            });
        }
        for (i, &tau) in taus.iter().enumerate() {
            finite_parameter(format!("taus[{i}]"), tau)?;
        }
        let fractions = self.run(std::slice::from_ref(scores), taus.len(), |sample, out| {
            for (slot, &tau) in out.iter_mut().zip(taus) {
                *slot = 1.0 - sample.fraction_at_most(tau);
            }
        });
        Ok(Profile {
            taus: taus.to_vec(),
            fractions,
        })
    }

    /// The estimate of `point` with the percentile interval of `replicates` (sorted here).
    fn percentile(&self, point: f64, replicates: &mut [f64]) -> Estimate {
        replicates.sort_unstable_by(f64::total_cmp);
        let tail = (1.0 - self.confidence()) / 2.0;
        Estimate {
            point,
            interval: Interval {
                lower: quantile(replicates, tail),
                upper: quantile(replicates, 1.0 - tail),
                confidence: self.confidence(),
            },
        }
    }
}

/// The run indices of one resample of two methods: per task, as many runs as each has, drawn within the task.
#[derive(Default)]
struct Draws {
    first: Vec<usize>,
    second: Vec<usize>,
}

impl Draws {
    fn draw(&mut self, rng: &mut ChaCha8Rng, scores: &Scores) {
        fill(&mut self.first, rng, scores);
    }

    fn draw_second(&mut self, rng: &mut ChaCha8Rng, scores: &Scores) {
        fill(&mut self.second, rng, scores);
    }
}

/// Task-major run indices of one resample of `scores`, drawn like the rest of the crate's bootstrap.
fn fill(out: &mut Vec<usize>, rng: &mut ChaCha8Rng, scores: &Scores) {
    let runs = scores.runs();
    out.clear();
    out.extend(
        (0..runs * scores.references())
            .map(|_| ((u128::from(rng.next_u64()) * runs as u128) >> 64) as usize),
    );
}

/// The Mann–Whitney probability of improvement of `x` over `y` averaged over tasks, on the runs `draws` picks (all
/// runs as given without).
fn improvement_of(x: &Scores, y: &Scores, draws: Option<&Draws>) -> f64 {
    let (m, n) = (x.runs(), y.runs());
    let mut total = 0.0;
    for task in 0..x.references() {
        let (xs, ys) = (
            x.reference(task).unwrap_or_default(),
            y.reference(task).unwrap_or_default(),
        );
        let pick = |values: &[f64], runs: usize, chosen: Option<&Vec<usize>>, i: usize| match chosen
        {
            Some(c) => values[c[task * runs + i]],
            None => values[i],
        };
        let mut wins = 0.0;
        for i in 0..m {
            let a = pick(xs, m, draws.map(|d| &d.first), i);
            for k in 0..n {
                let b = pick(ys, n, draws.map(|d| &d.second), k);
                wins += if a > b {
                    1.0
                } else if a == b {
                    0.5
                } else {
                    0.0
                };
            }
        }
        total += wins / (m * n) as f64;
    }
    total / x.references() as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Statistic;

    fn scores(rows: &[[f64; 3]]) -> Scores {
        Scores::from_runs(rows).unwrap()
    }

    #[test]
    fn improvement_of_x_over_y_and_of_y_over_x_sum_to_one() {
        let x = scores(&[[0.1, 0.5, 0.9], [0.4, 0.5, 0.2], [0.7, 0.3, 0.3]]);
        let y = scores(&[[0.2, 0.5, 0.3], [0.6, 0.1, 0.9]]);
        let b = Bootstrap::new(3).with_resamples(200).unwrap();
        let (xy, yx) = (
            b.improvement(&x, &y).unwrap(),
            b.improvement(&y, &x).unwrap(),
        );
        assert!((xy.point + yx.point - 1.0).abs() < 1e-12);
        assert!(xy.interval.lower <= xy.interval.upper);
        // Against itself every pair of a run with itself is a tie; the others split evenly: ½.
        assert_eq!(b.improvement(&x, &x).unwrap().point, 0.5);
    }

    #[test]
    fn the_score_distribution_is_the_complement_of_the_profile() {
        let x = scores(&[[0.1, 0.5, 0.9], [0.4, 0.5, 0.2]]);
        let b = Bootstrap::new(5).with_resamples(100).unwrap();
        let taus = [0.0, 0.3, 0.5, 1.0];
        let above = b.score_distribution(&x, &taus).unwrap();
        let below = b.profile(&x, &taus).unwrap();
        for (a, p) in above.fractions.iter().zip(&below.fractions) {
            assert!((a.point + p.point - 1.0).abs() < 1e-12);
            assert!((a.interval.lower + p.interval.upper - 1.0).abs() < 1e-12);
        }
        // The IQM of normalised scores is the crate's IQM: direction does not matter to it.
        let iqm = b.estimate(&x, Statistic::Iqm).unwrap();
        assert!((iqm.point - (0.4 + 0.5 + 0.5 + 0.2) / 4.0).abs() < 1e-12);
    }
}
