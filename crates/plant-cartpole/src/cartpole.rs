//! The continuous-time cart-pole: its right-hand side, energy, momentum and linearisation.

use std::f64::consts::PI;

use crate::error::ParamError;
use crate::params::CartPoleParams;

/// The cart-pole's state: cart position and velocity, pole angle from upright and angular velocity.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CartPoleState {
    /// Cart position `x`, m.
    pub x: f64,
    /// Cart velocity `ẋ`, m/s.
    pub v: f64,
    /// Pole angle θ from upright, rad (not wrapped).
    pub theta: f64,
    /// Pole angular velocity θ̇, rad/s.
    pub omega: f64,
}

impl CartPoleState {
    /// A state from its four components.
    pub const fn new(x: f64, v: f64, theta: f64, omega: f64) -> Self {
        Self { x, v, theta, omega }
    }

    /// At rest at the track's origin with the pole hanging down: where a swing-up starts.
    pub const fn hanging() -> Self {
        Self::new(0.0, 0.0, PI, 0.0)
    }

    /// The components `(x, ẋ, θ, θ̇)`.
    pub const fn to_array(self) -> [f64; 4] {
        [self.x, self.v, self.theta, self.omega]
    }

    /// A state from `(x, ẋ, θ, θ̇)`.
    pub const fn from_array(a: [f64; 4]) -> Self {
        Self::new(a[0], a[1], a[2], a[3])
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }
}

/// The linearisation at the upright equilibrium: `ż = A z + B F` with `z = (x, ẋ, θ, θ̇)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Linearization {
    /// `A`, 4 × 4.
    pub a: [[f64; 4]; 4],
    /// `B`, 4 × 1.
    pub b: [f64; 4],
}

/// A validated cart-pole. With `J = I_c + m l²` and `D = (M + m) J − (m l cos θ)²`:
///
/// ```text
/// (M + m) ẍ + m l cos θ · θ̈ − m l sin θ · θ̇² = sat(F)
/// m l cos θ · ẍ + J θ̈ − m g l sin θ = 0
/// ```
///
/// so `ẍ = (J (F + m l sin θ θ̇²) − m² l² g sin θ cos θ) / D` and
/// `θ̈ = ((M + m) m g l sin θ − m l cos θ (F + m l sin θ θ̇²)) / D`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CartPole {
    params: CartPoleParams,
}

impl CartPole {
    /// A cart-pole with checked parameters.
    ///
    /// # Errors
    /// [`ParamError`] from [`CartPoleParams::validate`].
    pub fn new(params: CartPoleParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self { params })
    }

    /// The parameters.
    pub fn params(&self) -> &CartPoleParams {
        &self.params
    }

    /// The force actually applied for a request: clamped to `±F_max` (a finite request; NaN passes through).
    pub fn saturate(&self, force: f64) -> f64 {
        force.clamp(-self.params.force_limit, self.params.force_limit)
    }

    /// The accelerations `(ẍ, θ̈)` at angle `theta`, angular velocity `omega`, under an already saturated force.
    #[inline]
    pub fn accelerations(&self, theta: f64, omega: f64, force: f64) -> (f64, f64) {
        let p = &self.params;
        let (s, c) = theta.sin_cos();
        let (m, l, j, mt) = (
            p.pole_mass,
            p.com_distance,
            p.pivot_inertia(),
            p.total_mass(),
        );
        let ml = m * l;
        let push = force + ml * s * omega * omega;
        let det = mt * j - ml * ml * c * c;
        let xacc = (j * push - ml * ml * p.gravity * s * c) / det;
        let thacc = (mt * ml * p.gravity * s - ml * c * push) / det;
        (xacc, thacc)
    }

    /// The right-hand side `(ẋ, ẍ, θ̇, θ̈)` under an already saturated force.
    #[inline]
    pub fn derivative(&self, z: &[f64; 4], force: f64) -> [f64; 4] {
        let (xacc, thacc) = self.accelerations(z[2], z[3], force);
        [z[1], xacc, z[3], thacc]
    }

    /// The force that gives the cart the acceleration `xacc` at this state (the model inverted for the cart:
    /// a partial feedback linearisation), before saturation.
    pub fn force_for(&self, s: &CartPoleState, xacc: f64) -> f64 {
        let p = &self.params;
        let (sn, c) = s.theta.sin_cos();
        let ml = p.pole_mass * p.com_distance;
        let thacc = (ml * p.gravity * sn - ml * c * xacc) / p.pivot_inertia();
        p.total_mass() * xacc + ml * c * thacc - ml * sn * s.omega * s.omega
    }

    /// The total mechanical energy
    /// `½ (M + m) ẋ² + m l ẋ θ̇ cos θ + ½ J θ̇² + m g l cos θ`, J (potential zero at the pivot's height);
    /// conserved without force.
    pub fn energy(&self, s: &CartPoleState) -> f64 {
        let p = &self.params;
        let ml = p.pole_mass * p.com_distance;
        0.5 * p.total_mass() * s.v * s.v
            + ml * s.v * s.omega * s.theta.cos()
            + 0.5 * p.pivot_inertia() * s.omega * s.omega
            + ml * p.gravity * s.theta.cos()
    }

    /// The pole's own energy seen from the pivot, `½ J θ̇² + m g l (cos θ − 1)`: zero upright at rest,
    /// `−2 m g l` hanging at rest; what a swing-up drives to zero.
    pub fn pole_energy(&self, s: &CartPoleState) -> f64 {
        let p = &self.params;
        0.5 * p.pivot_inertia() * s.omega * s.omega
            + p.pole_mass * p.com_distance * p.gravity * (s.theta.cos() - 1.0)
    }

    /// The horizontal momentum `(M + m) ẋ + m l θ̇ cos θ`, kg·m/s; conserved without force.
    pub fn momentum(&self, s: &CartPoleState) -> f64 {
        let p = &self.params;
        p.total_mass() * s.v + p.pole_mass * p.com_distance * s.omega * s.theta.cos()
    }

    /// The period of small oscillations of the hanging pole with the cart free, s:
    /// `2π √(((M + m) J − m² l²) / ((M + m) m g l))`; infinite without gravity.
    pub fn small_oscillation_period(&self) -> f64 {
        let p = &self.params;
        let ml = p.pole_mass * p.com_distance;
        let det = p.total_mass() * p.pivot_inertia() - ml * ml;
        2.0 * PI * (det / (p.total_mass() * ml * p.gravity)).sqrt()
    }

    /// The linearisation at the upright equilibrium.
    pub fn linearize_upright(&self) -> Linearization {
        let p = &self.params;
        let ml = p.pole_mass * p.com_distance;
        let (j, mt) = (p.pivot_inertia(), p.total_mass());
        let det = mt * j - ml * ml;
        Linearization {
            a: [
                [0.0, 1.0, 0.0, 0.0],
                [0.0, 0.0, -ml * ml * p.gravity / det, 0.0],
                [0.0, 0.0, 0.0, 1.0],
                [0.0, 0.0, mt * ml * p.gravity / det, 0.0],
            ],
            b: [0.0, j / det, 0.0, -ml / det],
        }
    }
}
