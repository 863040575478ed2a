//! A user's agent for the swing-ups: tabular Q-learning over a product of uniform bins of some detectors.

use bench_base::error::BenchError;
use bench_base::rng::BenchRng;
use cl_experiment::agent_state::Resumable;
use cl_experiment::agents::AgentMemory;
use cl_experiment::compare::{Memory, MemoryKind};
use control_traits::{Agent, Controller, End, Transition};
use rand::SeedableRng;
use rl_baselines::{LearningRate, QLearning, QLearningConfig, QLearningState, Successor};
use serde::{Deserialize, Serialize};

/// One coordinate of the table: detector `detector`'s value in `n` uniform bins over `[lo, hi]` (edges open).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bin {
    detector: usize,
    lo: f64,
    hi: f64,
    n: usize,
}

const PI: f64 = std::f64::consts::PI;

/// The pendulum's table: wrapped angle (24 bins) × velocity (16 bins); the energy is not used.
pub const PENDULUM: [Bin; 2] = [
    Bin {
        detector: 0,
        lo: -PI,
        hi: PI,
        n: 24,
    },
    Bin {
        detector: 1,
        lo: -8.0,
        hi: 8.0,
        n: 16,
    },
];

/// The cart-pole's table: angle (24) × pole velocity (16) × cart position (6) × cart velocity (6).
pub const CARTPOLE: [Bin; 4] = [
    Bin {
        detector: 0,
        lo: -PI,
        hi: PI,
        n: 24,
    },
    Bin {
        detector: 1,
        lo: -8.0,
        hi: 8.0,
        n: 16,
    },
    Bin {
        detector: 2,
        lo: -2.4,
        hi: 2.4,
        n: 6,
    },
    Bin {
        detector: 3,
        lo: -4.0,
        hi: 4.0,
        n: 6,
    },
];

/// Tabular Q-learning with ε-greedy exploration, γ = 0.99 (a swing-up takes tens of periods to pay), over the
/// product of its bins.
#[derive(Clone, Debug)]
pub struct TableQ {
    q: QLearning,
    rng: BenchRng,
    bins: Vec<Bin>,
}

impl TableQ {
    pub fn new(seed: u64, bins: &[Bin], actions: usize) -> Self {
        let config = QLearningConfig {
            discount: 0.99,
            epsilon: 0.1,
            rate: LearningRate::Constant(0.2),
            initial_value: 0.0,
        };
        let cells = bins.iter().map(|b| b.n).product();
        Self {
            q: QLearning::new(cells, actions, config).unwrap(),
            rng: BenchRng::seed_from_u64(seed),
            bins: bins.to_vec(),
        }
    }

    /// The cell of the detector values.
    fn state(&self, values: &[f64]) -> usize {
        self.bins.iter().fold(0, |cell, b| {
            let x = (values[b.detector] - b.lo) / (b.hi - b.lo) * b.n as f64;
            cell * b.n + (x.floor() as i64).clamp(0, b.n as i64 - 1) as usize
        })
    }
}

impl Controller<[f64]> for TableQ {
    type Action = usize;
    type Error = BenchError;
    fn act(&mut self, values: &[f64]) -> Result<usize, BenchError> {
        Ok(self.q.greedy(self.state(values))?)
    }
}

impl Agent<[f64]> for TableQ {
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

/// The saved state of a [`TableQ`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TableQState {
    q: QLearningState,
    rng: BenchRng,
    bins: Vec<Bin>,
}

impl<T: ?Sized> Resumable<T> for TableQ {
    type State = TableQState;
    fn save(&self) -> TableQState {
        TableQState {
            q: self.q.state(),
            rng: self.rng.clone(),
            bins: self.bins.clone(),
        }
    }
    fn restore(_: &T, state: TableQState) -> Result<Self, BenchError> {
        Ok(Self {
            q: QLearning::from_state(state.q)?,
            rng: state.rng,
            bins: state.bins,
        })
    }
}

impl AgentMemory for TableQ {
    fn memory(&self) -> Memory {
        Memory {
            kind: MemoryKind::Cells,
            count: self.q.cells() as u64,
            bytes: self.q.memory_bytes() as u64,
        }
    }
}
