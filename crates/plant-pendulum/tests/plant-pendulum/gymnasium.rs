//! Gymnasium's `Pendulum-v1` against `GymPendulum` and the physical model, on the trajectories that
//! `tests/fixtures/gymnasium_pendulum.py` recorded from Gymnasium itself.

use control_traits::Plant;
use plant_pendulum::{GymPendulum, Pendulum, PendulumParams, PendulumState, SampledPendulum};

const FIXTURE: &str = include_str!("../fixtures/gymnasium_pendulum.csv");

/// One recorded step: trajectory, the state before, the action, the state after, Gymnasium's reward.
struct Row {
    trajectory: usize,
    before: PendulumState,
    u: f64,
    after: PendulumState,
    reward: f64,
}

fn rows() -> Vec<Row> {
    FIXTURE
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("trajectory"))
        .map(|line| {
            let f: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            assert_eq!(f.len(), 8, "{line}");
            Row {
                trajectory: f[0] as usize,
                before: PendulumState::new(f[2], f[3]),
                u: f[4],
                after: PendulumState::new(f[5], f[6]),
                reward: f[7],
            }
        })
        .collect()
}

#[test]
fn the_fixture_covers_the_clips() {
    let rows = rows();
    assert_eq!(rows.len(), 600);
    assert!(
        rows.iter().any(|r| r.u.abs() > 2.0),
        "a torque beyond the limit"
    );
    assert!(
        rows.iter().any(|r| r.after.omega.abs() == 8.0),
        "the speed clip"
    );
}

#[test]
fn every_step_matches_gymnasium_from_its_own_state() {
    let gym = GymPendulum::default();
    let mut worst = 0.0f64;
    for r in rows() {
        let mut s = r.before;
        gym.step(&mut s, r.u).unwrap();
        worst = worst
            .max((s.theta - r.after.theta).abs())
            .max((s.omega - r.after.omega).abs())
            .max((gym.reward(&r.before, r.u) - r.reward).abs());
    }
    // The same operations in the same order: only the platform's `sin` may differ, by an ulp.
    assert!(worst < 1e-13, "largest difference {worst}");
}

#[test]
fn whole_trajectories_replayed_from_their_starts_match_gymnasium() {
    let gym = GymPendulum::default();
    let rows = rows();
    for trajectory in 0..3 {
        let steps: Vec<&Row> = rows.iter().filter(|r| r.trajectory == trajectory).collect();
        let mut s = steps[0].before;
        let mut worst = 0.0f64;
        for r in &steps {
            gym.step(&mut s, r.u).unwrap();
            worst = worst
                .max((s.theta - r.after.theta).abs())
                .max((s.omega - r.after.omega).abs());
        }
        assert!(
            worst < 1e-9,
            "trajectory {trajectory}: largest difference {worst}"
        );
    }
}

#[test]
fn gymnasium_acceleration_is_the_physical_models_for_the_rod() {
    let gym = GymPendulum::default();
    let p = Pendulum::new(PendulumParams::gymnasium()).unwrap();
    for r in rows() {
        let u = p.saturate(r.u);
        let (th, g, m, l) = (r.before.theta, gym.g, gym.m, gym.l);
        let gym_accel = 3.0 * g / (2.0 * l) * th.sin() + 3.0 / (m * l * l) * u;
        let accel = p.derivative(&[th, r.before.omega], u)[1];
        assert!((accel - gym_accel).abs() < 1e-12, "{accel} vs {gym_accel}");
    }
}

#[test]
fn gymnasium_update_converges_to_the_rk4_plant_at_first_order() {
    // Gymnasium's semi-implicit Euler, without its velocity clip, at ever smaller steps, against one RK4 period.
    let plant = SampledPendulum::new(PendulumParams::gymnasium(), 0.5, 100).unwrap();
    let start = PendulumState::new(2.5, 1.0);
    let mut exact = start;
    plant.step(&mut exact, 1.5).unwrap();
    let error = |n: u32| {
        let gym = GymPendulum {
            dt: 0.5 / f64::from(n),
            max_speed: f64::INFINITY,
            ..GymPendulum::default()
        };
        let mut s = start;
        for _ in 0..n {
            gym.step(&mut s, 1.5).unwrap();
        }
        (s.theta - exact.theta)
            .abs()
            .max((s.omega - exact.omega).abs())
    };
    let (e1, e2) = (error(1000), error(2000));
    assert!(e1 < 5e-3, "error {e1}");
    assert!((e1 / e2 - 2.0).abs() < 0.2, "ratio {}", e1 / e2);
}
