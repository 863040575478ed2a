//! The voltage computed to hold the arm at an angle holds it there.

use plant_dcmotor::{Arm, ArmParams, ArmState, CONTROL_PERIOD, DT};

const ANGLES: [f64; 7] = [-1.5, -0.8, -0.2, 0.0, 0.4, 1.0, 1.5];

#[test]
fn holding_voltage_holds_exactly_with_friction() {
    let arm = Arm::new(ArmParams::paper()).unwrap();
    for theta in ANGLES {
        let mut s = ArmState::at_rest(theta);
        for _ in 0..200 {
            arm.advance(&mut s, arm.holding_voltage(theta), CONTROL_PERIOD, DT)
                .unwrap();
        }
        assert_eq!(s, ArmState::at_rest(theta), "theta = {theta}");
    }
}

#[test]
fn holding_voltage_holds_without_friction() {
    // Without friction nothing sticks: the arm stays because the net torque is zero (to rounding).
    let mut p = ArmParams::paper();
    p.motor.friction_torque = 0.0;
    let arm = Arm::new(p).unwrap();
    for theta in ANGLES {
        let mut s = ArmState::at_rest(theta);
        for _ in 0..40 {
            arm.advance(&mut s, arm.holding_voltage(theta), CONTROL_PERIOD, DT)
                .unwrap();
        }
        assert!(
            (s.theta - theta).abs() < 1e-12 && s.omega.abs() < 1e-12,
            "theta = {theta}: {s:?}"
        );
    }
}

#[test]
fn net_torque_is_zero_at_the_holding_voltage() {
    let mut p = ArmParams::paper();
    p.motor.friction_torque = 0.0;
    let arm = Arm::new(p).unwrap();
    for theta in ANGLES {
        let t = arm.torques(ArmState::at_rest(theta), arm.holding_voltage(theta));
        assert!(t.net.abs() < 1e-12, "theta = {theta}: {t:?}");
        assert!((t.motor - 49.05 * theta.cos()).abs() < 1e-12);
    }
}
