//! Tabular Q-learning over a product of uniform bins of chosen detectors: the simplest learning agent a task's own
//! tests can put beside CL, on any task, without a complete table over every detector.
//!
//! [`crate::baseline_agents`] holds the comparison's Q-learning on the arm's own discretisation; this agent takes its
//! table from the caller ([`Bin`]s of the detector values), so a task chooses the few detectors and ranges that
//! matter to it.

use bench_base::BenchError;
use bench_base::rng::BenchRng;
use control_traits::{Agent, Controller, End, Transition};
use rand::SeedableRng;
use rl_baselines::{QLearning, QLearningConfig, QLearningState, Successor};
use serde::{Deserialize, Serialize};

use crate::agent_state::Resumable;
use crate::agents::AgentMemory;
use crate::memory::{Memory, MemoryKind};

/// One coordinate of the table: detector `detector`'s value in `n` uniform bins over `[lo, hi]`; values outside
/// fall in the first or the last bin.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bin {
    /// The detector's index in the task's detector values.
    pub detector: usize,
    /// The low end of the first bin.
    pub lo: f64,
    /// The high end of the last bin.
    pub hi: f64,
    /// The number of bins.
    pub n: usize,
}

/// Tabular Q-learning with ε-greedy exploration over the product of its [`Bin`]s.
#[derive(Clone, Debug)]
pub struct BinnedQ {
    q: QLearning,
    rng: BenchRng,
    bins: Vec<Bin>,
}

impl BinnedQ {
    /// The agent on the table of `bins` × `actions`, learning by `config`, exploring with a generator seeded with
    /// `seed`.
    ///
    /// # Errors
    /// [`BenchError::Config`] if `bins` is empty, a bin has `n = 0` or an empty range, or the table's size
    /// overflows; the learner's refusals of `config` or `actions`.
    pub fn new(
        seed: u64,
        bins: &[Bin],
        actions: usize,
        config: QLearningConfig,
    ) -> Result<Self, BenchError> {
        check_bins(bins)?;
        let cells = bins
            .iter()
            .try_fold(1usize, |cells, b| cells.checked_mul(b.n))
            .ok_or_else(|| {
                BenchError::config(
                    "agent.bins",
                    bins.len(),
                    "a table of at most usize::MAX cells",
                )
            })?;
        Ok(Self {
            q: QLearning::new(cells, actions, config)?,
            rng: BenchRng::seed_from_u64(seed),
            bins: bins.to_vec(),
        })
    }

    /// The table's cell of the detector values.
    fn state(&self, values: &[f64]) -> usize {
        self.bins.iter().fold(0, |cell, b| {
            let x = (values[b.detector] - b.lo) / (b.hi - b.lo) * b.n as f64;
            cell * b.n + (x.floor() as i64).clamp(0, b.n as i64 - 1) as usize
        })
    }
}

/// Every bin has at least one cell and a finite, non-empty range.
fn check_bins(bins: &[Bin]) -> Result<(), BenchError> {
    if bins.is_empty() {
        return Err(BenchError::config("agent.bins", 0, "at least one bin"));
    }
    for (i, b) in bins.iter().enumerate() {
        if b.n == 0 {
            return Err(BenchError::config(
                format!("agent.bins[{i}].n"),
                0,
                "at least 1",
            ));
        }
        if !(b.lo.is_finite() && b.hi.is_finite() && b.lo < b.hi) {
            return Err(BenchError::config(
                format!("agent.bins[{i}]"),
                format!("[{}, {}]", b.lo, b.hi),
                "a finite range with lo < hi",
            ));
        }
    }
    Ok(())
}

impl Controller<[f64]> for BinnedQ {
    type Action = usize;
    type Error = BenchError;
    fn act(&mut self, values: &[f64]) -> Result<usize, BenchError> {
        Ok(self.q.greedy(self.state(values))?)
    }
}

