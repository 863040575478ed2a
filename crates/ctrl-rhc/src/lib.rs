//! A receding-horizon controller over a finite action set, searching a model of the plant.
//!
//! At every sample the controller considers the sequences of actions over a horizon of [`Horizon::stages`] stages,
//! each action held for [`Horizon::hold`] control periods, simulates each on its model of the plant from the current
//! state, and applies the first action of the sequence with the least cost
//!
//! `J = Σ_{j=1}^{stages · hold} c(j, x_{k+j})`,
//!
//! with `c` the caller's stage cost of the state `j` periods ahead. Only the first period of the plan is applied; the
//! search is repeated at the next sample (the receding horizon).
//!
//! The search ([`Search::BranchAndBound`], the default) is exact: a depth-first branch and bound over non-negative stage
//! costs. The children of a node are simulated together, visited cheapest first, and a partial sequence is abandoned as
//! soon as its cost exceeds the best complete one, so it returns the same action as [`Search::Exhaustive`]
//! (ties go to the lowest action index in both) with fewer simulated periods.
//!
//! The crate knows nothing of a particular plant: the model is any [`Plant`] with clonable states and inputs.
//! A step of the model that fails (a diverging state, say) makes that sequence infeasible rather than the search.
//!
//! # Example
//!
//! ```
//! use control_traits::Plant;
//! use ctrl_rhc::{Horizon, RecedingHorizon};
//!
//! /// x ← x + u: an integrator.
//! struct Integrator;
//! impl Plant for Integrator {
//!     type State = f64;
//!     type Input = f64;
//!     type Error = std::convert::Infallible;
//!     fn step(&self, x: &mut f64, u: f64) -> Result<(), Self::Error> {
//!         *x += u;
//!         Ok(())
//!     }
//! }
//!
//! let rhc = RecedingHorizon::new(Integrator, vec![-1.0, 0.0, 1.0], Horizon { stages: 3, hold: 1 })?;
//! // Drive x from 0 towards 2.5: the first action is +1.
//! let plan = rhc.plan(&0.0, |_, x: &f64| (x - 2.5).powi(2))?;
//! assert_eq!(plan.action, 2);
//! assert_eq!(plan.cost, 1.5 * 1.5 + 0.5 * 0.5 + 0.5 * 0.5);
//! # Ok::<(), ctrl_rhc::RhcError>(())
//! ```

use control_traits::Plant;

/// Largest number of action sequences a horizon may have (`actions^stages`), so that a search is bounded.
pub const MAX_SEQUENCES: u64 = 1 << 24;

/// The shape of the horizon: `stages` piecewise-constant stages of `hold` control periods each.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Horizon {
    /// Number of stages (decisions) in a sequence, `>= 1`.
    pub stages: usize,
    /// Control periods each stage's action is held, `>= 1`.
    pub hold: usize,
}

impl Horizon {
    /// Periods the horizon spans: `stages · hold`.
    pub fn periods(&self) -> usize {
        self.stages * self.hold
    }
}

/// How the sequences are searched.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Search {
    /// Depth-first branch and bound, children cheapest first: exact, and the default.
    #[default]
    BranchAndBound,
    /// Every sequence simulated to the end: the reference the branch and bound is tested against.
    Exhaustive,
}

/// Why a controller could not be built or a plan found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RhcError {
    /// A parameter outside its allowed range.
    #[error("`{field}` = {value} is out of range: {expected}")]
    OutOfRange {
        /// Which parameter (`actions`, `horizon.stages`, `horizon.hold`).
        field: &'static str,
        /// The value given.
        value: u64,
        /// The allowed range, in words.
        expected: &'static str,
    },
    /// The stage cost returned a negative or non-finite value (the branch and bound needs costs `>= 0`).
    #[error("the stage cost {periods_ahead} periods ahead is {value}; it must be finite and >= 0")]
    BadCost {
        /// How many periods ahead of the current sample.
        periods_ahead: usize,
        /// The value returned.
        value: f64,
    },
    /// Every sequence made the model fail.
    #[error("no action sequence can be simulated: the model failed on every one")]
    NoFeasibleSequence,
}

/// The outcome of one search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plan {
    /// Index of the first action of the best sequence.
    pub action: usize,
    /// That sequence's cost `J`.
    pub cost: f64,
    /// Control periods simulated on the model during the search.
    pub simulated_periods: u64,
    /// Complete sequences whose cost was compared with the best.
    pub leaves: u64,
}

/// A receding-horizon controller: a model plant, its finite actions, a horizon and a search.
#[derive(Clone, Debug)]
pub struct RecedingHorizon<P: Plant> {
    model: P,
    actions: Vec<P::Input>,
    horizon: Horizon,
    search: Search,
}

