//! Closed forms: the hold of a double integrator and of an inverted pendulum, the scalar Riccati equation, and the
//! continuous-time LQR of `θ̈ = a θ + β u` as the limit of small periods.

use ctrl_lqr::nalgebra::{DMatrix, dmatrix};
use ctrl_lqr::{RiccatiOptions, closed_loop_eigenvalues, dlqr, zero_order_hold};

#[test]
fn hold_of_a_double_integrator() {
    let t = 0.3;
    let sys = zero_order_hold(&dmatrix![0.0, 1.0; 0.0, 0.0], &dmatrix![0.0; 1.0], t).unwrap();
    assert!((sys.a - dmatrix![1.0, t; 0.0, 1.0]).amax() < 1e-15);
    assert!((sys.b - dmatrix![t * t / 2.0; t]).amax() < 1e-15);
}

#[test]
fn hold_of_an_inverted_pendulum() {
    // θ̈ = a θ + β u: exp(A t) = [[cosh, sinh/w], [w sinh, cosh]] with w = √a.
    let (a, beta, t) = (15.0f64, 3.0, 0.05);
    let w = a.sqrt();
    let (c, s) = ((w * t).cosh(), (w * t).sinh());
    let sys = zero_order_hold(&dmatrix![0.0, 1.0; a, 0.0], &dmatrix![0.0; beta], t).unwrap();
    assert!((sys.a - dmatrix![c, s / w; w * s, c]).amax() < 1e-14);
    assert!((sys.b - dmatrix![beta * (c - 1.0) / a; beta * s / w]).amax() < 1e-14);
}

#[test]
fn scalar_riccati_has_its_closed_form() {
    // p = q + a² p − a² b² p² / (r + b² p)  ⇔  b² p² + (r − a² r − q b²) p − q r = 0.
    for (a, b, q, r) in [
        (1.2f64, 0.5f64, 2.0f64, 0.3f64),
        (0.5, 1.0, 1.0, 1.0),
        (-3.0, 0.1, 0.01, 5.0),
    ] {
        let c = r - a * a * r - q * b * b;
        let p = (-c + (c * c + 4.0 * b * b * q * r).sqrt()) / (2.0 * b * b);
        let k = a * b * p / (r + b * b * p);
        let lqr = dlqr(
            &dmatrix![a],
            &dmatrix![b],
            &dmatrix![q],
            &dmatrix![r],
            RiccatiOptions::default(),
        )
        .unwrap();
        assert!(
            (lqr.cost_to_go()[0] - p).abs() < 1e-10 * p,
            "P {} vs {p}",
            lqr.cost_to_go()[0]
        );
        assert!(
            (lqr.gain()[0] - k).abs() < 1e-10 * k.abs(),
            "K {} vs {k}",
            lqr.gain()[0]
        );
        assert!((a - b * k).abs() < 1.0);
    }
}

/// The continuous-time LQR gain of `θ̈ = a θ + β u` with weights `diag(q1, q2)` and `r`, from the three scalar
/// equations of the continuous Riccati equation.
fn continuous_gain(a: f64, beta: f64, q1: f64, q2: f64, r: f64) -> [f64; 2] {
    let p2 = r / (beta * beta) * (a + (a * a + beta * beta * q1 / r).sqrt());
    let k1 = beta * p2 / r;
    let k2 = ((2.0 * p2 + q2) / r).sqrt();
    [k1, k2]
}

#[test]
fn small_periods_tend_to_the_continuous_gain() {
    let (a, beta, q1, q2, r) = (15.0, 3.0, 10.0, 1.0, 0.1);
    let exact = continuous_gain(a, beta, q1, q2, r);
    let gap = |t: f64| {
        let sys = zero_order_hold(&dmatrix![0.0, 1.0; a, 0.0], &dmatrix![0.0; beta], t).unwrap();
        // The sampled cost of x'Qx + u'Ru dt: weights scaled by the period.
        let q = DMatrix::from_diagonal(&[q1 * t, q2 * t].to_vec().into());
        let lqr = dlqr(
            &sys.a,
            &sys.b,
            &q,
            &dmatrix![r * t],
            RiccatiOptions::default(),
        )
        .unwrap();
        let eig = closed_loop_eigenvalues(&sys.a, &sys.b, lqr.gain());
        assert!(eig.iter().all(|z| z.norm() < 1.0), "{eig:?}");
        (0..2)
            .map(|i| (lqr.gain()[i] - exact[i]).abs() / exact[i])
            .fold(0.0, f64::max)
    };
    let (g1, g2) = (gap(2e-3), gap(1e-3));
    assert!(g2 < 1e-2, "relative gap {g2} at 1 ms");
    assert!(
        (g1 / g2 - 2.0).abs() < 0.2,
        "the gap shrinks at first order: {g1} then {g2}"
    );
}
