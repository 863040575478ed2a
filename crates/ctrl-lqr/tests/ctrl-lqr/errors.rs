//! Bad designs are errors, not panics.

use ctrl_lqr::nalgebra::dmatrix;
use ctrl_lqr::{LqrError, RiccatiOptions, dlqr, zero_order_hold};

#[test]
fn bad_inputs_are_refused() {
    let (a, b) = (dmatrix![0.0, 1.0; 15.0, 0.0], dmatrix![0.0; 3.0]);
    let (q, r) = (dmatrix![1.0, 0.0; 0.0, 1.0], dmatrix![1.0]);
    let opts = RiccatiOptions::default();
    assert!(matches!(
        zero_order_hold(&a, &b, 0.0),
        Err(LqrError::NonPositivePeriod(_))
    ));
    assert!(matches!(
        zero_order_hold(&a, &b, f64::NAN),
        Err(LqrError::NonFinite { .. })
    ));
    assert!(matches!(
        zero_order_hold(&a, &dmatrix![1.0], 0.1),
        Err(LqrError::Shape { what: "B", .. })
    ));
    assert!(matches!(
        dlqr(&a, &b, &dmatrix![1.0, 2.0; 0.0, 1.0], &r, opts),
        Err(LqrError::NotSymmetric { .. })
    ));
    assert!(matches!(
        dlqr(&a, &b, &dmatrix![1.0, 0.0; 0.0, -1.0], &r, opts),
        Err(LqrError::QIndefinite(_))
    ));
    assert!(matches!(
        dlqr(&a, &b, &q, &dmatrix![0.0], opts),
        Err(LqrError::RNotPositiveDefinite)
    ));
    assert!(matches!(
        dlqr(&a, &b, &q, &dmatrix![f64::NAN], opts),
        Err(LqrError::NonFinite { .. })
    ));
}

#[test]
fn an_unstabilisable_system_does_not_converge() {
    // An unstable mode the input cannot reach, weighted by Q: its cost grows without bound.
    let a = dmatrix![1.1, 0.0; 0.0, 0.5];
    let b = dmatrix![0.0; 1.0];
    let opts = RiccatiOptions {
        max_iterations: 500,
        ..RiccatiOptions::default()
    };
    let e = dlqr(&a, &b, &dmatrix![1.0, 0.0; 0.0, 1.0], &dmatrix![1.0], opts).unwrap_err();
    assert!(matches!(e, LqrError::NotConverged { .. }), "{e}");
}

#[test]
fn the_input_needs_one_entry_per_state() {
    let lqr = dlqr(
        &dmatrix![1.0, 0.1; 0.0, 1.0],
        &dmatrix![0.0; 0.1],
        &dmatrix![1.0, 0.0; 0.0, 1.0],
        &dmatrix![1.0],
        RiccatiOptions::default(),
    )
    .unwrap();
    let k = lqr.gain();
    let u = lqr.input(&[0.5, -1.0]).unwrap();
    assert_eq!(u, vec![-(k[0] * 0.5 - k[1])]);
    assert!(matches!(
        lqr.input(&[0.5]),
        Err(LqrError::Shape { what: "x", .. })
    ));
    assert!(matches!(
        lqr.input(&[0.5, f64::NAN]),
        Err(LqrError::NonFinite { what: "x" })
    ));
}
