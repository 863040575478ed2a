//! ctrl-lqr: linear-quadratic regulators for sampled plants.
//!
//! A plant linearised about an equilibrium, `ẋ = A x + B u`, and sampled with its input held over each control
//! period `T` (a zero-order hold) is the discrete system `x⁺ = A_d x + B_d u` of [`zero_order_hold`]:
//! `[[A_d, B_d], [0, I]] = exp([[A, B], [0, 0]] T)`, the matrix exponential of the augmented matrix (exact for the
//! linear model, whatever `A`'s invertibility).
//!
//! [`dlqr`] minimises `Σ_k x_kᵀ Q x_k + u_kᵀ R u_k` over that system. The cost-to-go `x ᵀ P x` solves the
//! discrete-time algebraic Riccati equation
//!
//! ```text
//! P = Q + A_dᵀ P A_d − A_dᵀ P B_d (R + B_dᵀ P B_d)⁻¹ B_dᵀ P A_d,
//! ```
//!
//! found by iterating its right-hand side from `P = Q` (value iteration of the infinite-horizon problem: the
//! finite-horizon costs increase monotonically to the stabilising solution when `(A_d, B_d)` is stabilisable and
//! `(A_d, Q^½)` detectable) until the largest change of an entry is below a relative tolerance. The control is
//! `u = −K x` with `K = (R + B_dᵀ P B_d)⁻¹ B_dᵀ P A_d` ([`Lqr::input`]); [`closed_loop_eigenvalues`] are those
//! of `A_d − B_d K`, inside the unit circle for a stabilising gain.
//!
//! The discrete design is the one a sampled controller needs: a continuous-time gain applied through a hold is only
//! an approximation at a 50 ms period. The tests check the discretization against closed forms, the gain against
//! the scalar closed form, the continuous-time closed form in the limit of small periods, and SciPy's
//! `solve_discrete_are` (a Schur-method solver) on two plants.
//!
//! # Example
//!
//! ```
//! use ctrl_lqr::{closed_loop_eigenvalues, dlqr, zero_order_hold, RiccatiOptions};
//! use nalgebra::dmatrix;
//!
//! // An inverted pendulum linearised upright: θ̈ = 15 θ + 3 u, sampled every 50 ms.
//! let (a, b) = (dmatrix![0.0, 1.0; 15.0, 0.0], dmatrix![0.0; 3.0]);
//! let sys = zero_order_hold(&a, &b, 0.05)?;
//! let q = dmatrix![10.0, 0.0; 0.0, 1.0];
//! let lqr = dlqr(&sys.a, &sys.b, &q, &dmatrix![0.1], RiccatiOptions::default())?;
//! assert!(closed_loop_eigenvalues(&sys.a, &sys.b, lqr.gain()).iter().all(|z| z.norm() < 1.0));
//! let u = lqr.input(&[0.1, 0.0])?;
//! assert!(u[0] < 0.0, "pushes back towards upright");
//! # Ok::<(), ctrl_lqr::LqrError>(())
//! ```

use nalgebra::{Complex, DMatrix, DVector};

pub use nalgebra;

/// Why a design was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LqrError {
    /// A matrix has the wrong shape for the others.
    #[error("{what} is {rows}×{cols}, expected {expected_rows}×{expected_cols}")]
    Shape {
        /// Which matrix.
        what: &'static str,
        /// Its rows.
        rows: usize,
        /// Its columns.
        cols: usize,
        /// The rows expected.
        expected_rows: usize,
        /// The columns expected.
        expected_cols: usize,
    },
    /// A matrix or the period has a NaN or infinite entry.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which matrix.
        what: &'static str,
    },
    /// The period is zero or negative.
    #[error("the period must be positive, got {0}")]
    NonPositivePeriod(f64),
    /// `Q` or `R` is not symmetric.
    #[error("{what} is not symmetric")]
    NotSymmetric {
        /// Which matrix.
        what: &'static str,
    },
    /// `Q` has a negative eigenvalue.
    #[error("Q is not positive semi-definite (smallest eigenvalue {0})")]
    QIndefinite(f64),
    /// `R` is not positive definite (no Cholesky factor).
    #[error("R is not positive definite")]
    RNotPositiveDefinite,
    /// The iteration did not settle: `(A, B)` is not stabilisable, or `(A, Q)` not detectable, or the tolerance
    /// is below what rounding allows.
    #[error(
        "the Riccati iteration did not converge in {iterations} iterations (last relative change {change})"
    )]
    NotConverged {
        /// Iterations done.
        iterations: usize,
        /// The last relative change of `P`.
        change: f64,
    },
}

