//! Tabular Q-learning (Watkins 1989) over a complete discrete state space, with ε-greedy exploration.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, StepError, check_action, finite, in_closed, in_half_open};
use crate::policy::{Successor, argmax_first, epsilon_greedy};

/// The largest table [`QLearning::new`] builds: 2²⁸ cells (2 GiB of `f64`), so that a mistaken size is a
/// [`ConfigError::TooLarge`], not an allocation failure.
pub const MAX_CELLS: usize = 1 << 28;

/// How the learning rate α of a cell is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum LearningRate {
    /// The same α for every update, in (0, 1].
    Constant(f64),
    /// α = 1/(1 + n), where n is the number of earlier updates of that cell: each cell averages its targets.
    /// Keeps one `u32` count per cell.
    Visits,
}

/// The parameters of [`QLearning`].
///
/// There is no `Default`: every field is a choice of the experiment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QLearningConfig {
    /// The discount factor γ, in [0, 1].
    pub discount: f64,
    /// The exploration probability ε of [`QLearning::select`], in [0, 1].
    pub epsilon: f64,
    /// The learning rate α.
    pub rate: LearningRate,
    /// The value every cell starts with: 0, or an optimistic value that drives exploration. Finite.
    pub initial_value: f64,
}

impl QLearningConfig {
    /// Checks every field.
    ///
    /// # Errors
    ///
    /// [`ConfigError::OutOfRange`] naming the first bad field, its value and its allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        in_closed("discount", self.discount, 0.0, 1.0, "[0, 1]")?;
        in_closed("epsilon", self.epsilon, 0.0, 1.0, "[0, 1]")?;
        if let LearningRate::Constant(alpha) = self.rate {
            in_half_open("rate.constant", alpha, 0.0, 1.0, "(0, 1]")?;
        }
        in_closed(
            "initial_value",
            self.initial_value,
            f64::MIN,
            f64::MAX,
            "finite",
        )
    }
}

/// A dense table of action values `Q(s, a)`, learned by Watkins' Q-learning.
///
/// The table holds `states × actions` cells of `f64`, state-major (the actions of a state are contiguous).
/// A zero initial value allocates it zeroed, so that pages of cells never visited cost no physical memory on
/// systems that map zeroed pages lazily; any other initial value fills it.
/// The update of one transition `(s, a, r, s')` is
///
/// `Q(s, a) ← Q(s, a) + α [r + γ max_b Q(s', b) − Q(s, a)]`,
///
/// with the bootstrap term dropped when `s'` is terminal.
///
/// # Examples
///
/// ```
/// use rand::SeedableRng;
/// use rand::rngs::Xoshiro256PlusPlus;
/// use rl_baselines::{LearningRate, QLearning, QLearningConfig, Successor};
///
/// let config = QLearningConfig {
///     discount: 0.9,
///     epsilon: 0.1,
///     rate: LearningRate::Constant(0.5),
///     initial_value: 0.0,
/// };
/// let mut q = QLearning::new(3, 2, config).unwrap();
/// let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
/// let a = q.select(0, &mut rng).unwrap();
/// q.learn(0, a, 1.0, Successor::Terminal).unwrap();
/// assert_eq!(q.value(0, a).unwrap(), 0.5);
/// assert_eq!(q.greedy(0).unwrap(), a);
/// assert_eq!(q.cells(), 6);
/// ```
///
/// # References
///
/// C. J. C. H. Watkins (1989), *Learning from Delayed Rewards*, PhD thesis, Cambridge;
/// R. S. Sutton and A. G. Barto (2018), *Reinforcement Learning: An Introduction*, 2nd ed., section 6.5.
#[derive(Debug, Clone)]
pub struct QLearning {
    pub(crate) config: QLearningConfig,
    pub(crate) states: usize,
    pub(crate) actions: usize,
    pub(crate) q: Vec<f64>,
    /// Updates per cell, for [`LearningRate::Visits`]; empty otherwise.
    pub(crate) visits: Vec<u32>,
}

