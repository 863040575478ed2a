//! The arm: equations 5 and 6, Karnopp stiction, saturation and the fixed-step simulation loop.

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, SimError};
use crate::linear::Linearization;
use crate::params::ArmParams;
use control_traits::integrator::{Integrator, Rk4};

/// Relative tolerance on `period / dt` being an integer.
const PERIOD_TOLERANCE: f64 = 1e-9;

/// The state of the arm: joint angle and joint angular velocity.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct ArmState {
    /// Joint angle θ from the horizontal, rad, positive upwards. Not wrapped: full turns accumulate.
    pub theta: f64,
    /// Joint angular velocity θ̇, rad/s.
    pub omega: f64,
}

impl ArmState {
    /// A state from its angle (rad) and angular velocity (rad/s).
    pub const fn new(theta: f64, omega: f64) -> Self {
        Self { theta, omega }
    }

    /// The arm at rest at angle `theta` (rad).
    pub const fn at_rest(theta: f64) -> Self {
        Self { theta, omega: 0.0 }
    }

    /// Whether both components are finite.
    pub fn is_finite(&self) -> bool {
        self.theta.is_finite() && self.omega.is_finite()
    }
}

/// The torques of equation 5 at the joint, N·m.
///
/// `net = motor − gravity − friction = (n² J_R + m l²) θ̈`.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Torques {
    /// Motor torque through the gearbox, `n k_M i`.
    pub motor: f64,
    /// Gravity load `m l g cos θ` (positive: pulling θ down).
    pub gravity: f64,
    /// Friction at the joint: `n M_R sign(θ̇)` while slipping, the balancing torque (inside `±n M_R`) while stuck.
    pub friction: f64,
    /// What accelerates the arm: `motor − gravity − friction`.
    pub net: f64,
}

/// A validated arm with its constants precomputed for the hot path.
///
/// # Examples
///
/// ```
/// use plant_dcmotor::{Arm, ArmParams, ArmState};
///
/// let arm = Arm::new(ArmParams::paper()).unwrap();
/// let mut state = ArmState::at_rest(0.0);
/// let hold = arm.holding_voltage(0.0);
/// assert!((hold - 9.44).abs() < 0.01);
/// // One control period: the voltage is held for 50 RK4 steps of 1 ms.
/// arm.advance(&mut state, hold, 0.05, 0.001).unwrap();
/// assert_eq!(state, ArmState::at_rest(0.0)); // held by stiction, exactly
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Arm {
    params: ArmParams,
    /// 1 / (n² J_R + m l²), 1/(kg·m²).
    inv_inertia: f64,
    /// n k_M / R: motor torque at the joint per volt across the resistance, N·m/V.
    torque_per_volt: f64,
    /// Back-EMF per joint velocity, k_M n (0 without back-EMF), V·s/rad.
    emf: f64,
    /// 1 / R, S.
    conductance: f64,
    /// m l g, N·m.
    mlg: f64,
    /// n M_R, N·m.
    friction: f64,
    /// Stick band, rad/s.
    band: f64,
    /// The same coefficients divided by the joint inertia, for the integrator's hot path:
    /// n k_M / (R J) in rad/(s²·V).
    acc_per_volt: f64,
    /// n k_M · k_M n / (R J) (0 without back-EMF), 1/s.
    acc_per_omega: f64,
    /// m l g / J, rad/s².
    acc_gravity: f64,
    /// n M_R / J, rad/s².
    acc_friction: f64,
    /// Actuator limit, V.
    vmax: f64,
}

impl Arm {
    /// Validates `params` and precomputes the constants of equations 5 and 6.
    ///
    /// # Errors
    ///
    /// A [`ParamError`] naming the first bad field (see [`ArmParams::validate`]).
    pub fn new(params: ArmParams) -> Result<Self, ParamError> {
        params.validate()?;
        let m = &params.motor;
        let kn = m.torque_constant * params.gear_ratio;
        let inv_inertia = 1.0 / params.joint_inertia();
        let emf = if params.back_emf { kn } else { 0.0 };
        Ok(Self {
            params,
            inv_inertia,
            torque_per_volt: kn / m.terminal_resistance,
            emf,
            conductance: 1.0 / m.terminal_resistance,
            mlg: params.mass * params.length * params.gravity,
            friction: params.gear_ratio * m.friction_torque,
            band: params.stick_velocity,
            vmax: params.voltage_limit,
            acc_per_volt: kn / m.terminal_resistance * inv_inertia,
            acc_per_omega: kn / m.terminal_resistance * emf * inv_inertia,
            acc_gravity: params.mass * params.length * params.gravity * inv_inertia,
            acc_friction: params.gear_ratio * m.friction_torque * inv_inertia,
        })
    }

