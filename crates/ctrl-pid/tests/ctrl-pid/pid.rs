//! The PID step by step against hand-computed values, its limits and windup, and its error cases.

use ctrl_pid::{
    AntiWindup, ParallelGains, Pid, PidConfig, PidError, PidGains, PidState, TuneError, ZnRule,
    ziegler_nichols,
};

/// K_p = 2, T_i = 4 s, T_d = 0.5 s: K_i = 0.5, K_d = 1.
fn gains() -> PidGains {
    PidGains::new(2.0, 4.0, 0.5).unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

/// One step: `(error, error_rate, expected output)`.
fn check(config: PidConfig, steps: &[(f64, Option<f64>, f64)]) {
    let mut pid = Pid::new(gains(), config).unwrap();
    for (k, &(e, rate, expect)) in steps.iter().enumerate() {
        let u = pid.update(e, rate).unwrap();
        assert!(close(u, expect), "step {k}: got {u}, expected {expect}");
    }
}

#[test]
fn hand_computed_steps() {
    let dt = PidConfig::new(0.1);
    // Differencing: I = 0.1, 0.15, 0.10; ė = 0 (first sample), −5, −10.
    // u = 2e + 0.5 I + 1 ė.
    check(
        dt,
        &[(1.0, None, 2.05), (0.5, None, -3.925), (-0.5, None, -10.95)],
    );
    // Supplied rates: I = 0.1, 0.3; u = 2 + 0.05 + 2 = 4.05, then 4 + 0.15 − 1 = 3.15.
    check(dt, &[(1.0, Some(2.0), 4.05), (2.0, Some(-1.0), 3.15)]);
    // A supplied rate is not mixed with differencing, but the error is still remembered:
    // I = 0.1, 0.2; step 2 differences (1 − 1)/0.1 = 0.
    check(dt, &[(1.0, Some(3.0), 5.05), (1.0, None, 2.1)]);
    // Limits clip the output (4.05 → 3); then I = 0.1 − 0.1 = 0 and u = −2, inside the limits.
    check(
        dt.with_limits(-3.0, 3.0),
        &[(1.0, Some(2.0), 3.0), (-1.0, Some(0.0), -2.0)],
    );
    // P only (T_i infinite, T_d 0).
    let mut p = Pid::new(PidGains::p(3.0).unwrap(), dt).unwrap();
    assert_eq!(p.update(0.5, Some(100.0)).unwrap(), 1.5);
    assert_eq!(p.integral(), 0.05);
}

#[test]
fn step_reports_terms_and_saturation() {
    let mut pid = Pid::new(gains(), PidConfig::new(0.1).with_limits(-1.0, 1.0)).unwrap();
    assert!(!pid.saturated());
    let o = pid.step(1.0, Some(2.0)).unwrap();
    assert!(close(o.proportional, 2.0) && close(o.integral, 0.05) && close(o.derivative, 2.0));
    assert!(close(o.unclipped, 4.05) && o.output == 1.0 && o.saturated && pid.saturated());
    pid.reset();
    assert!(!pid.saturated() && pid.last_output().is_none() && pid.integral() == 0.0);
    // After reset the first differenced derivative is 0 again.
    assert!(close(pid.update(0.2, None).unwrap(), 0.41));
}

/// PI (K_p = 2, K_i = 0.5), limits ±1, error 1 for 20 samples of 0.1 s, then −0.3.
fn windup(anti_windup: AntiWindup) -> (f64, f64) {
    let pi = PidGains::new(2.0, 4.0, 0.0).unwrap();
    let config = PidConfig::new(0.1)
        .with_limits(-1.0, 1.0)
        .with_anti_windup(anti_windup);
    let mut pid = Pid::new(pi, config).unwrap();
    for _ in 0..20 {
        assert_eq!(pid.update(1.0, None).unwrap(), 1.0);
    }
    let integral = pid.integral();
    let after = pid.update(-0.3, None).unwrap();
    (integral, after)
}

#[test]
fn windup_behaviour() {
    // No anti-windup: the integral keeps growing, 20 · 0.1 = 2, and holds the output positive after the
    // error reverses: −0.6 + 0.5 · (2 − 0.03) = 0.385.
    let (i, u) = windup(AntiWindup::None);
    assert!(close(i, 2.0) && close(u, 0.385), "{i} {u}");
    // Conditional integration: every sample is clipped with a positive push, so nothing is integrated;
    // after the reversal u = −0.6 + 0.5 · (−0.03) = −0.615.
    let (i, u) = windup(AntiWindup::ConditionalIntegration);
    assert!(close(i, 0.0) && close(u, -0.615), "{i} {u}");
    // Back-calculation with T_t = 1 s: I ← (I + 0.1) + 0.1 (1 − 2 − 0.5 (I + 0.1)) / 0.5 = 0.9 I − 0.11,
    // so I_20 = −1.1 (1 − 0.9²⁰).
    let (i, u) = windup(AntiWindup::BackCalculation { tracking_time: 1.0 });
    let expect = -1.1 * (1.0 - 0.9f64.powi(20));
    assert!(close(i, expect), "{i} vs {expect}");
    assert!(u < -0.6);
}

#[test]
fn anti_windup_without_limits_changes_nothing() {
    let run = |aw| {
        let mut pid = Pid::new(gains(), PidConfig::new(0.05).with_anti_windup(aw)).unwrap();
        (0..50)
            .map(|k| pid.update((k as f64 * 0.3).sin() * 10.0, None).unwrap())
            .collect::<Vec<_>>()
    };
    let base = run(AntiWindup::None);
    assert_eq!(base, run(AntiWindup::ConditionalIntegration));
    assert_eq!(
        base,
        run(AntiWindup::BackCalculation { tracking_time: 0.5 })
    );
}

#[test]
fn parallel_form() {
    let p = ParallelGains::from(gains());
    assert_eq!(
        p,
        ParallelGains {
            kp: 2.0,
            ki: 0.5,
            kd: 1.0
        }
    );
    let mut a = Pid::new(gains(), PidConfig::new(0.1)).unwrap();
    let mut b = Pid::from_parallel(p, PidConfig::new(0.1)).unwrap();
    for e in [1.0, -2.0, 0.5, 3.0] {
        assert!(close(
            a.update(e, None).unwrap(),
            b.update(e, None).unwrap()
        ));
    }
}

#[test]
fn bad_pid_input() {
    let ok = PidConfig::new(0.1);
    let gain_cases: [((f64, f64, f64), &str); 7] = [
        ((f64::NAN, 1.0, 0.0), "kp"),
        ((f64::INFINITY, 1.0, 0.0), "kp"),
        ((1.0, f64::NAN, 0.0), "ti"),
        ((1.0, 0.0, 0.0), "ti"),
        ((1.0, -1.0, 0.0), "ti"),
        ((1.0, 1.0, -0.1), "td"),
        ((1.0, 1.0, f64::INFINITY), "td"),
    ];
    for ((kp, ti, td), name) in gain_cases {
        let direct = PidGains::new(kp, ti, td).unwrap_err();
        let via_pid = Pid::new(PidGains { kp, ti, td }, ok).unwrap_err();
        for err in [direct, via_pid] {
            match err {
                PidError::NonFinite { field, .. } | PidError::OutOfRange { field, .. } => {
                    assert_eq!(field, name)
                }
                other => panic!("{name}: {other:?}"),
            }
        }
    }
    let config_cases: [(PidConfig, PidError); 6] = [
        (
            PidConfig::new(0.0),
            PidError::OutOfRange {
                field: "dt",
                value: 0.0,
                expected: "> 0",
            },
        ),
        (
            PidConfig::new(f64::INFINITY),
            PidError::NonFinite {
                field: "dt",
                value: f64::INFINITY,
            },
        ),
        (
            ok.with_limits(1.0, 1.0),
            PidError::InvalidLimits {
                low: 1.0,
                high: 1.0,
            },
        ),
        (
            ok.with_limits(2.0, -2.0),
            PidError::InvalidLimits {
                low: 2.0,
                high: -2.0,
            },
        ),
        (
            ok.with_limits(-1.0, f64::INFINITY),
            PidError::InvalidLimits {
                low: -1.0,
                high: f64::INFINITY,
            },
        ),
        (
            ok.with_anti_windup(AntiWindup::BackCalculation { tracking_time: 0.0 }),
            PidError::OutOfRange {
                field: "tracking_time",
                value: 0.0,
                expected: "> 0",
            },
        ),
    ];
    for (config, expect) in config_cases {
        assert_eq!(Pid::new(gains(), config).unwrap_err(), expect);
    }
    let nan = ok.with_anti_windup(AntiWindup::BackCalculation {
        tracking_time: f64::NAN,
    });
    assert!(matches!(
        Pid::new(gains(), nan),
        Err(PidError::NonFinite {
            field: "tracking_time",
            ..
        })
    ));

    // Non-finite measurements are errors and leave the state alone.
    let mut pid = Pid::new(gains(), ok).unwrap();
    pid.update(1.0, None).unwrap();
    let before = pid.clone();
    for (e, rate, name) in [
        (f64::NAN, None, "error"),
        (f64::INFINITY, None, "error"),
        (1.0, Some(f64::NAN), "error_rate"),
        (1.0, Some(f64::NEG_INFINITY), "error_rate"),
    ] {
        assert!(
            matches!(pid.update(e, rate), Err(PidError::NonFinite { field, .. }) if field == name)
        );
        assert_eq!(pid, before);
    }
    // Overflow is an error, not an infinite output.
    let mut big = Pid::new(PidGains::new(1e300, 1e-300, 0.0).unwrap(), ok).unwrap();
    assert!(matches!(
        big.update(1e300, None),
        Err(PidError::NonFiniteOutput { .. })
    ));
    assert!(matches!(
        pid.set_integral(f64::NAN),
        Err(PidError::NonFinite {
            field: "integral",
            ..
        })
    ));
}

#[test]
fn parallel_conversion_errors() {
    let cases: [(ParallelGains, Option<&str>); 6] = [
        (
            ParallelGains {
                kp: f64::NAN,
                ki: 0.0,
                kd: 0.0,
            },
            Some("kp"),
        ),
        (
            ParallelGains {
                kp: 1.0,
                ki: f64::INFINITY,
                kd: 0.0,
            },
            Some("ki"),
        ),
        (
            ParallelGains {
                kp: 1.0,
                ki: 0.0,
                kd: f64::NAN,
            },
            Some("kd"),
        ),
        (
            ParallelGains {
                kp: 0.0,
                ki: 1.0,
                kd: 0.0,
            },
            None,
        ),
        (
            ParallelGains {
                kp: 1.0,
                ki: -1.0,
                kd: 0.0,
            },
            None,
        ),
        (
            ParallelGains {
                kp: 1.0,
                ki: 1.0,
                kd: -1.0,
            },
            None,
        ),
    ];
    for (g, field) in cases {
        match (PidGains::try_from(g), field) {
            (Err(PidError::NonFinite { field: f, .. }), Some(name)) => assert_eq!(f, name),
            (Err(PidError::NotIdealForm { .. }), None) => {}
            other => panic!("{g:?}: {other:?}"),
        }
    }
}

#[test]
fn ziegler_nichols_rules() {
    let (ku, tu) = (10.0, 2.0);
    let cases: [(ZnRule, (f64, f64, f64)); 8] = [
        (ZnRule::ClassicP, (5.0, f64::INFINITY, 0.0)),
        (ZnRule::ClassicPi, (4.5, 2.0 / 1.2, 0.0)),
        (ZnRule::ClassicPid, (6.0, 1.0, 0.25)),
        (ZnRule::TyreusLuyben, (10.0 / 2.2, 4.4, 2.0 / 6.3)),
        (ZnRule::TyreusLuybenPi, (10.0 / 3.2, 4.4, 0.0)),
        (ZnRule::SomeOvershoot, (10.0 / 3.0, 1.0, 2.0 / 3.0)),
        (ZnRule::NoOvershoot, (2.0, 1.0, 2.0 / 3.0)),
        (ZnRule::PessenIntegral, (7.0, 0.8, 0.3)),
    ];
    assert_eq!(cases.len(), ZnRule::ALL.len());
    for (rule, (kp, ti, td)) in cases {
        let g = ziegler_nichols(ku, tu, rule).unwrap();
        assert!(
            close(g.kp, kp) && (g.ti == ti || close(g.ti, ti)) && close(g.td, td),
            "{rule:?}: {g:?}"
        );
        g.validate().unwrap();
    }
    for (ku, tu, name) in [
        (f64::NAN, 1.0, "ku"),
        (0.0, 1.0, "ku"),
        (-1.0, 1.0, "ku"),
        (1.0, f64::INFINITY, "tu"),
        (1.0, 0.0, "tu"),
    ] {
        match ziegler_nichols(ku, tu, ZnRule::ClassicPid) {
            Err(TuneError::NonFinite { field, .. } | TuneError::OutOfRange { field, .. }) => {
                assert_eq!(field, name)
            }
            other => panic!("{name}: {other:?}"),
        }
    }
}

#[test]
fn a_restored_state_continues_the_controller_exactly() {
    let config = PidConfig {
        output_limits: Some((-1.0, 1.0)),
        anti_windup: AntiWindup::BackCalculation { tracking_time: 0.3 },
        ..PidConfig::new(0.1)
    };
    let errors = [0.9, 0.4, -0.2, 0.7, 1.5, -0.3, 0.05, 0.6];
    let mut whole = Pid::new(gains(), config).unwrap();
    let mut saved = None;
    let mut outputs = Vec::new();
    for (k, &e) in errors.iter().enumerate() {
        if k == 4 {
            saved = Some(whole.state());
        }
        outputs.push(whole.update(e, None).unwrap());
    }
    let state: PidState = saved.unwrap();
    let mut resumed = Pid::new(gains(), config).unwrap();
    resumed.restore(state).unwrap();
    let rest: Vec<f64> = errors[4..]
        .iter()
        .map(|&e| resumed.update(e, None).unwrap())
        .collect();
    assert_eq!(rest, outputs[4..]);
    assert_eq!(resumed, whole);
    let bad = PidState {
        previous_error: Some(f64::NAN),
        ..state
    };
    let before = resumed.clone();
    assert!(matches!(
        resumed.restore(bad),
        Err(PidError::NonFinite {
            field: "previous_error",
            ..
        })
    ));
    assert_eq!(resumed, before);
}