impl Agent<[f64]> for BinnedQ {
    fn explore(&mut self, values: &[f64]) -> Result<usize, BenchError> {
        Ok(self.q.select(self.state(values), &mut self.rng)?)
    }
    fn learn(&mut self, t: Transition<'_, [f64], usize>) -> Result<(), BenchError> {
        let next = match t.end {
            End::Terminal => Successor::Terminal,
            End::Continues | End::TimeLimit => Successor::Continue(self.state(t.next)),
        };
        self.q
            .learn(self.state(t.observation), t.action, t.reward, next)?;
        Ok(())
    }
}

/// The saved state of a [`BinnedQ`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BinnedQState {
    q: QLearningState,
    rng: BenchRng,
    bins: Vec<Bin>,
}

impl<T: ?Sized> Resumable<T> for BinnedQ {
    type State = BinnedQState;
    fn save(&self) -> BinnedQState {
        BinnedQState {
            q: self.q.state(),
            rng: self.rng.clone(),
            bins: self.bins.clone(),
        }
    }
    fn restore(_: &T, state: BinnedQState) -> Result<Self, BenchError> {
        check_bins(&state.bins)?;
        let cells = state
            .bins
            .iter()
            .try_fold(1usize, |c, b| c.checked_mul(b.n));
        if cells != Some(state.q.states) {
            return Err(BenchError::config(
                "agent.q.states",
                state.q.states,
                "the product of the saved bins' counts",
            ));
        }
        Ok(Self {
            q: QLearning::from_state(state.q)?,
            rng: state.rng,
            bins: state.bins,
        })
    }
}

impl AgentMemory for BinnedQ {
    fn memory(&self) -> Memory {
        Memory {
            kind: MemoryKind::Cells,
            count: self.q.cells() as u64,
            bytes: self.q.memory_bytes() as u64,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BINS: [Bin; 2] = [
        Bin {
            detector: 0,
            lo: -1.0,
            hi: 1.0,
            n: 4,
        },
        Bin {
            detector: 1,
            lo: 0.0,
            hi: 2.0,
            n: 3,
        },
    ];

    fn config() -> QLearningConfig {
        QLearningConfig {
            discount: 0.9,
            epsilon: 0.1,
            rate: rl_baselines::LearningRate::Constant(0.2),
            initial_value: 0.0,
        }
    }

    #[test]
    fn the_cell_is_the_product_of_the_bins_with_values_outside_at_the_ends() {
        let q = BinnedQ::new(1, &BINS, 2, config()).unwrap();
        assert_eq!(q.state(&[-1.0, 0.0]), 0);
        assert_eq!(q.state(&[-0.4, 1.9]), 3 + 2);
        assert_eq!(q.state(&[0.99, 0.7]), 3 * 3 + 1);
        assert_eq!(q.state(&[-7.0, 9.0]), 2);
        assert_eq!(q.state(&[7.0, -9.0]), 3 * 3);
        assert_eq!(q.memory().count, 4 * 3 * 2);
    }

    #[test]
    fn bad_bins_and_a_state_of_other_bins_are_refused_by_name() {
        let mut bad = BINS;
        bad[1].n = 0;
        let e = BinnedQ::new(1, &bad, 2, config()).unwrap_err().to_string();
        assert!(e.contains("agent.bins[1].n"), "{e}");
        bad = BINS;
        bad[0].hi = -1.0;
        let e = BinnedQ::new(1, &bad, 2, config()).unwrap_err().to_string();
        assert!(e.contains("agent.bins[0]"), "{e}");
        assert!(BinnedQ::new(1, &[], 2, config()).is_err());

        let q = BinnedQ::new(1, &BINS, 2, config()).unwrap();
        let mut state = Resumable::<()>::save(&q);
        state.bins[0].n = 5;
        let e = <BinnedQ as Resumable<()>>::restore(&(), state)
            .unwrap_err()
            .to_string();
        assert!(e.contains("agent.q.states"), "{e}");
    }
}