    /// The parameters the arm was built from.
    pub fn params(&self) -> &ArmParams {
        &self.params
    }

    /// Clips a voltage request to the actuator range `±voltage_limit`.
    ///
    /// A request beyond the limit is applied as the limit itself (no error, no wind-up state in the plant);
    /// a caller that needs to know compares `saturate(v)` with `v`.
    /// NaN stays NaN: [`Arm::advance`] rejects non-finite requests before saturating.
    #[inline]
    pub fn saturate(&self, volt: f64) -> f64 {
        volt.clamp(-self.vmax, self.vmax)
    }

    /// Motor torque at the joint `n k_M i` with `i = (Volt − k_M n θ̇) / R` (equation 6), N·m.
    #[inline(always)]
    fn motor_torque(&self, omega: f64, volt: f64) -> f64 {
        self.torque_per_volt * (volt - self.emf * omega)
    }

    /// Motor torque minus the gravity load, `n k_M i − m l g cos θ` (equation 5), N·m: what friction has to hold.
    #[inline(always)]
    fn applied_torque_cos(&self, cos_theta: f64, omega: f64, volt: f64) -> f64 {
        self.motor_torque(omega, volt) - self.mlg * cos_theta
    }

    /// Friction torque of the Karnopp model given the applied torque, N·m.
    #[inline(always)]
    fn friction_torque(&self, omega: f64, applied: f64) -> f64 {
        karnopp(omega, applied, self.band, self.friction)
    }

    /// The right-hand side of equations 5 and 6: `(θ̇, θ̈)` for terminal voltage `volt`.
    ///
    /// `i = (Volt − k_M n θ̇) / R` (equation 6) and
    /// `θ̈ = (n k_M i − m l g cos θ − F) / (n² J_R + m l²)` (equation 5),
    /// where the friction `F` is `n M_R sign(θ̇)` outside the stick band and, inside it (`|θ̇| <` `stick_velocity`),
    /// the Karnopp friction: equal to the applied torque while that is within `±n M_R`, `n M_R` against it otherwise.
    /// The voltage is used as given (no saturation): this is the motor's terminal voltage.
    /// The function is pure; the exact `θ̇ = 0` of a stuck arm is enforced by the simulation loop ([`Arm::advance`]).
    ///
    /// # References
    ///
    /// Agostini & Celaya (2005), equations 5 and 6.
    #[inline(always)]
    pub fn derivative(&self, state: ArmState, volt: f64) -> (f64, f64) {
        (
            state.omega,
            self.acceleration(state.theta.cos(), state.omega, volt),
        )
    }

    /// θ̈ of equation 5 given `cos θ`: `(n k_M i − m l g cos θ − F) / (n² J_R + m l²)`.
    #[inline(always)]
    fn acceleration(&self, cos_theta: f64, omega: f64, volt: f64) -> f64 {
        self.acceleration_from_gravity(self.acc_gravity * cos_theta, omega, volt)
    }

    /// θ̈ of equation 5 given the gravity term `m l g cos θ / J` (rad/s²), every torque divided by the joint inertia:
    /// `n k_M (Volt − k_M n θ̇) / (R J) − m l g cos θ / J − F / J`, with the Karnopp friction `F` of [`karnopp`].
    #[inline(always)]
    fn acceleration_from_gravity(&self, gravity_acc: f64, omega: f64, volt: f64) -> f64 {
        let applied = self.acc_per_volt * volt - self.acc_per_omega * omega - gravity_acc;
        applied - karnopp(omega, applied, self.band, self.acc_friction)
    }

    /// Motor current `i = (Volt − k_M n θ̇) / R`, A, for terminal voltage `volt` (equation 6, not saturated).
    ///
    /// # References
    ///
    /// Agostini & Celaya (2005), equation 6.
    pub fn current(&self, state: ArmState, volt: f64) -> f64 {
        (volt - self.emf * state.omega) * self.conductance
    }

