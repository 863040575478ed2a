//! The linearised model agrees with the simulation for small signals.

use plant_dcmotor::{Arm, ArmParams, ArmState};

#[test]
fn parameters_at_the_horizontal() {
    let arm = Arm::new(ArmParams::paper()).unwrap();
    let lin = arm.linearize(0.0);
    let kn = 60.3e-3 * 100.0;
    assert!((lin.gain() - 1.0 / kn).abs() < 1e-12);
    assert!(
        (lin.time_constant() - 0.0843).abs() < 5e-4,
        "tau {}",
        lin.time_constant()
    );
    assert!(lin.stiffness.abs() < 1e-12);
    let [p1, p2] = lin.poles();
    assert!(p1.0.abs() < 1e-9 && (p2.0 + 1.0 / lin.time_constant()).abs() < 1e-9);
    assert!((lin.friction_band - 1.16 * 60.3e-3 * 69e-3 / 60.3e-3).abs() < 1e-12);
    // Integrator plus lag: −90° at low frequency, −135° at 1/τ.
    let (_, phase) = lin.frequency_response(1.0 / lin.time_constant());
    assert!((phase + 0.75 * std::f64::consts::PI).abs() < 1e-3);
}

#[test]
fn gravity_stiffness_sign() {
    let arm = Arm::new(ArmParams::paper()).unwrap();
    // Below the horizontal gravity restores, above it destabilises.
    assert!(arm.linearize(-0.5).stiffness > 0.0);
    let up = arm.linearize(0.5);
    assert!(up.stiffness < 0.0 && up.poles()[0].0 > 0.0);
}

#[test]
fn small_step_matches_the_linear_response() {
    // Friction off, at θ = 0: a 0.05 V step over the holding voltage.
    let mut p = ArmParams::paper();
    p.motor.friction_torque = 0.0;
    let arm = Arm::new(p).unwrap();
    let lin = arm.linearize(0.0);
    let dv = 0.05;
    let mut s = ArmState::at_rest(0.0);
    let (k, tau) = (lin.gain(), lin.time_constant());
    for i in 1..=10 {
        arm.advance(&mut s, lin.holding_voltage + dv, 0.05, 1e-3)
            .unwrap();
        let t = 0.05 * f64::from(i);
        let theta = k * dv * (t - tau * (1.0 - (-t / tau).exp()));
        // Second-order effect of gravity: relative error of the order of θ itself.
        assert!(
            (s.theta - theta).abs() < 0.05 * theta.abs() + 1e-12,
            "t {t}: {} vs {theta}",
            s.theta
        );
    }
}
