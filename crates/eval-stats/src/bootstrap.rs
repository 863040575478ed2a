//! The stratified bootstrap: resampling runs within each reference, percentile intervals.

use rand::rngs::ChaCha8Rng;
use rand::{Rng, SeedableRng};

use crate::error::EvalStatsError;
use crate::estimate::{Estimate, Interval};
use crate::scores::Scores;
use crate::statistic::{Sample, quantile};

/// The number of bootstrap resamples unless set otherwise.
pub const DEFAULT_RESAMPLES: usize = 2000;

/// The coverage of the intervals unless set otherwise.
pub const DEFAULT_CONFIDENCE: f64 = 0.95;

/// A seeded stratified bootstrap: its number of resamples, the coverage of its intervals and its seed.
///
/// Each resample draws, for every reference independently, as many runs as it has, with replacement,
/// from that reference's runs (rliable's `StratifiedBootstrap` without task resampling).
/// An interval is the percentile interval of the resampled statistic: its `(1 − c)/2` and `(1 + c)/2`
/// quantiles with NumPy's linear interpolation.
///
/// Resample `r` draws from its own stream: ChaCha8 with the key `ChaCha8Rng::seed_from_u64(seed)` has,
/// stream number `r`.
/// Results therefore depend only on the seed, the number of resamples and the input, never on how
/// the resamples are scheduled, and are the same on every platform.
/// A run index is drawn as `⌊u · runs / 2⁶⁴⌋` from one 64-bit output `u` (bias below `runs / 2⁶⁴`).
///
/// With the `serde` feature it serializes (as `{"resamples", "confidence", "seed"}`, for a report to record
/// how its intervals were made); it is built only through its validating constructors.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Bootstrap {
    resamples: usize,
    confidence: f64,
    seed: u64,
}

impl Default for Bootstrap {
    fn default() -> Self {
        Self::new(0)
    }
}

impl Bootstrap {
    /// A bootstrap of [`DEFAULT_RESAMPLES`] resamples with [`DEFAULT_CONFIDENCE`] intervals.
    pub fn new(seed: u64) -> Self {
        Self {
            resamples: DEFAULT_RESAMPLES,
            confidence: DEFAULT_CONFIDENCE,
            seed,
        }
    }

    /// The same bootstrap with `resamples` resamples.
    ///
    /// # Errors
    ///
    /// [`EvalStatsError::Parameter`] when `resamples` is 0.
    pub fn with_resamples(self, resamples: usize) -> Result<Self, EvalStatsError> {
        if resamples == 0 {
            return Err(EvalStatsError::Parameter {
                name: "resamples".into(),
                value: 0.0,
                allowed: "at least 1",
            });
        }
        Ok(Self { resamples, ..self })
    }

    /// The same bootstrap with intervals of coverage `confidence`.
    ///
    /// # Errors
    ///
    /// [`EvalStatsError::Parameter`] unless `0 < confidence < 1`.
    pub fn with_confidence(self, confidence: f64) -> Result<Self, EvalStatsError> {
        if !(confidence > 0.0 && confidence < 1.0) {
            return Err(EvalStatsError::Parameter {
                name: "confidence".into(),
                value: confidence,
                allowed: "strictly between 0 and 1",
            });
        }
        Ok(Self { confidence, ..self })
    }

    /// The number of resamples.
    pub fn resamples(&self) -> usize {
        self.resamples
    }

    /// The coverage of the intervals.
    pub fn confidence(&self) -> f64 {
        self.confidence
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Point estimates and intervals of `width` values per matrix, all matrices resampled with the
    /// same run indices (same shape required); `eval` writes the `width` values of one matrix.
    pub(crate) fn run(
        &self,
        matrices: &[Scores],
        width: usize,
        eval: impl Fn(&Sample<'_>, &mut [f64]),
    ) -> Vec<Estimate> {
        let mut scratch = Scratch::default();
        let points = evaluate_all(matrices, width, None, &mut scratch, &eval);
        let outputs = points.len();
        // replicates[k * resamples + r]: output k of resample r.
        let mut replicates = vec![0.0; outputs * self.resamples];
        let (runs, references) = (matrices[0].runs(), matrices[0].references());
        let mut indices = vec![0; runs * references];
        let key = ChaCha8Rng::seed_from_u64(self.seed).get_seed();
        for r in 0..self.resamples {
            let mut rng = ChaCha8Rng::from_seed(key);
            rng.set_stream(r as u64);
            for (j, slot) in indices.iter_mut().enumerate() {
                *slot = (j / runs) * runs + draw_index(&mut rng, runs);
            }
            let values = evaluate_all(matrices, width, Some(&indices), &mut scratch, &eval);
            for (k, v) in values.into_iter().enumerate() {
                replicates[k * self.resamples + r] = v;
            }
        }
        let tail = (1.0 - self.confidence) / 2.0;
        points
            .into_iter()
            .zip(replicates.chunks_mut(self.resamples))
            .map(|(point, column)| {
                column.sort_unstable_by(f64::total_cmp);
                Estimate {
                    point,
                    interval: Interval {
                        lower: quantile(column, tail),
                        upper: quantile(column, 1.0 - tail),
                        confidence: self.confidence,
                    },
                }
            })
            .collect()
    }
}

/// Reused buffers of one resample.
#[derive(Default)]
struct Scratch {
    by_reference: Vec<f64>,
    sorted: Vec<f64>,
}

/// The outputs of `eval` on every matrix, resampled by `indices` (positions into the reference-major values).
fn evaluate_all(
    matrices: &[Scores],
    width: usize,
    indices: Option<&[usize]>,
    scratch: &mut Scratch,
    eval: &impl Fn(&Sample<'_>, &mut [f64]),
) -> Vec<f64> {
    let mut out = vec![0.0; matrices.len() * width];
    for (scores, slot) in matrices.iter().zip(out.chunks_mut(width)) {
        scratch.by_reference.clear();
        match indices {
            Some(indices) => scratch
                .by_reference
                .extend(indices.iter().map(|&i| scores.values()[i])),
            None => scratch.by_reference.extend_from_slice(scores.values()),
        }
        scratch.sorted.clone_from(&scratch.by_reference);
        scratch.sorted.sort_unstable_by(f64::total_cmp);
        let sample = Sample {
            by_reference: &scratch.by_reference,
            runs: scores.runs(),
            sorted: &scratch.sorted,
        };
        eval(&sample, slot);
    }
    out
}

/// A uniform index below `n` from one 64-bit output (Lemire's multiply-shift, without rejection).
fn draw_index(rng: &mut impl Rng, n: usize) -> usize {
    ((u128::from(rng.next_u64()) * n as u128) >> 64) as usize
}