    /// The torques of equation 5 at the joint for terminal voltage `volt` (not saturated).
    pub fn torques(&self, state: ArmState, volt: f64) -> Torques {
        let motor = self.motor_torque(state.omega, volt);
        let gravity = self.mlg * state.theta.cos();
        let friction = self.friction_torque(state.omega, motor - gravity);
        Torques {
            motor,
            gravity,
            friction,
            net: motor - gravity - friction,
        }
    }

    /// Whether the arm in `state` under terminal voltage `volt` sticks:
    /// friction is on, `|θ̇|` is inside the stick band (or zero) and the applied torque at rest is within `±n M_R`.
    #[inline(always)]
    pub fn sticks(&self, state: ArmState, volt: f64) -> bool {
        self.sticks_cos(state, state.theta.cos(), volt)
    }

    /// [`Arm::sticks`] given `cos θ`.
    #[inline(always)]
    fn sticks_cos(&self, state: ArmState, cos_theta: f64, volt: f64) -> bool {
        self.friction > 0.0
            && (state.omega.abs() < self.band || state.omega == 0.0)
            && self.applied_torque_cos(cos_theta, 0.0, volt).abs() <= self.friction
    }

    /// The voltage that holds the arm at rest at `theta` against gravity, V: `R m l g cos θ / (n k_M)`.
    ///
    /// With friction, every voltage within `± R M_R / k_M` of it holds the arm too.
    /// Not saturated (at most ≈ 9.4 V for the paper's arm, well inside ±48 V).
    pub fn holding_voltage(&self, theta: f64) -> f64 {
        self.mlg * theta.cos() / self.torque_per_volt
    }

    /// The model linearised around rest at `theta`, as the parameters of its transfer function from voltage to angle.
    ///
    /// See [`Linearization`].
    pub fn linearize(&self, theta: f64) -> Linearization {
        let kn = self.params.motor.torque_constant * self.params.gear_ratio;
        Linearization {
            theta,
            holding_voltage: self.holding_voltage(theta),
            inertia: 1.0 / self.inv_inertia,
            damping: self.torque_per_volt * self.emf,
            stiffness: -self.mlg * theta.sin(),
            input_gain: self.torque_per_volt,
            friction_band: self.friction / self.torque_per_volt,
            back_emf_constant: kn,
        }
    }

    /// One hybrid step: stick exactly, or integrate and stick at a zero crossing of θ̇ inside the friction band.
    ///
    /// `sc` is `(sin θ, cos θ)` of the step's starting angle; the returned pair is that of the end angle.
    /// The stages evaluate [`Arm::derivative`]'s equations with `cos θ` from `sc` and the angle-addition formula
    /// (see [`rotate`]), so that a step costs no libm call while the angle moves by less than 0.01 rad.
    /// A step that friction brings to θ̇ = 0 before its end stops there (see [`Arm::stop_within_step`]).
    #[inline(always)]
    fn step<I: Integrator>(
        &self,
        integrator: &I,
        x: ArmState,
        sc: (f64, f64),
        volt: f64,
        dt: f64,
    ) -> (ArmState, (f64, f64)) {
        let (sin0, cos0) = sc;
        if self.sticks_cos(x, cos0, volt) {
            // Stuck (see `Arm::sticks`): θ̇ = 0 exactly, θ unchanged.
            return (ArmState::at_rest(x.theta), sc);
        }
        let theta0 = x.theta;
        // m l g cos(θ₀ + δ) / J = g_c cos δ − g_s sin δ.
        let (g_c, g_s) = (self.acc_gravity * cos0, self.acc_gravity * sin0);
        let y = integrator.step(
            |s| {
                let (sin_d, cos_d) = small_sin_cos(s[0] - theta0);
                let gravity = if (s[0] - theta0).abs() < SERIES_LIMIT {
                    g_c * cos_d - g_s * sin_d
                } else {
                    self.acc_gravity * s[0].cos()
                };
                [s[1], self.acceleration_from_gravity(gravity, s[1], volt)]
            },
            [x.theta, x.omega],
            dt,
        );
        let next = ArmState::new(y[0], y[1]);
        let sc1 = rotate(theta0, sin0, cos0, next.theta);
        if self.friction > 0.0 && !opposite_signs(next.omega, x.omega) {
            // Friction stops the arm within the step if the starting deceleration brings θ̇ to zero before its end.
            let a0 = self.acceleration_from_gravity(g_c, x.omega, volt);
            if opposite_signs(a0, x.omega)
                && x.omega.abs() <= dt * a0.abs()
                && let Some(stop) = self.stop_within_step(x, sc, a0, volt)
            {
                return stop;
            }
        }
        (self.settle(x, next, sc1.1, volt), sc1)
    }

