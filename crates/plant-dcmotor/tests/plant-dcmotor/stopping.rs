//! A slipping arm whose torque at rest is inside the friction band comes to rest, and stays there,
//! for every stick band (including none) and every step up to a whole control period.

use plant_dcmotor::{Arm, ArmParams, ArmState, CONTROL_PERIOD, DT, Euler, Heun, Integrator, Rk4};

/// The paper's arm with stick band `band` (rad/s).
fn arm_with_band(band: f64) -> Arm {
    let mut p = ArmParams::paper();
    p.stick_velocity = band;
    Arm::new(p).unwrap()
}

/// How a run from a slipping state ended.
struct Stop {
    /// Time of the first step that ended with θ̇ = 0, s.
    time: f64,
    /// The state there.
    state: ArmState,
    /// Sign changes of θ̇ before it.
    sign_changes: usize,
}

/// Holds `volt` in steps of `dt` from `start` for at most `limit` seconds; `None` if θ̇ never became exactly 0.
fn run_to_rest<I: Integrator>(
    arm: &Arm,
    integrator: &I,
    start: ArmState,
    volt: f64,
    dt: f64,
    limit: f64,
) -> Option<Stop> {
    let mut s = start;
    let mut sign_changes = 0;
    let steps = (limit / dt).round() as u32;
    for k in 1..=steps {
        let before = s.omega;
        arm.advance_with(integrator, &mut s, volt, 0.0, dt, dt)
            .unwrap();
        if s.omega == 0.0 {
            return Some(Stop {
                time: f64::from(k) * dt,
                state: s,
                sign_changes,
            });
        }
        if (s.omega > 0.0) != (before > 0.0) {
            sign_changes += 1;
        }
    }
    None
}

/// Asserts that `arm` stays exactly at `rest` under `volt` for 5 s of the paper's control periods.
fn assert_stays(arm: &Arm, rest: ArmState, volt: f64) {
    let mut s = rest;
    for _ in 0..100 {
        arm.advance(&mut s, volt, CONTROL_PERIOD, DT).unwrap();
    }
    assert_eq!(s, rest, "creeping after the stop");
}

#[test]
fn without_a_stick_band_a_coasting_arm_comes_to_rest_and_stays() {
    // Gravity balanced at 0 (the torque at rest is 0); from ±0.5 rad/s back-EMF and friction stop the arm in 308 ms.
    let arm = arm_with_band(0.0);
    let volt = arm.holding_voltage(0.0);
    for w0 in [0.5, -0.5, 2e-3, -1e-5] {
        for dt in [1e-3, 5e-3] {
            for (name, stop) in [
                (
                    "RK4",
                    run_to_rest(&arm, &Rk4, ArmState::new(0.0, w0), volt, dt, 0.4),
                ),
                (
                    "Heun",
                    run_to_rest(&arm, &Heun, ArmState::new(0.0, w0), volt, dt, 0.4),
                ),
                (
                    "Euler",
                    run_to_rest(&arm, &Euler, ArmState::new(0.0, w0), volt, dt, 0.4),
                ),
            ] {
                let stop =
                    stop.unwrap_or_else(|| panic!("{name}, dt {dt}, w0 {w0}: no stop in 0.4 s"));
                assert_eq!(stop.sign_changes, 0, "{name}, dt {dt}, w0 {w0}");
                assert!(w0 * stop.state.theta >= 0.0, "{name}, dt {dt}, w0 {w0}");
                assert_stays(&arm, stop.state, volt);
            }
        }
    }
}

