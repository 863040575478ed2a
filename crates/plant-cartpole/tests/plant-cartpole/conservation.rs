//! Conserved quantities: energy and horizontal momentum without force; under a constant force, momentum grows as
//! `F t` and `E − F x` is conserved.

use control_traits::Plant;
use plant_cartpole::{CartPoleParams, CartPoleState, SampledCartPole};

fn point_mass_pole() -> CartPoleParams {
    CartPoleParams {
        cart_mass: 0.7,
        pole_mass: 0.3,
        com_distance: 0.4,
        pole_inertia: 0.0,
        gravity: 9.81,
        force_limit: 5.0,
    }
}

/// The largest relative energy drift and absolute momentum drift over 100 s without force.
fn drift(params: CartPoleParams, start: CartPoleState, substeps: u32) -> (f64, f64) {
    let plant = SampledCartPole::new(params, SampledCartPole::PERIOD, substeps).unwrap();
    let cp = plant.cartpole();
    let (e0, p0) = (cp.energy(&start), cp.momentum(&start));
    let scale = params.pole_mass * params.gravity * params.com_distance;
    let mut s = start;
    let (mut de, mut dp) = (0.0f64, 0.0f64);
    for _ in 0..5000 {
        plant.step(&mut s, 0.0).unwrap();
        de = de.max((cp.energy(&s) - e0).abs() / scale);
        dp = dp.max((cp.momentum(&s) - p0).abs());
    }
    (de, dp)
}

#[test]
fn energy_and_momentum_are_conserved_without_force() {
    for params in [CartPoleParams::gymnasium(), point_mass_pole()] {
        for start in [
            CartPoleState::new(0.0, 0.0, 0.1, 0.0),
            CartPoleState::new(1.0, -0.5, 2.5, 4.0),
            CartPoleState::new(0.0, 2.0, -1.0, -8.0),
        ] {
            let (de, dp) = drift(params, start, SampledCartPole::SUBSTEPS);
            assert!(
                de < 1e-5,
                "{start:?}: relative energy drift {de} over 100 s"
            );
            assert!(dp < 1e-5, "{start:?}: momentum drift {dp} over 100 s");
            // What drift there is, is the integrator's: four times finer steps shrink it a hundredfold.
            let (fine_de, fine_dp) = drift(params, start, 4 * SampledCartPole::SUBSTEPS);
            assert!(
                fine_de < de / 100.0 + 1e-12,
                "{start:?}: energy drift {fine_de} with finer steps"
            );
            assert!(
                fine_dp < dp / 100.0 + 1e-13,
                "{start:?}: momentum drift {fine_dp} with finer steps"
            );
        }
    }
}

#[test]
fn a_constant_force_adds_its_impulse_and_its_work() {
    let force = 3.0;
    let plant = SampledCartPole::standard(point_mass_pole()).unwrap();
    let cp = plant.cartpole();
    let mut s = CartPoleState::hanging();
    let (e0, p0) = (cp.energy(&s), cp.momentum(&s));
    for k in 1..=100 {
        plant.step(&mut s, force).unwrap();
        let t = f64::from(k) * plant.period();
        let impulse = cp.momentum(&s) - p0;
        assert!(
            (impulse - force * t).abs() < 1e-9,
            "impulse {impulse} at {t} s"
        );
        let work = cp.energy(&s) - e0;
        assert!(
            (work - force * s.x).abs() < 1e-7,
            "work {work} at {t} s, F x = {}",
            force * s.x
        );
    }
}