    /// The stop of a step from `x` whose starting acceleration `a0 = θ̈(θ₀, θ̇₀)` (against θ̇₀) brings θ̇ to zero before
    /// the step's end (`|θ̇₀| ≤ h |a0|`) while the end velocity keeps the sign of θ̇₀: the scheme's later stages then
    /// saw the friction reversed and averaged kinetic friction of both signs, which can leave a small θ̇ of the
    /// starting sign step after step (for RK4 about `h n M_R / (6 J)`) instead of a stop.
    /// If the torque at rest is inside the friction band where the arm stops under the constant deceleration `a0`,
    /// `θ₀ + θ̇₀² / (2 |a0|)` on the side of θ̇₀ (at most `|θ̇₀| h / 2`), it stops there with θ̇ = 0.
    /// Returns the stopped state and its angle's sine and cosine, or `None` when friction cannot hold the arm there.
    #[inline(always)]
    fn stop_within_step(
        &self,
        x: ArmState,
        (sin0, cos0): SinCos,
        a0: f64,
        volt: f64,
    ) -> Option<(ArmState, SinCos)> {
        let reach = x.omega * x.omega / (2.0 * a0.abs());
        let theta = x.theta + reach.copysign(x.omega);
        let sc = rotate(x.theta, sin0, cos0, theta);
        (self.applied_torque_cos(sc.1, 0.0, volt).abs() <= self.friction)
            .then_some((ArmState::at_rest(theta), sc))
    }

    /// [`Arm::step`] out of line: with [`Arm::rk4_slipping`] taking the common case, the general step's
    /// libm calls stay off the hot loop, whose values can then stay in registers.
    #[cold]
    #[inline(never)]
    /// Returns the new state, its angle's sine and cosine, and the next kernel step's `(sin d, cos d)`.
    fn step_out_of_line<I: Integrator>(
        &self,
        integrator: &I,
        kernel: &SlipKernel,
        x: ArmState,
        sc: SinCos,
    ) -> (ArmState, SinCos, SinCos) {
        let (next, sc1) = self.step(integrator, x, sc, kernel.volt, kernel.h);
        (next, sc1, kernel.half_angle(next.omega))
    }

    /// The end of a step from `x` to `next` (`cos_next` = cos of its angle): if θ̇ changed sign within the step and
    /// the torque at rest there is inside the friction band, the arm stops (θ̇ = 0).
    #[inline(always)]
    fn settle(&self, x: ArmState, mut next: ArmState, cos_next: f64, volt: f64) -> ArmState {
        if self.friction > 0.0
            && opposite_signs(next.omega, x.omega)
            && self.applied_torque_cos(cos_next, 0.0, volt).abs() <= self.friction
        {
            next.omega = 0.0;
        }
        next
    }

