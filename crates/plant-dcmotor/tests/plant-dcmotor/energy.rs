//! Without back-EMF, friction and input the arm is a conservative pendulum:
//! `E = ½ (n² J_R + m l²) θ̇² + m l g sin θ` is conserved to the integrator's accuracy.

use plant_dcmotor::{Arm, ArmParams, ArmState};

fn energy(p: &ArmParams, s: ArmState) -> f64 {
    0.5 * p.joint_inertia() * s.omega * s.omega + p.mass * p.length * p.gravity * s.theta.sin()
}

/// Largest energy deviation over 10 s, relative to `m l g`.
fn max_drift(dt: f64) -> f64 {
    let mut p = ArmParams::paper();
    p.back_emf = false;
    p.motor.friction_torque = 0.0;
    let arm = Arm::new(p).unwrap();
    let mut s = ArmState::new(0.5, 1.0);
    let e0 = energy(&p, s);
    let mut worst = 0.0f64;
    for _ in 0..200 {
        arm.advance(&mut s, 0.0, 0.05, dt).unwrap();
        worst = worst.max((energy(&p, s) - e0).abs());
    }
    worst / (p.mass * p.length * p.gravity)
}

#[test]
fn energy_is_conserved_to_rk4_accuracy() {
    let d1 = max_drift(1e-3);
    let d2 = max_drift(2e-3);
    assert!(d1 < 1e-9, "relative drift {d1}");
    // RK4's energy error scales like dt⁴.
    assert!(d2 / d1 > 10.0, "drift ratio {}", d2 / d1);
}

#[test]
fn pendulum_actually_swings() {
    // Guard against a vacuous conservation test: the arm must move through a large angle.
    let mut p = ArmParams::paper();
    p.back_emf = false;
    p.motor.friction_torque = 0.0;
    let arm = Arm::new(p).unwrap();
    let mut s = ArmState::new(0.5, 1.0);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for _ in 0..200 {
        arm.advance(&mut s, 0.0, 0.05, 1e-3).unwrap();
        lo = lo.min(s.theta);
        hi = hi.max(s.theta);
    }
    assert!(hi - lo > 3.0, "swing {lo}..{hi}");
}
