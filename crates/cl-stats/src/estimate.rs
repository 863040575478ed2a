//! The running estimate of equation 4.

use rand::Rng;

use crate::StatsError;
use crate::error::{finite, non_negative};
use crate::sampling::{dispersion, mean};

/// A running estimate of a rule's return: mean `q`, variance `e²` and count `n` (equation 4).
///
/// `update(x)` moves the mean towards `x` with the paper's learning coefficient α = 1/(1 + n),
/// where `n` counts the updates made before this one, and moves the population variance
/// `v = e² (n − 1)/n` with the same coefficient ("the e_r value is updated with identical schema"),
/// towards the squared deviation of the target from the mean before the update:
///
/// ```text
/// d  = x − q
/// q  ← q + α d
/// v  ← v + α ((1 − α) d² − v)
/// n  ← n + 1
/// ```
///
/// With α = 1/(1 + n) this is exactly Welford's recurrence:
/// after `n` updates `q` is the sample mean and [`Estimate::e2`] the unbiased sample variance
/// of the values seen, which makes equations 1 and 2 the exact posteriors of a normal sample's σ and μ.
/// The estimate stores `e²` itself (not `v`), so that [`Estimate::from_parts`] and serialization
/// restore it bit for bit.
///
/// [`Estimate::update_with_rate`] takes another α (habituation, learning-rate floors);
/// `n` still counts updates, and the mean and variance are then exponentially weighted.
/// Whatever the rate, the first update (from `n = 0`) takes the target whole: `q = x`, `e² = 0`, `n = 1`.
///
/// Every field stays finite: updates with non-finite targets, or that would overflow, are rejected
/// and leave the estimate unchanged.
///
/// # Examples
///
/// ```
/// use cl_stats::Estimate;
///
/// let mut est = Estimate::new();
/// for x in [2.0, 4.0, 9.0] {
///     est.update(x)?;
/// }
/// assert_eq!(est.q(), 5.0);
/// assert!((est.e2() - 13.0).abs() < 1e-12); // ((2−5)² + (4−5)² + (9−5)²) / 2
/// assert_eq!(est.n(), 3);
/// assert!(est.update(f64::NAN).is_err());
/// assert_eq!(est.n(), 3);
/// # Ok::<(), cl_stats::StatsError>(())
/// ```
///
/// # References
///
/// Agostini & Celaya (2005), equation 4;
/// B. P. Welford (1962), "Note on a method for calculating corrected sums of squares and products",
/// Technometrics 4(3), 419–420.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "EstimateRepr", into = "EstimateRepr")
)]
pub struct Estimate {
    q: f64,
    e2: f64,
    n: u32,
}

impl Estimate {
    /// An estimate with no samples: `q = 0`, `e² = 0`, `n = 0`.
    pub const fn new() -> Self {
        Self {
            q: 0.0,
            e2: 0.0,
            n: 0,
        }
    }

    /// An estimate from its parts: mean `q`, unbiased sample variance `e2`, count `n`.
    ///
    /// # Errors
    ///
    /// [`StatsError::NonFinite`] or [`StatsError::Negative`] for a non-finite `q` or a negative or non-finite `e2`;
    /// [`StatsError::VarianceWithoutSamples`] for a non-zero `e2` with `n < 2`
    /// (fewer than two samples have no variance).
    ///
    /// # Examples
    ///
    /// ```
    /// use cl_stats::{Estimate, StatsError};
    ///
    /// let est = Estimate::from_parts(-0.3, 0.01, 12)?;
    /// assert_eq!((est.q(), est.e2(), est.n()), (-0.3, 0.01, 12));
    /// assert!(matches!(Estimate::from_parts(0.0, -1.0, 12), Err(StatsError::Negative { name: "e2", .. })));
    /// assert!(matches!(Estimate::from_parts(0.0, 1.0, 1), Err(StatsError::VarianceWithoutSamples { .. })));
    /// # Ok::<(), StatsError>(())
    /// ```
    pub fn from_parts(q: f64, e2: f64, n: u32) -> Result<Self, StatsError> {
        finite("q", q)?;
        non_negative("e2", e2)?;
        if n < 2 && e2 != 0.0 {
            return Err(StatsError::VarianceWithoutSamples { e2, n });
        }
        // −0.0 is stored as 0.0, so that equal estimates compare and serialize equal.
        Ok(Self { q, e2: e2 + 0.0, n })
    }

    /// The estimated mean return `q_r`.
    #[inline]
    pub fn q(&self) -> f64 {
        self.q
    }

    /// The number of updates `n_r`.
    ///
    /// It saturates at `u32::MAX`: further updates still move `q` and `e²` (with α ≈ 2.3 · 10⁻¹⁰).
    #[inline]
    pub fn n(&self) -> u32 {
        self.n
    }

    /// The unbiased sample variance `e_r²` (0 while `n < 2`).
    #[inline]
    pub fn e2(&self) -> f64 {
        self.e2
    }

    /// The standard error of the mean, sqrt(e² / n) (0 while `n < 2`).
    #[inline]
    pub fn standard_error(&self) -> f64 {
        if self.n >= 2 {
            (self.e2 / f64::from(self.n)).sqrt()
        } else {
            0.0
        }
    }

    /// The paper's learning coefficient α = 1/(1 + n) for the next update (equation 4).
    #[inline]
    pub fn alpha(&self) -> f64 {
        1.0 / (1.0 + f64::from(self.n))
    }

