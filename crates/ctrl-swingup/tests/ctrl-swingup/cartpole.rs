//! The cart-pole's swing-up and balance: the LQR against SciPy, the closed loop's eigenvalues, and the swing-up
//! from rest hanging reaching and holding the top within Gymnasium's track.

use std::f64::consts::PI;

use control_traits::{Controller, Plant};
use ctrl_lqr::closed_loop_eigenvalues;
use ctrl_lqr::nalgebra::DMatrix;
use ctrl_swingup::{CartPoleSwingUp, CartPoleSwingUpConfig, DesignError};
use plant_cartpole::{CartPoleParams, CartPoleState, GymCartPole, SampledCartPole};

fn gymnasium() -> SampledCartPole {
    SampledCartPole::standard(CartPoleParams::gymnasium()).unwrap()
}

/// What a run shows: when it settled upright and centred for good (s), and how far the cart went (m).
struct Run {
    settled: Option<f64>,
    widest: f64,
}

fn run<P>(plant: &P, controller: &mut CartPoleSwingUp, start: CartPoleState, horizon: f64) -> Run
where
    P: Plant<State = CartPoleState, Input = f64>,
    P::Error: std::fmt::Debug,
{
    let period = 0.02;
    let limit = CartPoleParams::gymnasium().force_limit;
    let (mut s, mut settled, mut widest) = (start, None, 0.0f64);
    for k in 0..(horizon / period).round() as u32 {
        let wrapped = (s.theta + PI).rem_euclid(2.0 * PI) - PI;
        let near =
            wrapped.abs() < 0.05 && s.omega.abs() < 0.1 && s.x.abs() < 0.1 && s.v.abs() < 0.1;
        match (near, settled) {
            (true, None) => settled = Some(f64::from(k) * period),
            (false, Some(_)) => settled = None,
            _ => {}
        }
        let f = controller.act(&s).unwrap();
        assert!(f.abs() <= limit, "request {f} beyond the limit");
        plant.step(&mut s, f).unwrap();
        widest = widest.max(s.x.abs());
    }
    Run { settled, widest }
}

#[test]
fn lqr_gain_matches_scipy() {
    // ctrl-lqr's tests/fixtures/scipy_dlqr.py: Gymnasium's cart-pole linearised upright, period 0.02 s,
    // Q = diag(1, 1, 10, 1), R = 0.1, from SciPy's solve_discrete_are.
    let scipy = [
        -2.776161030306221,
        -5.22236752373354,
        -45.314616738177584,
        -11.738532062784317,
    ];
    let config = CartPoleSwingUpConfig {
        q: [1.0, 1.0, 10.0, 1.0],
        ..CartPoleSwingUpConfig::default()
    };
    let c = CartPoleSwingUp::new(&gymnasium(), config).unwrap();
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
    let plant = gymnasium();
    let c = CartPoleSwingUp::new(&plant, CartPoleSwingUpConfig::default()).unwrap();
    let lin = plant.cartpole().linearize_upright();
    let sys = ctrl_lqr::zero_order_hold(
        &DMatrix::from_fn(4, 4, |i, j| lin.a[i][j]),
        &DMatrix::from_fn(4, 1, |i, _| lin.b[i]),
        plant.period(),
    )
    .unwrap();
    let eig = closed_loop_eigenvalues(&sys.a, &sys.b, c.lqr().gain());
    assert!(eig.iter().all(|z| z.norm() < 0.99), "{eig:?}");
    assert!(
        sys.a.complex_eigenvalues().iter().any(|z| z.norm() > 1.05),
        "the open loop is unstable"
    );
    // The saturated LQR settles the nonlinear plant from the edge of its switching region.
    let mut c = c;
    for start in [
        CartPoleState::new(0.0, 0.0, 0.25, 0.0),
        CartPoleState::new(0.5, -0.5, -0.2, 0.5),
    ] {
        assert!(c.balancing(&start));
        let r = run(&plant, &mut c, start, 20.0);
        assert!(
            r.settled.is_some_and(|t| t < 10.0),
            "{start:?}: settled at {:?}",
            r.settled
        );
    }
}

#[test]
fn swing_up_reaches_and_holds_the_top_from_rest_within_the_track() {
    let plant = gymnasium();
    let mut c = CartPoleSwingUp::new(&plant, CartPoleSwingUpConfig::default()).unwrap();
    // Upright and centred within 10 s of rest hanging, held to 30 s, the cart within Gymnasium's ±2.4 m.
    let r = run(&plant, &mut c, CartPoleState::hanging(), 30.0);
    assert!(
        r.settled.is_some_and(|t| t <= 10.0),
        "settled at {:?}",
        r.settled
    );
    assert!(
        r.widest < 2.4,
        "the cart went {} m from the origin",
        r.widest
    );
}

#[test]
fn swing_up_works_from_other_starts() {
    let plant = gymnasium();
    let mut c = CartPoleSwingUp::new(&plant, CartPoleSwingUpConfig::default()).unwrap();
    // Starts outside the tuning grid of examples/tune_cartpole.rs (moving carts, other angles and velocities).
    for start in [
        CartPoleState::new(0.3, 0.0, PI, 0.0),
        CartPoleState::new(-0.3, 0.5, PI - 0.5, 0.0),
        CartPoleState::new(0.0, 0.0, 2.0, 3.0),
        CartPoleState::new(0.0, -1.0, -PI / 2.0, -2.0),
        CartPoleState::new(0.8, 0.3, 0.8, 1.0),
        CartPoleState::new(-0.2, -0.4, -2.0, 4.5),
    ] {
        let r = run(&plant, &mut c, start, 30.0);
        assert!(
            r.settled.is_some_and(|t| t <= 15.0),
            "{start:?}: settled at {:?}",
            r.settled
        );
        assert!(r.widest < 2.4, "{start:?}: the cart went {} m", r.widest);
    }
}

#[test]
fn the_same_controller_swings_gymnasiums_cart_pole_up() {
    let mut c = CartPoleSwingUp::new(&gymnasium(), CartPoleSwingUpConfig::default()).unwrap();
    let r = run(
        &GymCartPole::default(),
        &mut c,
        CartPoleState::hanging(),
        30.0,
    );
    assert!(
        r.settled.is_some_and(|t| t <= 10.0),
        "settled at {:?}",
        r.settled
    );
    assert!(r.widest < 2.4, "the cart went {} m", r.widest);
}

#[test]
fn bad_settings_are_refused() {
    let ok = CartPoleSwingUpConfig::default();
    for (config, field) in [
        (CartPoleSwingUpConfig { r: -1.0, ..ok }, "r"),
        (
            CartPoleSwingUpConfig {
                pump_acceleration: 0.0,
                ..ok
            },
            "pump_acceleration",
        ),
        (
            CartPoleSwingUpConfig {
                centring_velocity: f64::NAN,
                ..ok
            },
            "centring_velocity",
        ),
    ] {
        let e = CartPoleSwingUp::new(&gymnasium(), config).unwrap_err();
        assert!(
            matches!(e, DesignError::Setting { field: f, .. } if f == field),
            "{e}"
        );
    }
    let no_centring = CartPoleSwingUpConfig {
        centring_position: 0.0,
        centring_velocity: 0.0,
        ..ok
    };
    assert!(CartPoleSwingUp::new(&gymnasium(), no_centring).is_ok());
}
