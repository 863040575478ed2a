//! With gravity and friction off, a constant voltage gives a first-order velocity response:
//! the simulation must match the closed form, and converge at the integrator's order.

use plant_dcmotor::{Arm, ArmParams, ArmState, Euler, Heun, Integrator, Rk4};

const VOLT: f64 = 24.0;
const T: f64 = 0.4;
const START: ArmState = ArmState::new(0.1, -0.5);

/// θ(t), θ̇(t) of `J θ̈ = (n k_M / R)(V − k_M n θ̇)`.
fn closed_form(p: &ArmParams, t: f64) -> ArmState {
    let kn = p.motor.torque_constant * p.gear_ratio;
    let tau = p.motor.terminal_resistance * p.joint_inertia() / (kn * kn);
    let w_inf = VOLT / kn;
    let decay = (-t / tau).exp();
    ArmState::new(
        START.theta + w_inf * t - (w_inf - START.omega) * tau * (1.0 - decay),
        w_inf + (START.omega - w_inf) * decay,
    )
}

/// Largest error in θ and in θ̇ over the trajectory, sampled every 20 ms.
fn errors<I: Integrator>(integ: &I, dt: f64) -> (f64, f64) {
    let p = ArmParams::paper().without_gravity_and_friction();
    let arm = Arm::new(p).unwrap();
    let mut s = START;
    let (mut eth, mut ew) = (0.0f64, 0.0f64);
    let mut t = 0.0;
    for k in 1..=20 {
        t = arm
            .advance_with(integ, &mut s, VOLT, t, T / 20.0, dt)
            .unwrap();
        let exact = closed_form(&p, f64::from(k) * T / 20.0);
        eth = eth.max((s.theta - exact.theta).abs());
        ew = ew.max((s.omega - exact.omega).abs());
    }
    (eth, ew)
}

fn check_order<I: Integrator>(integ: &I, coarse: f64) {
    let (th1, w1) = errors(integ, coarse);
    let (th2, w2) = errors(integ, coarse / 2.0);
    let expected = 2f64.powi(integ.order() as i32);
    for (what, ratio) in [("theta", th1 / th2), ("omega", w1 / w2)] {
        assert!(
            (ratio / expected - 1.0).abs() < 0.2,
            "order {}: {what} error ratio {ratio}, expected {expected}",
            integ.order()
        );
    }
}

#[test]
fn rk4_matches_closed_form_at_the_paper_step() {
    let (eth, ew) = errors(&Rk4, 1e-3);
    assert!(
        eth < 1e-9 && ew < 1e-8,
        "theta error {eth}, omega error {ew}"
    );
}

#[test]
fn rk4_converges_at_fourth_order() {
    check_order(&Rk4, 4e-3);
}

#[test]
fn heun_and_euler_converge_at_their_orders() {
    check_order(&Heun, 2e-3);
    check_order(&Euler, 1e-3);
}