/// The sampled linear system `x⁺ = a x + b u`.
#[derive(Clone, Debug, PartialEq)]
pub struct Discretized {
    /// `A_d = exp(A T)`.
    pub a: DMatrix<f64>,
    /// `B_d = ∫₀ᵀ exp(A s) ds B`.
    pub b: DMatrix<f64>,
}

fn check_shape(
    what: &'static str,
    m: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), LqrError> {
    if m.nrows() != rows || m.ncols() != cols {
        return Err(LqrError::Shape {
            what,
            rows: m.nrows(),
            cols: m.ncols(),
            expected_rows: rows,
            expected_cols: cols,
        });
    }
    if m.iter().any(|v| !v.is_finite()) {
        return Err(LqrError::NonFinite { what });
    }
    Ok(())
}

/// The zero-order-hold discretization of `ẋ = A x + B u` at `period`: the blocks of `exp([[A, B], [0, 0]] T)`.
///
/// # Errors
/// [`LqrError::Shape`] unless `A` is square and `B` has as many rows, [`LqrError::NonFinite`],
/// [`LqrError::NonPositivePeriod`].
pub fn zero_order_hold(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    period: f64,
) -> Result<Discretized, LqrError> {
    let n = a.nrows();
    check_shape("A", a, n, n)?;
    let m = b.ncols();
    check_shape("B", b, n, m)?;
    if !period.is_finite() {
        return Err(LqrError::NonFinite { what: "period" });
    }
    if period <= 0.0 {
        return Err(LqrError::NonPositivePeriod(period));
    }
    let mut aug = DMatrix::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * period));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * period));
    let e = aug.exp();
    Ok(Discretized {
        a: e.view((0, 0), (n, n)).into_owned(),
        b: e.view((0, n), (n, m)).into_owned(),
    })
}

/// The stopping rule of the Riccati iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RiccatiOptions {
    /// Stop when the largest change of an entry of `P` is at most `tolerance · max(1, max |P_ij|)`.
    pub tolerance: f64,
    /// Give up after this many iterations.
    pub max_iterations: usize,
}

impl Default for RiccatiOptions {
    /// A relative tolerance of 1e-13 and at most 100 000 iterations.
    fn default() -> Self {
        Self {
            tolerance: 1e-13,
            max_iterations: 100_000,
        }
    }
}

/// A discrete-time LQR design: the gain `K`, the cost-to-go `P`, and how many iterations found it.
#[derive(Clone, Debug, PartialEq)]
pub struct Lqr {
    gain: DMatrix<f64>,
    cost_to_go: DMatrix<f64>,
    iterations: usize,
}

impl Lqr {
    /// The gain `K` (inputs × states): the control is `u = −K x`.
    pub fn gain(&self) -> &DMatrix<f64> {
        &self.gain
    }

    /// The Riccati solution `P`: the optimal cost from `x` is `xᵀ P x`.
    pub fn cost_to_go(&self) -> &DMatrix<f64> {
        &self.cost_to_go
    }

