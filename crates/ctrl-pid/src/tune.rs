//! Gains that minimise a closed-loop objective: Nelder–Mead (argmin) over the logarithms of `K_p`, `K_i`, `K_d`.
//!
//! The caller supplies the objective as a closure of the parallel-form gains (typically the mean squared error of
//! closed-loop runs); the search starts from a given set of gains (for example Ziegler–Nichols') and moves in
//! `ln K_p, ln K_i, ln K_d`, so that every gain stays positive and a step means the same relative change at any
//! scale. An objective that is not finite at some gains (a diverging loop) counts as [`TuneOptions::penalty`],
//! a finite value worse than any real one, so the simplex moves away from it.
//!
//! # Example
//!
//! ```
//! use ctrl_pid::{ParallelGains, TuneOptions, tune_gains};
//!
//! // A bowl with its minimum at K_p = 2, K_i = 0.5, K_d = 0.1 (in log space).
//! let target = [2.0f64.ln(), 0.5f64.ln(), 0.1f64.ln()];
//! let bowl = |g: ParallelGains| {
//!     let x = [g.kp.ln(), g.ki.ln(), g.kd.ln()];
//!     x.iter().zip(&target).map(|(a, b)| (a - b).powi(2)).sum::<f64>()
//! };
//! let start = ParallelGains { kp: 1.0, ki: 1.0, kd: 1.0 };
//! let tuned = tune_gains(start, bowl, &TuneOptions::default())?;
//! assert!((tuned.gains.kp - 2.0).abs() < 1e-3 && (tuned.gains.kd - 0.1).abs() < 1e-4);
//! # Ok::<(), ctrl_pid::TuneError>(())
//! ```
//!
//! # References
//!
//! J. A. Nelder and R. Mead (1965), "A simplex method for function minimization", The Computer Journal 7(4), 308–313.

use std::cell::Cell;

use argmin::core::{CostFunction, Executor, State, TerminationReason, TerminationStatus};
use argmin::solver::neldermead::NelderMead;
use serde::{Deserialize, Serialize};

use crate::error::{TuneError, positive_tune};
use crate::gains::ParallelGains;

/// Options of [`tune_gains`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TuneOptions {
    /// Largest number of Nelder–Mead iterations, `>= 1`.
    pub max_iterations: u64,
    /// The search stops when the sample standard deviation of the objective over the simplex falls below this, `> 0`.
    pub tolerance: f64,
    /// Size of the initial simplex in natural-log units: vertex `i` multiplies gain `i` of the start by `exp(step)`, `> 0`.
    pub initial_step: f64,
    /// The objective's value wherever the closure returns NaN or infinity, finite.
    pub penalty: f64,
}

impl Default for TuneOptions {
    /// 200 iterations, tolerance 10⁻⁹, an initial step of 0.5 (a factor 1.65 on each gain), penalty 10¹².
    fn default() -> Self {
        Self {
            max_iterations: 200,
            tolerance: 1e-9,
            initial_step: 0.5,
            penalty: 1e12,
        }
    }
}

impl TuneOptions {
    /// Checks the options.
    ///
    /// # Errors
    /// [`TuneError::NonFinite`] or [`TuneError::OutOfRange`] naming the bad field.
    pub fn validate(&self) -> Result<(), TuneError> {
        if self.max_iterations == 0 {
            return Err(TuneError::OutOfRange {
                field: "max_iterations",
                value: 0.0,
                expected: ">= 1",
            });
        }
        positive_tune("tolerance", self.tolerance)?;
        positive_tune("initial_step", self.initial_step)?;
        crate::error::finite_tune("penalty", self.penalty)?;
        Ok(())
    }
}

/// The outcome of [`tune_gains`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TunedGains {
    /// The best gains found.
    pub gains: ParallelGains,
    /// The objective there.
    pub objective: f64,
    /// The objective at the start.
    pub start_objective: f64,
    /// Nelder–Mead iterations run.
    pub iterations: u64,
    /// Evaluations of the objective (the search's, and one more of the start).
    pub evaluations: u64,
    /// Whether the simplex converged (`false`: the iteration limit stopped it).
    pub converged: bool,
}

/// The objective in log-gain coordinates, with non-finite values replaced by the penalty.
struct LogObjective<F> {
    objective: F,
    penalty: f64,
    evaluations: Cell<u64>,
}

/// The gains of a point `(ln K_p, ln K_i, ln K_d)`.
fn gains_of(x: &[f64]) -> ParallelGains {
    ParallelGains {
        kp: x[0].exp(),
        ki: x[1].exp(),
        kd: x[2].exp(),
    }
}

impl<F: Fn(ParallelGains) -> f64> LogObjective<F> {
    fn value(&self, x: &[f64]) -> f64 {
        self.evaluations.set(self.evaluations.get() + 1);
        let v = (self.objective)(gains_of(x));
        if v.is_finite() { v } else { self.penalty }
    }
}

impl<F: Fn(ParallelGains) -> f64> CostFunction for LogObjective<F> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        Ok(self.value(x))
    }
}

