//! Bad parameters and non-finite inputs give the documented errors.

use plant_dcmotor::{Arm, ArmParams, ArmState, ParamError, SimError, Simulator};

type Edit = fn(&mut ArmParams, f64);

const FIELDS: [(&str, Edit); 10] = [
    ("mass", |p, v| p.mass = v),
    ("length", |p, v| p.length = v),
    ("gear_ratio", |p, v| p.gear_ratio = v),
    ("voltage_limit", |p, v| p.voltage_limit = v),
    ("motor.terminal_resistance", |p, v| {
        p.motor.terminal_resistance = v
    }),
    ("motor.torque_constant", |p, v| p.motor.torque_constant = v),
    ("motor.rotor_inertia", |p, v| p.motor.rotor_inertia = v),
    ("motor.nominal_voltage", |p, v| p.motor.nominal_voltage = v),
    ("gravity", |p, v| p.gravity = v),
    ("motor.friction_torque", |p, v| p.motor.friction_torque = v),
];

/// Fields that may be zero (the last three of `FIELDS` and `stick_velocity`).
fn may_be_zero(field: &str) -> bool {
    matches!(
        field,
        "gravity" | "motor.friction_torque" | "stick_velocity"
    )
}

fn expect(field: &'static str, value: f64) -> Option<ParamError> {
    if !value.is_finite() {
        Some(ParamError::NonFinite { field, value })
    } else if may_be_zero(field) {
        (value < 0.0).then_some(ParamError::Negative { field, value })
    } else {
        (value <= 0.0).then_some(ParamError::NonPositive { field, value })
    }
}

#[test]
fn bad_parameters_name_the_field() {
    let mut fields: Vec<(&'static str, Edit)> = FIELDS.to_vec();
    fields.push(("stick_velocity", |p, v| p.stick_velocity = v));
    for (field, edit) in fields {
        for value in [
            0.0,
            -1.0,
            -1e-300,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e-3,
        ] {
            let mut p = ArmParams::paper();
            edit(&mut p, value);
            let got = Arm::new(p).err();
            let want = expect(field, value);
            // NaN != NaN: compare the debug strings.
            assert_eq!(format!("{got:?}"), format!("{want:?}"), "{field} = {value}");
            if let Some(e) = got {
                assert!(e.to_string().contains(field));
            }
        }
    }
}

#[test]
fn simulator_reports_parameter_errors() {
    let mut p = ArmParams::paper();
    p.motor.terminal_resistance = 0.0;
    let err = Simulator::from_params(p, ArmState::default()).unwrap_err();
    assert_eq!(
        err,
        SimError::Param(ParamError::NonPositive {
            field: "motor.terminal_resistance",
            value: 0.0
        })
    );
}

fn check_advance(state: ArmState, volt: f64, t0: f64, period: f64, dt: f64, want: &str) {
    let arm = Arm::new(ArmParams::paper()).unwrap();
    let mut s = state;
    let got = arm.advance_at(&mut s, volt, t0, period, dt);
    assert_eq!(
        format!("{got:?}"),
        want,
        "{state:?}, {volt}, {t0}, {period}, {dt}"
    );
    if got.is_err() {
        assert_eq!(
            format!("{s:?}"),
            format!("{state:?}"),
            "state must be untouched"
        );
    }
}

#[test]
fn bad_run_inputs() {
    let ok = ArmState::new(0.1, 0.2);
    let cases: [(ArmState, f64, f64, f64, f64, &str); 11] = [
        (
            ok,
            f64::NAN,
            7.0,
            0.05,
            1e-3,
            "Err(NonFiniteVoltage { time: 7.0, value: NaN })",
        ),
        (
            ok,
            f64::INFINITY,
            7.0,
            0.05,
            1e-3,
            "Err(NonFiniteVoltage { time: 7.0, value: inf })",
        ),
        (
            ok,
            f64::NEG_INFINITY,
            0.0,
            0.05,
            1e-3,
            "Err(NonFiniteVoltage { time: 0.0, value: -inf })",
        ),
        (
            ArmState::new(f64::NAN, 0.0),
            0.0,
            2.0,
            0.05,
            1e-3,
            "Err(NonFiniteState { time: 2.0, theta: NaN, omega: 0.0 })",
        ),
        (
            ArmState::new(0.0, f64::INFINITY),
            0.0,
            2.0,
            0.05,
            1e-3,
            "Err(NonFiniteState { time: 2.0, theta: 0.0, omega: inf })",
        ),
        (
            ok,
            0.0,
            0.0,
            0.05,
            0.0,
            "Err(InvalidTiming { field: \"dt\", value: 0.0 })",
        ),
        (
            ok,
            0.0,
            0.0,
            0.05,
            f64::NAN,
            "Err(InvalidTiming { field: \"dt\", value: NaN })",
        ),
        (
            ok,
            0.0,
            0.0,
            -0.05,
            1e-3,
            "Err(InvalidTiming { field: \"period\", value: -0.05 })",
        ),
        (
            ok,
            0.0,
            0.0,
            0.0505,
            1e-3,
            "Err(PeriodNotMultiple { period: 0.0505, dt: 0.001 })",
        ),
        (ok, 1e6, 1.0, 0.05, 1e-3, "Ok(1.05)"),
        (ok, -1e6, 1.0, 0.05, 1e-3, "Ok(1.05)"),
    ];
    for (state, volt, t0, period, dt, want) in cases {
        check_advance(state, volt, t0, period, dt, want);
    }
}

#[test]
fn state_becoming_non_finite_reports_the_step_time() {
    // A finite but absurd velocity overflows the back-EMF term within the first step.
    let arm = Arm::new(ArmParams::paper()).unwrap();
    let start = ArmState::new(0.0, 1e307);
    let mut s = start;
    match arm.advance_at(&mut s, 0.0, 3.0, 0.05, 1e-3) {
        Err(SimError::NonFiniteState { time, .. }) => assert_eq!(time, 3.0 + 1e-3),
        other => panic!("expected NonFiniteState, got {other:?}"),
    }
    assert_eq!(s, start, "the last finite state is kept");

    let mut sim = Simulator::new(arm, ArmState::default()).unwrap();
    sim.step(10.0).unwrap();
    sim.step(10.0).unwrap();
    sim.set_state(start).unwrap();
    match sim.step(0.0) {
        Err(SimError::NonFiniteState { time, .. }) => assert!((time - 0.101).abs() < 1e-12),
        other => panic!("expected NonFiniteState, got {other:?}"),
    }
    assert_eq!(sim.state(), start);
    assert!((sim.time() - 0.1).abs() < 1e-12);
    assert!(matches!(
        sim.step(f64::NAN),
        Err(SimError::NonFiniteVoltage { .. })
    ));
    assert!(matches!(
        sim.set_state(ArmState::new(f64::NAN, 0.0)),
        Err(SimError::NonFiniteState { .. })
    ));
}

#[test]
fn saturation_clips_to_the_limit() {
    let arm = Arm::new(ArmParams::paper()).unwrap();
    for (req, applied) in [
        (0.0, 0.0),
        (47.9, 47.9),
        (48.0, 48.0),
        (48.1, 48.0),
        (1e9, 48.0),
        (-60.0, -48.0),
    ] {
        assert_eq!(arm.saturate(req), applied);
    }
    // A request beyond the limit moves the arm exactly as the limit does.
    let (mut a, mut b) = (ArmState::default(), ArmState::default());
    arm.advance(&mut a, 500.0, 0.05, 1e-3).unwrap();
    arm.advance(&mut b, 48.0, 0.05, 1e-3).unwrap();
    assert_eq!(a, b);
}