    /// One classical RK4 step of equations 5–6 written out for the arm while it slips one way, with the new
    /// angle's sine and cosine, or `None` when the step leaves that regime (then the general [`Arm::step`] runs).
    ///
    /// While every stage velocity is outside the stick band with the sign of θ̇₀ (or friction is off), the
    /// friction is the constant `n M_R sign(θ̇₀)` and θ̈ = `k − b θ̇ − G cos θ` with `k`, `b`, `G` fixed over the step.
    /// The RK4 stages then are, with `h` the step and `ω = θ̇`:
    /// `a₁ = f(θ₀, ω₀)`, `a₂ = f(θ₀ + hω₀/2, ω₀ + h a₁/2)`, `a₃ = f(θ₀ + hω₀/2 + h²a₁/4, ω₀ + h a₂/2)`,
    /// `a₄ = f(θ₀ + hω₀ + h²a₂/2, ω₀ + h a₃)`, and the step ends at
    /// `θ₁ = θ₀ + hω₀ + h²(a₁ + a₂ + a₃)/6`, `ω₁ = ω₀ + h(a₁ + 2a₂ + 2a₃ + a₄)/6`:
    /// the same scheme as [`Rk4`] on [`Arm::derivative`], the sums regrouped.
    /// The stage angles are `θ₀ + d` and `θ₀ + 2d` (`d = hω₀/2`) plus offsets `ε` proportional to the stage
    /// accelerations, whose sines and cosines are corrected to `ε³` (see [`NearAngle`]).
    /// `half` is `(sin d, cos d)`; the step returns the next step's, from the change of `d`, `h (ω₁ − ω₀) / 2`,
    /// another small offset: no series and no libm call sits on the chain from one step's θ̇ to the next.
    /// This is the hot path: its chain of dependent operations is about half that of the general step.
    /// `None` too when `|d|` ≥ [`SERIES_LIMIT`] or an `|ε|` ≥ [`NEAR_LIMIT`] (at 1 ms, beyond 20 rad/s or 240 rad/s²),
    /// and near a stop: the test that every stage slips, `|θ̇₀| − h max|θ̈ₖ| ≥` band, is conservative.
    #[inline(always)]
    fn rk4_slipping(
        &self,
        k: &SlipKernel,
        x: ArmState,
        (s0, c0): SinCos,
        (sd, cd): SinCos,
    ) -> Option<(ArmState, SinCos, SinCos)> {
        let w0 = x.omega;
        let sign = 1.0f64.copysign(w0);
        let (b, g) = (self.acc_per_omega, self.acc_gravity);
        // θ̈ without gravity at ω₀; the velocity terms of later stages are added as −b h a.
        let base = (k.drive - self.acc_friction * sign) - b * w0;
        // Stage 1 at θ₀.
        let a1 = base - g * c0;
        // Stage 2 at θ₀ + d, ω₀ + h a₁ / 2; the sines and cosines of θ₀ + d and θ₀ + 2d do not wait for a₁.
        let d = k.h2 * w0;
        let (s2, c2) = (s0 * cd + c0 * sd, c0 * cd - s0 * sd);
        let (s4, c4) = (s2 * cd + c2 * sd, c2 * cd - s2 * sd);
        let a2 = (base - g * c2) - k.bh2 * a1;
        // Stage 3 at θ₀ + d + ε₃, ω₀ + h a₂ / 2 (the gravity term last: it waits longest).
        let a3 = (base - k.bh2 * a2) - k.stage3.cos(g * s2, g * c2, a1);
        // Stage 4 at θ₀ + 2d + ε₄, ω₀ + h a₃.
        let a4 = (base - k.stage4.cos(g * s4, g * c4, a2)) - k.bh * a3;
        // End at θ₀ + 2d + ε₁.
        let sum = (a1 + a2) + a3;
        let e1 = k.end.offset * sum;
        // 6 (ω₁ − ω₀) / h; the next step's d is this one's plus h (ω₁ − ω₀) / 2.
        let dw = (a1 + 2.0 * (a2 + a3)) + a4;
        let next = ArmState::new(x.theta + (2.0 * d + e1), w0 + k.h6 * dw);
        let sc1 = k.end.sin_cos(s4, c4, sum);
        let half1 = k.half_change.sin_cos(sd, cd, dw);
        // The regime: |d| and every |ε| within their series' range, and every stage velocity
        // (ω₀ + h a₁/2, ω₀ + h a₂/2, ω₀ + h a₃) and the end velocity ω₁ slipping with the sign of ω₀,
        // which `|ω₀| − h max|aₖ| ≥` band ensures; so no velocity reverses and no zero-crossing stop can apply.
        let (speed, acc) = (w0.abs(), a1.abs().max(a2.abs()).max(a3.abs()).max(a4.abs()));
        let regime = speed < k.omega_limit
            && acc < k.acc_limit
            && (self.friction == 0.0 || speed - k.h * acc >= k.band);
        if !regime {
            return None;
        }
        Some((next, sc1, half1))
    }

