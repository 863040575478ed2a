//! The RK4 sampling converges at fourth order, towards the same trajectory whatever the step.

use control_traits::Plant;
use plant_pendulum::{PendulumParams, PendulumState, SampledPendulum};

/// The state after 2 s of a torque sequence that swings the rod hard, with `substeps` RK4 steps per 50 ms period.
fn run(substeps: u32) -> PendulumState {
    let params = PendulumParams {
        damping: 0.1,
        ..PendulumParams::gymnasium()
    };
    let plant = SampledPendulum::new(params, 0.05, substeps).unwrap();
    let mut s = PendulumState::new(2.0, 3.0);
    for k in 0..40 {
        let u = if (k / 5) % 2 == 0 { 2.0 } else { -1.5 };
        plant.step(&mut s, u).unwrap();
    }
    s
}

fn error(s: PendulumState, reference: PendulumState) -> f64 {
    (s.theta - reference.theta)
        .abs()
        .max((s.omega - reference.omega).abs())
}

#[test]
fn rk4_converges_at_fourth_order() {
    let reference = run(512);
    let (e1, e2, e4) = (
        error(run(2), reference),
        error(run(4), reference),
        error(run(8), reference),
    );
    for ratio in [e1 / e2, e2 / e4] {
        assert!(
            (ratio / 16.0 - 1.0).abs() < 0.25,
            "error ratio {ratio}, expected 16 ({e1}, {e2}, {e4})"
        );
    }
    let standard = error(run(SampledPendulum::SUBSTEPS), reference);
    assert!(standard < 1e-6, "the standard sampling's error {standard}");
}