#[test]
fn one_step_control_periods_come_to_rest_and_stay() {
    // A whole 50 ms period in one RK4 step: one step changes θ̇ by up to 2 n M_R h / J = 1.6e-2 rad/s,
    // far more than the 1e-3 rad/s band, so the band alone cannot catch the stop.
    for band in [1e-3, 0.0] {
        let arm = arm_with_band(band);
        let volt = arm.holding_voltage(0.0);
        for w0 in [0.5, -0.5, 0.05] {
            let start = ArmState::new(0.0, w0);
            let stop = run_to_rest(&arm, &Rk4, start, volt, CONTROL_PERIOD, 0.5)
                .unwrap_or_else(|| panic!("band {band}, w0 {w0}: no stop in 0.5 s"));
            assert_eq!(stop.sign_changes, 0, "band {band}, w0 {w0}");
            let mut s = stop.state;
            for _ in 0..100 {
                arm.advance(&mut s, volt, CONTROL_PERIOD, CONTROL_PERIOD)
                    .unwrap();
            }
            assert_eq!(
                s, stop.state,
                "band {band}, w0 {w0}: creeping after the stop"
            );
        }
    }
}

/// Where and when the arm without gravity, at 0 V, stops from `w0 > 0`:
/// `θ̈ = −a_F − b θ̇` with `a_F = n M_R / J` and `b = (k_M n)² / (R J)` gives
/// `θ̇(t) = (w0 + a_F / b) e^{−b t} − a_F / b`, zero at `t* = ln(1 + b w0 / a_F) / b`,
/// after `Δθ = (w0 − a_F t*) / b`.
fn closed_form_stop(p: &ArmParams, w0: f64) -> (f64, f64) {
    let kn = p.motor.torque_constant * p.gear_ratio;
    let b = kn * kn / (p.motor.terminal_resistance * p.joint_inertia());
    let a_f = p.gear_ratio * p.motor.friction_torque / p.joint_inertia();
    let t_stop = (1.0 + b * w0 / a_f).ln() / b;
    (t_stop, (w0 - a_f * t_stop) / b)
}

#[test]
fn the_stop_matches_the_closed_form() {
    let w0 = 0.5;
    // (dt, tolerance on the stop angle): the last step's θ̇ is at most h (n M_R / J + b |θ̇|),
    // and the angle it misses or adds is of the order of h² n M_R / J.
    // A band stops the arm early, once θ̇ falls inside it: up to `band / (n M_R / J)` sooner and
    // `band² / (2 n M_R / J)` short of the closed-form angle.
    for (dt, tol) in [(1e-3, 1e-6), (1e-2, 1e-4), (5e-2, 2e-3)] {
        for band in [1e-3, 0.0] {
            let mut p = ArmParams::paper();
            p.gravity = 0.0;
            p.stick_velocity = band;
            let arm = Arm::new(p).unwrap();
            let (t_stop, angle) = closed_form_stop(&p, w0);
            let a_f = p.gear_ratio * p.motor.friction_torque / p.joint_inertia();
            assert!((t_stop - 0.308).abs() < 1e-3 && (angle - 0.0381).abs() < 1e-4);
            let stop = run_to_rest(&arm, &Rk4, ArmState::new(0.0, w0), 0.0, dt, 1.0)
                .unwrap_or_else(|| panic!("dt {dt}, band {band}: no stop in 1 s"));
            assert!(
                (stop.time - t_stop).abs() <= dt + band / a_f,
                "dt {dt}, band {band}: stopped at {} s, closed form {t_stop} s",
                stop.time
            );
            assert!(
                (stop.state.theta - angle).abs() < tol + band * band / a_f,
                "dt {dt}, band {band}: stopped at {} rad, closed form {angle} rad",
                stop.state.theta
            );
            assert_stays(&arm, stop.state, 0.0);
        }
    }
}