    /// Holds `volt` (saturated) for `period` seconds in steps of `dt` with the default integrator ([`Rk4`]).
    ///
    /// `period` must be an integer multiple of `dt` (relative tolerance 1e-9); 50 ms at 1 ms is 50 steps.
    /// Error times are measured from the start of this call; use [`Arm::advance_at`] or [`Simulator`](crate::Simulator)
    /// for absolute times.
    ///
    /// # Errors
    ///
    /// [`SimError::NonFiniteVoltage`], [`SimError::NonFiniteState`] (on entry or after a step),
    /// [`SimError::InvalidTiming`], [`SimError::PeriodNotMultiple`].
    /// On error `state` keeps its last finite value.
    ///
    /// # Examples
    ///
    /// ```
    /// use plant_dcmotor::{Arm, ArmParams, ArmState};
    ///
    /// let arm = Arm::new(ArmParams::paper()).unwrap();
    /// let mut s = ArmState::default();
    /// arm.advance(&mut s, 100.0, 0.05, 0.001).unwrap(); // applied as +48 V
    /// assert!(s.omega > 0.0);
    /// assert!(arm.advance(&mut s, f64::NAN, 0.05, 0.001).is_err());
    /// ```
    #[inline]
    pub fn advance(
        &self,
        state: &mut ArmState,
        volt: f64,
        period: f64,
        dt: f64,
    ) -> Result<(), SimError> {
        self.advance_with(&Rk4, state, volt, 0.0, period, dt)
            .map(|_| ())
    }

    /// As [`Arm::advance`], with the caller's clock: starts at time `t0` (s) and returns `t0 + period`.
    ///
    /// # Errors
    ///
    /// As [`Arm::advance`], with times on the caller's clock.
    #[inline]
    pub fn advance_at(
        &self,
        state: &mut ArmState,
        volt: f64,
        t0: f64,
        period: f64,
        dt: f64,
    ) -> Result<f64, SimError> {
        self.advance_with(&Rk4, state, volt, t0, period, dt)
    }

    /// As [`Arm::advance_at`], with any fixed-step [`Integrator`].
    ///
    /// # Errors
    ///
    /// As [`Arm::advance`].
    pub fn advance_with<I: Integrator>(
        &self,
        integrator: &I,
        state: &mut ArmState,
        volt: f64,
        t0: f64,
        period: f64,
        dt: f64,
    ) -> Result<f64, SimError> {
        let steps = step_count(period, dt)?;
        if !volt.is_finite() {
            return Err(SimError::NonFiniteVoltage {
                time: t0,
                value: volt,
            });
        }
        if !state.is_finite() {
            return Err(SimError::NonFiniteState {
                time: t0,
                theta: state.theta,
                omega: state.omega,
            });
        }
        let volt = self.saturate(volt);
        let kernel = SlipKernel::new(self, volt, dt);
        let mut x = *state;
        let mut sc = x.theta.sin_cos();
        let mut half = if I::CLASSICAL_RK4 {
            kernel.half_angle(x.omega)
        } else {
            (0.0, 1.0)
        };
        for k in 0..steps {
            // The kernel takes a slipping arm; a stuck or slow one, or a step it declines, goes to the general step.
            let (next, sc1) = if !I::CLASSICAL_RK4 {
                self.step(integrator, x, sc, volt, dt)
            } else if self.sticks_cos(x, sc.1, volt) {
                // Stuck, as the general step would find first: θ̇ = 0 exactly, θ unchanged, d = 0.
                half = (0.0, 1.0);
                (ArmState::at_rest(x.theta), sc)
            } else {
                let fast = (self.friction == 0.0 || x.omega.abs() >= kernel.band)
                    .then(|| self.rk4_slipping(&kernel, x, sc, half))
                    .flatten();
                let (next, sc1, half1) =
                    fast.unwrap_or_else(|| self.step_out_of_line(integrator, &kernel, x, sc));
                half = half1;
                (next, sc1)
            };
            sc = sc1;
            if !next.is_finite() {
                *state = x;
                return Err(SimError::NonFiniteState {
                    time: t0 + f64::from(k + 1) * dt,
                    theta: next.theta,
                    omega: next.omega,
                });
            }
            x = next;
        }
        *state = x;
        Ok(t0 + period)
    }
}