/// Minimises `objective` over positive parallel-form gains with Nelder–Mead, starting from `start`.
///
/// Every gain of `start` must be finite and `> 0` (the search is in log space).
/// The result is the best vertex of the final simplex, never worse than `start`.
///
/// # Errors
/// [`TuneError::NonFinite`] or [`TuneError::OutOfRange`] naming a bad option or start gain (`start.kp`, …);
/// [`TuneError::Optimizer`] if argmin reports an error.
pub fn tune_gains<F>(
    start: ParallelGains,
    objective: F,
    options: &TuneOptions,
) -> Result<TunedGains, TuneError>
where
    F: Fn(ParallelGains) -> f64,
{
    options.validate()?;
    positive_tune("start.kp", start.kp)?;
    positive_tune("start.ki", start.ki)?;
    positive_tune("start.kd", start.kd)?;
    let origin = vec![start.kp.ln(), start.ki.ln(), start.kd.ln()];
    let mut simplex = vec![origin.clone()];
    for i in 0..3 {
        let mut vertex = origin.clone();
        vertex[i] += options.initial_step;
        simplex.push(vertex);
    }
    let problem = LogObjective {
        objective,
        penalty: options.penalty,
        evaluations: Cell::new(0),
    };
    let start_objective = problem.value(&origin);
    let optimizer = |e: argmin::core::Error| TuneError::Optimizer(e.to_string());
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(options.tolerance)
        .map_err(optimizer)?;
    let result = Executor::new(problem, solver)
        .configure(|state| state.max_iters(options.max_iterations))
        .run()
        .map_err(optimizer)?;
    let state = result.state();
    let best = state
        .get_best_param()
        .ok_or_else(|| TuneError::Optimizer("no best parameter".into()))?;
    let evaluations = result
        .problem()
        .problem
        .as_ref()
        .map_or(0, |p| p.evaluations.get());
    Ok(TunedGains {
        gains: gains_of(best),
        objective: state.get_best_cost(),
        start_objective,
        iterations: state.get_iter(),
        evaluations,
        converged: matches!(
            state.get_termination_status(),
            TerminationStatus::Terminated(TerminationReason::SolverConverged)
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A quadratic bowl in log-gain space with its minimum `floor` at `target`.
    fn bowl(target: [f64; 3], floor: f64) -> impl Fn(ParallelGains) -> f64 {
        move |g| {
            let x = [g.kp.ln(), g.ki.ln(), g.kd.ln()];
            let w = [1.0, 3.0, 0.5];
            floor
                + x.iter()
                    .zip(&target)
                    .zip(&w)
                    .map(|((a, b), w)| w * (a - b).powi(2))
                    .sum::<f64>()
        }
    }

    fn start() -> ParallelGains {
        ParallelGains {
            kp: 100.0,
            ki: 20.0,
            kd: 3.0,
        }
    }

    #[test]
    fn finds_the_minimum_of_a_quadratic_bowl() {
        let target = [5.0f64.ln(), 0.2f64.ln(), 1.5f64.ln()];
        let options = TuneOptions {
            max_iterations: 1000,
            tolerance: 1e-14,
            ..TuneOptions::default()
        };
        let tuned = tune_gains(start(), bowl(target, 0.25), &options).unwrap();
        assert!(tuned.converged, "{tuned:?}");
        assert!((tuned.gains.kp / 5.0 - 1.0).abs() < 1e-3, "{tuned:?}");
        assert!((tuned.gains.ki / 0.2 - 1.0).abs() < 1e-3, "{tuned:?}");
        assert!((tuned.gains.kd / 1.5 - 1.0).abs() < 1e-3, "{tuned:?}");
        assert!((tuned.objective - 0.25).abs() < 1e-8);
        assert!(tuned.start_objective > tuned.objective);
        assert!(tuned.iterations > 0 && tuned.evaluations > tuned.iterations);
    }

    #[test]
    fn the_iteration_limit_stops_the_search_without_converging() {
        let target = [5.0f64.ln(), 0.2f64.ln(), 1.5f64.ln()];
        let options = TuneOptions {
            max_iterations: 3,
            ..TuneOptions::default()
        };
        let tuned = tune_gains(start(), bowl(target, 0.0), &options).unwrap();
        assert_eq!(tuned.iterations, 3);
        assert!(!tuned.converged);
        assert!(tuned.objective <= tuned.start_objective);
    }

    #[test]
    fn non_finite_objectives_are_penalised_not_fatal() {
        // NaN wherever K_p > 4: the minimum at K_p = 5 is out of reach, so the search settles inside the region.
        let target = [5.0f64.ln(), 0.2f64.ln(), 1.5f64.ln()];
        let inner = bowl(target, 0.0);
        let objective = move |g: ParallelGains| if g.kp > 4.0 { f64::NAN } else { inner(g) };
        let s = ParallelGains { kp: 1.0, ..start() };
        let tuned = tune_gains(s, objective, &TuneOptions::default()).unwrap();
        assert!(tuned.objective.is_finite() && tuned.objective < tuned.start_objective);
        assert!(tuned.gains.kp <= 4.0, "{tuned:?}");
    }

    #[test]
    fn bad_options_and_start_gains_are_named() {
        let f = |_: ParallelGains| 0.0;
        let bad = TuneOptions {
            initial_step: 0.0,
            ..TuneOptions::default()
        };
        let err = tune_gains(start(), f, &bad).unwrap_err();
        assert!(err.to_string().contains("initial_step"), "{err}");
        let s = ParallelGains { ki: 0.0, ..start() };
        let err = tune_gains(s, f, &TuneOptions::default()).unwrap_err();
        assert!(err.to_string().contains("start.ki"), "{err}");
        let zero_iter = TuneOptions {
            max_iterations: 0,
            ..TuneOptions::default()
        };
        assert!(tune_gains(start(), f, &zero_iter).is_err());
    }
}
