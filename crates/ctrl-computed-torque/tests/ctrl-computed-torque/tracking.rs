//! Tracking a moving reference on both joints at once: the error settles to a small residue from the hold, and
//! shrinks as the gains rise.

use control_traits::{Controller, Plant};
use ctrl_computed_torque::{ComputedTorque, Gains, JointReference, Tracking};
use plant_twolink::{SampledTwoLink, TwoLinkParams, TwoLinkState};

/// Both joints sweep sinusoids of different frequencies, so that the coupling terms change all the time.
fn reference(t: f64) -> JointReference {
    let (a, w) = ([0.8, 1.0], [2.0, 3.0]);
    JointReference {
        q: [0.3 + a[0] * (w[0] * t).sin(), 0.5 + a[1] * (w[1] * t).sin()],
        qd: [
            a[0] * w[0] * (w[0] * t).cos(),
            a[1] * w[1] * (w[1] * t).cos(),
        ],
        qdd: [
            -a[0] * w[0] * w[0] * (w[0] * t).sin(),
            -a[1] * w[1] * w[1] * (w[1] * t).sin(),
        ],
    }
}

/// The largest tracking error over the first second, and over the last two of 6 s.
fn errors(omega: f64) -> (f64, f64) {
    let plant = SampledTwoLink::standard(TwoLinkParams::standard()).unwrap();
    let mut ctc = ComputedTorque::new(
        *plant.arm(),
        Gains::critically_damped([omega, omega]).unwrap(),
    );
    // Starting off the reference, at rest (the first periods saturate at the higher gains).
    let mut s = TwoLinkState::at_rest([0.0, 0.0]);
    let (mut early, mut late) = (0.0f64, 0.0f64);
    for k in 0..600 {
        let t = f64::from(k) * plant.period();
        let r = reference(t);
        let e = (r.q[0] - s.q[0]).abs().max((r.q[1] - s.q[1]).abs());
        if t < 1.0 {
            early = early.max(e);
        }
        if t >= 4.0 {
            late = late.max(e);
        }
        let tau = ctc
            .act(&Tracking {
                state: s,
                reference: r,
            })
            .unwrap();
        plant.step(&mut s, tau).unwrap();
    }
    (early, late)
}

#[test]
fn tracking_error_settles_and_shrinks_with_the_gains() {
    let results: Vec<(f64, f64)> = [5.0, 10.0, 20.0].into_iter().map(errors).collect();
    for (early, late) in &results {
        assert!(
            late < &(0.05 * early),
            "the error settles: {early} rad early, {late} rad late"
        );
    }
    for pair in results.windows(2) {
        assert!(
            pair[1].1 < 0.6 * pair[0].1,
            "higher gains track closer: {results:?}"
        );
    }
    assert!(
        results[2].1 < 5e-3,
        "at ω = 20 rad/s the residue is {} rad",
        results[2].1
    );
}
