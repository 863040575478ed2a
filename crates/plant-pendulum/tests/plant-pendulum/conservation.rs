//! Conserved quantities: energy without damping and torque, energy minus the work of a constant torque, and the
//! energy lost to damping.

use control_traits::Plant;
use plant_pendulum::{PendulumParams, PendulumState, SampledPendulum};

fn relative_drift(params: PendulumParams, torque: f64, start: PendulumState, periods: u32) -> f64 {
    let plant = SampledPendulum::standard(params).unwrap();
    let p = plant.pendulum();
    // The work of a constant torque u over a turn Δθ is u Δθ: E − u θ is conserved.
    let invariant = |s: &PendulumState| p.energy(s) - torque * s.theta;
    let (mut s, e0) = (start, invariant(&start));
    let mut worst = 0.0f64;
    for _ in 0..periods {
        plant.step(&mut s, torque).unwrap();
        worst = worst.max((invariant(&s) - e0).abs());
    }
    worst / p.upright_energy()
}

#[test]
fn energy_is_conserved_without_damping_and_torque() {
    for start in [
        PendulumState::new(3.0, 0.0),
        PendulumState::new(0.1, 6.0),
        PendulumState::new(-1.0, -2.0),
    ] {
        let drift = relative_drift(PendulumParams::gymnasium().conservative(), 0.0, start, 2000);
        assert!(
            drift < 1e-7,
            "{start:?}: relative energy drift {drift} over 100 s"
        );
    }
}

#[test]
fn a_constant_torque_adds_its_work() {
    let params = PendulumParams::point_mass(0.7, 0.4, 9.81, 1.0).conservative();
    let drift = relative_drift(params, 0.8, PendulumState::hanging(), 400);
    assert!(drift < 1e-7, "relative drift of E − u θ {drift}");
}

#[test]
fn damping_dissipates_the_integral_of_b_omega_squared() {
    let params = PendulumParams {
        damping: 0.05,
        ..PendulumParams::gymnasium()
    };
    // Fine periods, so that the trapezoid rule on θ̇² is accurate.
    let plant = SampledPendulum::new(params, 1e-3, 1).unwrap();
    let p = plant.pendulum();
    let mut s = PendulumState::new(0.5, 0.0);
    let e0 = p.energy(&s);
    let mut dissipated = 0.0;
    for _ in 0..5000 {
        let w0 = s.omega;
        plant.step(&mut s, 0.0).unwrap();
        dissipated += params.damping * 0.5 * (w0 * w0 + s.omega * s.omega) * 1e-3;
    }
    let lost = e0 - p.energy(&s);
    assert!(lost > 0.5, "the pendulum lost {lost} J");
    assert!(
        (lost - dissipated).abs() < 1e-5 * lost,
        "lost {lost} J, dissipated {dissipated} J"
    );
}
