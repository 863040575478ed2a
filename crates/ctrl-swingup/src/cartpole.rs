//! The cart-pole: the pole's energy pumped by the cart's acceleration, then an LQR upright.

use std::convert::Infallible;
use std::f64::consts::PI;

use control_traits::Controller;
use ctrl_lqr::nalgebra::DMatrix;
use ctrl_lqr::{Lqr, RiccatiOptions, dlqr, spectral_radius, zero_order_hold};
use plant_cartpole::{CartPole, CartPoleState, SampledCartPole};

use crate::error::DesignError;

/// θ wrapped into `[−π, π)`.
fn wrap(theta: f64) -> f64 {
    (theta + PI).rem_euclid(2.0 * PI) - PI
}

/// The settings of a [`CartPoleSwingUp`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CartPoleSwingUpConfig {
    /// LQR state weights on `(x, ẋ, θ, θ̇)` per control period.
    pub q: [f64; 4],
    /// LQR input weight per control period.
    pub r: f64,
    /// The cart acceleration that pumps the pole's energy, m/s².
    pub pump_acceleration: f64,
    /// The energy deficit, J, below which the pumping falls proportionally to zero.
    pub energy_band: f64,
    /// The gain pulling the cart back to the track's origin while swinging, 1/s² (on `x`).
    pub centring_position: f64,
    /// The gain damping the cart while swinging, 1/s (on `ẋ`).
    pub centring_velocity: f64,
    /// The balancing LQR takes over when the wrapped angle from upright is below this, rad.
    pub switch_angle: f64,
}

impl Default for CartPoleSwingUpConfig {
    /// `Q = diag(5, 1, 10, 1)`, `R = 0.1`; pumping at 4 m/s² with a band of 0.02 J; centring gains 2 (on `x`) and
    /// 4 (on `ẋ`); the switch at 0.3 rad: chosen on the tuning grid of `examples/tune_cartpole.rs`.
    fn default() -> Self {
        Self {
            q: [5.0, 1.0, 10.0, 1.0],
            r: 0.1,
            pump_acceleration: 4.0,
            energy_band: 0.02,
            centring_position: 2.0,
            centring_velocity: 4.0,
            switch_angle: 0.3,
        }
    }
}

/// Energy-based swing-up and LQR balance for a [`SampledCartPole`].
///
/// Away from the top it asks for the cart acceleration
/// `a = −a_p · sat(−E_p / band) · s(θ̇ cos θ) − k_x x − k_v ẋ`, where `E_p = ½ J θ̇² + m g l (cos θ − 1)` is the
/// pole's energy (zero upright at rest) and `s(y) = +1` for `y ≥ 0`, `−1` otherwise: since
/// `dE_p/dt = −m l cos θ · θ̇ · ẍ`, the first term adds energy while it is missing (Åström & Furuta 2000), and the
/// others keep the cart near the origin. The force that gives that acceleration comes from the exact model
/// ([`CartPole::force_for`]), saturated at `±F_max`. Near the top it applies `F = sat(−K (x, ẋ, wrap(θ), θ̇))`,
/// the discrete LQR of the linearisation at the plant's period.
///
/// # Examples
///
/// ```
/// use control_traits::{Controller, Plant};
/// use ctrl_swingup::{CartPoleSwingUp, CartPoleSwingUpConfig};
/// use plant_cartpole::{CartPoleParams, CartPoleState, SampledCartPole};
///
/// let plant = SampledCartPole::standard(CartPoleParams::gymnasium())?;
/// let mut controller = CartPoleSwingUp::new(&plant, CartPoleSwingUpConfig::default())?;
/// let mut s = CartPoleState::hanging();
/// for _ in 0..1000 {
///     let f = controller.act(&s)?;
///     plant.step(&mut s, f)?;
/// }
/// assert!(s.theta.cos() > 0.9999 && s.x.abs() < 0.01, "upright and centred after 20 s: {s:?}");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct CartPoleSwingUp {
    cartpole: CartPole,
    config: CartPoleSwingUpConfig,
    lqr: Lqr,
    gain: [f64; 4],
    radius: f64,
}

