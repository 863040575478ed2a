//! Cost of one control period of the paper's arm: 50 RK4 steps of 1 ms under a held voltage.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use plant_dcmotor::{Arm, ArmParams, ArmState, CONTROL_PERIOD, DT, Integrator, Rk4};

fn period(c: &mut Criterion) {
    let arm = Arm::new(ArmParams::paper()).expect("paper parameters are valid");
    let mut group = c.benchmark_group("period");
    // A moving arm: the state is fed back, the voltage sweeps the actuator range deterministically.
    group.bench_function("advance_50_rk4_steps_moving", |b| {
        let mut state = ArmState::at_rest(0.0);
        let mut k = 0u32;
        b.iter(|| {
            k = k.wrapping_add(1);
            let volt = 40.0 * (f64::from(k % 64) / 32.0 - 1.0) - 20.0 * state.theta;
            arm.advance(black_box(&mut state), black_box(volt), CONTROL_PERIOD, DT)
                .expect("finite");
            if !state.theta.is_finite() || state.theta.abs() > 100.0 {
                state = ArmState::at_rest(0.0);
            }
        });
    });
    // The same motion through the general step (RK4 applied to `derivative` stage by stage), for the kernel's gain.
    group.bench_function("advance_50_general_rk4_steps_moving", |b| {
        let mut state = ArmState::at_rest(0.0);
        let mut k = 0u32;
        b.iter(|| {
            k = k.wrapping_add(1);
            let volt = 40.0 * (f64::from(k % 64) / 32.0 - 1.0) - 20.0 * state.theta;
            arm.advance_with(
                &GeneralRk4,
                black_box(&mut state),
                black_box(volt),
                0.0,
                CONTROL_PERIOD,
                DT,
            )
            .expect("finite");
            if !state.theta.is_finite() || state.theta.abs() > 100.0 {
                state = ArmState::at_rest(0.0);
            }
        });
    });
    // A held arm: every step takes the stiction shortcut.
    group.bench_function("advance_50_rk4_steps_stuck", |b| {
        let hold = arm.holding_voltage(0.3);
        let mut state = ArmState::at_rest(0.3);
        b.iter(|| {
            arm.advance(black_box(&mut state), black_box(hold), CONTROL_PERIOD, DT)
                .expect("finite")
        });
    });
    // Reference for the machine's speed: 50 RK4 steps of a linear 2-state system (no trigonometry, no friction).
    group.bench_function("reference_linear_50_rk4_steps", |b| {
        let mut x = [0.1f64, 0.2];
        b.iter(|| {
            for _ in 0..50 {
                x = Rk4.step(|s| [s[1], 5.0 - 12.0 * s[1] - 0.3 * s[0]], black_box(x), DT);
            }
            x
        });
    });
    group.finish();
}

/// [`Rk4`] without its `CLASSICAL_RK4` mark: the arm steps it through the general path.
struct GeneralRk4;

impl Integrator for GeneralRk4 {
    fn order(&self) -> u32 {
        4
    }

    fn step<const N: usize, F>(&self, f: F, x: [f64; N], dt: f64) -> [f64; N]
    where
        F: Fn(&[f64; N]) -> [f64; N],
    {
        Rk4.step(f, x, dt)
    }
}

criterion_group!(benches, period);
criterion_main!(benches);
