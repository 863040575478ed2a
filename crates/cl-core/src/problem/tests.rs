//! Unit tests of `problem`.

use super::*;

fn uniform(f: u16, min: f64, max: f64) -> Result<Detector, ProblemError> {
    Detector::uniform("d", f, min, max)
}

#[test]
fn uniform_bins_and_edges() {
    let d = uniform(4, 0.0, 1.0).unwrap();
    for (x, j) in [
        (-5.0, 0),
        (0.0, 0),
        (0.24, 0),
        (0.25, 1),
        (0.5, 2),
        (0.99, 3),
        (1.0, 3),
        (7.0, 3),
    ] {
        assert_eq!(d.feature(x).unwrap(), j, "x = {x}");
    }
    let b = Detector::new("b", 3, Discretizer::Breakpoints(vec![0.0, 1.0])).unwrap();
    for (x, j) in [(-1.0, 0), (0.0, 1), (0.5, 1), (1.0, 2), (3.0, 2)] {
        assert_eq!(b.feature(x).unwrap(), j, "x = {x}");
    }
}

#[test]
fn bad_detectors() {
    let cases: Vec<(Result<Detector, ProblemError>, &str)> = vec![
        (uniform(0, 0.0, 1.0), "features"),
        (uniform(3, 1.0, 1.0), "max"),
        (uniform(3, f64::NAN, 1.0), "min"),
        (uniform(3, 0.0, f64::INFINITY), "max"),
        (uniform(3, -f64::MAX, f64::MAX), "max"),
        (
            Detector::new("b", 3, Discretizer::Breakpoints(vec![1.0, 0.0])),
            "breakpoints",
        ),
        (
            Detector::new("b", 2, Discretizer::Breakpoints(vec![0.0, 1.0])),
            "features",
        ),
        (
            uniform(2, 0.0, 1.0).unwrap().with_labels(vec!["a".into()]),
            "labels",
        ),
    ];
    for (r, field) in cases {
        match r {
            Err(ProblemError::Discretizer { field: f, .. }) => assert_eq!(f, field),
            other => panic!("expected a discretizer error on {field}, got {other:?}"),
        }
    }
    assert!(matches!(
        Detector::uniform("", 2, 0.0, 1.0),
        Err(ProblemError::DetectorName { .. })
    ));
    assert!(matches!(
        Detector::uniform("a+b", 2, 0.0, 1.0),
        Err(ProblemError::DetectorName { .. })
    ));
}

#[test]
fn paper_situations_total() {
    let d = |n: &str| Detector::uniform(n, 22, -1.0, 1.0).unwrap();
    let actions = (0..17).map(|i| format!("a{i}")).collect();
    let p = Problem::new(vec![d("e0"), d("e"), d("de"), d("ie")], actions, &[(0, 1)]).unwrap();
    assert_eq!(p.situations_total(), 362_032);
    assert_eq!(p.possible_rules(), 404_668);
    assert!(!p.combinable(0b0011));
    assert!(p.combinable(0b1101));
    assert_eq!(p.combination_name(0b1101), "e0+de+ie");
}