/// `(sin x, cos x)` of an angle.
type SinCos = (f64, f64);

/// Whether `a` and `b` are non-zero with opposite signs.
#[inline(always)]
fn opposite_signs(a: f64, b: f64) -> bool {
    (a > 0.0 && b < 0.0) || (a < 0.0 && b > 0.0)
}

/// Largest angle offset for which [`rotate`] uses its series.
const SERIES_LIMIT: f64 = 0.01;

/// 1/6 as a constant: a division would cost the hot path more than a multiplication.
const SIXTH: f64 = 1.0 / 6.0;

/// Largest offset for [`NearAngle`]: its truncation `ε⁴/24` is below 1e-17 there.
const NEAR_LIMIT: f64 = 1.2e-4;

/// The sine and cosine of `x + ε` from those of `x`, for a small offset `ε = κ a` proportional to an acceleration `a`:
/// the angle-addition formula with `cos ε` and `sin ε` to `ε³` (truncation below `ε⁴/24`, 1e-17 within [`NEAR_LIMIT`]),
/// `cos(x + ε) = (cos x − ε sin x) − ε² (cos x / 2 − ε sin x / 6)` and
/// `sin(x + ε) = (sin x + ε cos x) − ε² (sin x / 2 + ε cos x / 6)`.
/// The powers of `κ` are folded into the constants, so that few dependent operations follow `a`.
/// Linear in `(sin x, cos x)`: scaled inputs give scaled outputs.
#[derive(Clone, Copy, Debug)]
struct NearAngle {
    /// `κ`.
    offset: f64,
    /// `κ²/2`.
    half_square: f64,
    /// `κ³/6`.
    sixth_cube: f64,
}

impl NearAngle {
    fn new(kappa: f64) -> Self {
        Self {
            offset: kappa,
            half_square: 0.5 * kappa * kappa,
            sixth_cube: SIXTH * kappa * kappa * kappa,
        }
    }

    /// `cos(x + κ a)`.
    #[inline(always)]
    fn cos(&self, sin_x: f64, cos_x: f64, a: f64) -> f64 {
        (cos_x - a * (self.offset * sin_x))
            - (a * a) * (self.half_square * cos_x - a * (self.sixth_cube * sin_x))
    }

    /// `(sin(x + κ a), cos(x + κ a))`.
    #[inline(always)]
    fn sin_cos(&self, sin_x: f64, cos_x: f64, a: f64) -> (f64, f64) {
        let sin = (sin_x + a * (self.offset * cos_x))
            - (a * a) * (self.half_square * sin_x + a * (self.sixth_cube * cos_x));
        (sin, self.cos(sin_x, cos_x, a))
    }
}

/// The constants of [`Arm::rk4_slipping`] for one held voltage and step `h`, computed once per [`Arm::advance_with`].
#[derive(Clone, Copy, Debug)]
struct SlipKernel {
    /// The held (saturated) voltage, V.
    volt: f64,
    /// `n k_M Volt / (R J)`, rad/s².
    drive: f64,
    /// `h`, s.
    h: f64,
    /// `h/2`, s.
    h2: f64,
    /// `h/6`, s.
    h6: f64,
    /// Stage 3's angle offset from `θ₀ + d`, `h² a₁ / 4`.
    stage3: NearAngle,
    /// Stage 4's angle offset from `θ₀ + 2d`, `h² a₂ / 2`.
    stage4: NearAngle,
    /// The end angle's offset from `θ₀ + 2d`, `h² (a₁ + a₂ + a₃) / 6`.
    end: NearAngle,
    /// The change of `d` from one step to the next, `h (ω₁ − ω₀) / 2 = h² (a₁ + 2a₂ + 2a₃ + a₄) / 12`.
    half_change: NearAngle,
    /// `b h` with `b = n k_M · k_M n / (R J)` the back-EMF damping, 1.
    bh: f64,
    /// `b h/2`, 1.
    bh2: f64,
    /// The stick band, at least the smallest normal number (θ̇ = 0 never slips), rad/s.
    band: f64,
    /// `|θ̇|` below which `|d| = |θ̇| h/2` < [`SERIES_LIMIT`], rad/s.
    omega_limit: f64,
    /// `|θ̈|` below which every `|ε| ≤ h² |θ̈| / 2` < [`NEAR_LIMIT`], rad/s².
    acc_limit: f64,
}

