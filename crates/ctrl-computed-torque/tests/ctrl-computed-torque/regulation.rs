//! A set point from rest: the error follows the chosen second-order decay, joint by joint, despite the coupling.

use control_traits::{Controller, Plant};
use ctrl_computed_torque::{ComputedTorque, GainError, Gains, JointReference, Tracking};
use plant_twolink::{SampledTwoLink, TwoLinkParams, TwoLinkState};

/// `e(t) = e₀ (1 + ω t) e^{−ω t}`: the critically damped decay from rest.
fn decay(e0: f64, omega: f64, t: f64) -> f64 {
    e0 * (1.0 + omega * t) * (-omega * t).exp()
}

#[test]
fn the_error_decays_as_the_gains_choose() {
    let plant = SampledTwoLink::standard(TwoLinkParams::standard()).unwrap();
    let limits = [40.0, 20.0];
    // Sampled at 10 ms, ω T = 0.05 and 0.1: the hold costs a few per cent of the decay's shape.
    for omega in [5.0, 10.0] {
        let mut ctc = ComputedTorque::new(
            *plant.arm(),
            Gains::critically_damped([omega, omega]).unwrap(),
        );
        let target = [0.8, -1.2];
        let reference = JointReference::at_rest(target);
        let start = [0.2, 0.3];
        let mut s = TwoLinkState::at_rest(start);
        for k in 1..=200 {
            let tau = ctc
                .act(&Tracking {
                    state: s,
                    reference,
                })
                .unwrap();
            assert!(
                tau[0].abs() < limits[0] && tau[1].abs() < limits[1],
                "saturated: {tau:?}"
            );
            plant.step(&mut s, tau).unwrap();
            let t = f64::from(k) * plant.period();
            for i in 0..2 {
                let (e, e0) = (target[i] - s.q[i], target[i] - start[i]);
                let predicted = decay(e0, omega, t);
                assert!(
                    (e - predicted).abs() < 0.05 * e0.abs() * (omega * t).min(1.0),
                    "ω = {omega}, joint {i} at {t:.2} s: error {e}, predicted {predicted}"
                );
            }
        }
    }
}

#[test]
fn without_the_model_the_same_gains_do_worse() {
    // The same K_p, K_d as a PD per joint with gravity compensation only (no M(q), no Coriolis): the coupling
    // shows as a larger error along the way.
    let plant = SampledTwoLink::standard(TwoLinkParams::standard()).unwrap();
    let gains = Gains::critically_damped([10.0, 10.0]).unwrap();
    let target = [0.8, -1.2];
    let reference = JointReference::at_rest(target);
    let run = |model_based: bool| {
        let mut ctc = ComputedTorque::new(*plant.arm(), gains);
        let mut s = TwoLinkState::at_rest([0.2, 0.3]);
        let mut worst_gap = 0.0f64;
        for k in 1..=200 {
            let o = Tracking {
                state: s,
                reference,
            };
            let tau = if model_based {
                ctc.act(&o).unwrap()
            } else {
                let a = ctc.commanded_acceleration(&o);
                let g = plant.arm().gravity(s.q);
                [a[0] + g[0], a[1] + g[1]]
            };
            plant.step(&mut s, tau).unwrap();
            let t = f64::from(k) * plant.period();
            // The designed decay of each joint's error from (0.6, −1.5) rad.
            let predicted = [decay(0.6, 10.0, t), decay(-1.5, 10.0, t)];
            for ((r, q), p) in target.iter().zip(s.q).zip(predicted) {
                worst_gap = worst_gap.max((r - q - p).abs());
            }
        }
        worst_gap
    };
    let (exact, naive) = (run(true), run(false));
    assert!(
        naive > 5.0 * exact,
        "departure from the designed decay: {exact} with the model, {naive} without"
    );
}

#[test]
fn bad_gains_are_refused() {
    assert_eq!(
        Gains::new([1.0, 0.0], [1.0, 1.0]),
        Err(GainError {
            field: "kp[1]",
            value: 0.0
        })
    );
    assert!(Gains::new([1.0, 1.0], [f64::NAN, 1.0]).is_err());
    assert!(Gains::critically_damped([-1.0, 1.0]).is_err());
    let g = Gains::critically_damped([3.0, 4.0]).unwrap();
    assert_eq!((g.kp(), g.kd()), ([9.0, 16.0], [6.0, 8.0]));
}
