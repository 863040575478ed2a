//! A user's agent for the swing-up: tabular Q-learning over the wrapped angle (24 bins) × the velocity (16 bins).

use arm_task::error::BenchError;
use arm_task::rng::BenchRng;
use cl_experiment::agent_state::Resumable;
use cl_experiment::agents::AgentMemory;
use cl_experiment::compare::{Memory, MemoryKind};
use control_traits::{Agent, Controller, End, Transition};
use rand::SeedableRng;
use rl_baselines::{LearningRate, QLearning, QLearningConfig, QLearningState, Successor};
use serde::{Deserialize, Serialize};
use task_swingup::PendulumSwingUpTask;

/// Angle bins × velocity bins.
const ANGLE_BINS: usize = 24;
const VELOCITY_BINS: usize = 16;

/// Tabular Q-learning with ε-greedy exploration, γ = 0.99 (a swing-up takes tens of periods to pay).
#[derive(Clone, Debug)]
pub struct TableQ {
    q: QLearning,
    rng: BenchRng,
}

impl TableQ {
    pub fn new(seed: u64) -> Self {
        let config = QLearningConfig {
            discount: 0.99,
            epsilon: 0.1,
            rate: LearningRate::Constant(0.2),
            initial_value: 0.0,
        };
        Self {
            q: QLearning::new(ANGLE_BINS * VELOCITY_BINS, 5, config).unwrap(),
            rng: BenchRng::seed_from_u64(seed),
        }
    }

    /// The cell of the detector values (angle, velocity, energy); the energy is not used.
    fn state(values: &[f64]) -> usize {
        let bin = |v: f64, lo: f64, hi: f64, n: usize| {
            (((v - lo) / (hi - lo) * n as f64).floor() as i64).clamp(0, n as i64 - 1) as usize
        };
        let pi = std::f64::consts::PI;
        bin(values[0], -pi, pi, ANGLE_BINS) * VELOCITY_BINS
            + bin(values[1], -8.0, 8.0, VELOCITY_BINS)
    }
}

impl Controller<[f64]> for TableQ {
    type Action = usize;
    type Error = BenchError;
    fn act(&mut self, values: &[f64]) -> Result<usize, BenchError> {
        Ok(self.q.greedy(Self::state(values))?)
    }
}

impl Agent<[f64]> for TableQ {
    fn explore(&mut self, values: &[f64]) -> Result<usize, BenchError> {
        Ok(self.q.select(Self::state(values), &mut self.rng)?)
    }
    fn learn(&mut self, t: Transition<'_, [f64], usize>) -> Result<(), BenchError> {
        let next = match t.end {
            End::Terminal => Successor::Terminal,
            End::Continues | End::TimeLimit => Successor::Continue(Self::state(t.next)),
        };
        self.q
            .learn(Self::state(t.observation), t.action, t.reward, next)?;
        Ok(())
    }
}

/// The saved state of a [`TableQ`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TableQState {
    q: QLearningState,
    rng: BenchRng,
}

impl Resumable<PendulumSwingUpTask> for TableQ {
    type State = TableQState;
    fn save(&self) -> TableQState {
        TableQState {
            q: self.q.state(),
            rng: self.rng.clone(),
        }
    }
    fn restore(_: &PendulumSwingUpTask, state: TableQState) -> Result<Self, BenchError> {
        Ok(Self {
            q: QLearning::from_state(state.q)?,
            rng: state.rng,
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
