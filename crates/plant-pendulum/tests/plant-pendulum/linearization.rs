//! The upright linearisation against finite differences of the right-hand side.

use plant_pendulum::{Pendulum, PendulumParams};

#[test]
fn linearization_matches_finite_differences() {
    let params = PendulumParams {
        damping: 0.2,
        ..PendulumParams::point_mass(1.3, 0.6, 9.81, 3.0)
    };
    let p = Pendulum::new(params).unwrap();
    let lin = p.linearize_upright();
    let h = 1e-6;
    for (j, dx) in [[h, 0.0], [0.0, h]].into_iter().enumerate() {
        let plus = p.derivative(&dx, 0.0);
        let minus = p.derivative(&[-dx[0], -dx[1]], 0.0);
        for i in 0..2 {
            let fd = (plus[i] - minus[i]) / (2.0 * h);
            assert!(
                (fd - lin.a[i][j]).abs() < 1e-8,
                "A[{i}][{j}] = {} vs {fd}",
                lin.a[i][j]
            );
        }
    }
    let du = p.derivative(&[0.0, 0.0], 1.0);
    assert!((du[1] - lin.b[1]).abs() < 1e-12 && lin.b[0] == 0.0);
    assert_eq!(
        p.derivative(&[0.0, 0.0], 0.0),
        [0.0, 0.0],
        "upright at rest is an equilibrium"
    );
}
