//! The ultimate-gain search against plants whose ultimate point is known analytically.

use std::f64::consts::{PI, TAU};

use crate::common::{DelayedIntegrator, third_order_lag, third_order_p_experiment};
use ctrl_pid::{
    ExperimentTrace, TuneError, UltimateGain, UltimateGainOptions, ZnRule, find_ultimate_gain,
    ziegler_nichols,
};

fn check_within(u: &UltimateGain, ku: f64, tu: f64, tol: f64) {
    let (eku, etu) = (u.ku / ku - 1.0, u.tu / tu - 1.0);
    assert!(
        eku.abs() < tol,
        "ku = {} vs {ku} ({:+.3} %), {u:?}",
        u.ku,
        100.0 * eku
    );
    assert!(
        etu.abs() < tol,
        "tu = {} vs {tu} ({:+.3} %), {u:?}",
        u.tu,
        100.0 * etu
    );
    assert!(u.bracket.0 <= u.ku && u.ku <= u.bracket.1, "{u:?}");
    assert!(u.relative_uncertainty() < tol, "{u:?}");
}

#[test]
fn third_order_lag_about_an_offset() {
    // K_u = 8, ω_u = √3 (see common::third_order_lag); sampled every 0.1 s, 36 samples per period.
    // Start at 1.3 so that no probe lands on K_u exactly.
    let options = UltimateGainOptions::new(1.3, 100.0).with_settle_time(10.0);
    let u = find_ultimate_gain(|k| third_order_p_experiment(k, None), &options).unwrap();
    check_within(&u, 8.0, TAU / 3f64.sqrt(), 0.01);
    println!("1/(s+1)^3: {u:?}");
}

#[test]
fn third_order_lag_with_loose_limits_is_unaffected() {
    // Limits that the oscillation reaches only late: the analysis stops at the first clipped sample.
    let options = UltimateGainOptions::new(1.3, 100.0).with_settle_time(10.0);
    let u = find_ultimate_gain(
        |k| third_order_p_experiment(k, Some((-30.0, 30.0))),
        &options,
    )
    .unwrap();
    check_within(&u, 8.0, TAU / 3f64.sqrt(), 0.01);
}

/// `y(k+1) = y(k) + c (u(k−1) + load)` under `u(k) = K (r − y(k))`:
/// `y(k+1) − y(k) + cK y(k−1) = const`, characteristic polynomial `z² − z + cK`.
/// For `cK > 1/4` the roots are complex with `|z|² = cK`, so the discrete gain margin is `K_u = 1/c`;
/// there `z = e^{±jθ}` with `2 cos θ = 1`, `θ = π/3`: the period is 6 samples, `T_u = 6 dt`.
#[test]
fn delayed_integrator_discrete_gain_margin() {
    for (c, dt, load) in [(0.25, 0.05, 0.3), (2.0, 0.01, -1.0), (0.04, 0.2, 0.0)] {
        let plant = DelayedIntegrator { c, load, dt };
        let experiment = |k: f64| {
            let (y, _) = plant.run(|y| k * (1.0 - y), 600);
            ExperimentTrace::new(dt, y)
        };
        let options = UltimateGainOptions::new(0.1 / c, 100.0 / c).with_settle_time(20.0 * dt);
        let u = find_ultimate_gain(experiment, &options).unwrap();
        check_within(&u, 1.0 / c, 6.0 * dt, 0.01);
        println!(
            "delayed integrator c = {c}: ku·c = {}, tu/dt = {}",
            u.ku * c,
            u.tu / dt
        );
        assert!((2.0 * PI / 6.0 - TAU * dt / u.tu).abs() < 0.01);
    }
}

#[test]
fn search_downwards_from_an_unstable_start() {
    let options = UltimateGainOptions::new(50.0, 100.0).with_settle_time(10.0);
    let u = find_ultimate_gain(|k| third_order_p_experiment(k, None), &options).unwrap();
    check_within(&u, 8.0, TAU / 3f64.sqrt(), 0.01);
}

#[test]
fn gains_from_the_search() {
    let options = UltimateGainOptions::new(1.0, 100.0).with_settle_time(10.0);
    let u = find_ultimate_gain(|k| third_order_p_experiment(k, None), &options).unwrap();
    let g = ziegler_nichols(u.ku, u.tu, ZnRule::ClassicPid).unwrap();
    assert!(
        (g.kp / 4.8 - 1.0).abs() < 0.01 && (g.ti / (TAU / 3f64.sqrt() / 2.0) - 1.0).abs() < 0.01
    );
}

