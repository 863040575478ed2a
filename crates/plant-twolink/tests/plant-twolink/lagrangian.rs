//! The equations of motion against the Lagrangian built independently from the links' kinematics: the energies agree,
//! and the Euler–Lagrange residual `d/dt ∂L/∂q̇ − ∂L/∂q − (τ − B q̇)`, by finite differences, vanishes.

use plant_twolink::{Link, TwoLink, TwoLinkParams, TwoLinkState};

/// Kinetic and potential energy from the centres of mass' velocities and heights, not from `M(q)`.
fn energies(p: &TwoLinkParams, q: [f64; 2], qd: [f64; 2]) -> (f64, f64) {
    let [a, b] = p.links;
    let (q12, w12) = (q[0] + q[1], qd[0] + qd[1]);
    let v1 = [
        -a.com_distance * qd[0] * q[0].sin(),
        a.com_distance * qd[0] * q[0].cos(),
    ];
    let v2 = [
        -a.length * qd[0] * q[0].sin() - b.com_distance * w12 * q12.sin(),
        a.length * qd[0] * q[0].cos() + b.com_distance * w12 * q12.cos(),
    ];
    let t = 0.5 * a.mass * (v1[0] * v1[0] + v1[1] * v1[1])
        + 0.5 * a.inertia * qd[0] * qd[0]
        + 0.5 * b.mass * (v2[0] * v2[0] + v2[1] * v2[1])
        + 0.5 * b.inertia * w12 * w12;
    let y1 = a.com_distance * q[0].sin();
    let y2 = a.length * q[0].sin() + b.com_distance * q12.sin();
    (t, p.gravity * (a.mass * y1 + b.mass * y2))
}

fn lagrangian(p: &TwoLinkParams, q: [f64; 2], qd: [f64; 2]) -> f64 {
    let (t, v) = energies(p, q, qd);
    t - v
}

fn unequal_links() -> TwoLinkParams {
    TwoLinkParams {
        links: [
            Link {
                mass: 1.7,
                length: 0.6,
                com_distance: 0.25,
                inertia: 0.04,
                friction: 0.3,
                torque_limit: f64::INFINITY,
            },
            Link {
                mass: 0.9,
                length: 0.45,
                com_distance: 0.3,
                inertia: 0.01,
                friction: 0.1,
                torque_limit: f64::INFINITY,
            },
        ],
        gravity: 9.81,
    }
}

const STATES: [([f64; 2], [f64; 2]); 4] = [
    ([0.3, -1.1], [0.7, 2.0]),
    ([-1.5, 2.5], [-3.0, 1.0]),
    ([2.0, 0.0], [0.0, 0.0]),
    ([0.0, 3.0], [5.0, -6.0]),
];

#[test]
fn energies_agree_with_the_kinematics() {
    for params in [TwoLinkParams::standard(), unequal_links()] {
        let arm = TwoLink::new(params).unwrap();
        for (q, qd) in STATES {
            let (t, v) = energies(&params, q, qd);
            let s = TwoLinkState::new(q, qd);
            assert!(
                (arm.kinetic_energy(&s) - t).abs() < 1e-12,
                "T at {q:?}, {qd:?}"
            );
            assert!((arm.potential_energy(q) - v).abs() < 1e-12, "V at {q:?}");
        }
    }
}

#[test]
fn euler_lagrange_residual_vanishes() {
    let params = unequal_links();
    let arm = TwoLink::new(params).unwrap();
    let h = 1e-5;
    let tau = [1.3, -0.4];
    for (q, qd) in STATES {
        let s = TwoLinkState::new(q, qd);
        let qdd = arm.accelerations(&s, tau);
        // ∂L/∂q̇ at (q, q̇), by central differences.
        let momentum = |q: [f64; 2], qd: [f64; 2]| -> [f64; 2] {
            std::array::from_fn(|i| {
                let (mut plus, mut minus) = (qd, qd);
                plus[i] += h;
                minus[i] -= h;
                (lagrangian(&params, q, plus) - lagrangian(&params, q, minus)) / (2.0 * h)
            })
        };
        // d/dt along the motion: the momentum at (q ± ε q̇, q̇ ± ε q̈).
        let e = 1e-4;
        let ahead = momentum(
            [q[0] + e * qd[0], q[1] + e * qd[1]],
            [qd[0] + e * qdd[0], qd[1] + e * qdd[1]],
        );
        let behind = momentum(
            [q[0] - e * qd[0], q[1] - e * qd[1]],
            [qd[0] - e * qdd[0], qd[1] - e * qdd[1]],
        );
        for i in 0..2 {
            let (mut plus, mut minus) = (q, q);
            plus[i] += h;
            minus[i] -= h;
            let dl_dq =
                (lagrangian(&params, plus, qd) - lagrangian(&params, minus, qd)) / (2.0 * h);
            let dp_dt = (ahead[i] - behind[i]) / (2.0 * e);
            let residual = dp_dt - dl_dq - (tau[i] - params.links[i].friction * qd[i]);
            assert!(
                residual.abs() < 1e-5,
                "joint {i} at {q:?}, {qd:?}: residual {residual}"
            );
        }
    }
}
