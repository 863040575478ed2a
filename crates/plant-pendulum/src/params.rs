//! The physical parameters and their named sets.

use crate::error::ParamError;

/// A rigid pendulum on a frictionless or viscously damped pivot, driven by a torque at the pivot.
///
/// SI units throughout. The angle θ is measured from the upright position, so that θ = 0 is the unstable equilibrium
/// and θ = π hangs down; a positive torque accelerates θ positively.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PendulumParams {
    /// Mass `m`, kg.
    pub mass: f64,
    /// Distance `l_c` from the pivot to the centre of mass, m.
    pub com_distance: f64,
    /// Moment of inertia `J` about the pivot, kg·m² (at least `m l_c²`).
    pub inertia: f64,
    /// Viscous damping `b` at the pivot, N·m·s/rad.
    pub damping: f64,
    /// Gravitational acceleration `g`, m/s².
    pub gravity: f64,
    /// Largest torque magnitude `u_max` the actuator gives, N·m; requests beyond it are applied as the limit.
    pub torque_limit: f64,
}

impl PendulumParams {
    /// Gymnasium's `Pendulum-v1`: a uniform rod of mass 1 kg and length 1 m (`l_c` = 0.5 m, `J` = m l²/3 = 1/3 kg·m²),
    /// g = 10 m/s², no damping, torque limit 2 N·m, well below the gravity torque `m g l_c` = 5 N·m.
    ///
    /// Gymnasium's update `θ̇ += (3 g / (2 l) sin θ + 3 / (m l²) u) dt` is `J θ̈ = m g l_c sin θ + u` for this rod.
    pub const fn gymnasium() -> Self {
        Self {
            mass: 1.0,
            com_distance: 0.5,
            inertia: 1.0 / 3.0,
            damping: 0.0,
            gravity: 10.0,
            torque_limit: 2.0,
        }
    }

    /// A point mass `mass` at distance `length` (`J = m l²`), undamped, with the given gravity and torque limit.
    pub const fn point_mass(mass: f64, length: f64, gravity: f64, torque_limit: f64) -> Self {
        Self {
            mass,
            com_distance: length,
            inertia: mass * length * length,
            damping: 0.0,
            gravity,
            torque_limit,
        }
    }

    /// The same pendulum without damping and without a torque limit (an unlimited actuator), for conservation checks.
    pub const fn conservative(self) -> Self {
        Self {
            damping: 0.0,
            torque_limit: f64::INFINITY,
            ..self
        }
    }

    /// The largest gravity torque, `m g l_c` (horizontal pendulum), N·m.
    pub fn gravity_torque(&self) -> f64 {
        self.mass * self.gravity * self.com_distance
    }

    /// Checks that the set describes a physical pendulum.
    ///
    /// # Errors
    /// [`ParamError`] naming the first offending field. The torque limit may be infinite (an unlimited actuator).
    pub fn validate(&self) -> Result<(), ParamError> {
        for (field, value) in [
            ("mass", self.mass),
            ("com_distance", self.com_distance),
            ("inertia", self.inertia),
            ("damping", self.damping),
            ("gravity", self.gravity),
        ] {
            if !value.is_finite() {
                return Err(ParamError::NonFinite { field, value });
            }
        }
        for (field, value) in [
            ("mass", self.mass),
            ("com_distance", self.com_distance),
            ("inertia", self.inertia),
        ] {
            if value <= 0.0 {
                return Err(ParamError::NonPositive { field, value });
            }
        }
        for (field, value) in [("damping", self.damping), ("gravity", self.gravity)] {
            if value < 0.0 {
                return Err(ParamError::Negative { field, value });
            }
        }
        if self.torque_limit.is_nan() {
            return Err(ParamError::NonFinite {
                field: "torque_limit",
                value: self.torque_limit,
            });
        }
        if self.torque_limit <= 0.0 {
            return Err(ParamError::NonPositive {
                field: "torque_limit",
                value: self.torque_limit,
            });
        }
        let point_mass = self.mass * self.com_distance * self.com_distance;
        // The rounding of m l² / 3 and friends: a relative slack of a few ulps.
        if self.inertia < point_mass * (1.0 - 4.0 * f64::EPSILON) {
            return Err(ParamError::InertiaBelowPointMass {
                inertia: self.inertia,
                point_mass,
            });
        }
        Ok(())
    }
}