impl QLearning {
    /// A table of `states × actions` cells, each at `config.initial_value`.
    ///
    /// # Errors
    ///
    /// An invalid `config` ([`QLearningConfig::validate`]); [`ConfigError::CountOutOfRange`] when `states` or
    /// `actions` is zero; [`ConfigError::TooLarge`] when the table would have more than [`MAX_CELLS`] cells.
    pub fn new(
        states: usize,
        actions: usize,
        config: QLearningConfig,
    ) -> Result<Self, ConfigError> {
        config.validate()?;
        crate::error::count_in("states", states, 1, usize::MAX, "[1, ∞)")?;
        crate::error::count_in("actions", actions, 1, u16::MAX as usize, "[1, 65535]")?;
        let cells = crate::error::table_len(
            states,
            actions,
            MAX_CELLS,
            "states",
            "the table (states × actions)",
        )?;
        let q = vec![config.initial_value; cells];
        let visits = match config.rate {
            LearningRate::Visits => vec![0; cells],
            LearningRate::Constant(_) => Vec::new(),
        };
        Ok(Self {
            config,
            states,
            actions,
            q,
            visits,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &QLearningConfig {
        &self.config
    }

    /// The number of states.
    pub fn states(&self) -> usize {
        self.states
    }

    /// The number of actions.
    pub fn actions(&self) -> usize {
        self.actions
    }

    /// The number of cells, `states × actions`: the table's size, fixed at construction.
    pub fn cells(&self) -> usize {
        self.q.len()
    }

    /// The bytes the learner holds on the heap and inline: the value table, the visit counts if any, the struct.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>()
            + self.q.capacity() * std::mem::size_of::<f64>()
            + self.visits.capacity() * std::mem::size_of::<u32>()
    }

    /// The values of every action in `state`.
    ///
    /// # Errors
    ///
    /// [`StepError::StateOutOfRange`].
    pub fn values(&self, state: usize) -> Result<&[f64], StepError> {
        if state >= self.states {
            return Err(StepError::StateOutOfRange {
                state,
                states: self.states,
            });
        }
        Ok(&self.q[state * self.actions..(state + 1) * self.actions])
    }

    /// `Q(state, action)`.
    ///
    /// # Errors
    ///
    /// [`StepError::StateOutOfRange`] or [`StepError::ActionOutOfRange`].
    pub fn value(&self, state: usize, action: usize) -> Result<f64, StepError> {
        check_action(action, self.actions)?;
        Ok(self.values(state)?[action])
    }

    /// The greedy action in `state`: the first of greatest value (deterministic, no exploration).
    ///
    /// # Errors
    ///
    /// [`StepError::StateOutOfRange`].
    pub fn greedy(&self, state: usize) -> Result<usize, StepError> {
        Ok(argmax_first(self.values(state)?))
    }

    /// An ε-greedy action in `state` (ε from the configuration, ties broken at random, see [`epsilon_greedy`]).
    ///
    /// # Errors
    ///
    /// [`StepError::StateOutOfRange`].
    pub fn select<R: Rng + ?Sized>(&self, state: usize, rng: &mut R) -> Result<usize, StepError> {
        Ok(epsilon_greedy(
            self.values(state)?,
            self.config.epsilon,
            rng,
        ))
    }

    /// Learns from the transition `(state, action, reward, next)` and returns the temporal-difference error
    /// `r + γ max_b Q(s', b) − Q(s, a)` (`r − Q(s, a)` when `next` is terminal).
    ///
    /// # Errors
    ///
    /// [`StepError::StateOutOfRange`], [`StepError::ActionOutOfRange`], [`StepError::NonFinite`] for the
    /// reward, or [`StepError::Diverged`] when the new value would not be finite; the table is then unchanged.
    pub fn learn(
        &mut self,
        state: usize,
        action: usize,
        reward: f64,
        next: Successor<usize>,
    ) -> Result<f64, StepError> {
        let current = self.value(state, action)?;
        finite(|| "reward".into(), reward)?;
        let bootstrap = match next {
            Successor::Continue(s) => {
                let values = self.values(s)?;
                self.config.discount * values[argmax_first(values)]
            }
            Successor::Terminal => 0.0,
        };
        let error = reward + bootstrap - current;
        let cell = state * self.actions + action;
        let alpha = match self.config.rate {
            LearningRate::Constant(alpha) => alpha,
            LearningRate::Visits => 1.0 / (1.0 + f64::from(self.visits[cell])),
        };
        let updated = current + alpha * error;
        if !updated.is_finite() {
            return Err(StepError::Diverged {
                what: "action value",
                value: updated,
            });
        }
        self.q[cell] = updated;
        if let Some(n) = self.visits.get_mut(cell) {
            *n = n.saturating_add(1);
        }
        Ok(error)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config() -> QLearningConfig {
        QLearningConfig {
            discount: 0.9,
            epsilon: 0.1,
            rate: LearningRate::Constant(0.5),
            initial_value: 0.0,
        }
    }

    #[test]
    fn bad_configurations_name_the_field() {
        let cases: &[(QLearningConfig, &str)] = &[
            (
                QLearningConfig {
                    discount: 1.5,
                    ..config()
                },
                "discount = 1.5 is outside its allowed range [0, 1]",
            ),
            (
                QLearningConfig {
                    epsilon: f64::NAN,
                    ..config()
                },
                "epsilon = NaN",
            ),
            (
                QLearningConfig {
                    rate: LearningRate::Constant(0.0),
                    ..config()
                },
                "rate.constant = 0 is outside its allowed range (0, 1]",
            ),
            (
                QLearningConfig {
                    initial_value: f64::INFINITY,
                    ..config()
                },
                "initial_value = inf",
            ),
        ];
        for (cfg, expect) in cases {
            let err = QLearning::new(2, 2, *cfg).unwrap_err().to_string();
            assert!(err.contains(expect), "{err:?} lacks {expect:?}");
        }
        assert!(matches!(
            QLearning::new(0, 2, config()),
            Err(ConfigError::CountOutOfRange { .. })
        ));
        assert!(matches!(
            QLearning::new(MAX_CELLS / 4 + 1, 4, config()),
            Err(ConfigError::TooLarge { .. })
        ));
    }

    #[test]
    fn bad_steps_are_errors_and_leave_the_table_unchanged() {
        let mut q = QLearning::new(2, 2, config()).unwrap();
        assert_eq!(
            q.learn(2, 0, 0.0, Successor::Terminal),
            Err(StepError::StateOutOfRange {
                state: 2,
                states: 2
            })
        );
        assert!(matches!(
            q.learn(0, 2, 0.0, Successor::Terminal),
            Err(StepError::ActionOutOfRange { .. })
        ));
        assert!(matches!(
            q.learn(0, 0, 0.0, Successor::Continue(9)),
            Err(StepError::StateOutOfRange { state: 9, .. })
        ));
        assert!(matches!(
            q.learn(0, 0, f64::NAN, Successor::Terminal),
            Err(StepError::NonFinite { .. })
        ));
        assert!(q.learn(0, 0, f64::MAX, Successor::Terminal).is_ok());
        // Q(0, 0) = MAX / 2; a second reward of MAX overflows.
        assert!(matches!(
            q.learn(0, 0, f64::MAX, Successor::Continue(0)),
            Err(StepError::Diverged { .. })
        ));
        assert_eq!(q.value(0, 0).unwrap(), f64::MAX / 2.0);
    }

    #[test]
    fn visit_rate_averages_the_targets() {
        let cfg = QLearningConfig {
            rate: LearningRate::Visits,
            ..config()
        };
        let mut q = QLearning::new(1, 1, cfg).unwrap();
        for r in [1.0, 2.0, 6.0] {
            q.learn(0, 0, r, Successor::Terminal).unwrap();
        }
        assert_eq!(q.value(0, 0).unwrap(), 3.0);
        assert_eq!(q.memory_bytes(), std::mem::size_of::<QLearning>() + 8 + 4);
    }

    #[test]
    fn optimistic_initial_value_fills_the_table() {
        let cfg = QLearningConfig {
            initial_value: 5.0,
            ..config()
        };
        let q = QLearning::new(3, 4, cfg).unwrap();
        assert!((0..3).all(|s| q.values(s).unwrap() == [5.0; 4]));
    }
}
