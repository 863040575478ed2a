//! Cost of the comparison's non-learning baselines on one reference (the first tuning reference, about 70 s, 1 400 periods):
//! the receding-horizon controller of each preview at its recommended horizon, and one evaluation of the PID's objective
//! (the tuned PID on the four tuning references), the unit of the gain search.
//!
//! The cost target of the receding-horizon bound is ≤ 5 s per reference on the 2-core machine at rest (`docs/performance.md`).

use std::hint::black_box;
use std::time::Duration;

use arm_task::config::TaskConfig;
use arm_task::pid_baseline;
use arm_task::reference::SetName;
use arm_task::rhc_baseline::{Preview, RhcConfig, evaluate_on};
use arm_task::task::Task;
use arm_task::tuned_pid::{PidSetup, set_mse};
use criterion::{Criterion, criterion_group, criterion_main};
use ctrl_pid::AntiWindup;

fn rhc(c: &mut Criterion) {
    let task = Task::new(TaskConfig::paper()).expect("the paper's task is valid");
    let reference = &task.set(SetName::Tuning)[0];
    let mut group = c.benchmark_group("rhc_one_reference");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(5));
    for (name, preview) in [
        ("held", Preview::Held),
        ("extrapolated", Preview::Extrapolated),
        ("exact", Preview::Exact),
    ] {
        let config = RhcConfig::recommended(preview);
        group.bench_function(name, |b| {
            b.iter(|| {
                evaluate_on(&task, &config, black_box(reference)).expect("the arm is controlled")
            })
        });
    }
    group.finish();
}

fn pid_objective(c: &mut Criterion) {
    let task = Task::new(TaskConfig::paper()).expect("the paper's task is valid");
    let zn = pid_baseline::tune(&task, &Default::default())
        .expect("ZN tunes")
        .gains;
    let setup = PidSetup::new(zn, AntiWindup::ConditionalIntegration);
    c.bench_function("pid_objective_tuning_set", |b| {
        b.iter(|| set_mse(&task, black_box(&setup), SetName::Tuning).expect("the PID runs"))
    });
}

criterion_group! {
    name = benches;
    // No plots: criterion's plotting needs system fonts, which a fresh machine lacks.
    config = Criterion::default().without_plots();
    targets = rhc, pid_objective
}
criterion_main!(benches);
