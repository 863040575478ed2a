//! Energy: conserved without torque and friction; its rate is `q̇ᵀ (τ − B q̇)`; friction dissipates `∫ q̇ᵀ B q̇ dt`.

use control_traits::Plant;
use plant_twolink::{SampledTwoLink, TwoLink, TwoLinkParams, TwoLinkState};

/// The largest relative energy drift over 20 s without torque and friction, at `substeps` RK4 steps per period.
fn drift(start: TwoLinkState, substeps: u32) -> f64 {
    let plant = SampledTwoLink::new(
        TwoLinkParams::standard().conservative(),
        SampledTwoLink::PERIOD,
        substeps,
    )
    .unwrap();
    let arm = plant.arm();
    let scale = arm.potential_energy([std::f64::consts::FRAC_PI_2, 0.0]);
    let e0 = arm.energy(&start);
    let mut s = start;
    let mut worst = 0.0f64;
    for _ in 0..2000 {
        plant.step(&mut s, [0.0, 0.0]).unwrap();
        worst = worst.max((arm.energy(&s) - e0).abs() / scale);
    }
    worst
}

#[test]
fn energy_is_conserved_without_torque_and_friction() {
    for start in [
        TwoLinkState::at_rest([0.0, 0.0]),
        TwoLinkState::new([1.0, -2.0], [3.0, -4.0]),
        TwoLinkState::new([-1.2, 0.3], [0.0, 9.0]),
    ] {
        let coarse = drift(start, SampledTwoLink::SUBSTEPS);
        assert!(
            coarse < 1e-5,
            "{start:?}: relative energy drift {coarse} over 20 s"
        );
        // What drift there is, is the integrator's: four times finer steps shrink it a hundredfold.
        let fine = drift(start, 4 * SampledTwoLink::SUBSTEPS);
        assert!(
            fine < coarse / 100.0 + 1e-12,
            "{start:?}: drift {fine} with finer steps"
        );
    }
}

#[test]
fn energy_rate_is_the_power_of_torque_and_friction() {
    let arm = TwoLink::new(TwoLinkParams::standard()).unwrap();
    let tau = [5.0, -2.0];
    for (q, qd) in [([0.3, -1.1], [0.7, 2.0]), ([-1.5, 2.5], [-3.0, 1.0])] {
        let z = TwoLinkState::new(q, qd).to_array();
        let dz = arm.derivative(&z, tau);
        let h = 1e-6;
        let at = |sign: f64| {
            arm.energy(&TwoLinkState::from_array(std::array::from_fn(|i| {
                z[i] + sign * h * dz[i]
            })))
        };
        let rate = (at(1.0) - at(-1.0)) / (2.0 * h);
        let f = arm.friction(qd);
        let power = qd[0] * (tau[0] - f[0]) + qd[1] * (tau[1] - f[1]);
        assert!(
            (rate - power).abs() < 1e-6 * power.abs().max(1.0),
            "dE/dt {rate} vs {power}"
        );
    }
}

#[test]
fn friction_dissipates_its_integral() {
    let params = TwoLinkParams::standard();
    let plant = SampledTwoLink::new(params, 1e-3, 1).unwrap();
    let arm = plant.arm();
    let mut s = TwoLinkState::at_rest([0.0, 0.0]);
    let e0 = arm.energy(&s);
    let mut dissipated = 0.0;
    let power = |s: &TwoLinkState| {
        let f = arm.friction(s.qd);
        s.qd[0] * f[0] + s.qd[1] * f[1]
    };
    for _ in 0..3000 {
        let before = power(&s);
        plant.step(&mut s, [0.0, 0.0]).unwrap();
        dissipated += 0.5 * (before + power(&s)) * 1e-3;
    }
    let lost = e0 - arm.energy(&s);
    assert!(lost > 1.0, "the arm lost {lost} J");
    assert!(
        (lost - dissipated).abs() < 1e-4 * lost,
        "lost {lost} J, dissipated {dissipated} J"
    );
}
