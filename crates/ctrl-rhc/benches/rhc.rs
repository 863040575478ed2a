//! The cost of one plan: a 17-action search on a nonlinear pendulum, branch and bound against exhaustive.

use std::convert::Infallible;
use std::hint::black_box;

use control_traits::Plant;
use criterion::{Criterion, criterion_group, criterion_main};
use ctrl_rhc::{Horizon, RecedingHorizon, Search};

/// A damped pendulum, one Euler step of 10 ms per period.
struct Pendulum;

impl Plant for Pendulum {
    type State = (f64, f64);
    type Input = f64;
    type Error = Infallible;
    fn step(&self, s: &mut (f64, f64), u: f64) -> Result<(), Infallible> {
        let alpha = u - 9.81 * s.0.cos() - 0.5 * s.1;
        s.0 += 0.01 * s.1;
        s.1 += 0.01 * alpha;
        Ok(())
    }
}

fn plan(c: &mut Criterion) {
    let actions: Vec<f64> = (0..17).map(|i| -48.0 + 6.0 * i as f64).collect();
    let horizon = Horizon { stages: 3, hold: 2 };
    for (name, search) in [
        ("branch_and_bound", Search::BranchAndBound),
        ("exhaustive", Search::Exhaustive),
    ] {
        let rhc = RecedingHorizon::new(Pendulum, actions.clone(), horizon)
            .unwrap()
            .with_search(search);
        c.bench_function(&format!("plan_17x3x2_{name}"), |b| {
            b.iter(|| {
                rhc.plan(black_box(&(0.2, 0.5)), |_, s| (s.0 - 0.4).powi(2))
                    .unwrap()
            })
        });
    }
}

criterion_group! {
    name = benches;
    // No plots: criterion's plotting needs system fonts, which a fresh machine lacks.
    config = Criterion::default().without_plots();
    targets = plan
}
criterion_main!(benches);
