//! The tests' tabular Q-learning (`cl_experiment::binned_q`): the bins of the detectors it reads, and its settings.

use cl_experiment::binned_q::{Bin, BinnedQ};
use rl_baselines::{LearningRate, QLearningConfig};

use std::f64::consts::FRAC_PI_2;

/// The arm's table: the position error (22 bins over ±π/2 rad) × its rate (22 over ±5 rad/s), Table 1's ranges.
pub const ARM: [Bin; 2] = [
    Bin {
        detector: 1,
        lo: -FRAC_PI_2,
        hi: FRAC_PI_2,
        n: 22,
    },
    Bin {
        detector: 2,
        lo: -5.0,
        hi: 5.0,
        n: 22,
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
