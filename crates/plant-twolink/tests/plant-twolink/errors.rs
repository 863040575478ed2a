//! Bad parameters and inputs are errors; saturation is silent; a refused step leaves the state unchanged.

use control_traits::Plant;
use plant_twolink::{Link, ParamError, SampledTwoLink, StepError, TwoLinkParams, TwoLinkState};

#[test]
fn bad_parameters_are_named() {
    let ok = TwoLinkParams::standard();
    let with = |i: usize, f: fn(&mut Link)| {
        let mut p = ok;
        f(&mut p.links[i]);
        p
    };
    for (params, what) in [
        (with(0, |l| l.mass = 0.0), "links[0].mass"),
        (with(1, |l| l.com_distance = 0.5), "links[1].com_distance"),
        (with(1, |l| l.friction = -0.1), "links[1].friction"),
        (
            with(0, |l| l.torque_limit = f64::NAN),
            "links[0].torque_limit",
        ),
        (
            TwoLinkParams {
                gravity: -1.0,
                ..ok
            },
            "gravity",
        ),
    ] {
        let e = SampledTwoLink::standard(params).unwrap_err();
        assert!(e.to_string().contains(what), "{what}: {e}");
    }
    let massless_tip = with(1, |l| {
        l.com_distance = 0.0;
        l.inertia = 0.0;
    });
    assert_eq!(
        SampledTwoLink::standard(massless_tip),
        Err(ParamError::SingularMassMatrix)
    );
    assert_eq!(
        SampledTwoLink::new(ok, 0.01, 0),
        Err(ParamError::NoSubsteps)
    );
    assert!(SampledTwoLink::standard(ok.conservative()).is_ok());
}

#[test]
fn torques_saturate_silently_per_joint() {
    let plant = SampledTwoLink::standard(TwoLinkParams::standard()).unwrap();
    let start = TwoLinkState::new([0.1, 0.2], [0.3, 0.4]);
    let (mut a, mut b) = (start, start);
    plant.step(&mut a, [40.0, -20.0]).unwrap();
    plant.step(&mut b, [1e4, -1e4]).unwrap();
    assert_eq!(a, b);
}

#[test]
fn non_finite_inputs_are_refused_and_leave_the_state() {
    let plant = SampledTwoLink::standard(TwoLinkParams::standard()).unwrap();
    let start = TwoLinkState::new([0.1, 0.2], [0.3, 0.4]);
    let mut s = start;
    assert!(matches!(
        plant.step(&mut s, [0.0, f64::NAN]),
        Err(StepError::NonFiniteTorque { .. })
    ));
    assert_eq!(s, start);
    let mut bad = TwoLinkState::new([f64::NAN, 0.0], [0.0, 0.0]);
    assert!(matches!(
        plant.step(&mut bad, [0.0, 0.0]),
        Err(StepError::NonFiniteState { .. })
    ));
    let mut huge = TwoLinkState::new([0.0, 1.0], [1e200, 0.0]);
    let before = huge;
    assert!(matches!(
        plant.step(&mut huge, [0.0, 0.0]),
        Err(StepError::Diverged { .. })
    ));
    assert_eq!(huge, before);
}
