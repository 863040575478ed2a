//! Cost of one training iteration (select, one plant control period, learn) on the paper's task, and of the plant
//! period alone under the same voltages, for `recommended()`, `paper()` and `sample_efficient()`.
//!
//! Each learner first trains for 10 000 iterations (seed 2005), so the rule set is past its first growth;
//! the timed iterations continue that run.
//! The plant bench replays 512 voltages that the run chose after its warm-up, from the state it was in,
//! so both benches integrate the same kind of motion; their ratio is the "iteration ≤ 6 × plant period".
//! `cl-bench bench` takes both in alternating batches of one run, which is the figure to quote on a
//! shared machine; these benches are the criterion view of the same work.

use std::hint::black_box;

use arm_task::config::TaskConfig;
use arm_task::rng::run_seeds;
use arm_task::task::Task;
use arm_task::training::TrainingRun;
use cl_core::LearnerConfig;
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};

/// Warm-up iterations before timing.
const WARM_UP: u64 = 10_000;

fn iteration(c: &mut Criterion) {
    let task = Task::new(TaskConfig::paper()).expect("the paper's task is valid");
    let mut group = c.benchmark_group("training");
    for (name, config) in [
        ("recommended", LearnerConfig::recommended()),
        ("paper", LearnerConfig::paper()),
        ("sample_efficient", LearnerConfig::sample_efficient()),
    ] {
        let mut run = TrainingRun::new(&task, &config, run_seeds(2005, 0)).expect("valid learner");
        for _ in 0..WARM_UP {
            run.iterate().expect("the paper's task does not diverge");
        }
        let start = run.state();
        let volts: Vec<f64> = (0..512)
            .map(|_| task.voltages()[run.iterate().expect("no divergence").action])
            .collect();
        group.bench_function(BenchmarkId::new("iteration", name), |b| {
            b.iter(|| run.iterate().expect("no divergence"))
        });
        let mut k = 0usize;
        let mut state = start;
        group.bench_function(BenchmarkId::new("plant_period", name), |b| {
            b.iter(|| {
                if k.is_multiple_of(volts.len()) {
                    state = start;
                }
                task.advance(black_box(&mut state), black_box(volts[k % volts.len()]))
                    .expect("no divergence");
                k += 1;
            })
        });
    }
    group.finish();
}

criterion_group!(benches, iteration);
criterion_main!(benches);