#[test]
fn a_pushed_arm_sticks_inside_the_static_equilibrium() {
    // Below the horizontal gravity restores. Under the holding voltage of θ* = −0.4 rad the static equilibria are
    // the closed-form interval `m l g cos θ ∈ n k_M V / R ± n M_R`, θ < 0, i.e. θ ∈ [θ_lo, θ_hi] around θ*.
    // Pushed from θ* at ±0.2 or ±0.05 rad/s, the arm stops inside it, on the side it was pushed to, no farther
    // than it would coast without gravity (which only adds a restoring torque on the way out).
    let target = -0.4;
    for band in [1e-3, 0.0] {
        for dt in [DT, CONTROL_PERIOD] {
            for w0 in [0.2f64, -0.2, 0.05, -0.05] {
                let arm = arm_with_band(band);
                let p = *arm.params();
                let volt = arm.holding_voltage(target);
                let kn = p.motor.torque_constant * p.gear_ratio;
                let mlg = p.mass * p.length * p.gravity;
                let friction = p.gear_ratio * p.motor.friction_torque;
                let motor = kn * volt / p.motor.terminal_resistance;
                let theta_hi = -((motor + friction) / mlg).acos();
                let theta_lo = -((motor - friction) / mlg).acos();
                assert!(theta_lo < target && target < theta_hi);
                let (_, coast) = closed_form_stop(&p, w0.abs());
                let case = format!("band {band}, dt {dt}, w0 {w0}");
                let stop = run_to_rest(&arm, &Rk4, ArmState::new(target, w0), volt, dt, 0.3)
                    .unwrap_or_else(|| panic!("{case}: no stop in 0.3 s"));
                let moved = stop.state.theta - target;
                assert!(
                    theta_lo <= stop.state.theta && stop.state.theta <= theta_hi,
                    "{case}: stuck at {}, equilibria [{theta_lo}, {theta_hi}]",
                    stop.state.theta
                );
                assert!(
                    moved * w0 > 0.0 && moved.abs() <= coast,
                    "{case}: moved {moved}, coast {coast}"
                );
                assert!(arm.sticks(stop.state, volt), "{case}");
                assert_stays(&arm, stop.state, volt);
            }
        }
    }
}

proptest::proptest! {
    #[test]
    fn every_band_and_step_stops_at_the_closed_form_time(
        band in proptest::sample::select(vec![0.0, 1e-3]),
        steps_per_period in proptest::sample::select(vec![1u32, 2, 5, 10, 25, 50]),
        w0 in -2.0f64..2.0,
        frac in -0.9f64..0.9,
    ) {
        // Without gravity the torque at rest is `n k_M V / R` = frac · n M_R whatever θ, and a slipping arm
        // decelerates at `a' + b |θ̇|` with `a' = (n M_R − frac n M_R sign θ̇₀) / J`: it stops at
        // `t* = ln(1 + b |θ̇₀| / a') / b`, or up to `band / a'` sooner when a band catches it.
        proptest::prop_assume!(w0.abs() > 1e-6);
        let mut p = ArmParams::paper();
        p.gravity = 0.0;
        p.stick_velocity = band;
        let arm = Arm::new(p).unwrap();
        let friction = p.gear_ratio * p.motor.friction_torque;
        let kn = p.motor.torque_constant * p.gear_ratio;
        let volt = frac * friction * p.motor.terminal_resistance / kn;
        let b = kn * kn / (p.motor.terminal_resistance * p.joint_inertia());
        let a = friction * (1.0 - frac * w0.signum()) / p.joint_inertia();
        let t_stop = (1.0 + b * w0.abs() / a).ln() / b;
        let dt = CONTROL_PERIOD / f64::from(steps_per_period);
        let stop = run_to_rest(&arm, &Rk4, ArmState::new(0.0, w0), volt, dt, t_stop + 3.0 * dt);
        let stop = stop.expect("no stop by the closed-form time and three steps");
        proptest::prop_assert_eq!(stop.sign_changes, 0);
        proptest::prop_assert!(
            stop.time >= t_stop - dt - band / a,
            "stopped at {} s, closed form {} s", stop.time, t_stop
        );
        let mut s = stop.state;
        arm.advance(&mut s, volt, CONTROL_PERIOD, dt).unwrap();
        proptest::prop_assert_eq!(s, stop.state);
    }
}
