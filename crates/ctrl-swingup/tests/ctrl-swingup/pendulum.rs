//! The pendulum's swing-up and balance: the LQR against SciPy, the closed loop's eigenvalues, and the swing-up from
//! rest reaching and holding the top under a torque limit below the gravity torque.

use control_traits::{Controller, Plant};
use ctrl_lqr::nalgebra::DMatrix;
use ctrl_lqr::{closed_loop_eigenvalues, zero_order_hold};
use ctrl_swingup::{DesignError, PendulumSwingUp, PendulumSwingUpConfig};
use plant_pendulum::{GymPendulum, PendulumParams, PendulumState, SampledPendulum, wrap_angle};

fn rod() -> SampledPendulum {
    SampledPendulum::standard(PendulumParams::gymnasium()).unwrap()
}

/// The first control period (s) from which the pendulum stays within `tolerance` of upright at rest until `horizon`
/// seconds, or `None`; also checks that no request exceeds the torque limit.
fn settle_time<P>(
    plant: &P,
    controller: &mut PendulumSwingUp,
    start: PendulumState,
    horizon: f64,
) -> Option<f64>
where
    P: Plant<State = PendulumState, Input = f64>,
    P::Error: std::fmt::Debug,
{
    let period = 0.05;
    let limit = PendulumParams::gymnasium().torque_limit;
    let mut s = start;
    let mut settled: Option<f64> = None;
    let steps = (horizon / period).round() as u32;
    for k in 0..steps {
        let near = wrap_angle(s.theta).abs() < 0.05 && s.omega.abs() < 0.1;
        match (near, settled) {
            (true, None) => settled = Some(f64::from(k) * period),
            (false, Some(_)) => settled = None,
            _ => {}
        }
        let u = controller.act(&s).unwrap();
        assert!(u.abs() <= limit, "request {u} beyond the limit");
        plant.step(&mut s, u).unwrap();
    }
    settled
}

#[test]
fn the_torque_limit_is_below_the_gravity_torque() {
    let p = PendulumParams::gymnasium();
    assert!(
        p.torque_limit < p.gravity_torque() / 2.0,
        "2 N·m against 5 N·m"
    );
}

#[test]
fn lqr_gain_matches_scipy() {
    // ctrl-lqr's tests/fixtures/scipy_dlqr.py: the same rod, period, Q = diag(10, 1) and R = 0.1, from SciPy's
    // solve_discrete_are.
    let scipy = [12.960051588399352, 3.5898737739180113];
    let config = PendulumSwingUpConfig {
        r: 0.1,
        ..PendulumSwingUpConfig::default()
    };
    let c = PendulumSwingUp::new(&rod(), config).unwrap();
    for (i, expected) in scipy.into_iter().enumerate() {
        let k = c.lqr().gain()[i];
        assert!(
            (k / expected - 1.0).abs() < 1e-9,
            "K[{i}] = {k}, SciPy {expected}"
        );
    }
}

#[test]
fn the_balancing_loop_is_stable() {
    let plant = rod();
    let c = PendulumSwingUp::new(&plant, PendulumSwingUpConfig::default()).unwrap();
    // The eigenvalues from an independent construction of the sampled linear model: A_d, B_d in closed form.
    let (a, beta, t) = (15.0f64, 3.0, plant.period());
    let w = a.sqrt();
    let (ch, sh) = ((w * t).cosh(), (w * t).sinh());
    let ad = DMatrix::from_row_slice(2, 2, &[ch, sh / w, w * sh, ch]);
    let bd = DMatrix::from_row_slice(2, 1, &[beta * (ch - 1.0) / a, beta * sh / w]);
    let lin = plant.pendulum().linearize_upright();
    let sys = zero_order_hold(
        &DMatrix::from_fn(2, 2, |i, j| lin.a[i][j]),
        &DMatrix::from_fn(2, 1, |i, _| lin.b[i]),
        t,
    )
    .unwrap();
    assert!((&sys.a - &ad).amax() < 1e-13 && (&sys.b - &bd).amax() < 1e-13);
    let eig = closed_loop_eigenvalues(&ad, &bd, c.lqr().gain());
    assert!(eig.iter().all(|z| z.norm() < 0.95), "{eig:?}");
    assert!(
        (c.closed_loop_radius() - eig.iter().map(|z| z.norm()).fold(0.0, f64::max)).abs() < 1e-12
    );
    // Open loop, the upright is unstable: exp(√15 · 0.05) ≈ 1.21.
    assert!(ad.complex_eigenvalues().iter().any(|z| z.norm() > 1.2));
}