impl CartPoleSwingUp {
    /// The controller for `plant`, its LQR designed at the plant's period.
    ///
    /// # Errors
    /// [`DesignError::Setting`] for a setting that is not finite and positive (the centring gains may be zero),
    /// [`DesignError::Lqr`] if the Riccati iteration fails.
    pub fn new(
        plant: &SampledCartPole,
        config: CartPoleSwingUpConfig,
    ) -> Result<Self, DesignError> {
        let c = &config;
        let positive = [
            ("q[0]", c.q[0]),
            ("q[1]", c.q[1]),
            ("q[2]", c.q[2]),
            ("q[3]", c.q[3]),
            ("r", c.r),
            ("pump_acceleration", c.pump_acceleration),
            ("energy_band", c.energy_band),
            ("switch_angle", c.switch_angle),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(DesignError::Setting { field, value });
            }
        }
        for (field, value) in [
            ("centring_position", c.centring_position),
            ("centring_velocity", c.centring_velocity),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(DesignError::Setting { field, value });
            }
        }
        let cartpole = *plant.cartpole();
        let lin = cartpole.linearize_upright();
        let a = DMatrix::from_fn(4, 4, |i, j| lin.a[i][j]);
        let b = DMatrix::from_fn(4, 1, |i, _| lin.b[i]);
        let sys = zero_order_hold(&a, &b, plant.period())?;
        let q = DMatrix::from_diagonal(&config.q.to_vec().into());
        let r = DMatrix::from_element(1, 1, config.r);
        let lqr = dlqr(&sys.a, &sys.b, &q, &r, RiccatiOptions::default())?;
        let radius = spectral_radius(&sys.a, &sys.b, lqr.gain());
        let gain = std::array::from_fn(|j| lqr.gain()[(0, j)]);
        Ok(Self {
            cartpole,
            config,
            lqr,
            gain,
            radius,
        })
    }

    /// The balancing LQR design.
    pub fn lqr(&self) -> &Lqr {
        &self.lqr
    }

    /// The spectral radius of the sampled, linearised, unsaturated closed loop (below 1: stable).
    pub fn closed_loop_radius(&self) -> f64 {
        self.radius
    }

    /// The settings.
    pub fn config(&self) -> &CartPoleSwingUpConfig {
        &self.config
    }

    /// Whether the balancing LQR is in charge at `state`.
    pub fn balancing(&self, state: &CartPoleState) -> bool {
        wrap(state.theta).abs() < self.config.switch_angle
    }

    /// The force the swing-up law asks for, saturated at the actuator's limit.
    pub fn swing_force(&self, s: &CartPoleState) -> f64 {
        let c = &self.config;
        let deficit = -self.cartpole.pole_energy(s);
        let direction = if s.omega * s.theta.cos() >= 0.0 {
            1.0
        } else {
            -1.0
        };
        let pump = -c.pump_acceleration * (deficit / c.energy_band).clamp(-1.0, 1.0) * direction;
        let xacc = pump - c.centring_position * s.x - c.centring_velocity * s.v;
        self.cartpole.saturate(self.cartpole.force_for(s, xacc))
    }

    /// The force the LQR asks for, saturated at the actuator's limit.
    pub fn balance_force(&self, s: &CartPoleState) -> f64 {
        let x = [s.x, s.v, wrap(s.theta), s.omega];
        let u = -self.gain.iter().zip(x).map(|(k, x)| k * x).sum::<f64>();
        self.cartpole.saturate(u)
    }
}

impl Controller<CartPoleState> for CartPoleSwingUp {
    type Action = f64;
    type Error = Infallible;

    /// The force for `state`: the LQR's near the top, the swing-up law's elsewhere.
    fn act(&mut self, state: &CartPoleState) -> Result<f64, Infallible> {
        Ok(if self.balancing(state) {
            self.balance_force(state)
        } else {
            self.swing_force(state)
        })
    }
}
