//! The pendulum example (`examples/pendulum.rs`) runs end to end on a small budget: a task on another plant,
//! built from public API only, where the CL learner learns to balance.

#[path = "../../examples/pendulum.rs"]
mod pendulum;

#[test]
fn the_learner_balances_the_pendulum_near_the_pd_law() {
    let [cl, pd, zero] = pendulum::compare(5000).expect("the example runs");
    assert!(zero > 1.0, "without torque the pendulum falls: {zero}");
    assert!(
        cl < zero / 100.0,
        "CL learns to balance: {cl} against {zero} without torque"
    );
    assert!(cl < 2.0 * pd, "CL comes near the PD law: {cl} against {pd}");
}

#[test]
fn the_pendulum_rejects_a_non_finite_torque() {
    use control_traits::Plant;
    let task = pendulum::task().expect("a valid task");
    let mut s = pendulum::State {
        theta: 0.1,
        omega: 0.0,
    };
    assert!(task.plant().step(&mut s, f64::NAN).is_err());
}
