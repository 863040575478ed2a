//! The mass matrix is symmetric positive definite everywhere, with the closed-form determinant, and `Ṁ − 2C` is
//! skew-symmetric (the passivity property a computed-torque or adaptive controller relies on).

use plant_twolink::{Link, TwoLink, TwoLinkParams};

fn param_sets() -> Vec<TwoLinkParams> {
    let point = |mass: f64, length: f64| Link {
        mass,
        length,
        com_distance: length,
        inertia: 0.0,
        friction: 0.0,
        torque_limit: 10.0,
    };
    vec![
        TwoLinkParams::standard(),
        TwoLinkParams {
            links: [point(1.0, 1.0), point(1.0, 1.0)],
            gravity: 9.81,
        },
        TwoLinkParams {
            links: [Link::uniform_rod(5.0, 0.3, 10.0), point(0.2, 0.9)],
            gravity: 0.0,
        },
    ]
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    for params in param_sets() {
        let arm = TwoLink::new(params).unwrap();
        let [a, b] = params.links;
        let own1 =
            a.mass * a.com_distance * a.com_distance + a.inertia + b.mass * a.length * a.length;
        let own2 = b.mass * b.com_distance * b.com_distance + b.inertia;
        let c = b.mass * a.length * b.com_distance;
        for k in 0..64 {
            let q2 = -std::f64::consts::PI + f64::from(k) * std::f64::consts::PI / 32.0;
            let m = arm.mass_matrix([0.7, q2]);
            assert_eq!(m[0][1], m[1][0], "symmetric");
            let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
            let expected = own1 * own2 - (c * q2.cos()).powi(2);
            assert!(
                (det - expected).abs() < 1e-12 * expected.abs().max(1.0),
                "det {det} vs {expected}"
            );
            assert!(m[0][0] > 0.0 && det > 0.0, "positive definite at q₂ = {q2}");
            // The smallest eigenvalue is positive too.
            let (tr, disc) = (
                m[0][0] + m[1][1],
                ((m[0][0] - m[1][1]).powi(2) + 4.0 * m[0][1] * m[0][1]).sqrt(),
            );
            assert!(0.5 * (tr - disc) > 0.0);
        }
        // M does not depend on q₁.
        assert_eq!(arm.mass_matrix([0.0, 0.4]), arm.mass_matrix([2.0, 0.4]));
    }
}

#[test]
fn mdot_minus_two_c_is_skew_symmetric() {
    let arm = TwoLink::new(TwoLinkParams::standard()).unwrap();
    let h = 1e-6;
    for (q, qd) in [
        ([0.3, -1.1], [0.7, 2.0]),
        ([-1.5, 2.5], [-3.0, 1.0]),
        ([0.0, 0.9], [4.0, -5.0]),
    ] {
        let plus = arm.mass_matrix([q[0] + h * qd[0], q[1] + h * qd[1]]);
        let minus = arm.mass_matrix([q[0] - h * qd[0], q[1] - h * qd[1]]);
        let c = arm.coriolis_matrix(q, qd);
        let n: [[f64; 2]; 2] = std::array::from_fn(|i| {
            std::array::from_fn(|j| (plus[i][j] - minus[i][j]) / (2.0 * h) - 2.0 * c[i][j])
        });
        assert!(n[0][0].abs() < 1e-7 && n[1][1].abs() < 1e-7, "{n:?}");
        assert!((n[0][1] + n[1][0]).abs() < 1e-7, "{n:?}");
        // And C q̇ is the Coriolis vector.
        let cv = arm.coriolis(q, qd);
        for i in 0..2 {
            assert!((c[i][0] * qd[0] + c[i][1] * qd[1] - cv[i]).abs() < 1e-12);
        }
    }
}
