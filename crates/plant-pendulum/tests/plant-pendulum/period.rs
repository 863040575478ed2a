//! Oscillation periods: the small-oscillation closed form and the large-amplitude elliptic integral.

use std::f64::consts::PI;

use control_traits::Plant;
use plant_pendulum::{Pendulum, PendulumParams, PendulumState, SampledPendulum};

/// The period of a free oscillation from rest at `amplitude` about the hanging position, from the first and the third
/// upward crossing of the hanging position (linear interpolation between 1 ms samples).
fn measured_period(params: PendulumParams, amplitude: f64) -> f64 {
    let plant = SampledPendulum::new(params, 1e-3, 1).unwrap();
    let mut s = PendulumState::new(PI - amplitude, 0.0);
    let mut crossings = Vec::new();
    let mut t = 0.0;
    while crossings.len() < 3 {
        let before = s.theta - PI;
        plant.step(&mut s, 0.0).unwrap();
        let after = s.theta - PI;
        if before < 0.0 && after >= 0.0 {
            crossings.push(t + 1e-3 * before / (before - after));
        }
        if before > 0.0 && after <= 0.0 {
            crossings.push(t + 1e-3 * before / (before - after));
        }
        t += 1e-3;
    }
    crossings[2] - crossings[0]
}

/// The complete elliptic integral of the first kind `K(k)`, by the arithmetic–geometric mean.
fn elliptic_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (1.0 - k * k).sqrt());
    while (a - b).abs() > 1e-15 {
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
    }
    PI / (2.0 * a)
}

#[test]
fn small_oscillations_have_the_closed_form_period() {
    let rod = Pendulum::new(PendulumParams::gymnasium()).unwrap();
    let expected = 2.0 * PI * ((1.0 / 3.0) / (1.0 * 10.0 * 0.5f64)).sqrt();
    assert!((rod.small_oscillation_period() - expected).abs() < 1e-15);
    let point = PendulumParams::point_mass(2.0, 0.8, 9.81, 1.0);
    let point_expected = 2.0 * PI * (0.8f64 / 9.81).sqrt();
    assert!(
        (Pendulum::new(point).unwrap().small_oscillation_period() - point_expected).abs() < 1e-15
    );
    for (params, period) in [
        (PendulumParams::gymnasium(), expected),
        (point, point_expected),
    ] {
        let measured = measured_period(params, 1e-4);
        assert!(
            (measured / period - 1.0).abs() < 1e-6,
            "{measured} s vs {period} s"
        );
    }
}

#[test]
fn large_oscillations_have_the_elliptic_period() {
    let params = PendulumParams::gymnasium();
    let small = Pendulum::new(params).unwrap().small_oscillation_period();
    for amplitude in [0.5, 1.5, 2.5, 3.0] {
        let expected = small * 2.0 / PI * elliptic_k((0.5f64 * amplitude).sin());
        let measured = measured_period(params, amplitude);
        assert!(
            (measured / expected - 1.0).abs() < 1e-6,
            "amplitude {amplitude}: {measured} s vs {expected} s"
        );
    }
}
