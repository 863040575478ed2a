//! Bad parameters and inputs are errors; saturation is silent; a refused step leaves the state unchanged.

use control_traits::Plant;
use plant_cartpole::{
    CartPoleParams, CartPoleState, GymCartPole, ParamError, SampledCartPole, StepError,
};

#[test]
fn bad_parameters_are_named() {
    let ok = CartPoleParams::gymnasium();
    for (params, what) in [
        (
            CartPoleParams {
                cart_mass: 0.0,
                ..ok
            },
            "cart_mass",
        ),
        (
            CartPoleParams {
                pole_inertia: -1.0,
                ..ok
            },
            "pole_inertia",
        ),
        (
            CartPoleParams {
                gravity: f64::NAN,
                ..ok
            },
            "gravity",
        ),
        (
            CartPoleParams {
                force_limit: -1.0,
                ..ok
            },
            "force_limit",
        ),
    ] {
        let e = SampledCartPole::standard(params).unwrap_err();
        assert!(e.to_string().contains(what), "{e}");
    }
    assert_eq!(
        SampledCartPole::new(ok, 0.02, 0),
        Err(ParamError::NoSubsteps)
    );
    assert!(SampledCartPole::new(ok, 0.0, 1).is_err());
    assert!(SampledCartPole::standard(ok.unlimited()).is_ok());
}

#[test]
fn force_saturates_silently() {
    let plant = SampledCartPole::standard(CartPoleParams::gymnasium()).unwrap();
    let start = CartPoleState::new(0.1, 0.2, 0.3, 0.4);
    let (mut a, mut b) = (start, start);
    plant.step(&mut a, -10.0).unwrap();
    plant.step(&mut b, -1e6).unwrap();
    assert_eq!(a, b);
    let gym = GymCartPole::default();
    let (mut a, mut b) = (start, start);
    gym.step(&mut a, gym.force(0)).unwrap();
    gym.step(&mut b, -1e6).unwrap();
    assert_eq!(a, b);
}

#[test]
fn non_finite_inputs_are_refused_and_leave_the_state() {
    let plant = SampledCartPole::standard(CartPoleParams::gymnasium()).unwrap();
    let gym = GymCartPole::default();
    let start = CartPoleState::new(0.1, 0.2, 0.3, 0.4);
    for force in [f64::NAN, f64::NEG_INFINITY] {
        let mut s = start;
        assert!(matches!(
            plant.step(&mut s, force),
            Err(StepError::NonFiniteForce { .. })
        ));
        assert!(matches!(
            gym.step(&mut s, force),
            Err(StepError::NonFiniteForce { .. })
        ));
        assert_eq!(s, start);
    }
    let mut bad = CartPoleState::new(0.0, f64::INFINITY, 0.0, 0.0);
    assert!(matches!(
        plant.step(&mut bad, 0.0),
        Err(StepError::NonFiniteState { .. })
    ));
    let mut huge = CartPoleState::new(0.0, 0.0, 1.0, 1e200);
    let before = huge;
    assert!(matches!(
        plant.step(&mut huge, 0.0),
        Err(StepError::Diverged { .. })
    ));
    assert_eq!(huge, before);
}
