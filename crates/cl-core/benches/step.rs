//! One learner step (select + learn) on the paper's problem shape (4 detectors of 22 features, the two position
//! detectors exclusive, 17 actions) with rule sets of the paper's size (≈ 7 500 rules) and ten times larger.
//!
//! Fixed seeds. The rule set is grown on random situations, then capped (`max_rules`) at its size so that it stays
//! the same during the measurement; the measured stream is a random walk in feature space, like a tracking task.
//! Configurations `recommended()`, `compact()`, `paper()` and `sample_efficient()`, need-driven generation, and a capacity (eviction at the
//! cap while generation goes on), each at about 7 500 and 75 000 rules; the bytes per rule
//! (`Learner::memory_bytes`) are printed when each learner is built and after its measurement.

use std::hint::black_box;

use cl_core::{
    Capacity, Detector, Learner, LearnerConfig, Need, NewViewRules, Problem, Situation, Victim,
};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};

fn paper_problem() -> Problem {
    let d = |n: &str, r: f64| Detector::uniform(n, 22, -r, r).unwrap();
    Problem::new(
        vec![
            d("e_theta0", 0.39),
            d("e_theta", 1.57),
            d("de_theta", 5.0),
            d("ie_theta", 0.005),
        ],
        (0..17).map(|a| format!("{} V", 6 * a - 48)).collect(),
        &[(0, 1)],
    )
    .unwrap()
}

/// A learner with about `rules` rules, under `config` (capped at that size).
fn learner(config: &LearnerConfig, rules: usize) -> Learner {
    let mut fill = LearnerConfig::recommended();
    fill.generation.min_samples = 1;
    fill.generation.rules = NewViewRules::AllActions;
    fill.generation.max_rules = Some(rules);
    let p = paper_problem();
    let mut l = Learner::new(p.clone(), fill.check().unwrap());
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let random = |rng: &mut Xoshiro256PlusPlus| {
        let f: Vec<u16> = (0..4).map(|_| rng.random_range(0..22)).collect();
        p.situation_from_features(&f).unwrap()
    };
    let mut s = random(&mut rng);
    while l.rules_total() + 17 <= rules {
        let a = l.select(&s, &mut rng).unwrap();
        let next = random(&mut rng);
        l.learn(&s, a, -rng.random::<f64>(), &next, &mut rng)
            .unwrap();
        s = next;
    }
    // Same rules, the measured configuration, capped at this size (with a capacity: evicting at it).
    let mut cfg = config.clone();
    match cfg.capacity.as_mut() {
        Some(c) => c.max_rules = l.rules_total(),
        None => cfg.generation.max_rules = Some(l.rules_total()),
    }
    let l = l.with_config(cfg.check().unwrap()).unwrap();
    eprintln!(
        "{} rules, {} bytes, {:.1} bytes per rule",
        l.rules_total(),
        l.memory_bytes(),
        l.memory_bytes() as f64 / l.rules_total() as f64
    );
    l
}

/// A random walk in feature space: each detector's feature moves by −1, 0 or +1 per step.
fn walk(p: &Problem, len: usize) -> Vec<Situation> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
    let mut f = [11i32; 4];
    (0..len)
        .map(|_| {
            for x in &mut f {
                *x = (*x + rng.random_range(-1..=1)).clamp(0, 21);
            }
            let g: Vec<u16> = f.iter().map(|&x| x as u16).collect();
            p.situation_from_features(&g).unwrap()
        })
        .collect()
}

fn step(c: &mut Criterion) {
    let mut group = c.benchmark_group("select+learn");
    for (name, config) in [
        ("recommended", LearnerConfig::recommended()),
        ("compact", LearnerConfig::compact()),
        ("paper", LearnerConfig::paper()),
        ("sample_efficient", LearnerConfig::sample_efficient()),
        ("need", {
            let mut c = LearnerConfig::recommended();
            c.generation.need = Some(Need {
                factor: 0.5,
                floor: 0.02,
            });
            c
        }),
        ("capacity", {
            // Generation goes on at the cap: every new rule evicts one (the eviction bookkeeping is measured).
            let mut c = LearnerConfig::recommended();
            c.capacity = Some(Capacity {
                max_rules: usize::MAX,
                victim: Victim::LeastSamples,
                candidates: 256,
                protect: None,
                subsume: None,
                dominated: None,
                schedule: None,
                consolidate: None,
                evict_order1: false,
                share: false,
            });
            c
        }),
    ] {
        for rules in [7_500, 75_000] {
            let mut l = learner(&config, rules);
            let sits = walk(l.problem(), 4096);
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
            let mut i = 0usize;
            group.bench_function(BenchmarkId::new(name, rules), |b| {
                b.iter(|| {
                    let (s, next) = (&sits[i % 4096], &sits[(i + 1) % 4096]);
                    let a = l.select(black_box(s), &mut rng).unwrap();
                    l.learn(s, a, -0.1, next, &mut rng).unwrap();
                    i += 1;
                })
            });
            // Elimination (paper(), compact()) shrinks the rule set during the run; the slab keeps its capacity.
            eprintln!(
                "after {name}/{rules}: {} rules, {:.1} bytes per rule",
                l.rules_total(),
                l.memory_bytes() as f64 / l.rules_total() as f64
            );
        }
    }
    group.finish();
    let l = learner(&LearnerConfig::recommended(), 7_500);
    let sits = walk(l.problem(), 4096);
    let mut i = 0usize;
    c.bench_function("greedy/recommended/7500", |b| {
        b.iter(|| {
            i += 1;
            l.greedy(black_box(&sits[i % 4096])).unwrap()
        })
    });
}

criterion_group!(benches, step);
criterion_main!(benches);
