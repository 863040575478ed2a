//! The continuous-time arm: mass matrix, Coriolis and centrifugal terms, gravity, energy.

use crate::error::ParamError;
use crate::params::TwoLinkParams;

/// The arm's state: joint angles and velocities.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TwoLinkState {
    /// `(q₁, q₂)`: link 1 from the horizontal, link 2 relative to link 1, rad (not wrapped).
    pub q: [f64; 2],
    /// `(q̇₁, q̇₂)`, rad/s.
    pub qd: [f64; 2],
}

impl TwoLinkState {
    /// A state from its angles and velocities.
    pub const fn new(q: [f64; 2], qd: [f64; 2]) -> Self {
        Self { q, qd }
    }

    /// At rest at `q`.
    pub const fn at_rest(q: [f64; 2]) -> Self {
        Self::new(q, [0.0, 0.0])
    }

    /// `(q₁, q₂, q̇₁, q̇₂)`.
    pub const fn to_array(self) -> [f64; 4] {
        [self.q[0], self.q[1], self.qd[0], self.qd[1]]
    }

    /// A state from `(q₁, q₂, q̇₁, q̇₂)`.
    pub const fn from_array(a: [f64; 4]) -> Self {
        Self::new([a[0], a[1]], [a[2], a[3]])
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.to_array().iter().all(|v| v.is_finite())
    }
}

/// A 2 × 2 matrix, rows first.
pub type Mat2 = [[f64; 2]; 2];

/// `M⁻¹ v` for a symmetric positive definite 2 × 2 `M`.
pub fn solve2(m: &Mat2, v: [f64; 2]) -> [f64; 2] {
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    [
        (m[1][1] * v[0] - m[0][1] * v[1]) / det,
        (m[0][0] * v[1] - m[1][0] * v[0]) / det,
    ]
}

/// A validated two-link arm: `M(q) q̈ + C(q, q̇) q̇ + g(q) = sat(τ) − B q̇`.
///
/// With `a = m₁ l_c1² + I₁ + m₂ l₁²`, `b = m₂ l_c2² + I₂`, `c = m₂ l₁ l_c2`:
///
/// ```text
/// M(q) = [[a + b + 2c cos q₂, b + c cos q₂], [b + c cos q₂, b]]
/// C(q, q̇) = c sin q₂ · [[−q̇₂, −(q̇₁ + q̇₂)], [q̇₁, 0]]
/// g(q) = g · [(m₁ l_c1 + m₂ l₁) cos q₁ + m₂ l_c2 cos(q₁ + q₂), m₂ l_c2 cos(q₁ + q₂)]
/// ```
///
/// `B = diag(b₁, b₂)` is the joints' viscous friction and `sat` clamps each torque to its joint's limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoLink {
    params: TwoLinkParams,
    a: f64,
    b: f64,
    c: f64,
}

impl TwoLink {
    /// An arm with checked parameters.
    ///
    /// # Errors
    /// [`ParamError`] from [`TwoLinkParams::validate`].
    pub fn new(params: TwoLinkParams) -> Result<Self, ParamError> {
        params.validate()?;
        let [l1, l2] = params.links;
        Ok(Self {
            params,
            a: l1.mass * l1.com_distance * l1.com_distance
                + l1.inertia
                + l2.mass * l1.length * l1.length,
            b: l2.mass * l2.com_distance * l2.com_distance + l2.inertia,
            c: l2.mass * l1.length * l2.com_distance,
        })
    }

    /// The parameters.
    pub fn params(&self) -> &TwoLinkParams {
        &self.params
    }

    /// The torques actually applied for a request: each clamped to its joint's limit.
    pub fn saturate(&self, tau: [f64; 2]) -> [f64; 2] {
        let [l1, l2] = self.params.links;
        [
            tau[0].clamp(-l1.torque_limit, l1.torque_limit),
            tau[1].clamp(-l2.torque_limit, l2.torque_limit),
        ]
    }

    /// The mass (inertia) matrix `M(q)`, symmetric positive definite.
    pub fn mass_matrix(&self, q: [f64; 2]) -> Mat2 {
        let cos2 = q[1].cos();
        let off = self.b + self.c * cos2;
        [[self.a + self.b + 2.0 * self.c * cos2, off], [off, self.b]]
    }

