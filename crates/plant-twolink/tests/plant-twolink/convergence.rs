//! The RK4 sampling converges at fourth order.

use control_traits::Plant;
use plant_twolink::{SampledTwoLink, TwoLinkParams, TwoLinkState};

/// The states at the end of each of 50 periods of 20 ms under a switching torque, with `substeps` RK4 steps each.
fn run(substeps: u32) -> Vec<TwoLinkState> {
    let plant = SampledTwoLink::new(TwoLinkParams::standard(), 0.02, substeps).unwrap();
    let mut s = TwoLinkState::new([0.2, 1.0], [1.0, -1.0]);
    (0..50)
        .map(|k| {
            let tau = if (k / 10) % 2 == 0 {
                [6.0, -2.0]
            } else {
                [-4.0, 1.5]
            };
            plant.step(&mut s, tau).unwrap();
            s
        })
        .collect()
}

/// The largest deviation of any component at any period from the reference trajectory.
fn error(run: &[TwoLinkState], reference: &[TwoLinkState]) -> f64 {
    run.iter()
        .zip(reference)
        .flat_map(|(a, b)| {
            a.to_array()
                .into_iter()
                .zip(b.to_array())
                .map(|(x, y)| (x - y).abs())
        })
        .fold(0.0, f64::max)
}

#[test]
fn rk4_converges_at_fourth_order() {
    let reference = run(1024);
    let errors: Vec<f64> = [4, 8, 16]
        .into_iter()
        .map(|n| error(&run(n), &reference))
        .collect();
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!(
            (ratio / 16.0 - 1.0).abs() < 0.25,
            "error ratio {ratio}, expected 16 ({errors:?})"
        );
    }
}
