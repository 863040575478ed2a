//! Both learners on a deterministic chain with a known optimal policy; Q-learning's values against Q*.

use crate::common::Chain;
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use rl_baselines::{
    Dimension, LearningRate, NextStep, QLearning, QLearningConfig, SarsaLambda, SarsaLambdaConfig,
    Successor, TilingConfig, TraceKind,
};

/// Q-learning from uniformly random start states with ε-greedy behaviour; returns the learner.
fn train_q(rate: LearningRate, episodes: usize, seed: u64) -> QLearning {
    let config = QLearningConfig {
        discount: Chain::GAMMA,
        epsilon: 0.3,
        rate,
        initial_value: 0.0,
    };
    let mut q = QLearning::new(Chain::LEN - 1, 2, config).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    for _ in 0..episodes {
        let mut s = rng.random_range(0..Chain::LEN - 1);
        for _ in 0..100 {
            let a = q.select(s, &mut rng).unwrap();
            let (r, next) = Chain::step(s, a);
            match next {
                None => {
                    q.learn(s, a, r, Successor::Terminal).unwrap();
                    break;
                }
                Some(n) => {
                    q.learn(s, a, r, Successor::Continue(n)).unwrap();
                    s = n;
                }
            }
        }
    }
    q
}

/// The largest |Q − Q*| over every cell.
fn q_error(q: &QLearning) -> f64 {
    (0..Chain::LEN - 1)
        .flat_map(|s| (0..2).map(move |a| (s, a)))
        .map(|(s, a)| (q.value(s, a).unwrap() - Chain::q_star(s, a)).abs())
        .fold(0.0, f64::max)
}

#[test]
fn q_learning_with_a_constant_rate_converges_to_q_star() {
    for seed in 0..3 {
        let q = train_q(LearningRate::Constant(0.5), 2000, seed);
        let err = q_error(&q);
        assert!(err < 1e-9, "seed {seed}: max |Q - Q*| = {err}");
        assert!((0..Chain::LEN - 1).all(|s| q.greedy(s).unwrap() == 1));
    }
}

/// 1/(1 + n) averages every target a cell has seen, the early ones bootstrapped from unlearned values too, so
/// it approaches Q* slowly: here the error roughly halves for each fourfold budget.
#[test]
fn q_learning_with_visit_counts_approaches_q_star() {
    for seed in 0..3 {
        let early = q_error(&train_q(LearningRate::Visits, 1000, seed));
        let q = train_q(LearningRate::Visits, 20_000, seed);
        let err = q_error(&q);
        assert!(
            err < 0.3 && err < early / 1.5,
            "seed {seed}: max |Q - Q*| = {early} then {err}"
        );
        assert!((0..Chain::LEN - 1).all(|s| q.greedy(s).unwrap() == 1));
    }
}

/// SARSA(λ) on the chain with the state as a one-dimensional input, one tile per state per tiling.
fn train_sarsa(
    tilings: usize,
    trace: TraceKind,
    epsilon: f64,
    episodes: usize,
    seed: u64,
) -> SarsaLambda {
    let config = SarsaLambdaConfig {
        tiling: TilingConfig {
            dimensions: vec![Dimension {
                low: 0.0,
                high: (Chain::LEN - 1) as f64,
                tiles: Chain::LEN - 1,
            }],
            tilings,
            slots: 4096,
        },
        alpha: 0.5,
        lambda: 0.8,
        discount: Chain::GAMMA,
        epsilon,
        trace,
        trace_cutoff: 1e-6,
        initial_value: 0.0,
    };
    let mut learner = SarsaLambda::new(2, config).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    // The tile of state s is [s, s + 1); its centre is the input.
    let input = |s: usize| [s as f64 + 0.5];
    for _ in 0..episodes {
        let mut s = rng.random_range(0..Chain::LEN - 1);
        let mut a = learner.select(&input(s), &mut rng).unwrap();
        for _ in 0..100 {
            let (r, next) = Chain::step(s, a);
            match next {
                None => {
                    learner.learn(&input(s), a, r, Successor::Terminal).unwrap();
                    break;
                }
                Some(n) => {
                    let b = learner.select(&input(n), &mut rng).unwrap();
                    let step = NextStep {
                        input: &input(n),
                        action: b,
                    };
                    learner
                        .learn(&input(s), a, r, Successor::Continue(step))
                        .unwrap();
                    (s, a) = (n, b);
                }
            }
        }
        learner.reset_traces();
    }
    learner
}

#[test]
fn sarsa_lambda_finds_the_optimal_policy() {
    for trace in [TraceKind::Replacing, TraceKind::Accumulating] {
        for tilings in [1, 4] {
            for seed in 0..3 {
                let learner = train_sarsa(tilings, trace, 0.1, 500, seed);
                for s in 0..Chain::LEN - 1 {
                    let a = learner.greedy(&[s as f64 + 0.5]).unwrap();
                    assert_eq!(a, 1, "{trace:?}, {tilings} tilings, seed {seed}: state {s}");
                }
            }
        }
    }
}

#[test]
fn greedy_tabular_sarsa_values_converge_to_v_star() {
    // One tiling of one tile per state is a table; with ε = 0 SARSA evaluates the greedy policy,
    // which becomes the optimal one, so Q(s, right) tends to V*(s).
    let learner = train_sarsa(1, TraceKind::Replacing, 0.0, 3000, 11);
    for s in 0..Chain::LEN - 1 {
        let q = learner.value(&[s as f64 + 0.5], 1).unwrap();
        assert!(
            (q - Chain::v_star(s)).abs() < 1e-6,
            "state {s}: {q} vs {}",
            Chain::v_star(s)
        );
    }
}
