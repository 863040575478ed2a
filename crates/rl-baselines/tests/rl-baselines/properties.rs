//! Invariants under arbitrary transitions: the tables keep their size, values stay finite, traces stay bounded.

use proptest::prelude::*;
use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;
use rl_baselines::{
    Dimension, LearningRate, NextStep, QLearning, QLearningConfig, SarsaLambda, SarsaLambdaConfig,
    Successor, TilingConfig, TraceKind,
};

const STATES: usize = 12;
const ACTIONS: usize = 3;

/// `(state, action, reward, next state or terminal)`.
fn transition() -> impl Strategy<Value = (usize, usize, f64, Option<usize>)> {
    (
        0..STATES,
        0..ACTIONS,
        -100.0..100.0f64,
        prop::option::weighted(0.9, 0..STATES),
    )
}

fn rate() -> impl Strategy<Value = LearningRate> {
    prop_oneof![
        (0.001..=1.0f64).prop_map(LearningRate::Constant),
        Just(LearningRate::Visits)
    ]
}

proptest! {
    #[test]
    fn q_learning_keeps_its_size_and_finite_values(
        rate in rate(),
        discount in 0.0..=1.0f64,
        steps in prop::collection::vec(transition(), 1..300),
    ) {
        let config = QLearningConfig { discount, epsilon: 0.1, rate, initial_value: 1.0 };
        let mut q = QLearning::new(STATES, ACTIONS, config).unwrap();
        let (cells, bytes) = (q.cells(), q.memory_bytes());
        for (s, a, r, next) in steps {
            let next = next.map_or(Successor::Terminal, Successor::Continue);
            let delta = q.learn(s, a, r, next).unwrap();
            prop_assert!(delta.is_finite());
        }
        prop_assert_eq!((q.cells(), q.memory_bytes()), (cells, bytes));
        for s in 0..STATES {
            // With |r| < 100 and a rate in (0, 1], every value stays within the rewards' discounted bound
            // when γ < 1, and finite always.
            prop_assert!(q.values(s).unwrap().iter().all(|v| v.is_finite()));
        }
    }
}

fn sarsa_config(trace: TraceKind, lambda: f64, discount: f64) -> SarsaLambdaConfig {
    let d = Dimension {
        low: -1.0,
        high: 1.0,
        tiles: 4,
    };
    SarsaLambdaConfig {
        tiling: TilingConfig {
            dimensions: vec![d, d],
            tilings: 4,
            slots: 64,
        },
        alpha: 0.1,
        lambda,
        discount,
        epsilon: 0.2,
        trace,
        trace_cutoff: 1e-3,
        initial_value: 0.0,
    }
}

/// `(input, reward, terminal)`; inputs reach outside the tiled box.
fn sarsa_step() -> impl Strategy<Value = ([f64; 2], f64, bool)> {
    (
        [-1.5..1.5f64, -1.5..1.5f64],
        -10.0..10.0f64,
        prop::bool::weighted(0.05),
    )
}

proptest! {
    #[test]
    fn sarsa_lambda_keeps_its_size_and_bounded_traces(
        accumulate in any::<bool>(),
        lambda in 0.0..=1.0f64,
        discount in 0.0..0.99f64,
        seed in any::<u64>(),
        steps in prop::collection::vec(sarsa_step(), 1..300),
    ) {
        let trace = if accumulate { TraceKind::Accumulating } else { TraceKind::Replacing };
        let config = sarsa_config(trace, lambda, discount);
        let cutoff = config.trace_cutoff;
        let mut l = SarsaLambda::new(ACTIONS, config).unwrap();
        let (weights, bytes_before) = (l.weights(), l.memory_bytes());
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let decay = discount * lambda;
        let bound = match trace {
            TraceKind::Replacing => 1.0,
            TraceKind::Accumulating => 1.0 / (1.0 - decay),
        };
        let mut x = [0.0, 0.0];
        let mut a = l.select(&x, &mut rng).unwrap();
        for (next, r, terminal) in steps {
            if terminal {
                l.learn(&x, a, r, Successor::Terminal).unwrap();
                prop_assert_eq!(l.active_traces(), 0);
            } else {
                let b = l.select(&next, &mut rng).unwrap();
                let step = NextStep { input: &next, action: b };
                l.learn(&x, a, r, Successor::Continue(step)).unwrap();
                a = b;
            }
            x = next;
            prop_assert!(l.trace_values().all(|z| z >= cutoff && z <= bound * (1.0 + 1e-12)));
            prop_assert!(l.active_traces() <= l.weights());
            if trace == TraceKind::Replacing {
                // Each step raises at most `tilings` traces to 1, and a trace outlives k decays only while
                // (γλ)^k ≥ cutoff.
                let lives = if decay > 0.0 { (cutoff.ln() / decay.ln()).floor() } else { 0.0 };
                prop_assert!(l.active_traces() as f64 <= 4.0 * (1.0 + lives));
            }
        }
        prop_assert_eq!(l.weights(), weights);
        prop_assert!(l.weight_values().iter().all(|w| w.is_finite()));
        // The trace list may grow its capacity; the weight table never changes size.
        prop_assert!(l.memory_bytes() >= bytes_before);
        prop_assert_eq!(l.weight_values().len(), 64 * ACTIONS);
    }
}
