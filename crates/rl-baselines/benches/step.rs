//! One learner step (select + learn) of each baseline, on the shape of the arm task, to set beside the CL
//! learner's step (`cargo bench -p cl-core`).
//!
//! - Q-learning over 44 × 22 × 22 states and 17 actions (the 362 032 cells of the complete situation–action
//!   space), a random walk in feature space, constant rate.
//! - SARSA(λ) over three inputs, 8 tilings of 10 tiles per dimension hashed into 4 096 slots, 17 actions,
//!   λ = 0.9, γ = 0.95, replacing and accumulating traces; the input is a random walk, so at most
//!   8 · ln(10⁻⁴) / ln(γλ) ≈ 470 traces are live at a time (the number is printed).
//!
//! Fixed seeds; the learners are warmed up for 10 000 steps before the measurement.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use rl_baselines::{
    Dimension, LearningRate, NextStep, QLearning, QLearningConfig, SarsaLambda, SarsaLambdaConfig,
    StateSpace, Successor, TilingConfig, TraceKind,
};

const ACTIONS: usize = 17;

/// One feature moved by −1, 0 or +1, kept inside its size.
fn walk(rng: &mut Xoshiro256PlusPlus, features: &mut [usize], sizes: &[usize]) {
    let i = rng.random_range(0..features.len());
    let step = rng.random_range(0..3usize);
    features[i] = (features[i] + step).saturating_sub(1).min(sizes[i] - 1);
}

fn q_learning(c: &mut Criterion) {
    let space = StateSpace::new(vec![44, 22, 22]).unwrap();
    let config = QLearningConfig {
        discount: 0.95,
        epsilon: 0.1,
        rate: LearningRate::Constant(0.1),
        initial_value: 0.0,
    };
    let mut q = QLearning::new(space.states(), ACTIONS, config).unwrap();
    println!(
        "q-learning: {} cells, {} bytes",
        q.cells(),
        q.memory_bytes()
    );
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let mut f = vec![22, 11, 11];
    let mut step = |q: &mut QLearning, rng: &mut Xoshiro256PlusPlus| {
        let s = space.index(&f).unwrap();
        let a = q.select(s, rng).unwrap();
        walk(rng, &mut f, space.sizes());
        let next = space.index(&f).unwrap();
        q.learn(s, a, -rng.random::<f64>(), Successor::Continue(next))
            .unwrap()
    };
    for _ in 0..10_000 {
        step(&mut q, &mut rng);
    }
    c.bench_function("q_learning/step", |b| {
        b.iter(|| black_box(step(&mut q, &mut rng)))
    });
}

fn sarsa_config(trace: TraceKind) -> SarsaLambdaConfig {
    let d = |r: f64| Dimension {
        low: -r,
        high: r,
        tiles: 10,
    };
    SarsaLambdaConfig {
        tiling: TilingConfig {
            dimensions: vec![d(1.57), d(5.0), d(0.5)],
            tilings: 8,
            slots: 4096,
        },
        alpha: 0.1,
        lambda: 0.9,
        discount: 0.95,
        epsilon: 0.1,
        trace,
        trace_cutoff: 1e-4,
        initial_value: 0.0,
    }
}

fn sarsa_lambda(c: &mut Criterion) {
    let mut group = c.benchmark_group("sarsa_lambda/step");
    for trace in [TraceKind::Replacing, TraceKind::Accumulating] {
        let mut learner = SarsaLambda::new(ACTIONS, sarsa_config(trace)).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
        let mut x = [0.0, 0.0, 0.0];
        let mut a = learner.select(&x, &mut rng).unwrap();
        let mut step = |l: &mut SarsaLambda, rng: &mut Xoshiro256PlusPlus| {
            let mut next = x;
            for (v, r) in next.iter_mut().zip([1.57, 5.0, 0.5]) {
                *v = (*v + rng.random_range(-0.02..0.02) * r).clamp(-r, r);
            }
            let b = l.select(&next, rng).unwrap();
            let to = NextStep {
                input: &next,
                action: b,
            };
            let delta = l
                .learn(&x, a, -rng.random::<f64>(), Successor::Continue(to))
                .unwrap();
            (x, a) = (next, b);
            delta
        };
        for _ in 0..10_000 {
            step(&mut learner, &mut rng);
        }
        println!(
            "sarsa_lambda {trace:?}: {} weights, {} bytes, {} live traces",
            learner.weights(),
            learner.memory_bytes(),
            learner.active_traces()
        );
        group.bench_function(BenchmarkId::from_parameter(format!("{trace:?}")), |b| {
            b.iter(|| black_box(step(&mut learner, &mut rng)))
        });
    }
    group.finish();
}

criterion_group!(benches, q_learning, sarsa_lambda);
criterion_main!(benches);
