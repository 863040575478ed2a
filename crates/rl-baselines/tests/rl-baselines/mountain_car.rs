//! SARSA(λ) with tile coding on mountain car (Sutton & Barto 2018, example 10.1 and figure 12.10's set-up):
//! 8 tilings of 8 × 8 tiles, replacing traces, λ = 0.9, γ = 1, ε = 0 (the zero initial values are optimistic
//! against the −1 reward per step, which drives exploration).
//!
//! The stated performance: after 100 episodes, the last 10 episodes average fewer than 200 steps, for each of
//! five seeds (the optimal policy needs about 100–120 steps from the start distribution; the first episode
//! takes thousands).

use crate::common::MountainCar;
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use rl_baselines::{
    Dimension, NextStep, SarsaLambda, SarsaLambdaConfig, Successor, TilingConfig, TraceKind,
};

const EPISODES: usize = 100;
const STEP_LIMIT: usize = 10_000;

fn config(trace: TraceKind, alpha: f64) -> SarsaLambdaConfig {
    SarsaLambdaConfig {
        tiling: TilingConfig {
            dimensions: vec![
                Dimension {
                    low: -1.2,
                    high: 0.5,
                    tiles: 8,
                },
                Dimension {
                    low: -0.07,
                    high: 0.07,
                    tiles: 8,
                },
            ],
            tilings: 8,
            slots: 4096,
        },
        alpha,
        lambda: 0.9,
        discount: 1.0,
        epsilon: 0.0,
        trace,
        trace_cutoff: 1e-4,
        initial_value: 0.0,
    }
}

/// One episode from the standard start distribution; returns its length in steps.
fn episode(learner: &mut SarsaLambda, rng: &mut Xoshiro256PlusPlus) -> usize {
    let mut car = MountainCar {
        x: rng.random_range(-0.6..-0.4),
        v: 0.0,
    };
    let mut a = learner.select(&car.input(), rng).unwrap();
    for step in 1..=STEP_LIMIT {
        let here = car.input();
        if car.step(a) {
            learner.learn(&here, a, -1.0, Successor::Terminal).unwrap();
            return step;
        }
        let b = learner.select(&car.input(), rng).unwrap();
        let next = NextStep {
            input: &car.input(),
            action: b,
        };
        learner
            .learn(&here, a, -1.0, Successor::Continue(next))
            .unwrap();
        a = b;
    }
    learner.reset_traces();
    STEP_LIMIT
}

/// The mean length of the last ten of `EPISODES` episodes.
fn late_mean(trace: TraceKind, alpha: f64, seed: u64) -> f64 {
    let mut learner = SarsaLambda::new(3, config(trace, alpha)).unwrap();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let lengths: Vec<usize> = (0..EPISODES)
        .map(|_| episode(&mut learner, &mut rng))
        .collect();
    assert!(learner.weight_values().iter().all(|w| w.is_finite()));
    lengths[EPISODES - 10..].iter().sum::<usize>() as f64 / 10.0
}

#[test]
fn replacing_traces_reach_the_goal_in_under_200_steps() {
    for seed in 0..5 {
        let mean = late_mean(TraceKind::Replacing, 0.5, seed);
        eprintln!("replacing seed {seed}: {mean}");
        assert!(
            mean < 200.0,
            "seed {seed}: episodes 91-100 took {mean} steps on average"
        );
    }
}

#[test]
fn accumulating_traces_reach_the_goal_in_under_200_steps() {
    for seed in 0..5 {
        let mean = late_mean(TraceKind::Accumulating, 0.3, seed);
        eprintln!("accumulating seed {seed}: {mean}");
        assert!(
            mean < 200.0,
            "seed {seed}: episodes 91-100 took {mean} steps on average"
        );
    }
}