    /// The iterations of the Riccati recursion.
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// The control `u = −K x` for the deviation `x` from the equilibrium.
    ///
    /// # Errors
    /// [`LqrError::Shape`] unless `x` has one entry per state, [`LqrError::NonFinite`] for a non-finite entry.
    pub fn input(&self, x: &[f64]) -> Result<Vec<f64>, LqrError> {
        let n = self.gain.ncols();
        let x = DVector::from_column_slice(x);
        check_shape(
            "x",
            &DMatrix::from_column_slice(x.len(), 1, x.as_slice()),
            n,
            1,
        )?;
        Ok((-(&self.gain * x)).iter().copied().collect())
    }
}

fn check_weight(what: &'static str, w: &DMatrix<f64>, size: usize) -> Result<(), LqrError> {
    check_shape(what, w, size, size)?;
    let scale = w.amax().max(f64::MIN_POSITIVE);
    if (w - w.transpose()).amax() > 1e-12 * scale {
        return Err(LqrError::NotSymmetric { what });
    }
    Ok(())
}

/// The one step of the Riccati recursion, and the gain it implies: `(K, P⁺)` from `P`.
fn riccati_step(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    p: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), LqrError> {
    let pa = p * a;
    let bt = b.transpose();
    // R + BᵀPB is positive definite when R is and P is semi-definite.
    let s = (r + &bt * p * b)
        .cholesky()
        .ok_or(LqrError::RNotPositiveDefinite)?;
    let k = s.solve(&(&bt * &pa));
    let next = q + a.transpose() * &pa - (a.transpose() * p * b) * &k;
    // Keep P exactly symmetric against rounding.
    Ok((k, 0.5 * (&next + next.transpose())))
}

/// The infinite-horizon discrete LQR of `x⁺ = a x + b u` with stage cost `xᵀ q x + uᵀ r u`.
///
/// # Errors
/// [`LqrError::Shape`], [`LqrError::NonFinite`], [`LqrError::NotSymmetric`] for bad matrices;
/// [`LqrError::QIndefinite`], [`LqrError::RNotPositiveDefinite`]; [`LqrError::NotConverged`].
pub fn dlqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    options: RiccatiOptions,
) -> Result<Lqr, LqrError> {
    let n = a.nrows();
    check_shape("A", a, n, n)?;
    let m = b.ncols();
    check_shape("B", b, n, m)?;
    check_weight("Q", q, n)?;
    check_weight("R", r, m)?;
    let smallest = q.clone().symmetric_eigenvalues().min();
    if smallest < -1e-12 * q.amax().max(f64::MIN_POSITIVE) {
        return Err(LqrError::QIndefinite(smallest));
    }
    if r.clone().cholesky().is_none() {
        return Err(LqrError::RNotPositiveDefinite);
    }
    let mut p = q.clone();
    let mut change = f64::INFINITY;
    for iteration in 1..=options.max_iterations {
        let (_, next) = riccati_step(a, b, q, r, &p)?;
        if next.iter().any(|v| !v.is_finite()) {
            return Err(LqrError::NotConverged {
                iterations: iteration,
                change,
            });
        }
        change = (&next - &p).amax() / next.amax().max(1.0);
        p = next;
        if change <= options.tolerance {
            let (gain, _) = riccati_step(a, b, q, r, &p)?;
            return Ok(Lqr {
                gain,
                cost_to_go: p,
                iterations: iteration,
            });
        }
    }
    Err(LqrError::NotConverged {
        iterations: options.max_iterations,
        change,
    })
}

/// The eigenvalues of the closed loop `a − b k`; a gain stabilises the sampled system when all lie inside the unit
/// circle ([`spectral_radius`] below 1).
pub fn closed_loop_eigenvalues(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    k: &DMatrix<f64>,
) -> Vec<Complex<f64>> {
    (a - b * k).complex_eigenvalues().iter().copied().collect()
}

/// The largest modulus of the closed-loop eigenvalues of `a − b k`.
pub fn spectral_radius(a: &DMatrix<f64>, b: &DMatrix<f64>, k: &DMatrix<f64>) -> f64 {
    closed_loop_eigenvalues(a, b, k)
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}