    /// The Coriolis and centrifugal matrix `C(q, q̇)` (the Christoffel form, so that `Ṁ − 2C` is skew-symmetric).
    pub fn coriolis_matrix(&self, q: [f64; 2], qd: [f64; 2]) -> Mat2 {
        let h = self.c * q[1].sin();
        [[-h * qd[1], -h * (qd[0] + qd[1])], [h * qd[0], 0.0]]
    }

    /// `C(q, q̇) q̇`.
    pub fn coriolis(&self, q: [f64; 2], qd: [f64; 2]) -> [f64; 2] {
        let h = self.c * q[1].sin();
        [
            -h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]),
            h * qd[0] * qd[0],
        ]
    }

    /// The gravity torques `g(q)`: what holds the arm still at `q`.
    pub fn gravity(&self, q: [f64; 2]) -> [f64; 2] {
        let [l1, l2] = self.params.links;
        let g = self.params.gravity;
        let outer = l2.mass * l2.com_distance * g * (q[0] + q[1]).cos();
        [
            (l1.mass * l1.com_distance + l2.mass * l1.length) * g * q[0].cos() + outer,
            outer,
        ]
    }

    /// The friction torques `B q̇`.
    pub fn friction(&self, qd: [f64; 2]) -> [f64; 2] {
        let [l1, l2] = self.params.links;
        [l1.friction * qd[0], l2.friction * qd[1]]
    }

    /// The joint accelerations `q̈ = M⁻¹ (τ − C q̇ − g − B q̇)` under already saturated torques.
    #[inline]
    pub fn accelerations(&self, s: &TwoLinkState, tau: [f64; 2]) -> [f64; 2] {
        let (c, g, f) = (
            self.coriolis(s.q, s.qd),
            self.gravity(s.q),
            self.friction(s.qd),
        );
        let rhs = [tau[0] - c[0] - g[0] - f[0], tau[1] - c[1] - g[1] - f[1]];
        solve2(&self.mass_matrix(s.q), rhs)
    }

    /// The right-hand side `(q̇, q̈)` under already saturated torques.
    #[inline]
    pub fn derivative(&self, z: &[f64; 4], tau: [f64; 2]) -> [f64; 4] {
        let s = TwoLinkState::from_array(*z);
        let qdd = self.accelerations(&s, tau);
        [z[2], z[3], qdd[0], qdd[1]]
    }

    /// The kinetic energy `½ q̇ᵀ M(q) q̇`, J.
    pub fn kinetic_energy(&self, s: &TwoLinkState) -> f64 {
        let m = self.mass_matrix(s.q);
        let [w1, w2] = s.qd;
        0.5 * (m[0][0] * w1 * w1 + 2.0 * m[0][1] * w1 * w2 + m[1][1] * w2 * w2)
    }

    /// The potential energy, J, zero with both centres of mass at the base's height:
    /// `(m₁ l_c1 + m₂ l₁) g sin q₁ + m₂ l_c2 g sin(q₁ + q₂)`.
    pub fn potential_energy(&self, q: [f64; 2]) -> f64 {
        let [l1, l2] = self.params.links;
        let g = self.params.gravity;
        (l1.mass * l1.com_distance + l2.mass * l1.length) * g * q[0].sin()
            + l2.mass * l2.com_distance * g * (q[0] + q[1]).sin()
    }

    /// The total mechanical energy, J; conserved without torque and friction, its rate `q̇ᵀ (τ − B q̇)`.
    pub fn energy(&self, s: &TwoLinkState) -> f64 {
        self.kinetic_energy(s) + self.potential_energy(s.q)
    }

    /// The tip's position `(x, y)`, m, from the base.
    pub fn tip(&self, q: [f64; 2]) -> [f64; 2] {
        let [l1, l2] = self.params.links;
        [
            l1.length * q[0].cos() + l2.length * (q[0] + q[1]).cos(),
            l1.length * q[0].sin() + l2.length * (q[0] + q[1]).sin(),
        ]
    }
}
