//! Gymnasium's `CartPole-v1` against `GymCartPole` and the physical model, on the trajectories that
//! `tests/fixtures/gymnasium_cartpole.py` recorded from Gymnasium itself.

use control_traits::Plant;
use plant_cartpole::{CartPole, CartPoleParams, CartPoleState, GymCartPole, GymIntegrator};

const FIXTURE: &str = include_str!("../fixtures/gymnasium_cartpole.csv");

/// One recorded step.
struct Row {
    trajectory: usize,
    integrator: GymIntegrator,
    before: CartPoleState,
    action: usize,
    after: CartPoleState,
    terminated: bool,
}

fn rows() -> Vec<Row> {
    FIXTURE
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("trajectory"))
        .map(|line| {
            let f: Vec<&str> = line.split(',').collect();
            assert_eq!(f.len(), 13, "{line}");
            let n = |i: usize| -> f64 { f[i].parse().unwrap() };
            Row {
                trajectory: f[0].parse().unwrap(),
                integrator: match f[2] {
                    "euler" => GymIntegrator::Euler,
                    "semi-implicit" => GymIntegrator::SemiImplicitEuler,
                    other => panic!("integrator {other}"),
                },
                before: CartPoleState::new(n(3), n(4), n(5), n(6)),
                action: f[7].parse().unwrap(),
                after: CartPoleState::new(n(8), n(9), n(10), n(11)),
                terminated: f[12] == "1",
            }
        })
        .collect()
}

fn gym(integrator: GymIntegrator) -> GymCartPole {
    GymCartPole {
        integrator,
        ..GymCartPole::default()
    }
}

fn gap(a: &CartPoleState, b: &CartPoleState) -> f64 {
    a.to_array()
        .iter()
        .zip(b.to_array())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn the_fixture_covers_both_integrators_and_every_angle() {
    let rows = rows();
    assert_eq!(rows.len(), 480);
    assert!(
        rows.iter()
            .any(|r| r.integrator == GymIntegrator::SemiImplicitEuler)
    );
    assert!(rows.iter().any(|r| r.terminated) && rows.iter().any(|r| !r.terminated));
    let cos: Vec<f64> = rows.iter().map(|r| r.after.theta.cos()).collect();
    assert!(cos.iter().any(|c| *c < -0.99) && cos.iter().any(|c| *c > 0.99));
}

#[test]
fn every_step_matches_gymnasium_from_its_own_state() {
    let mut worst = 0.0f64;
    for r in rows() {
        let g = gym(r.integrator);
        let mut s = r.before;
        g.step(&mut s, g.force(r.action)).unwrap();
        worst = worst.max(gap(&s, &r.after));
        assert_eq!(g.terminated(&s), r.terminated, "{:?}", r.after);
    }
    assert!(worst < 1e-13, "largest difference {worst}");
}

#[test]
fn whole_trajectories_replayed_from_their_starts_match_gymnasium() {
    let rows = rows();
    for trajectory in 0..4 {
        let steps: Vec<&Row> = rows.iter().filter(|r| r.trajectory == trajectory).collect();
        let g = gym(steps[0].integrator);
        let mut s = steps[0].before;
        let mut worst = 0.0f64;
        for r in &steps {
            g.step(&mut s, g.force(r.action)).unwrap();
            worst = worst.max(gap(&s, &r.after));
        }
        assert!(
            worst < 1e-9,
            "trajectory {trajectory}: largest difference {worst}"
        );
    }
}

#[test]
fn gymnasium_accelerations_are_the_physical_models_for_the_uniform_pole() {
    let cp = CartPole::new(CartPoleParams::gymnasium()).unwrap();
    let g = GymCartPole::default();
    for r in rows() {
        // One explicit Euler step of tau from the recorded state recovers Gymnasium's accelerations.
        if r.integrator != GymIntegrator::Euler {
            continue;
        }
        let xacc = (r.after.v - r.before.v) / g.tau;
        let thacc = (r.after.omega - r.before.omega) / g.tau;
        let (x, t) = cp.accelerations(r.before.theta, r.before.omega, g.force(r.action));
        assert!(
            (x - xacc).abs() < 1e-9 * (1.0 + xacc.abs()),
            "ẍ {x} vs {xacc}"
        );
        assert!(
            (t - thacc).abs() < 1e-9 * (1.0 + thacc.abs()),
            "θ̈ {t} vs {thacc}"
        );
    }
}
