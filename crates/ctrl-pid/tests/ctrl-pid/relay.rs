//! The relay method on the plants of `tests/ctrl-pid/ultimate.rs`, against the exact relay limit cycle.
//!
//! The relay method is exact about the limit cycle it measures (amplitude `a`, period `T`) and approximate in
//! reading the ultimate point from it (`K_u ≈ 4d / (π a)`, `T_u ≈ T`, the describing function).
//! So each test checks the measurement against the exact cycle, computed independently, and reports the
//! describing-function error against the true ultimate point.

use std::f64::consts::{PI, TAU};

use crate::common::{DelayedIntegrator, third_order_lag};
use ctrl_pid::{
    ExperimentTrace, Relay, RelayConfig, RelayOptions, TuneError, UltimateMethod, relay_estimate,
    relay_experiment,
};

/// Imaginary part and value of `G(jω) = 1/(1 + jω)³`.
fn g(w: f64) -> (f64, f64) {
    // (1 + jω)³ = (1 − 3ω²) + j(3ω − ω³).
    let (re, im) = (1.0 - 3.0 * w * w, 3.0 * w - w * w * w);
    let m2 = re * re + im * im;
    (re / m2, -im / m2)
}

/// The exact symmetric relay cycle of `1/(s+1)³` (relay amplitude `d`, no hysteresis) by its harmonic
/// series (Tsypkin's method): the square wave `u(t) = Σ_{n odd} (4d/(nπ)) sin(nωt)` gives
/// `y(t) = Σ (4d/(nπ)) Im[G(jnω) e^{jnωt}]`, the switch at `t = 0` needs `y(0) = Σ Im G(jnω) / n = 0`,
/// which fixes `ω`, and the amplitude is half the peak-to-peak of `y`.
/// Returns `(period, amplitude)`.
fn exact_relay_cycle(d: f64) -> (f64, f64) {
    const N: usize = 4001;
    let f = |w: f64| -> f64 {
        (1..N)
            .step_by(2)
            .map(|n| g(n as f64 * w).1 / n as f64)
            .sum()
    };
    let (mut lo, mut hi) = (1.2, 2.5);
    assert!(f(lo).signum() != f(hi).signum());
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if f(mid).signum() == f(lo).signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let w = 0.5 * (lo + hi);
    let y = |t: f64| -> f64 {
        (1..N)
            .step_by(2)
            .map(|n| {
                let (re, im) = g(n as f64 * w);
                let ph = n as f64 * w * t;
                4.0 * d / (n as f64 * PI) * (re * ph.sin() + im * ph.cos())
            })
            .sum()
    };
    let period = TAU / w;
    let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..2000 {
        let v = y(period * i as f64 / 2000.0);
        min = min.min(v);
        max = max.max(v);
    }
    (period, 0.5 * (max - min))
}

#[test]
fn third_order_lag_relay() {
    // Load 0.5 at the plant input and set-point 1: the input that holds y = 1 is 1 − 0.5 = 0.5 (G(0) = 1),
    // the bias that makes the cycle symmetric.
    let d = 2.0;
    let config = RelayConfig {
        amplitude: d,
        bias: 0.5,
        hysteresis: 0.0,
    };
    let options = RelayOptions::new(config).with_settle_time(20.0);
    let est = relay_experiment(
        |relay: &mut Relay| {
            let (y, _) = third_order_lag(|y| relay.update(1.0 - y).unwrap(), 0.5, 1e-3, 50, 3000);
            ExperimentTrace::new(0.05, y)
        },
        &options,
    )
    .unwrap();
    let (period, amplitude) = exact_relay_cycle(d);
    let ku_cycle = 4.0 * d / (PI * amplitude);
    assert_eq!(est.method, UltimateMethod::Relay);
    // The measurement matches the exact cycle.
    assert!(
        (est.tu / period - 1.0).abs() < 2e-3,
        "{est:?} vs period {period}"
    );
    assert!(
        (est.ku / ku_cycle - 1.0).abs() < 2e-3,
        "{est:?} vs {ku_cycle}"
    );
    // The describing-function error of the exact cycle against K_u = 8, T_u = 2π/√3.
    let (ku_err, tu_err) = (ku_cycle / 8.0 - 1.0, period / (TAU / 3f64.sqrt()) - 1.0);
    println!(
        "relay on 1/(s+1)^3: ku {:.4} tu {:.4}; exact cycle gives ku {ku_cycle:.4} ({:+.2} %), tu {period:.4} ({:+.2} %)",
        est.ku,
        est.tu,
        100.0 * ku_err,
        100.0 * tu_err
    );
    assert!(ku_err.abs() < 0.05 && tu_err.abs() < 0.05);
}