impl<P> RecedingHorizon<P>
where
    P: Plant,
    P::State: Clone,
    P::Input: Clone,
{
    /// A controller searching `actions` on `model` over `horizon` with [`Search::BranchAndBound`].
    ///
    /// # Errors
    /// [`RhcError::OutOfRange`] naming `actions` (none), `horizon.stages` or `horizon.hold` (zero),
    /// or `horizon.stages` if `actions^stages` exceeds [`MAX_SEQUENCES`].
    pub fn new(model: P, actions: Vec<P::Input>, horizon: Horizon) -> Result<Self, RhcError> {
        let positive = |field, value: usize| {
            if value == 0 {
                Err(RhcError::OutOfRange {
                    field,
                    value: 0,
                    expected: ">= 1",
                })
            } else {
                Ok(())
            }
        };
        positive("actions", actions.len())?;
        positive("horizon.stages", horizon.stages)?;
        positive("horizon.hold", horizon.hold)?;
        let sequences = u32::try_from(horizon.stages)
            .ok()
            .and_then(|s| (actions.len() as u64).checked_pow(s));
        if sequences.is_none_or(|n| n > MAX_SEQUENCES) {
            return Err(RhcError::OutOfRange {
                field: "horizon.stages",
                value: horizon.stages as u64,
                expected: "small enough that actions^stages <= MAX_SEQUENCES (2^24)",
            });
        }
        Ok(Self {
            model,
            actions,
            horizon,
            search: Search::default(),
        })
    }

    /// The same controller with another search.
    pub fn with_search(mut self, search: Search) -> Self {
        self.search = search;
        self
    }

    /// The model plant.
    pub fn model(&self) -> &P {
        &self.model
    }

    /// The actions, by index.
    pub fn actions(&self) -> &[P::Input] {
        &self.actions
    }

    /// The horizon.
    pub fn horizon(&self) -> Horizon {
        self.horizon
    }

    /// The best first action from `state`, with `cost(j, x)` the stage cost of the model's state `j` periods ahead (`1 ≤ j ≤ stages · hold`).
    ///
    /// # Errors
    /// [`RhcError::BadCost`] if `cost` returns a negative or non-finite value;
    /// [`RhcError::NoFeasibleSequence`] if the model fails on every sequence.
    pub fn plan<C>(&self, state: &P::State, cost: C) -> Result<Plan, RhcError>
    where
        C: FnMut(usize, &P::State) -> f64,
    {
        let mut search = Walk {
            rhc: self,
            cost,
            best: None,
            simulated: 0,
            leaves: 0,
            scratch: (0..self.horizon.stages).map(|_| Vec::new()).collect(),
        };
        search.expand(0, state, 0.0, None)?;
        let (cost, action) = search.best.ok_or(RhcError::NoFeasibleSequence)?;
        Ok(Plan {
            action,
            cost,
            simulated_periods: search.simulated,
            leaves: search.leaves,
        })
    }
}

/// One search in progress.
struct Walk<'a, P: Plant, C> {
    rhc: &'a RecedingHorizon<P>,
    cost: C,
    /// The best complete sequence so far: its cost and first action.
    best: Option<(f64, usize)>,
    simulated: u64,
    leaves: u64,
    /// One buffer of children per depth, reused across the search.
    scratch: Vec<Vec<(f64, usize, P::State)>>,
}

impl<P, C> Walk<'_, P, C>
where
    P: Plant,
    P::State: Clone,
    P::Input: Clone,
    C: FnMut(usize, &P::State) -> f64,
{
    /// Whether a (partial) cost can no longer beat the best complete sequence.
    fn beaten(&self, cost: f64) -> bool {
        self.rhc.search == Search::BranchAndBound && self.best.is_some_and(|(b, _)| cost > b)
    }

    /// Simulates one stage of `action` from `state` at `depth`: the state and the cost so far, or `None` if the model failed or the bound cut it.
    fn stage(
        &mut self,
        depth: usize,
        state: &P::State,
        action: usize,
        cost_so_far: f64,
    ) -> Result<Option<(f64, P::State)>, RhcError> {
        let hold = self.rhc.horizon.hold;
        let input = &self.rhc.actions[action];
        let mut s = state.clone();
        let mut total = cost_so_far;
        for p in 0..hold {
            if self.rhc.model.step(&mut s, input.clone()).is_err() {
                return Ok(None);
            }
            self.simulated += 1;
            let periods_ahead = depth * hold + p + 1;
            let c = (self.cost)(periods_ahead, &s);
            if !(c.is_finite() && c >= 0.0) {
                return Err(RhcError::BadCost {
                    periods_ahead,
                    value: c,
                });
            }
            total += c;
            if self.beaten(total) {
                return Ok(None);
            }
        }
        Ok(Some((total, s)))
    }

    /// Searches the subtree below `state` at `depth`, whose sequences start with `first` (`None` at the root).
    fn expand(
        &mut self,
        depth: usize,
        state: &P::State,
        cost_so_far: f64,
        first: Option<usize>,
    ) -> Result<(), RhcError> {
        let mut children = std::mem::take(&mut self.scratch[depth]);
        children.clear();
        for action in 0..self.rhc.actions.len() {
            if let Some((cost, s)) = self.stage(depth, state, action, cost_so_far)? {
                children.push((cost, action, s));
            }
        }
        if self.rhc.search == Search::BranchAndBound {
            children.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        }
        let last = depth + 1 == self.rhc.horizon.stages;
        let mut result = Ok(());
        for (cost, action, s) in &children {
            let first = first.unwrap_or(*action);
            if self.beaten(*cost) {
                continue;
            }
            if last {
                self.offer(*cost, first);
            } else if let Err(e) = self.expand(depth + 1, s, *cost, Some(first)) {
                result = Err(e);
                break;
            }
        }
        self.scratch[depth] = children;
        result
    }

    /// Records a complete sequence; ties go to the lower first action.
    fn offer(&mut self, cost: f64, first: usize) {
        self.leaves += 1;
        let better = match self.best {
            None => true,
            Some((b, f)) => cost < b || (cost == b && first < f),
        };
        if better {
            self.best = Some((cost, first));
        }
    }
}

#[cfg(test)]
mod tests;
