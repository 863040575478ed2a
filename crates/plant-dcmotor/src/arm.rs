//! The arm: equations 5 and 6, Karnopp stiction, saturation and the fixed-step simulation loop.

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, SimError};
use crate::linear::Linearization;
use crate::params::ArmParams;

mod kernel;

use control_traits::integrator::{Integrator, Rk4};
use kernel::{SERIES_LIMIT, SlipKernel, rotate, small_sin_cos};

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
