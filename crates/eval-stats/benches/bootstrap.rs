//! The cost of the statistics on a matrix of the size of an evaluation: 10 runs × 8 references.

use criterion::{Criterion, criterion_group, criterion_main};
use eval_stats::{Bootstrap, Scores, log_grid};

fn matrix() -> Scores {
    let rows: Vec<Vec<f64>> = (0..10)
        .map(|run| {
            (0..8)
                .map(|reference| 0.5 + ((run * 8 + reference) * 37 % 97) as f64 / 50.0)
                .collect()
        })
        .collect();
    Scores::from_runs(&rows).expect("a valid matrix")
}

fn bench(c: &mut Criterion) {
    let scores = matrix();
    let bootstrap = Bootstrap::new(1);
    let taus = log_grid(0.25, 4.0, 33).expect("a valid grid");
    c.bench_function("summary, 2000 resamples, 10x8", |b| {
        b.iter(|| bootstrap.summary(&scores))
    });
    c.bench_function("profile, 33 thresholds, 2000 resamples, 10x8", |b| {
        b.iter(|| bootstrap.profile(&scores, &taus))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