#[derive(Debug)]
struct PlantFailed;
impl std::fmt::Display for PlantFailed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("plant failed")
    }
}
impl std::error::Error for PlantFailed {}

#[test]
fn failure_modes() {
    let opts = UltimateGainOptions::new(1.0, 100.0).with_settle_time(10.0);
    // A first-order lag never oscillates under P control.
    let first_order = |k: f64| {
        let (mut y, mut out) = (0.0, Vec::new());
        for _ in 0..1000 {
            out.push(y);
            y += 0.001 * (k * (1.0 - y) - y);
        }
        ExperimentTrace::new(0.1, out)
    };
    assert!(matches!(
        find_ultimate_gain(first_order, &opts),
        Err(TuneError::NoOscillation { kp_max, .. }) if kp_max == 100.0
    ));
    // 1/(s+1)³ up to a gain of 6 only.
    let low = UltimateGainOptions::new(1.0, 6.0).with_settle_time(10.0);
    assert!(matches!(
        find_ultimate_gain(|k| third_order_p_experiment(k, None), &low),
        Err(TuneError::NoOscillation { growth: Some(g), .. }) if g < 1.0
    ));
    // Tight limits clip the oscillation from the start: saturation hides the boundary.
    assert!(matches!(
        find_ultimate_gain(|k| third_order_p_experiment(k, Some((-1.0, 2.0))), &opts),
        Err(TuneError::Saturated { .. })
    ));
    // 20 s of a 3.6 s oscillation after 10 s of settling is too short.
    let short = |k: f64| {
        let (y, _) = third_order_lag(|y| k * (1.0 - y), 0.5, 0.01, 10, 200);
        ExperimentTrace::new(0.1, y)
    };
    assert!(matches!(
        find_ultimate_gain(
            short,
            &UltimateGainOptions::new(6.0, 100.0).with_settle_time(10.0)
        ),
        Err(TuneError::TraceTooShort { .. })
    ));
    // The boundary lies below kp_min.
    let mut high = UltimateGainOptions::new(50.0, 100.0).with_settle_time(10.0);
    high.kp_min = 20.0;
    assert!(matches!(
        find_ultimate_gain(|k| third_order_p_experiment(k, None), &high),
        Err(TuneError::UnstableAtMinimumGain { kp_min }) if kp_min == 20.0
    ));
    // The experiment's own error is passed on.
    assert!(matches!(
        find_ultimate_gain(|_| Err::<ExperimentTrace, _>(PlantFailed), &opts),
        Err(TuneError::Experiment { kp, .. }) if kp == 1.0
    ));
    // A non-finite sample in the trace.
    assert!(matches!(
        find_ultimate_gain(
            |_| ExperimentTrace::new(0.1, vec![0.0, f64::NAN, 1.0]),
            &opts
        ),
        Err(TuneError::InvalidTrace { .. })
    ));
    // Too few experiments for the tolerance.
    let mut few = opts;
    few.max_experiments = 4;
    assert!(matches!(
        find_ultimate_gain(|k| third_order_p_experiment(k, None), &few),
        Err(TuneError::TooManyExperiments { limit: 4 })
    ));
}

#[test]
fn bad_options() {
    let base = UltimateGainOptions::new(1.0, 100.0);
    type Edit = fn(&mut UltimateGainOptions);
    let cases: Vec<(Edit, &str)> = vec![
        (|o| o.kp_start = f64::NAN, "kp_start"),
        (|o| o.kp_start = -1.0, "kp_start"),
        (|o| o.kp_min = 0.0, "kp_min"),
        (|o| o.kp_min = 2.0, "kp_min"),
        (|o| o.kp_max = f64::INFINITY, "kp_max"),
        (|o| o.kp_max = 0.5, "kp_max"),
        (|o| o.step_factor = 1.0, "step_factor"),
        (|o| o.rel_tol = 0.0, "rel_tol"),
        (|o| o.max_experiments = 1, "max_experiments"),
        (|o| o.analysis.settle_time = -1.0, "settle_time"),
        (|o| o.analysis.min_half_cycles = 2, "min_half_cycles"),
        (|o| o.analysis.hysteresis = 0.5, "hysteresis"),
        (|o| o.analysis.hysteresis = f64::NAN, "hysteresis"),
    ];
    for (edit, name) in cases {
        let mut o = base;
        edit(&mut o);
        let err = find_ultimate_gain(|k| third_order_p_experiment(k, None), &o).unwrap_err();
        match err {
            TuneError::NonFinite { field, .. } | TuneError::OutOfRange { field, .. } => {
                assert_eq!(field, name)
            }
            other => panic!("{name}: unexpected {other:?}"),
        }
    }
}