    /// Equation 4: moves the estimate towards `target` with α = 1/(1 + n).
    ///
    /// # Errors
    ///
    /// [`StatsError::NonFinite`] when `target` is not finite, or when the update would overflow
    /// (a target about 10¹⁵⁴ away from `q`); the estimate is left unchanged.
    ///
    /// # References
    ///
    /// Agostini & Celaya (2005), equation 4.
    #[inline]
    pub fn update(&mut self, target: f64) -> Result<(), StatsError> {
        let alpha = self.alpha();
        self.update_with_rate(target, alpha)
    }

    /// Moves the estimate towards `target` with the learning rate `alpha` in (0, 1].
    ///
    /// The first update (from `n = 0`) uses α = 1 whatever `alpha` is: an estimate without samples
    /// holds no information to average with.
    /// This is the one place where equation 4 is computed (see the type's documentation for the recurrence).
    ///
    /// # Errors
    ///
    /// [`StatsError::NonFinite`] for a non-finite target or an update that would overflow,
    /// [`StatsError::Rate`] for `alpha` outside (0, 1]; the estimate is left unchanged.
    ///
    /// # Examples
    ///
    /// ```
    /// use cl_stats::{Estimate, StatsError};
    ///
    /// let mut est = Estimate::new();
    /// est.update_with_rate(1.0, 0.1)?; // the first sample is taken whole
    /// est.update_with_rate(2.0, 0.1)?;
    /// assert!((est.q() - 1.1).abs() < 1e-15);
    /// assert_eq!(est.update_with_rate(2.0, 0.0), Err(StatsError::Rate(0.0)));
    /// # Ok::<(), StatsError>(())
    /// ```
    ///
    /// # References
    ///
    /// Agostini & Celaya (2005), equation 4.
    #[inline]
    pub fn update_with_rate(&mut self, target: f64, alpha: f64) -> Result<(), StatsError> {
        finite("target", target)?;
        if !(alpha > 0.0 && alpha <= 1.0) {
            return Err(StatsError::Rate(alpha));
        }
        if self.n == 0 {
            *self = Self {
                q: target,
                e2: 0.0,
                n: 1,
            };
            return Ok(());
        }
        let n = f64::from(self.n);
        let d = target - self.q;
        let q = self.q + alpha * d;
        // The population variance v = e² (n − 1)/n before and after the update (v = 0 at n = 1).
        let v = self.e2 * ((n - 1.0) / n);
        let v_new = (1.0 - alpha) * (v + alpha * (d * d));
        let e2 = v_new * ((n + 1.0) / n);
        if !(q.is_finite() && e2.is_finite()) {
            return Err(StatsError::NonFinite {
                name: "updated estimate",
                value: if q.is_finite() { e2 } else { q },
            });
        }
        self.q = q;
        self.e2 = e2;
        self.n = self.n.saturating_add(1);
        Ok(())
    }

    /// Equation 1: one draw of the dispersion σ ~ sqrt(e² · f / χ²(f)), f = n − 1; `None` while `n < 2`.
    ///
    /// # References
    ///
    /// Agostini & Celaya (2005), equation 1; computed by [`crate::sample_dispersion`].
    #[inline]
    pub fn sample_dispersion<R: Rng + ?Sized>(&self, rng: &mut R) -> Option<f64> {
        dispersion::<false, R>(self.e2, u64::from(self.n), rng)
    }

    /// The square σ² of [`Estimate::sample_dispersion`]'s draw, from the same random numbers, without its square roots:
    /// e² · f / χ²(f) (up to rounding, `sample_dispersion(rng)²` with the generator in the same state).
    ///
    /// Squares order draws as the dispersions do, so a caller that only compares dispersions (the winner of
    /// equation 1) may compare these instead. `+∞` only if e² · f / χ² overflows (e² near `f64::MAX`).
    ///
    /// # References
    ///
    /// Agostini & Celaya (2005), equation 1.
    #[inline]
    pub fn sample_dispersion_squared<R: Rng + ?Sized>(&self, rng: &mut R) -> Option<f64> {
        dispersion::<true, R>(self.e2, u64::from(self.n), rng)
    }

    /// Equation 2: one draw of the mean μ ~ q + t(f) · sqrt(e² / n), f = n − 1; `None` while `n < 2`.
    ///
    /// # References
    ///
    /// Agostini & Celaya (2005), equation 2; computed by [`crate::sample_mean`].
    #[inline]
    pub fn sample_mean<R: Rng + ?Sized>(&self, rng: &mut R) -> Option<f64> {
        mean(self.q, self.e2, u64::from(self.n), rng)
    }
}

/// The serialized form of an [`Estimate`]: the paper's three statistics.
#[cfg(feature = "serde")]
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct EstimateRepr {
    q: f64,
    e2: f64,
    n: u32,
}

#[cfg(feature = "serde")]
impl TryFrom<EstimateRepr> for Estimate {
    type Error = StatsError;
    fn try_from(r: EstimateRepr) -> Result<Self, StatsError> {
        Estimate::from_parts(r.q, r.e2, r.n)
    }
}

#[cfg(feature = "serde")]
impl From<Estimate> for EstimateRepr {
    fn from(e: Estimate) -> Self {
        EstimateRepr {
            q: e.q,
            e2: e.e2,
            n: e.n,
        }
    }
}
