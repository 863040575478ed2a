//! The arm's RK4 kernel for a slipping arm ([`Arm::rk4_slipping`]) and the angle arithmetic of the hot path: the
//! sines and cosines of nearby angles by the angle-addition formulas and short series, without libm calls.

use super::{Arm, ArmState, SinCos};

impl Arm {
    /// One classical RK4 step of equations 5–6 written out for the arm while it slips one way, with the new
    /// angle's sine and cosine, or `None` when the step leaves that regime (then the general [`Arm::step`] runs).
    ///
    /// While every stage velocity is outside the stick band with the sign of θ̇₀ (or friction is off), the
    /// friction is the constant `n M_R sign(θ̇₀)` and θ̈ = `k − b θ̇ − G cos θ` with `k`, `b`, `G` fixed over the step.
    /// The RK4 stages then are, with `h` the step and `ω = θ̇`:
    /// `a₁ = f(θ₀, ω₀)`, `a₂ = f(θ₀ + hω₀/2, ω₀ + h a₁/2)`, `a₃ = f(θ₀ + hω₀/2 + h²a₁/4, ω₀ + h a₂/2)`,
    /// `a₄ = f(θ₀ + hω₀ + h²a₂/2, ω₀ + h a₃)`, and the step ends at
    /// `θ₁ = θ₀ + hω₀ + h²(a₁ + a₂ + a₃)/6`, `ω₁ = ω₀ + h(a₁ + 2a₂ + 2a₃ + a₄)/6`:
    /// the same scheme as [`Rk4`](control_traits::integrator::Rk4) on [`Arm::derivative`], the sums regrouped.
    /// The stage angles are `θ₀ + d` and `θ₀ + 2d` (`d = hω₀/2`) plus offsets `ε` proportional to the stage
    /// accelerations, whose sines and cosines are corrected to `ε³` (see [`NearAngle`]).
    /// `half` is `(sin d, cos d)`; the step returns the next step's, from the change of `d`, `h (ω₁ − ω₀) / 2`,
    /// another small offset: no series and no libm call sits on the chain from one step's θ̇ to the next.
    /// This is the hot path: its chain of dependent operations is about half that of the general step.
    /// `None` too when `|d|` ≥ [`SERIES_LIMIT`] or an `|ε|` ≥ [`NEAR_LIMIT`] (at 1 ms, beyond 20 rad/s or 240 rad/s²),
    /// and near a stop: the test that every stage slips, `|θ̇₀| − h max|θ̈ₖ| ≥` band, is conservative.
    #[inline(always)]
    pub(super) fn rk4_slipping(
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
}

/// Largest angle offset for which [`rotate`] uses its series.
pub(super) const SERIES_LIMIT: f64 = 0.01;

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
pub(super) struct NearAngle {
    /// `κ`.
    offset: f64,
    /// `κ²/2`.
    half_square: f64,
    /// `κ³/6`.
    sixth_cube: f64,
}

impl NearAngle {
    pub(super) fn new(kappa: f64) -> Self {
        Self {
            offset: kappa,
            half_square: 0.5 * kappa * kappa,
            sixth_cube: SIXTH * kappa * kappa * kappa,
        }
    }

    /// `cos(x + κ a)`.
    #[inline(always)]
    pub(super) fn cos(&self, sin_x: f64, cos_x: f64, a: f64) -> f64 {
        (cos_x - a * (self.offset * sin_x))
            - (a * a) * (self.half_square * cos_x - a * (self.sixth_cube * sin_x))
    }

    /// `(sin(x + κ a), cos(x + κ a))`.
    #[inline(always)]
    pub(super) fn sin_cos(&self, sin_x: f64, cos_x: f64, a: f64) -> (f64, f64) {
        let sin = (sin_x + a * (self.offset * cos_x))
            - (a * a) * (self.half_square * sin_x + a * (self.sixth_cube * cos_x));
        (sin, self.cos(sin_x, cos_x, a))
    }
}

/// The constants of [`Arm::rk4_slipping`] for one held voltage and step `h`, computed once per [`Arm::advance_with`].
#[derive(Clone, Copy, Debug)]
pub(super) struct SlipKernel {
    /// The held (saturated) voltage, V.
    pub(super) volt: f64,
    /// `n k_M Volt / (R J)`, rad/s².
    drive: f64,
    /// `h`, s.
    pub(super) h: f64,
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
    pub(super) band: f64,
    /// `|θ̇|` below which `|d| = |θ̇| h/2` < [`SERIES_LIMIT`], rad/s.
    omega_limit: f64,
    /// `|θ̈|` below which every `|ε| ≤ h² |θ̈| / 2` < [`NEAR_LIMIT`], rad/s².
    acc_limit: f64,
}

impl SlipKernel {
    /// `(sin d, cos d)` for `d = h θ̇ / 2`: by the series while `|d| <` [`SERIES_LIMIT`], by libm beyond.
    pub(super) fn half_angle(&self, omega: f64) -> (f64, f64) {
        let d = self.h2 * omega;
        if d.abs() < SERIES_LIMIT {
            small_sin_cos(d)
        } else {
            d.sin_cos()
        }
    }

    pub(super) fn new(arm: &Arm, volt: f64, h: f64) -> Self {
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
pub(super) fn rotate(theta0: f64, sin0: f64, cos0: f64, theta: f64) -> (f64, f64) {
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
pub(super) fn small_sin_cos(d: f64) -> (f64, f64) {
    let d2 = d * d;
    // Horner forms with reciprocal constants (a division would sit on the integrator's critical path).
    let cos_d = 1.0 + d2 * (-1.0 / 2.0 + d2 * (1.0 / 24.0 + d2 * (-1.0 / 720.0)));
    let sin_d = d * (1.0 + d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0)));
    (sin_d, cos_d)
}
