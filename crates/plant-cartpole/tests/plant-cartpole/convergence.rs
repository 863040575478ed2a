//! The RK4 sampling converges at fourth order.

use control_traits::Plant;
use plant_cartpole::{CartPoleParams, CartPoleState, SampledCartPole};

fn run(substeps: u32) -> CartPoleState {
    let plant = SampledCartPole::new(CartPoleParams::gymnasium(), 0.02, substeps).unwrap();
    let mut s = CartPoleState::new(0.0, 0.0, 2.5, 3.0);
    for k in 0..100 {
        plant
            .step(&mut s, if (k / 10) % 2 == 0 { 10.0 } else { -6.0 })
            .unwrap();
    }
    s
}

fn error(a: CartPoleState, b: CartPoleState) -> f64 {
    a.to_array()
        .iter()
        .zip(b.to_array())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn rk4_converges_at_fourth_order() {
    let reference = run(256);
    let (e1, e2, e4) = (
        error(run(1), reference),
        error(run(2), reference),
        error(run(4), reference),
    );
    for ratio in [e1 / e2, e2 / e4] {
        assert!(
            (ratio / 16.0 - 1.0).abs() < 0.25,
            "error ratio {ratio}, expected 16 ({e1}, {e2}, {e4})"
        );
    }
    assert!(e4 < 1e-6, "the standard sampling's error {e4}");
}
