//! The model's closed forms: the small-oscillation period with the cart free, the upright linearisation, the
//! inverse for a cart acceleration, the equations of motion themselves.

use std::f64::consts::PI;

use control_traits::Plant;
use plant_cartpole::{CartPole, CartPoleParams, CartPoleState, SampledCartPole};

#[test]
fn the_accelerations_satisfy_both_equations_of_motion() {
    let p = CartPoleParams::gymnasium();
    let cp = CartPole::new(p).unwrap();
    let (m, l, j, mt) = (
        p.pole_mass,
        p.com_distance,
        p.pivot_inertia(),
        p.total_mass(),
    );
    for (theta, omega, force) in [
        (0.3, -1.0, 4.0),
        (2.9, 5.0, -10.0),
        (-1.4, 0.0, 0.0),
        (PI / 2.0, 2.0, 1.0),
    ] {
        let (xacc, thacc) = cp.accelerations(theta, omega, force);
        let (s, c) = (f64::sin(theta), f64::cos(theta));
        let cart = mt * xacc + m * l * c * thacc - m * l * s * omega * omega - force;
        let pole = m * l * c * xacc + j * thacc - m * l * p.gravity * s;
        assert!(
            cart.abs() < 1e-12 && pole.abs() < 1e-12,
            "residuals {cart}, {pole}"
        );
    }
}

#[test]
fn force_for_gives_the_requested_cart_acceleration() {
    let cp = CartPole::new(CartPoleParams::gymnasium()).unwrap();
    for (theta, omega, want) in [(0.3, -1.0, 2.0), (2.9, 5.0, -7.0), (PI, 0.0, 1.0)] {
        let s = CartPoleState::new(0.0, 0.0, theta, omega);
        let (xacc, _) = cp.accelerations(theta, omega, cp.force_for(&s, want));
        assert!((xacc - want).abs() < 1e-12, "{xacc} vs {want}");
    }
}

#[test]
fn small_oscillations_have_the_closed_form_period() {
    let p = CartPoleParams::gymnasium();
    let plant = SampledCartPole::new(p, 1e-3, 1).unwrap();
    let expected = {
        let ml = p.pole_mass * p.com_distance;
        2.0 * PI
            * ((p.total_mass() * p.pivot_inertia() - ml * ml) / (p.total_mass() * ml * p.gravity))
                .sqrt()
    };
    assert!((plant.cartpole().small_oscillation_period() - expected).abs() < 1e-15);
    // With the cart free and no momentum, the pole swings at the closed-form period.
    let mut s = CartPoleState::new(0.0, 0.0, PI - 1e-4, 0.0);
    let mut crossings = Vec::new();
    let mut t = 0.0;
    while crossings.len() < 3 {
        let before = s.theta - PI;
        plant.step(&mut s, 0.0).unwrap();
        let after = s.theta - PI;
        if before.signum() != after.signum() {
            crossings.push(t + 1e-3 * before / (before - after));
        }
        t += 1e-3;
    }
    let measured = crossings[2] - crossings[0];
    assert!(
        (measured / expected - 1.0).abs() < 1e-6,
        "{measured} s vs {expected} s"
    );
}

#[test]
fn linearization_matches_finite_differences() {
    let cp = CartPole::new(CartPoleParams {
        pole_inertia: 0.01,
        ..CartPoleParams::gymnasium()
    })
    .unwrap();
    let lin = cp.linearize_upright();
    let h = 1e-6;
    for j in 0..4 {
        let mut dz = [0.0; 4];
        dz[j] = h;
        let plus = cp.derivative(&dz, 0.0);
        let minus = cp.derivative(&dz.map(|v| -v), 0.0);
        for i in 0..4 {
            let fd = (plus[i] - minus[i]) / (2.0 * h);
            assert!(
                (fd - lin.a[i][j]).abs() < 1e-7,
                "A[{i}][{j}] = {} vs {fd}",
                lin.a[i][j]
            );
        }
    }
    let du = cp.derivative(&[0.0; 4], 1.0);
    for (i, (d, b)) in du.iter().zip(lin.b).enumerate() {
        assert!((d - b).abs() < 1e-12, "B[{i}]");
    }
    assert_eq!(
        cp.derivative(&[0.0; 4], 0.0),
        [0.0; 4],
        "upright at rest is an equilibrium"
    );
}
