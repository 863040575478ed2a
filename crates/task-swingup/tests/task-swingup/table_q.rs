//! The tests' tabular Q-learning for the swing-ups (`cl_experiment::binned_q`): the bins of the detectors it
//! reads, and its settings.

use cl_experiment::binned_q::{Bin, BinnedQ};
use rl_baselines::{LearningRate, QLearningConfig};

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

/// Tabular Q-learning with ε-greedy exploration (ε 0.1, a constant rate 0.2), γ = 0.99 (a swing-up takes tens of periods to pay), over the
/// product of `bins`.
pub fn table_q(seed: u64, bins: &[Bin], actions: usize) -> BinnedQ {
    let config = QLearningConfig {
        discount: 0.99,
        epsilon: 0.1,
        rate: LearningRate::Constant(0.2),
        initial_value: 0.0,
    };
    BinnedQ::new(seed, bins, actions, config).unwrap()
}
