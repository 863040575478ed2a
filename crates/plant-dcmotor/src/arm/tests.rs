//! Unit tests of `arm`.

use super::kernel::NearAngle;
use super::*;

#[test]
fn step_counts() {
    assert_eq!(step_count(0.05, 0.001), Ok(50));
    assert_eq!(step_count(0.001, 0.001), Ok(1));
    assert_eq!(step_count(1.0, 0.0005), Ok(2000));
    assert!(matches!(
        step_count(0.0505, 0.001),
        Err(SimError::PeriodNotMultiple { .. })
    ));
    assert!(matches!(
        step_count(0.0004, 0.001),
        Err(SimError::PeriodNotMultiple { .. })
    ));
}

#[test]
fn paper_sanity_figures() {
    // The stand-in motor's sanity figures (docs/plant.md): m l g / n at standstill needs ≈ 9.4 V,
    // and the no-load joint speed at 48 V is ≈ 8 rad/s.
    let arm = Arm::new(ArmParams::paper()).unwrap();
    assert!((arm.holding_voltage(0.0) - 9.436).abs() < 1e-3);
    let kn = arm.params().motor.torque_constant * arm.params().gear_ratio;
    assert!((48.0 / kn - 7.96).abs() < 0.01);
}

#[test]
fn rotate_matches_sin_cos() {
    for theta0 in [-7.0, -1.3, 0.0, 0.4, 2.9, 100.0] {
        let (s0, c0) = f64::sin_cos(theta0);
        for d in [
            -0.2, -0.0099, -0.005, -1e-6, 0.0, 3e-4, 0.008, 0.00999, 0.011, 1.0,
        ] {
            let (s, c) = rotate(theta0, s0, c0, theta0 + d);
            let (ws, wc) = (theta0 + d).sin_cos();
            assert!(
                (s - ws).abs() < 4e-16 && (c - wc).abs() < 4e-16,
                "theta0 {theta0}, d {d}"
            );
        }
    }
}

#[test]
fn fast_step_agrees_with_plain_rk4_on_derivative() {
    // The stepper's angle-addition cosine against RK4 on the public `derivative`, friction off (no stick logic).
    let mut p = ArmParams::paper();
    p.motor.friction_torque = 0.0;
    let arm = Arm::new(p).unwrap();
    let mut fast = ArmState::new(-0.3, 2.0);
    let mut sc = fast.theta.sin_cos();
    let mut plain = fast;
    for k in 0..3000 {
        let volt = 40.0 * (f64::from(k) * 0.003).sin();
        (fast, sc) = arm.step(&Rk4, fast, sc, volt, 1e-3);
        let y = Rk4.step(
            |s| {
                let (a, b) = arm.derivative(ArmState::new(s[0], s[1]), volt);
                [a, b]
            },
            [plain.theta, plain.omega],
            1e-3,
        );
        plain = ArmState::new(y[0], y[1]);
    }
    assert!(fast.theta.abs() > 1.0);
    assert!(
        (fast.theta - plain.theta).abs() < 1e-12 && (fast.omega - plain.omega).abs() < 1e-12,
        "{fast:?} vs {plain:?}"
    );
}

#[test]
fn near_corrections_match_sin_cos() {
    for x in [-7.0, -1.3, 0.0, 0.4, 1.57, 2.9, 100.0] {
        let (s0, c0) = f64::sin_cos(x);
        for e in [-1.19e-4, -3e-5, -1e-7, 0.0, 2e-6, 5e-5, 9e-5, 1.199e-4] {
            // The offset that `x + e` represents exactly.
            let e = (x + e) - x;
            let near = NearAngle::new(1e-7);
            let (s, c) = near.sin_cos(s0, c0, e / 1e-7);
            let (ws, wc) = (x + e).sin_cos();
            assert!(
                (s - ws).abs() < 4e-16 && (c - wc).abs() < 4e-16,
                "x {x}, e {e}: {s} {c} vs {ws} {wc}"
            );
            assert_eq!(near.cos(s0, c0, e / 1e-7), c);
        }
    }
}