impl SlipKernel {
    /// `(sin d, cos d)` for `d = h θ̇ / 2`: by the series while `|d| <` [`SERIES_LIMIT`], by libm beyond.
    fn half_angle(&self, omega: f64) -> (f64, f64) {
        let d = self.h2 * omega;
        if d.abs() < SERIES_LIMIT {
            small_sin_cos(d)
        } else {
            d.sin_cos()
        }
    }

    fn new(arm: &Arm, volt: f64, h: f64) -> Self {
        let hh = h * h;
        Self {
            volt,
            drive: arm.acc_per_volt * volt,
            h,
            h2: 0.5 * h,
            h6: SIXTH * h,
            stage3: NearAngle::new(0.25 * hh),
            stage4: NearAngle::new(0.5 * hh),
            end: NearAngle::new(SIXTH * hh),
            half_change: NearAngle::new(SIXTH * 0.5 * hh),
            bh: arm.acc_per_omega * h,
            bh2: arm.acc_per_omega * (0.5 * h),
            band: arm.band.max(f64::MIN_POSITIVE),
            omega_limit: SERIES_LIMIT / (0.5 * h),
            acc_limit: NEAR_LIMIT / (0.5 * hh),
        }
    }
}

/// `(sin θ, cos θ)` from `sin θ₀`, `cos θ₀` and the offset `δ = θ − θ₀` by the angle-addition formulas,
/// with `cos δ` and `sin δ` from their Taylor series when `|δ| < 0.01` (truncation below 3e-18),
/// and `θ.sin_cos()` otherwise.
/// At 1 ms steps `|δ| ≤ |θ̇| dt` stays below 0.01 rad up to 10 rad/s, above the motor's no-load joint speed.
#[inline(always)]
fn rotate(theta0: f64, sin0: f64, cos0: f64, theta: f64) -> (f64, f64) {
    let d = theta - theta0;
    if d.abs() < SERIES_LIMIT {
        let (sin_d, cos_d) = small_sin_cos(d);
        (sin0 * cos_d + cos0 * sin_d, cos0 * cos_d - sin0 * sin_d)
    } else {
        theta.sin_cos()
    }
}

/// `(sin δ, cos δ)` by their Taylor series to δ⁵ and δ⁶, accurate (truncation below 3e-18) for `|δ| <` [`SERIES_LIMIT`].
#[inline(always)]
fn small_sin_cos(d: f64) -> (f64, f64) {
    let d2 = d * d;
    // Horner forms with reciprocal constants (a division would sit on the integrator's critical path).
    let cos_d = 1.0 + d2 * (-1.0 / 2.0 + d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0)));
    let sin_d = d * (1.0 + d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0)));
    (sin_d, cos_d)
}

/// Karnopp friction in any consistent unit: `limit sign(θ̇)` while slipping (`|θ̇| ≥ band`, θ̇ ≠ 0);
/// inside the band, the applied torque itself while `|applied| ≤ limit` (sticking), `limit` against it otherwise (break-away).
#[inline(always)]
fn karnopp(omega: f64, applied: f64, band: f64, limit: f64) -> f64 {
    if omega.abs() >= band && omega != 0.0 {
        // Slipping: n M_R sign(θ̇), equation 5.
        limit.copysign(omega)
    } else if applied.abs() <= limit {
        applied
    } else {
        limit.copysign(applied)
    }
}

/// The number of steps of `dt` in `period`, checked.
#[inline]
pub(crate) fn step_count(period: f64, dt: f64) -> Result<u32, SimError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(SimError::InvalidTiming {
            field: "dt",
            value: dt,
        });
    }
    if !(period.is_finite() && period > 0.0) {
        return Err(SimError::InvalidTiming {
            field: "period",
            value: period,
        });
    }
    let n = (period / dt).round();
    if n < 1.0 || n > f64::from(u32::MAX) || (n * dt - period).abs() > PERIOD_TOLERANCE * period {
        return Err(SimError::PeriodNotMultiple { period, dt });
    }
    Ok(n as u32)
}

#[cfg(test)]
mod tests;