/// `y(k+1) = y(k) + c u(k−1)` (c = 1/8, so K_u = 8 and T_u = 6 dt, see `tests/ctrl-pid/ultimate.rs`) under a relay of
/// amplitude 1 about the set-point `r = c/2`: from `y = 0` the output settles at once into the cycle
/// `y_0 + c · (1, 2, 1, 0, −1, 0)` (checked sample by sample below; `y_0 = c/4` is the load acting on the first
/// sample, before the relay's first output arrives), so `a = 1.5 c` and `T = 6 dt`:
/// the relay reads `K_u ≈ 4 / (π · 1.5 c) = 0.849 / c`, 15 % low, and `T_u` exactly.
#[test]
fn delayed_integrator_relay() {
    let (c, dt) = (0.125, 0.1);
    let plant = DelayedIntegrator { c, load: 0.25, dt };
    let config = RelayConfig {
        amplitude: 1.0,
        bias: -0.25,
        hysteresis: 0.0,
    };
    let options = RelayOptions::new(config).with_settle_time(1.0);
    let mut cycle = Vec::new();
    let est = relay_experiment(
        |relay: &mut Relay| {
            let (y, _) = plant.run(|y| relay.update(c / 2.0 - y).unwrap(), 200);
            cycle = y[8..14].iter().map(|v| (v - y[11]) / c).collect();
            ExperimentTrace::new(dt, y)
        },
        &options,
    )
    .unwrap();
    assert_eq!(cycle, [1.0, 2.0, 1.0, 0.0, -1.0, 0.0]);
    let ku_cycle = 4.0 / (PI * 1.5 * c);
    assert!((est.ku / ku_cycle - 1.0).abs() < 1e-9, "{est:?}");
    assert!((est.tu / (6.0 * dt) - 1.0).abs() < 1e-9, "{est:?}");
    assert!((est.ku * c - 0.8488).abs() < 1e-3);
}

#[test]
fn hysteresis_formula_on_a_synthetic_cycle() {
    // A stationary sine of amplitude 0.5 about 3: K_u = 4d / (π sqrt(a² − ε²)).
    let y = (0..600)
        .map(|k| 3.0 + 0.5 * (k as f64 * 0.05 * TAU / 1.7).sin())
        .collect();
    let trace = ExperimentTrace::new(0.05, y);
    for eps in [0.0, 0.1, 0.3] {
        let options = RelayOptions::new(RelayConfig {
            amplitude: 2.0,
            bias: 0.0,
            hysteresis: eps,
        });
        let est = relay_estimate(&trace, &options).unwrap();
        let expect = 8.0 / (PI * (0.25f64 - eps * eps).sqrt());
        assert!((est.ku / expect - 1.0).abs() < 1e-3, "eps {eps}: {est:?}");
        assert!((est.tu / 1.7 - 1.0).abs() < 1e-3);
    }
}

#[test]
fn relay_switching() {
    let mut relay = Relay::new(RelayConfig {
        amplitude: 2.0,
        bias: 1.0,
        hysteresis: 0.1,
    })
    .unwrap();
    let outputs: Vec<f64> = [0.0, -0.05, -0.2, 0.05, 0.2, 0.0]
        .iter()
        .map(|&e| relay.update(e).unwrap())
        .collect();
    assert_eq!(outputs, [3.0, 3.0, -1.0, -1.0, 3.0, 3.0]);
    relay.reset();
    assert_eq!(relay.update(-0.01).unwrap(), -1.0);
}

#[test]
fn relay_errors() {
    let ok = RelayConfig::new(1.0);
    let cases: [(RelayConfig, &str); 5] = [
        (
            RelayConfig {
                amplitude: 0.0,
                ..ok
            },
            "amplitude",
        ),
        (
            RelayConfig {
                amplitude: f64::NAN,
                ..ok
            },
            "amplitude",
        ),
        (
            RelayConfig {
                bias: f64::INFINITY,
                ..ok
            },
            "bias",
        ),
        (
            RelayConfig {
                hysteresis: -0.1,
                ..ok
            },
            "hysteresis",
        ),
        (
            RelayConfig {
                hysteresis: f64::NAN,
                ..ok
            },
            "hysteresis",
        ),
    ];
    for (config, name) in cases {
        match Relay::new(config) {
            Err(TuneError::NonFinite { field, .. } | TuneError::OutOfRange { field, .. }) => {
                assert_eq!(field, name)
            }
            other => panic!("{name}: {other:?}"),
        }
    }
    let mut relay = Relay::new(ok).unwrap();
    assert!(matches!(
        relay.update(f64::NAN),
        Err(TuneError::NonFinite { field: "error", .. })
    ));
    // A growing oscillation is not a limit cycle.
    let growing = (0..600)
        .map(|k| (0.01 * k as f64).exp() * (k as f64 * 0.3).sin())
        .collect();
    assert!(matches!(
        relay_estimate(&ExperimentTrace::new(0.05, growing), &RelayOptions::new(ok)),
        Err(TuneError::NotStationary { .. })
    ));
    // Amplitude not above the hysteresis.
    let small = (0..600).map(|k| 0.05 * (k as f64 * 0.3).sin()).collect();
    let options = RelayOptions::new(RelayConfig {
        hysteresis: 0.1,
        ..ok
    });
    assert!(matches!(
        relay_estimate(&ExperimentTrace::new(0.05, small), &options),
        Err(TuneError::OutOfRange {
            field: "hysteresis",
            ..
        })
    ));
}
