//! The tests' tabular Q-learning (`cl_experiment::binned_q`): the bins of the detectors it reads, and its settings.

use cl_experiment::binned_q::{Bin, BinnedQ};
use rl_baselines::{LearningRate, QLearningConfig};

/// The two-link table: each joint's position error (8 bins over ±1 rad) and its rate (8 over ±2 rad/s).
pub const TWOLINK: [Bin; 4] = [
    Bin {
        detector: 1,
        lo: -1.0,
        hi: 1.0,
        n: 8,
    },
    Bin {
        detector: 2,
        lo: -2.0,
        hi: 2.0,
        n: 8,
    },
    Bin {
        detector: 5,
        lo: -1.0,
        hi: 1.0,
        n: 8,
    },
    Bin {
        detector: 6,
        lo: -2.0,
        hi: 2.0,
        n: 8,
    },
];

/// Tabular Q-learning with ε-greedy exploration (ε 0.1, a constant rate 0.2), γ = 0.9 (tracking pays every period), over the
/// product of `bins`.
pub fn table_q(seed: u64, bins: &[Bin], actions: usize) -> BinnedQ {
    let config = QLearningConfig {
        discount: 0.9,
        epsilon: 0.1,
        rate: LearningRate::Constant(0.2),
        initial_value: 0.0,
    };
    BinnedQ::new(seed, bins, actions, config).unwrap()
}
