//! SARSA(λ) with tile coding and sparse eligibility traces (Sutton & Barto 2018, sections 10.1 and 12.7).

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, StepError, check_action, count_in, finite, in_closed};
use crate::policy::{Successor, argmax_first, epsilon_greedy};
use crate::tiles::{TileCoder, TilingConfig};
use crate::traces::{TraceKind, Traces};

/// The largest weight table [`SarsaLambda::new`] builds: 2²⁸ weights (2 GiB of `f64`, and 1 GiB of trace
/// index), so that a mistaken size is a [`ConfigError::TooLarge`], not an allocation failure.
pub const MAX_WEIGHTS: usize = 1 << 28;

/// The parameters of [`SarsaLambda`].
///
/// There is no `Default`: every field is a choice of the experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SarsaLambdaConfig {
    /// The tile coder over the input vector.
    pub tiling: TilingConfig,
    /// The step size α, in (0, 2]; each weight moves by α / `tiling.tilings` times the error and its trace.
    pub alpha: f64,
    /// The trace-decay parameter λ, in [0, 1].
    pub lambda: f64,
    /// The discount factor γ, in [0, 1].
    pub discount: f64,
    /// The exploration probability ε of [`SarsaLambda::select`], in [0, 1].
    pub epsilon: f64,
    /// How a trace is raised.
    pub trace: TraceKind,
    /// Traces below this value are dropped after each decay, in (0, 1).
    pub trace_cutoff: f64,
    /// The value every action starts with in every state (each weight starts at this value / `tiling.tilings`).
    /// Finite.
    pub initial_value: f64,
}

impl SarsaLambdaConfig {
    /// Checks every field but the tiling (which [`TileCoder::new`] checks).
    ///
    /// # Errors
    ///
    /// [`ConfigError::OutOfRange`] naming the first bad field, its value and its allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !(self.alpha.is_finite() && self.alpha > 0.0 && self.alpha <= 2.0) {
            return Err(ConfigError::OutOfRange {
                field: "alpha".into(),
                value: self.alpha,
                range: "(0, 2]",
            });
        }
        in_closed("lambda", self.lambda, 0.0, 1.0, "[0, 1]")?;
        in_closed("discount", self.discount, 0.0, 1.0, "[0, 1]")?;
        in_closed("epsilon", self.epsilon, 0.0, 1.0, "[0, 1]")?;
        if !(self.trace_cutoff > 0.0 && self.trace_cutoff < 1.0) {
            return Err(ConfigError::OutOfRange {
                field: "trace_cutoff".into(),
                value: self.trace_cutoff,
                range: "(0, 1)",
            });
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

/// The on-policy successor of a SARSA transition: the next input and the action chosen there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NextStep<'a> {
    /// The next input vector.
    pub input: &'a [f64],
    /// The action selected for it (by [`SarsaLambda::select`], for on-policy learning).
    pub action: usize,
}

/// A linear action-value function over hashed tiles, learned by SARSA(λ).
///
/// `Q(x, a) = Σ_t w[slot_t(x) · actions + a]`: one weight per slot and action, `f64`, slot-major (the actions
/// of a slot are contiguous), so that all the values of an input come from `tilings` cache lines.
/// A transition `(x, a, r, x', a')` is learned as in Sutton & Barto's "Sarsa(λ) with binary features"
/// (2018, section 12.7):
///
/// 1. δ ← r − Q(x, a); raise the trace of each active weight of `(x, a)` (set to 1, or add 1);
/// 2. unless `x'` is terminal, δ ← δ + γ Q(x', a');
/// 3. w ← w + (α / tilings) δ z over the traces;
/// 4. z ← γλ z, dropping traces below the cut-off; a terminal transition drops them all.
///
/// Only the traces above the cut-off are stored, so one step costs the number of live traces, not the table.
///
/// # Examples
///
/// ```
/// use rand::SeedableRng;
/// use rand::rngs::Xoshiro256PlusPlus;
/// use rl_baselines::{Dimension, SarsaLambda, SarsaLambdaConfig, Successor, TraceKind, TilingConfig};
///
/// let config = SarsaLambdaConfig {
///     tiling: TilingConfig {
///         dimensions: vec![Dimension { low: -1.0, high: 1.0, tiles: 8 }],
///         tilings: 8,
///         slots: 1024,
///     },
///     alpha: 0.5,
///     lambda: 0.9,
///     discount: 0.95,
///     epsilon: 0.1,
///     trace: TraceKind::Replacing,
///     trace_cutoff: 1e-4,
///     initial_value: 0.0,
/// };
/// let mut learner = SarsaLambda::new(3, config).unwrap();
/// let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
/// let a = learner.select(&[0.2], &mut rng).unwrap();
/// learner.learn(&[0.2], a, 1.0, Successor::Terminal).unwrap();
/// // α = 0.5: the value moves half way to the reward.
/// assert!((learner.value(&[0.2], a).unwrap() - 0.5).abs() < 1e-12);
/// assert_eq!(learner.weights(), 1024 * 3);
/// ```
///
/// # References
///
/// R. S. Sutton and A. G. Barto (2018), *Reinforcement Learning: An Introduction*, 2nd ed., sections 10.1, 12.7;
/// S. P. Singh and R. S. Sutton (1996), "Reinforcement learning with replacing eligibility traces", *Machine
/// Learning* 22, pp. 123–158.
#[derive(Debug, Clone)]
pub struct SarsaLambda {
    pub(crate) config: SarsaLambdaConfig,
    coder: TileCoder,
    pub(crate) actions: usize,
    pub(crate) weights: Vec<f64>,
    pub(crate) traces: Traces,
    scratch: Scratch,
}

