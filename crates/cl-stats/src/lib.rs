//! Statistics of the CL (Categorization and Learning) algorithm of
//! Agostini & Celaya, "Feasible control of complex systems using automatic learning" (ICINCO 2005).
//!
//! Each partial rule of the learner keeps a running estimate of the discounted return it predicts:
//! its mean `q`, its variance `e²` and its sample count `n` ([`Estimate`], equation 4).
//! Action selection draws, for every active rule, a dispersion from the posterior of its standard deviation
//! ([`sample_dispersion`], equation 1) and a mean from the posterior of its mean ([`sample_mean`], equation 2).
//! The redundancy criterion of rule elimination asks whether two estimates are similar ([`SimilarityTest`]).
//!
//! # Main items
//!
//! - [`Estimate`]: `q`, `e²`, `n` of one rule and its update, equation 4 (Welford's recurrence with α = 1/(1 + n));
//!   `update_with_rate` for other rates; serde as `{"q", "e2", "n"}`, validated on load.
//! - [`sample_dispersion`] (equation 1) and [`sample_mean`] (equation 2), also as methods of [`Estimate`]:
//!   `None` while `n < 2`, exactly 0 and exactly `q` when `e² = 0`.
//! - [`sample_chi_squared`] and [`sample_student_t`]: exact χ²(f) and t(f) draws for any real `f > 0`
//!   (Marsaglia–Tsang gamma for each draw's own `f`).
//! - [`SimilarityTest`]: Welch's t-test of equal means with cached critical values, the redundancy criterion.
//! - [`StatsError`]: every rejected input, naming the field.
//!
//! Randomness is always injected: every sampling function takes `rng: &mut R` with `R: Rng + ?Sized`.
//! Nothing here uses a global or thread-local generator.
//!
//! # Example
//!
//! ```
//! use cl_stats::Estimate;
//! use rand::SeedableRng;
//! use rand::rngs::Xoshiro256PlusPlus;
//!
//! let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
//! let mut est = Estimate::new();
//! for target in [1.0, 2.0, 3.0, 4.0] {
//!     est.update(target).unwrap();
//! }
//! assert_eq!(est.q(), 2.5);
//! assert_eq!(est.n(), 4);
//! let sigma = est.sample_dispersion(&mut rng).expect("n >= 2 has a dispersion");
//! let mu = est.sample_mean(&mut rng).expect("n >= 2 has a mean posterior");
//! assert!(sigma > 0.0 && mu.is_finite());
//! ```
//!
//! # Performance
//!
//! The dispersion and mean draws of an estimate (f = n − 1) read the Marsaglia–Tsang set-up of f ≤ 4 095 from a
//! table built on first use by the same expressions, so the draws and the random stream are those of the set-up
//! computed per draw. `cargo bench -p cl-stats` times the draws; see `docs/statistics.md`.
//!
//! # References
//!
//! A. Agostini and E. Celaya (2005), ICINCO, pp. 284–287, equations 1, 2 and 4.

mod error;
mod estimate;
mod sampling;
mod similarity;

pub use error::StatsError;
pub use estimate::Estimate;
pub use sampling::{sample_chi_squared, sample_dispersion, sample_mean, sample_student_t};
pub use similarity::SimilarityTest;