/// One 1 ms step of the slipping kernel from `x`, if it takes it: the new state and its sine and cosine.
fn kernel_step(arm: &Arm, x: ArmState, volt: f64) -> Option<(ArmState, (f64, f64))> {
    let k = SlipKernel::new(arm, volt, 1e-3);
    arm.rk4_slipping(&k, x, x.theta.sin_cos(), k.half_angle(x.omega))
        .map(|(next, sc, _)| (next, sc))
}

/// One plain RK4 step on the public `derivative`.
fn plain_rk4(arm: &Arm, x: ArmState, volt: f64, dt: f64) -> ArmState {
    let y = Rk4.step(
        |s| {
            let (a, b) = arm.derivative(ArmState::new(s[0], s[1]), volt);
            [a, b]
        },
        [x.theta, x.omega],
        dt,
    );
    ArmState::new(y[0], y[1])
}

#[test]
fn slipping_kernel_agrees_with_plain_rk4_step_by_step() {
    // With friction on, from the states of a large, reversing motion: wherever the kernel applies,
    // its step equals plain RK4 on `derivative` (which evaluates the Karnopp friction at every stage).
    let arm = Arm::new(ArmParams::paper()).unwrap();
    let mut x = ArmState::new(0.2, 0.0);
    let (mut used, mut declined) = (0, 0);
    for k in 0..6000 {
        let volt = arm.saturate(60.0 * (f64::from(k) * 0.0021).sin());
        let sc = x.theta.sin_cos();
        match kernel_step(&arm, x, volt) {
            Some((fast, (s1, c1))) => {
                used += 1;
                let plain = arm.settle(x, plain_rk4(&arm, x, volt, 1e-3), c1, volt);
                assert!(
                    (fast.theta - plain.theta).abs() < 1e-14
                        && (fast.omega - plain.omega).abs() < 1e-13,
                    "step {k}: {fast:?} vs {plain:?}"
                );
                let (ws, wc) = fast.theta.sin_cos();
                assert!((s1 - ws).abs() < 1e-15 && (c1 - wc).abs() < 1e-15);
            }
            None => declined += 1,
        }
        (x, _) = arm.step(&Rk4, x, sc, volt, 1e-3);
    }
    // The kernel handles the motion; the general step takes the stops and reversals.
    assert!(
        used > 5000 && declined > 0,
        "used {used}, declined {declined}"
    );
}

#[test]
fn advance_agrees_with_plain_rk4_over_a_long_motion() {
    // The whole hot path (kernel, fallback, carried sine and cosine) against plain RK4, friction off.
    let mut p = ArmParams::paper();
    p.motor.friction_torque = 0.0;
    let arm = Arm::new(p).unwrap();
    let mut fast = ArmState::new(-0.3, 2.0);
    let mut plain = fast;
    for k in 0..60 {
        let volt = 40.0 * (f64::from(k) * 0.15).sin();
        arm.advance(&mut fast, volt, 0.05, 1e-3).unwrap();
        for _ in 0..50 {
            plain = plain_rk4(&arm, plain, volt, 1e-3);
        }
    }
    assert!(fast.theta.abs() > 1.0);
    assert!(
        (fast.theta - plain.theta).abs() < 1e-12 && (fast.omega - plain.omega).abs() < 1e-12,
        "{fast:?} vs {plain:?}"
    );
}

#[test]
fn kernel_declines_outside_its_regime() {
    let arm = Arm::new(ArmParams::paper()).unwrap();
    let hold = arm.holding_voltage(0.3);
    let at = |theta: f64, omega: f64| ArmState::new(theta, omega);
    for (name, x, volt) in [
        ("at rest", at(0.3, 0.0), hold),
        ("inside the stick band", at(0.3, 5e-4), hold),
        ("reversing within the step", at(0.3, 1e-3), -48.0),
        ("beyond the series", at(0.3, 25.0), 0.0),
    ] {
        assert!(kernel_step(&arm, x, volt).is_none(), "{name}");
    }
    assert!(kernel_step(&arm, at(0.3, 1.0), hold).is_some());
}

#[test]
fn derivative_at_rest_in_band_is_zero() {
    let arm = Arm::new(ArmParams::paper()).unwrap();
    let v = arm.holding_voltage(0.3) + 0.05;
    assert_eq!(arm.derivative(ArmState::at_rest(0.3), v), (0.0, 0.0));
}
