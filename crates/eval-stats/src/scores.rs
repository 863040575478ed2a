//! The score matrix: runs × references, optionally × master seeds, validated once.

use std::fmt;

use crate::error::EvalStatsError;

/// Where one score sits: its master seed, its run within that seed, and its reference (task).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Cell {
    /// Index of the master seed (0 when the scores have no seed axis).
    pub seed: usize,
    /// Index of the run within its master seed.
    pub run: usize,
    /// Index of the reference (task).
    pub reference: usize,
}

impl fmt::Display for Cell {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "seed {}, run {}, reference {}",
            self.seed, self.run, self.reference
        )
    }
}

/// A rectangular matrix of finite scores, every run scoring every reference (task).
///
/// Scores are costs: lower is better (for example the MSE of a learner divided by a baseline's MSE).
/// Negate rewards before building one.
///
/// With several master seeds, the runs of all seeds of a reference form that reference's stratum:
/// runs of different master seeds are independent repetitions of the same experiment,
/// and the bootstrap resamples them together (see [`Bootstrap`](crate::Bootstrap)).
#[derive(Debug, Clone, PartialEq)]
pub struct Scores {
    runs_per_seed: usize,
    seeds: usize,
    references: usize,
    /// Reference-major: the scores of reference `j` are `values[j * runs .. (j + 1) * runs]`,
    /// seed-major within a reference.
    values: Vec<f64>,
}

impl Scores {
    /// Scores from `rows[run][reference]`, the layout of rliable's score matrices.
    ///
    /// # Errors
    ///
    /// [`EvalStatsError::Empty`] without runs or references, [`EvalStatsError::Ragged`] when a run
    /// scores a different number of references than run 0, [`EvalStatsError::NonFinite`] for NaN or ±∞.
    ///
    /// # Examples
    ///
    /// ```
    /// let scores = eval_stats::Scores::from_runs(&[[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]]).unwrap();
    /// assert_eq!((scores.runs(), scores.references()), (3, 2));
    /// assert_eq!(scores.reference(1), Some(&[2.0, 4.0, 6.0][..]));
    /// ```
    pub fn from_runs<R: AsRef<[f64]>>(rows: &[R]) -> Result<Self, EvalStatsError> {
        Self::from_seeds(&[rows])
    }

    /// Scores from `seeds[seed][run][reference]`: several master seeds, each with the same runs and references.
    ///
    /// # Errors
    ///
    /// As [`Scores::from_runs`]; also [`EvalStatsError::Empty`] without seeds and
    /// [`EvalStatsError::Ragged`] when a seed has a different number of runs than seed 0.
    pub fn from_seeds<S: AsRef<[R]>, R: AsRef<[f64]>>(seeds: &[S]) -> Result<Self, EvalStatsError> {
        let first = seeds.first().ok_or(EvalStatsError::Empty {
            what: "scores",
            item: "master seed",
        })?;
        let runs_per_seed = first.as_ref().len();
        let references = first.as_ref().first().map_or(0, |r| r.as_ref().len());
        if runs_per_seed == 0 {
            return Err(EvalStatsError::Empty {
                what: "scores",
                item: "run",
            });
        }
        if references == 0 {
            return Err(EvalStatsError::Empty {
                what: "scores",
                item: "reference",
            });
        }
        let runs = runs_per_seed * seeds.len();
        let mut values = vec![0.0; runs * references];
        for (seed, rows) in seeds.iter().enumerate() {
            let rows = rows.as_ref();
            ragged("scores", "master seed", seed, rows.len(), runs_per_seed)?;
            for (run, row) in rows.iter().enumerate() {
                let row = row.as_ref();
                ragged(
                    "scores",
                    "run",
                    seed * runs_per_seed + run,
                    row.len(),
                    references,
                )?;
                for (reference, &value) in row.iter().enumerate() {
                    if !value.is_finite() {
                        let cell = Cell {
                            seed,
                            run,
                            reference,
                        };
                        return Err(EvalStatsError::NonFinite { cell, value });
                    }
                    values[reference * runs + seed * runs_per_seed + run] = value;
                }
            }
        }
        Ok(Self {
            runs_per_seed,
            seeds: seeds.len(),
            references,
            values,
        })
    }

    /// Runs per reference, over all master seeds.
    pub fn runs(&self) -> usize {
        self.runs_per_seed * self.seeds
    }

