//! ctrl-computed-torque: computed-torque control of the two-link planar arm with its exact model.
//!
//! For the arm `M(q) q̈ + C(q, q̇) q̇ + g(q) + B q̇ = τ` of [`plant_twolink`], the torque
//!
//! ```text
//! τ = M(q) (q̈_r + K_d (q̇_r − q̇) + K_p (q_r − q)) + C(q, q̇) q̇ + g(q) + B q̇
//! ```
//!
//! cancels the arm's dynamics (the inverse dynamics at the commanded acceleration), so that the tracking error
//! `e = q_r − q` of each joint obeys `ë + K_d ė + K_p e = 0`, decoupled and linear, whatever the coupling between the
//! joints. With [`Gains::critically_damped`] (`K_p = ω²`, `K_d = 2ω`) an initial error decays as
//! `e(t) = (e₀ + (ė₀ + ω e₀) t) e^{−ω t}`. Exact in continuous time with the exact model and no saturation; sampled,
//! the torque is held over each control period, which the tests bound.
//!
//! [`ComputedTorque`] is a [`control_traits::Controller`] of a [`Tracking`] observation: the arm's state and the
//! reference's position, velocity and acceleration at the same instant.
//!
//! # Example
//!
//! ```
//! use control_traits::{Controller, Plant};
//! use ctrl_computed_torque::{ComputedTorque, Gains, JointReference, Tracking};
//! use plant_twolink::{SampledTwoLink, TwoLinkParams, TwoLinkState};
//!
//! let plant = SampledTwoLink::standard(TwoLinkParams::standard())?;
//! let mut ctc = ComputedTorque::new(*plant.arm(), Gains::critically_damped([10.0, 10.0])?);
//! let reference = JointReference::at_rest([0.5, -0.3]);
//! let mut s = TwoLinkState::at_rest([0.0, 0.0]);
//! for _ in 0..100 {
//!     let tau = ctc.act(&Tracking { state: s, reference })?;
//!     plant.step(&mut s, tau)?;
//! }
//! // After 1 s, ω t = 10: the error is e₀ (1 + 10) e^{−10} ≈ 5e-4 e₀.
//! assert!((s.q[0] - 0.5).abs() < 1e-3 && (s.q[1] + 0.3).abs() < 1e-3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # References
//!
//! M. W. Spong, S. Hutchinson and M. Vidyasagar (2006), *Robot Modeling and Control*, Wiley, chapter 8
//! (inverse dynamics control).

use std::convert::Infallible;

use control_traits::Controller;
use plant_twolink::{TwoLink, TwoLinkState};

/// A gain that is not finite and positive.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field} must be finite and positive, got {value}")]
pub struct GainError {
    /// Which gain.
    pub field: &'static str,
    /// The value given.
    pub value: f64,
}

/// The error-dynamics gains of each joint: `ë + K_d ė + K_p e = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gains {
    kp: [f64; 2],
    kd: [f64; 2],
}

impl Gains {
    /// `K_p` (1/s²) and `K_d` (1/s) per joint.
    ///
    /// # Errors
    /// [`GainError`] for a gain that is not finite and positive.
    pub fn new(kp: [f64; 2], kd: [f64; 2]) -> Result<Self, GainError> {
        const NAMES: [&str; 4] = ["kp[0]", "kp[1]", "kd[0]", "kd[1]"];
        for (field, value) in NAMES.into_iter().zip([kp[0], kp[1], kd[0], kd[1]]) {
            if !(value.is_finite() && value > 0.0) {
                return Err(GainError { field, value });
            }
        }
        Ok(Self { kp, kd })
    }

    /// Critical damping at the natural frequency `omega` (rad/s) of each joint: `K_p = ω²`, `K_d = 2ω`.
    ///
    /// # Errors
    /// [`GainError`] for a frequency that is not finite and positive.
    pub fn critically_damped(omega: [f64; 2]) -> Result<Self, GainError> {
        for (field, value) in ["omega[0]", "omega[1]"].into_iter().zip(omega) {
            if !(value.is_finite() && value > 0.0) {
                return Err(GainError { field, value });
            }
        }
        Self::new(omega.map(|w| w * w), omega.map(|w| 2.0 * w))
    }

    /// `K_p` per joint, 1/s².
    pub fn kp(&self) -> [f64; 2] {
        self.kp
    }

    /// `K_d` per joint, 1/s.
    pub fn kd(&self) -> [f64; 2] {
        self.kd
    }
}

/// The reference at one instant: joint positions, velocities and accelerations.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointReference {
    /// `q_r`, rad.
    pub q: [f64; 2],
    /// `q̇_r`, rad/s.
    pub qd: [f64; 2],
    /// `q̈_r`, rad/s².
    pub qdd: [f64; 2],
}

impl JointReference {
    /// A fixed set point.
    pub const fn at_rest(q: [f64; 2]) -> Self {
        Self {
            q,
            qd: [0.0, 0.0],
            qdd: [0.0, 0.0],
        }
    }
}

/// What the controller observes: the arm's state and the reference at the same instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Tracking {
    /// The arm's state.
    pub state: TwoLinkState,
    /// The reference.
    pub reference: JointReference,
}

/// Computed-torque control with the arm's exact model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ComputedTorque {
    model: TwoLink,
    gains: Gains,
}

impl ComputedTorque {
    /// The controller of an arm whose model is `model` (the plant's own, for the exact-model reference).
    pub fn new(model: TwoLink, gains: Gains) -> Self {
        Self { model, gains }
    }

    /// The model.
    pub fn model(&self) -> &TwoLink {
        &self.model
    }

    /// The gains.
    pub fn gains(&self) -> &Gains {
        &self.gains
    }

    /// The commanded acceleration `q̈_r + K_d ė + K_p e`.
    pub fn commanded_acceleration(&self, o: &Tracking) -> [f64; 2] {
        let (s, r, g) = (&o.state, &o.reference, &self.gains);
        std::array::from_fn(|i| {
            r.qdd[i] + g.kd[i] * (r.qd[i] - s.qd[i]) + g.kp[i] * (r.q[i] - s.q[i])
        })
    }

    /// The torque `M(q) a + C(q, q̇) q̇ + g(q) + B q̇` for the commanded acceleration `a` (before the plant's saturation).
    pub fn torque(&self, o: &Tracking) -> [f64; 2] {
        let a = self.commanded_acceleration(o);
        let (q, qd) = (o.state.q, o.state.qd);
        let m = self.model.mass_matrix(q);
        let (c, g, f) = (
            self.model.coriolis(q, qd),
            self.model.gravity(q),
            self.model.friction(qd),
        );
        std::array::from_fn(|i| m[i][0] * a[0] + m[i][1] * a[1] + c[i] + g[i] + f[i])
    }
}

impl Controller<Tracking> for ComputedTorque {
    type Action = [f64; 2];
    type Error = Infallible;

    /// The computed torque for `observation`.
    fn act(&mut self, observation: &Tracking) -> Result<[f64; 2], Infallible> {
        Ok(self.torque(observation))
    }
}