/// Buffers reused by every step.
#[derive(Debug, Clone)]
struct Scratch {
    /// The slots of the current input.
    slots: Vec<usize>,
    /// The slots of the next input.
    next_slots: Vec<usize>,
    /// The values of every action of one input.
    values: Vec<f64>,
    /// The weights whose traces this step raised, with their previous traces, to undo them on divergence.
    raised: Vec<(usize, Option<f64>)>,
}

impl SarsaLambda {
    /// A learner over `actions` actions, every value at `config.initial_value`.
    ///
    /// # Errors
    ///
    /// An invalid `config` ([`SarsaLambdaConfig::validate`], [`TileCoder::new`]);
    /// [`ConfigError::CountOutOfRange`] when `actions` is zero; [`ConfigError::TooLarge`] when the table
    /// (`tiling.slots × actions`) would have more than [`MAX_WEIGHTS`] weights.
    pub fn new(actions: usize, config: SarsaLambdaConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let coder = TileCoder::new(&config.tiling)?;
        count_in("actions", actions, 1, u16::MAX as usize, "[1, 65535]")?;
        let weights = crate::error::table_len(
            coder.slots(),
            actions,
            MAX_WEIGHTS,
            "tiling.slots",
            "the weight table (slots × actions)",
        )?;
        let initial = config.initial_value / coder.tilings() as f64;
        Ok(Self {
            scratch: Scratch {
                slots: vec![0; coder.tilings()],
                next_slots: vec![0; coder.tilings()],
                values: vec![0.0; actions],
                raised: Vec::with_capacity(coder.tilings()),
            },
            weights: vec![initial; weights],
            traces: Traces::new(weights),
            actions,
            coder,
            config,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SarsaLambdaConfig {
        &self.config
    }

    /// The tile coder.
    pub fn coder(&self) -> &TileCoder {
        &self.coder
    }

    /// The number of actions.
    pub fn actions(&self) -> usize {
        self.actions
    }

    /// The number of weights, `slots × actions`: the table's size, fixed at construction.
    pub fn weights(&self) -> usize {
        self.weights.len()
    }

    /// The number of traces currently stored (at or above the cut-off).
    pub fn active_traces(&self) -> usize {
        self.traces.active().len()
    }

    /// The stored traces' values.
    pub fn trace_values(&self) -> impl Iterator<Item = f64> + '_ {
        self.traces.active().iter().map(|&(_, z)| z)
    }

    /// The weight table.
    pub fn weight_values(&self) -> &[f64] {
        &self.weights
    }

    /// The bytes the learner holds: the weights, the traces and their index, the buffers, the struct.
    pub fn memory_bytes(&self) -> usize {
        std::mem::size_of::<Self>()
            + self.weights.capacity() * std::mem::size_of::<f64>()
            + self.traces.memory_bytes()
            + (self.scratch.slots.capacity() + self.scratch.next_slots.capacity())
                * std::mem::size_of::<usize>()
            + self.scratch.values.capacity() * std::mem::size_of::<f64>()
            + self.scratch.raised.capacity() * std::mem::size_of::<(usize, Option<f64>)>()
    }

    /// The values of every action for `input`, written into `out` (of length [`SarsaLambda::actions`]).
    ///
    /// # Errors
    ///
    /// As [`TileCoder::tiles`]; [`StepError::WrongLength`] when `out` has the wrong length.
    pub fn values_into(&self, input: &[f64], out: &mut [f64]) -> Result<(), StepError> {
        let mut slots = vec![0; self.coder.tilings()];
        self.coder.tiles(input, &mut slots)?;
        if out.len() != self.actions {
            return Err(StepError::WrongLength {
                what: "value buffer",
                got: out.len(),
                expected: self.actions,
            });
        }
        sum_values(&self.weights, &slots, out);
        Ok(())
    }

    /// `Q(input, action)`.
    ///
    /// # Errors
    ///
    /// As [`TileCoder::tiles`]; [`StepError::ActionOutOfRange`].
    pub fn value(&self, input: &[f64], action: usize) -> Result<f64, StepError> {
        check_action(action, self.actions)?;
        let mut values = vec![0.0; self.actions];
        self.values_into(input, &mut values)?;
        Ok(values[action])
    }

    /// The greedy action for `input`: the first of greatest value (deterministic, no exploration).
    ///
    /// # Errors
    ///
    /// As [`TileCoder::tiles`].
    pub fn greedy(&self, input: &[f64]) -> Result<usize, StepError> {
        let mut values = vec![0.0; self.actions];
        self.values_into(input, &mut values)?;
        Ok(argmax_first(&values))
    }

    /// An ε-greedy action for `input` (ε from the configuration, ties broken at random, see [`epsilon_greedy`]).
    ///
    /// # Errors
    ///
    /// As [`TileCoder::tiles`].
    pub fn select<R: Rng + ?Sized>(
        &mut self,
        input: &[f64],
        rng: &mut R,
    ) -> Result<usize, StepError> {
        let s = &mut self.scratch;
        self.coder.tiles(input, &mut s.slots)?;
        sum_values(&self.weights, &s.slots, &mut s.values);
        Ok(epsilon_greedy(&s.values, self.config.epsilon, rng))
    }

    /// Drops every trace: call it when an episode ends without a terminal transition (a time limit).
    pub fn reset_traces(&mut self) {
        self.traces.clear();
    }

    /// Learns from the transition `(input, action, reward, next)` and returns the error δ.
    ///
    /// # Errors
    ///
    /// As [`TileCoder::tiles`] for either input; [`StepError::ActionOutOfRange`]; [`StepError::NonFinite`]
    /// for the reward; [`StepError::Diverged`] when δ or a new weight would not be finite.
    /// On an error nothing has changed: neither the weights nor the traces.
    pub fn learn(
        &mut self,
        input: &[f64],
        action: usize,
        reward: f64,
        next: Successor<NextStep<'_>>,
    ) -> Result<f64, StepError> {
        check_action(action, self.actions)?;
        finite(|| "reward".into(), reward)?;
        let s = &mut self.scratch;
        self.coder.tiles(input, &mut s.slots)?;
        let mut delta = reward - value_of(&self.weights, &s.slots, self.actions, action);
        if let Successor::Continue(step) = next {
            check_action(step.action, self.actions)?;
            self.coder.tiles(step.input, &mut s.next_slots)?;
            let next_value = value_of(&self.weights, &s.next_slots, self.actions, step.action);
            delta += self.config.discount * next_value;
        }
        if !delta.is_finite() {
            return Err(StepError::Diverged {
                what: "temporal-difference error",
                value: delta,
            });
        }
        let step = self.config.alpha / self.coder.tilings() as f64 * delta;
        s.raised.clear();
        for &slot in &s.slots {
            let weight = slot * self.actions + action;
            s.raised
                .push((weight, self.traces.raise(weight, self.config.trace)));
        }
        let overflow = self
            .traces
            .active()
            .iter()
            .map(|&(w, z)| self.weights[w as usize] + step * z)
            .find(|v| !v.is_finite());
        if let Some(value) = overflow {
            for &(weight, previous) in s.raised.iter().rev() {
                self.traces.undo_raise(weight, previous);
            }
            return Err(StepError::Diverged {
                what: "weight",
                value,
            });
        }
        match next {
            Successor::Continue(_) => self.traces.apply_and_decay(
                &mut self.weights,
                step,
                self.config.discount * self.config.lambda,
                self.config.trace_cutoff,
            ),
            Successor::Terminal => {
                self.traces.apply(&mut self.weights, step);
                self.traces.clear();
            }
        }
        Ok(delta)
    }
}

/// `out[a] = Σ_t w[slot_t · actions + a]` for every action.
fn sum_values(weights: &[f64], slots: &[usize], out: &mut [f64]) {
    let actions = out.len();
    out.fill(0.0);
    for &slot in slots {
        let row = &weights[slot * actions..(slot + 1) * actions];
        for (v, w) in out.iter_mut().zip(row) {
            *v += w;
        }
    }
}

/// `Σ_t w[slot_t · actions + action]`.
fn value_of(weights: &[f64], slots: &[usize], actions: usize, action: usize) -> f64 {
    slots
        .iter()
        .map(|&slot| weights[slot * actions + action])
        .sum()
}
