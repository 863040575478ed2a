//! The discretization and the gain against SciPy (`expm` and `solve_discrete_are`), from the values that
//! `tests/fixtures/scipy_dlqr.py` wrote.

use ctrl_lqr::nalgebra::DMatrix;
use ctrl_lqr::{RiccatiOptions, dlqr, spectral_radius, zero_order_hold};

include!("../fixtures/scipy_dlqr.rs");

fn matrix(rows: &[&[f64]]) -> DMatrix<f64> {
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn check(
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    q: &[f64],
    r: f64,
    period: f64,
    expected: [&[&[f64]]; 3],
) {
    let sys = zero_order_hold(&a, &b, period).unwrap();
    let [ad, bd, k] = expected.map(matrix);
    assert!((&sys.a - &ad).amax() < 1e-13, "A_d {} vs SciPy {ad}", sys.a);
    assert!((&sys.b - &bd).amax() < 1e-13, "B_d {} vs SciPy {bd}", sys.b);
    let q = DMatrix::from_diagonal(&q.to_vec().into());
    let lqr = dlqr(
        &sys.a,
        &sys.b,
        &q,
        &DMatrix::from_element(1, 1, r),
        RiccatiOptions::default(),
    )
    .unwrap();
    let relative = (lqr.gain() - &k).amax() / k.amax();
    assert!(
        relative < 1e-9,
        "K {} vs SciPy {k}: relative difference {relative}",
        lqr.gain()
    );
    assert!(spectral_radius(&sys.a, &sys.b, lqr.gain()) < 1.0);
}

#[test]
fn pendulum_matches_scipy() {
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 15.0, 0.0]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 3.0]);
    check(
        a,
        b,
        &[10.0, 1.0],
        0.1,
        0.05,
        [PENDULUM_AD, PENDULUM_BD, PENDULUM_K],
    );
}

#[test]
fn cart_pole_matches_scipy() {
    let (g, mc, mp, l) = (9.8, 1.0, 0.1, 0.5);
    let mt = mc + mp;
    let den = l * (4.0 / 3.0 - mp / mt);
    let (a32, b3) = (g / den, -1.0 / (mt * den));
    #[rustfmt::skip]
    let a = DMatrix::from_row_slice(4, 4, &[
        0.0, 1.0, 0.0, 0.0,
        0.0, 0.0, -mp * l * a32 / mt, 0.0,
        0.0, 0.0, 0.0, 1.0,
        0.0, 0.0, a32, 0.0,
    ]);
    let b = DMatrix::from_row_slice(4, 1, &[0.0, 1.0 / mt - mp * l * b3 / mt, 0.0, b3]);
    check(
        a,
        b,
        &[1.0, 1.0, 10.0, 1.0],
        0.1,
        0.02,
        [CARTPOLE_AD, CARTPOLE_BD, CARTPOLE_K],
    );
}