    /// Runs per reference and master seed.
    pub fn runs_per_seed(&self) -> usize {
        self.runs_per_seed
    }

    /// Master seeds (1 for scores built with [`Scores::from_runs`]).
    pub fn seeds(&self) -> usize {
        self.seeds
    }

    /// References (tasks).
    pub fn references(&self) -> usize {
        self.references
    }

    /// All scores, `runs() * references()` of them.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Always false: a `Scores` holds at least one score.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The scores of one reference, one per run (seed-major); `None` past the last reference.
    pub fn reference(&self, reference: usize) -> Option<&[f64]> {
        let runs = self.runs();
        self.values.get(reference * runs..(reference + 1) * runs)
    }

    /// All scores, reference-major.
    pub(crate) fn values(&self) -> &[f64] {
        &self.values
    }

    /// Where the `index`-th run (over all seeds) of `reference` sits.
    pub(crate) fn cell(&self, run: usize, reference: usize) -> Cell {
        Cell {
            seed: run / self.runs_per_seed,
            run: run % self.runs_per_seed,
            reference,
        }
    }

    /// Every score divided by the baseline's score on the same reference: `self[run][j] / baseline[j]`.
    ///
    /// With a deterministic baseline such as a PID (one score per reference), a ratio below 1 is a
    /// run–reference pair on which the scores beat the baseline.
    ///
    /// # Errors
    ///
    /// [`EvalStatsError::Shape`] when `baseline` does not have one score per reference,
    /// [`EvalStatsError::Baseline`] when one of them is not finite and positive,
    /// [`EvalStatsError::NonFinite`] when a ratio overflows.
    pub fn ratios_to(&self, baseline: &[f64]) -> Result<Self, EvalStatsError> {
        if baseline.len() != self.references {
            return Err(EvalStatsError::Shape {
                what: "baseline: scores per reference".into(),
                expected: self.references,
                found: baseline.len(),
            });
        }
        if let Some((reference, &value)) = baseline
            .iter()
            .enumerate()
            .find(|(_, b)| !(b.is_finite() && **b > 0.0))
        {
            return Err(EvalStatsError::Baseline { reference, value });
        }
        let runs = self.runs();
        let mut ratios = self.clone();
        for (i, value) in ratios.values.iter_mut().enumerate() {
            let reference = i / runs;
            *value /= baseline[reference];
            if !value.is_finite() {
                let cell = self.cell(i % runs, reference);
                return Err(EvalStatsError::NonFinite {
                    cell,
                    value: *value,
                });
            }
        }
        Ok(ratios)
    }

    /// Every score mapped by `f(reference, score)`; an error names the first cell where the result is not finite.
    pub(crate) fn map_by_reference(
        &self,
        f: impl Fn(usize, f64) -> f64,
    ) -> Result<Self, EvalStatsError> {
        let runs = self.runs();
        let mut mapped = self.clone();
        for (i, value) in mapped.values.iter_mut().enumerate() {
            *value = f(i / runs, *value);
            if !value.is_finite() {
                let cell = self.cell(i % runs, i / runs);
                return Err(EvalStatsError::NonFinite {
                    cell,
                    value: *value,
                });
            }
        }
        Ok(mapped)
    }

    /// The worst score (the largest: lower is better) and where it is; the first in (seed, run, reference) order on ties.
    pub fn worst(&self) -> WorstRun {
        let runs = self.runs();
        let mut worst = WorstRun {
            value: self.values[0],
            cell: self.cell(0, 0),
        };
        for (i, &value) in self.values.iter().enumerate() {
            let cell = self.cell(i % runs, i / runs);
            if value > worst.value || (value == worst.value && cell < worst.cell) {
                worst = WorstRun { value, cell };
            }
        }
        worst
    }
}

/// The worst run–reference pair of a score matrix: its score and where it is.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct WorstRun {
    /// The score (the largest of the matrix).
    pub value: f64,
    /// Where it is.
    pub cell: Cell,
}

fn ragged(
    what: &'static str,
    item: &'static str,
    index: usize,
    found: usize,
    expected: usize,
) -> Result<(), EvalStatsError> {
    if found == expected {
        Ok(())
    } else {
        Err(EvalStatsError::Ragged {
            what,
            item,
            index,
            found,
            expected,
        })
    }
}
