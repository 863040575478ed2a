//! The Karnopp stick band: rest inside the friction band is exact, leaving it starts motion, and θ̇ never chatters in sign.

use plant_dcmotor::{Arm, ArmParams, ArmState, CONTROL_PERIOD, DT};

fn arm() -> Arm {
    Arm::new(ArmParams::paper()).unwrap()
}

/// Half-width of the friction band in volts at standstill.
fn band_volts(arm: &Arm) -> f64 {
    arm.linearize(0.0).friction_band
}

/// Number of sign changes among the non-zero entries of `w`.
fn sign_changes(w: &[f64]) -> usize {
    let nonzero: Vec<bool> = w.iter().filter(|x| **x != 0.0).map(|x| *x > 0.0).collect();
    nonzero.windows(2).filter(|p| p[0] != p[1]).count()
}

#[test]
fn torque_inside_the_band_leaves_the_arm_at_rest_exactly() {
    let arm = arm();
    let band = band_volts(&arm);
    for theta in [-1.0, 0.0, 0.3, 1.2] {
        for frac in [-0.95, -0.5, 0.0, 0.5, 0.95] {
            let volt = arm.holding_voltage(theta) + frac * band;
            let mut s = ArmState::at_rest(theta);
            for _ in 0..100 {
                arm.advance(&mut s, volt, CONTROL_PERIOD, DT).unwrap();
            }
            assert_eq!(
                s,
                ArmState::at_rest(theta),
                "theta {theta}, {frac} of the band"
            );
            // The friction reported balances the applied torque.
            let t = arm.torques(s, volt);
            assert!(
                t.net.abs() < 1e-12
                    && t.friction.abs() <= 100.0 * arm.params().motor.friction_torque
            );
        }
    }
}

#[test]
fn small_velocity_inside_the_band_stops_at_once() {
    let arm = arm();
    let theta = 0.3;
    let mut s = ArmState::new(theta, 5e-4);
    arm.advance(&mut s, arm.holding_voltage(theta), DT, DT)
        .unwrap();
    assert_eq!(s, ArmState::at_rest(theta));
}

#[test]
fn leaving_the_band_starts_motion_in_the_right_direction() {
    let arm = arm();
    let band = band_volts(&arm);
    for (frac, dir) in [(1.2, 1.0), (-1.2, -1.0), (3.0, 1.0), (-3.0, -1.0)] {
        let theta = 0.0;
        let volt = arm.holding_voltage(theta) + frac * band;
        let mut s = ArmState::at_rest(theta);
        let mut omegas = Vec::new();
        for _ in 0..20 {
            arm.advance(&mut s, volt, CONTROL_PERIOD, DT).unwrap();
            omegas.push(s.omega);
        }
        assert!(dir * (s.theta - theta) > 0.0, "{frac}: {s:?}");
        assert!(omegas.iter().all(|w| dir * w > 0.0), "{frac}: {omegas:?}");
    }
}

#[test]
fn coasting_arm_comes_to_rest_without_chattering() {
    let arm = arm();
    // Gravity balanced at 0; the arm coasts upwards, back-EMF and friction stop it inside the band.
    for (dt, w0) in [
        (1e-3, 0.5),
        (1e-3, -0.5),
        (5e-3, 0.3),
        (1e-2, 0.3),
        (1e-3, 2e-3),
    ] {
        let volt = arm.holding_voltage(0.0);
        let mut s = ArmState::new(0.0, w0);
        let mut omegas = Vec::new();
        for _ in 0..1000 {
            arm.advance(&mut s, volt, dt, dt).unwrap();
            omegas.push(s.omega);
        }
        assert_eq!(sign_changes(&omegas), 0, "dt {dt}, w0 {w0}");
        assert_eq!(s.omega, 0.0, "dt {dt}, w0 {w0}: not stuck");
        let stuck_at = s.theta;
        arm.advance(&mut s, volt, 1.0, dt).unwrap();
        assert_eq!(s, ArmState::at_rest(stuck_at), "creeping after sticking");
    }
}

#[test]
fn slow_voltage_ramp_through_the_band() {
    // From rest, ramp the voltage from 2 band widths below to 2 above the holding voltage over 4 s.
    let arm = arm();
    let band = band_volts(&arm);
    let theta = 0.2;
    let hold = arm.holding_voltage(theta);
    let mut s = ArmState::at_rest(theta);
    let mut omegas = Vec::new();
    let steps = 4000;
    for k in 0..steps {
        let volt = hold + band * (-2.0 + 4.0 * f64::from(k) / f64::from(steps));
        arm.advance(&mut s, volt, DT, DT).unwrap();
        omegas.push(s.omega);
    }
    // It moves down while below the band, sticks, then moves up: at most one sign change, with a stuck stretch.
    assert!(sign_changes(&omegas) <= 1);
    assert!(omegas.iter().any(|w| *w < 0.0));
    assert!(omegas.iter().any(|w| *w > 0.0));
    let first_pos = omegas.iter().position(|w| *w > 0.0).unwrap();
    let last_neg = omegas.iter().rposition(|w| *w < 0.0).unwrap();
    assert!(last_neg < first_pos);
    assert!(omegas[last_neg + 1..first_pos].iter().all(|w| *w == 0.0));
    assert!(
        first_pos - last_neg > 500,
        "stuck for {} ms",
        first_pos - last_neg
    );
}