#[test]
fn lqr_holds_the_nonlinear_pendulum_from_the_edge_of_its_region() {
    let plant = rod();
    let mut c = PendulumSwingUp::new(&plant, PendulumSwingUpConfig::default()).unwrap();
    for start in [
        PendulumState::new(0.45, 0.0),
        PendulumState::new(-0.45, 0.0),
        PendulumState::new(0.3, -1.0),
        PendulumState::new(2.0 * std::f64::consts::PI - 0.2, 0.5),
    ] {
        assert!(c.balancing(&start));
        let settled = settle_time(&plant, &mut c, start, 10.0);
        assert!(
            settled.is_some_and(|t| t < 3.0),
            "{start:?}: settled at {settled:?}"
        );
    }
}

#[test]
fn swing_up_reaches_and_holds_the_top_from_rest() {
    let plant = rod();
    let mut c = PendulumSwingUp::new(&plant, PendulumSwingUpConfig::default()).unwrap();
    // Within 5 s of starting at rest hanging, and held for the 25 s after.
    let settled = settle_time(&plant, &mut c, PendulumState::hanging(), 30.0);
    assert!(settled.is_some_and(|t| t <= 5.0), "settled at {settled:?}");
}

#[test]
fn swing_up_works_from_any_start() {
    let plant = rod();
    let mut c = PendulumSwingUp::new(&plant, PendulumSwingUpConfig::default()).unwrap();
    for theta in [std::f64::consts::PI, 2.0, -2.0, 1.0, -1.0] {
        for omega in [-4.0, 0.0, 3.0] {
            let start = PendulumState::new(theta, omega);
            let settled = settle_time(&plant, &mut c, start, 20.0);
            assert!(
                settled.is_some_and(|t| t <= 10.0),
                "{start:?}: settled at {settled:?}"
            );
        }
    }
}

#[test]
fn the_lqr_alone_cannot_lift_it() {
    // Without the swing-up, the saturated LQR from rest hanging never reaches the top.
    let plant = rod();
    let c = PendulumSwingUp::new(&plant, PendulumSwingUpConfig::default()).unwrap();
    let mut s = PendulumState::new(std::f64::consts::PI - 1e-3, 0.0);
    let mut closest = f64::INFINITY;
    for _ in 0..600 {
        let u = c.balance_torque(&s);
        plant.step(&mut s, u).unwrap();
        closest = closest.min(wrap_angle(s.theta).abs());
    }
    assert!(closest > 1.0, "came within {closest} rad of upright");
}

#[test]
fn the_same_controller_swings_gymnasiums_pendulum_up() {
    // Gymnasium's update is a cruder model of the same rod; the controller designed on the RK4 plant handles it.
    let mut c = PendulumSwingUp::new(&rod(), PendulumSwingUpConfig::default()).unwrap();
    let settled = settle_time(
        &GymPendulum::default(),
        &mut c,
        PendulumState::hanging(),
        30.0,
    );
    assert!(settled.is_some_and(|t| t <= 5.0), "settled at {settled:?}");
}

#[test]
fn bad_settings_are_refused() {
    let ok = PendulumSwingUpConfig::default();
    for (config, field) in [
        (PendulumSwingUpConfig { r: 0.0, ..ok }, "r"),
        (
            PendulumSwingUpConfig {
                q: [f64::NAN, 1.0],
                ..ok
            },
            "q[0]",
        ),
        (
            PendulumSwingUpConfig {
                switch_angle: -0.1,
                ..ok
            },
            "switch_angle",
        ),
    ] {
        let e = PendulumSwingUp::new(&rod(), config).unwrap_err();
        assert!(
            matches!(e, DesignError::Setting { field: f, .. } if f == field),
            "{e}"
        );
    }
}
