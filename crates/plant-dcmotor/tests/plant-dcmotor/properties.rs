//! Properties over random states and voltages.

use plant_dcmotor::{Arm, ArmParams, ArmState, CONTROL_PERIOD, DT};
use proptest::prelude::*;

fn arm() -> Arm {
    Arm::new(ArmParams::paper()).unwrap()
}

proptest! {
    #[test]
    fn requests_beyond_the_limit_act_as_the_limit(theta in -4.0f64..4.0, omega in -10.0f64..10.0, excess in 0.0f64..1e6) {
        let arm = arm();
        for sign in [1.0, -1.0] {
            let (mut a, mut b) = (ArmState::new(theta, omega), ArmState::new(theta, omega));
            arm.advance(&mut a, sign * (48.0 + excess), CONTROL_PERIOD, DT).unwrap();
            arm.advance(&mut b, sign * 48.0, CONTROL_PERIOD, DT).unwrap();
            prop_assert_eq!(a, b);
        }
    }

    #[test]
    fn speed_stays_physical(theta in -4.0f64..4.0, omega in -10.0f64..10.0, volt in -100.0f64..100.0) {
        // Steady speed is bounded by (48 V + R m l g / (n k_M)) / (k_M n) ≈ 9.5 rad/s; starting inside ±10 it stays inside.
        let arm = arm();
        let mut s = ArmState::new(theta, omega);
        for _ in 0..20 {
            arm.advance(&mut s, volt, CONTROL_PERIOD, DT).unwrap();
            prop_assert!(s.is_finite() && s.omega.abs() < 10.0, "{:?}", s);
        }
    }

    #[test]
    fn sticking_means_zero_derivative_and_no_motion(theta in -4.0f64..4.0, frac in -0.99f64..0.99) {
        let arm = arm();
        let volt = arm.holding_voltage(theta) + frac * arm.linearize(theta).friction_band;
        let rest = ArmState::at_rest(theta);
        prop_assert!(arm.sticks(rest, volt));
        prop_assert_eq!(arm.derivative(rest, volt), (0.0, 0.0));
        let mut s = rest;
        arm.advance(&mut s, volt, CONTROL_PERIOD, DT).unwrap();
        prop_assert_eq!(s, rest);
    }

    #[test]
    fn current_and_torques_agree(theta in -4.0f64..4.0, omega in -10.0f64..10.0, volt in -48.0f64..48.0) {
        let arm = arm();
        let p = arm.params();
        let s = ArmState::new(theta, omega);
        let t = arm.torques(s, volt);
        let i = arm.current(s, volt);
        prop_assert!((t.motor - p.gear_ratio * p.motor.torque_constant * i).abs() < 1e-9);
        let (_, acc) = arm.derivative(s, volt);
        prop_assert!((t.net - p.joint_inertia() * acc).abs() < 1e-9);
    }
}
