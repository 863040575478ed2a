//! Bad parameters and inputs are errors; saturation is silent; a refused step leaves the state unchanged.

use control_traits::Plant;
use plant_pendulum::{
    GymPendulum, ParamError, PendulumParams, PendulumState, SampledPendulum, StepError, wrap_angle,
};

#[test]
fn bad_parameters_are_named() {
    let ok = PendulumParams::gymnasium();
    let cases = [
        (PendulumParams { mass: 0.0, ..ok }, "mass"),
        (
            PendulumParams {
                inertia: f64::NAN,
                ..ok
            },
            "inertia",
        ),
        (
            PendulumParams {
                damping: -1.0,
                ..ok
            },
            "damping",
        ),
        (
            PendulumParams {
                torque_limit: 0.0,
                ..ok
            },
            "torque_limit",
        ),
        (PendulumParams { inertia: 0.2, ..ok }, "inertia 0.2"),
    ];
    for (params, what) in cases {
        let e = SampledPendulum::standard(params).unwrap_err();
        assert!(e.to_string().contains(what), "{e}");
    }
    assert_eq!(
        SampledPendulum::new(ok, 0.05, 0),
        Err(ParamError::NoSubsteps)
    );
    assert!(SampledPendulum::new(ok, -0.05, 1).is_err());
    assert!(SampledPendulum::new(ok, f64::INFINITY, 1).is_err());
    assert!(
        SampledPendulum::standard(ok.conservative()).is_ok(),
        "an unlimited actuator is allowed"
    );
}

#[test]
fn torque_saturates_silently() {
    let plant = SampledPendulum::standard(PendulumParams::gymnasium()).unwrap();
    let (mut a, mut b) = (PendulumState::new(1.0, 0.5), PendulumState::new(1.0, 0.5));
    plant.step(&mut a, 2.0).unwrap();
    plant.step(&mut b, 50.0).unwrap();
    assert_eq!(a, b);
}

#[test]
fn non_finite_inputs_are_refused_and_leave_the_state() {
    let plant = SampledPendulum::standard(PendulumParams::gymnasium()).unwrap();
    let gym = GymPendulum::default();
    let start = PendulumState::new(1.0, 0.5);
    for torque in [f64::NAN, f64::INFINITY] {
        let mut s = start;
        assert!(matches!(
            plant.step(&mut s, torque),
            Err(StepError::NonFiniteTorque { .. })
        ));
        assert!(matches!(
            gym.step(&mut s, torque),
            Err(StepError::NonFiniteTorque { .. })
        ));
        assert_eq!(s, start);
    }
    let mut bad = PendulumState::new(f64::NAN, 0.0);
    assert!(matches!(
        plant.step(&mut bad, 0.0),
        Err(StepError::NonFiniteState { .. })
    ));
    let mut huge = PendulumState::new(0.0, f64::MAX);
    let before = huge;
    assert!(matches!(
        plant.step(&mut huge, 0.0),
        Err(StepError::Diverged { .. })
    ));
    assert_eq!(huge, before);
}

#[test]
fn wrap_angle_is_gymnasiums_angle_normalize() {
    use std::f64::consts::PI;
    for (x, expected) in [
        (0.0, 0.0),
        (PI, -PI),
        (-PI, -PI),
        (3.0 * PI / 2.0, -PI / 2.0),
        (-7.0, -7.0 + 2.0 * PI),
    ] {
        assert!(
            (wrap_angle(x) - expected).abs() < 1e-12,
            "{x}: {}",
            wrap_angle(x)
        );
    }
}
