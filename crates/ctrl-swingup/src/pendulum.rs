//! The torque-limited pendulum: energy pumping, then an LQR upright.

use std::convert::Infallible;

use control_traits::Controller;
use ctrl_lqr::nalgebra::DMatrix;
use ctrl_lqr::{Lqr, RiccatiOptions, dlqr, spectral_radius, zero_order_hold};
use plant_pendulum::{Pendulum, PendulumState, SampledPendulum, wrap_angle};

use crate::error::DesignError;

/// The settings of a [`PendulumSwingUp`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PendulumSwingUpConfig {
    /// LQR state weights on `(θ, θ̇)` per control period.
    pub q: [f64; 2],
    /// LQR input weight per control period.
    pub r: f64,
    /// The energy deficit, J, below which the pumping torque falls proportionally from the limit to zero
    /// (a bang-bang law with a proportional band, so that it does not chatter at the target energy).
    pub energy_band: f64,
    /// The balancing LQR takes over when the wrapped angle from upright is below this, rad.
    pub switch_angle: f64,
}

impl Default for PendulumSwingUpConfig {
    /// `Q = diag(10, 1)`, `R = 1`, an energy band of 0.1 J, the switch at 0.5 rad from upright.
    fn default() -> Self {
        Self {
            q: [10.0, 1.0],
            r: 1.0,
            energy_band: 0.1,
            switch_angle: 0.5,
        }
    }
}

/// Energy-based swing-up and LQR balance for a [`SampledPendulum`].
///
/// Away from the top (`|wrap(θ)| ≥ switch_angle`) it applies `u = u_max · sat((E_top − E) / band) · s(θ̇)`, where
/// `E = ½ J θ̇² + m g l_c cos θ` is the pendulum's energy, `E_top = m g l_c` its value upright at rest and
/// `s(θ̇) = +1` for `θ̇ ≥ 0`, `−1` otherwise: the torque does work `u θ̇ ≥ 0` while energy is missing (and removes
/// it when there is too much); at rest hanging it starts with `+u_max`. Near the top it applies
/// `u = sat(−K (wrap(θ), θ̇))`, the discrete LQR of the linearisation at the plant's period.
///
/// # Examples
///
/// ```
/// use control_traits::{Controller, Plant};
/// use ctrl_swingup::{PendulumSwingUp, PendulumSwingUpConfig};
/// use plant_pendulum::{PendulumParams, PendulumState, SampledPendulum, wrap_angle};
///
/// let plant = SampledPendulum::standard(PendulumParams::gymnasium())?;
/// let mut controller = PendulumSwingUp::new(&plant, PendulumSwingUpConfig::default())?;
/// let mut s = PendulumState::hanging();
/// for _ in 0..200 {
///     let u = controller.act(&s)?;
///     plant.step(&mut s, u)?;
/// }
/// assert!(wrap_angle(s.theta).abs() < 1e-3 && s.omega.abs() < 1e-3, "upright after 10 s");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct PendulumSwingUp {
    pendulum: Pendulum,
    config: PendulumSwingUpConfig,
    lqr: Lqr,
    gain: [f64; 2],
    radius: f64,
}

impl PendulumSwingUp {
    /// The controller for `plant`, its LQR designed at the plant's period.
    ///
    /// # Errors
    /// [`DesignError::Setting`] for a setting that is not finite and positive, [`DesignError::Lqr`] if the Riccati
    /// iteration fails.
    pub fn new(
        plant: &SampledPendulum,
        config: PendulumSwingUpConfig,
    ) -> Result<Self, DesignError> {
        for (field, value) in [
            ("q[0]", config.q[0]),
            ("q[1]", config.q[1]),
            ("r", config.r),
            ("energy_band", config.energy_band),
            ("switch_angle", config.switch_angle),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(DesignError::Setting { field, value });
            }
        }
        let pendulum = *plant.pendulum();
        let lin = pendulum.linearize_upright();
        let a = DMatrix::from_fn(2, 2, |i, j| lin.a[i][j]);
        let b = DMatrix::from_fn(2, 1, |i, _| lin.b[i]);
        let sys = zero_order_hold(&a, &b, plant.period())?;
        let q = DMatrix::from_diagonal(&config.q.to_vec().into());
        let lqr = dlqr(
            &sys.a,
            &sys.b,
            &q,
            &DMatrix::from_element(1, 1, config.r),
            RiccatiOptions::default(),
        )?;
        let radius = spectral_radius(&sys.a, &sys.b, lqr.gain());
        let gain = std::array::from_fn(|j| lqr.gain()[(0, j)]);
        Ok(Self {
            pendulum,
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
    pub fn config(&self) -> &PendulumSwingUpConfig {
        &self.config
    }

    /// Whether the balancing LQR is in charge at `state`.
    pub fn balancing(&self, state: &PendulumState) -> bool {
        wrap_angle(state.theta).abs() < self.config.switch_angle
    }

    /// The torque the swing-up law asks for (before the plant's saturation).
    pub fn swing_torque(&self, state: &PendulumState) -> f64 {
        let limit = self.pendulum.params().torque_limit;
        let deficit = self.pendulum.upright_energy() - self.pendulum.energy(state);
        let direction = if state.omega >= 0.0 { 1.0 } else { -1.0 };
        limit * (deficit / self.config.energy_band).clamp(-1.0, 1.0) * direction
    }

    /// The torque the LQR asks for, saturated at the actuator's limit.
    pub fn balance_torque(&self, state: &PendulumState) -> f64 {
        let x = [wrap_angle(state.theta), state.omega];
        let u = -self.gain.iter().zip(x).map(|(k, x)| k * x).sum::<f64>();
        self.pendulum.saturate(u)
    }
}

impl Controller<PendulumState> for PendulumSwingUp {
    type Action = f64;
    type Error = Infallible;

    /// The torque for `state`: the LQR's near the top, the swing-up law's elsewhere.
    fn act(&mut self, state: &PendulumState) -> Result<f64, Infallible> {
        Ok(if self.balancing(state) {
            self.balance_torque(state)
        } else {
            self.swing_torque(state)
        })
    }
}
