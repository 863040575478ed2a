//! The physical parameters and their named sets.

use crate::error::ParamError;

/// A cart on a frictionless horizontal track, a rigid pole on a frictionless pivot on the cart, and a force on the
/// cart along the track.
///
/// SI units throughout. The pole's angle θ is measured from upright, positive in the direction of positive `x`
/// (the pole's centre of mass is at `(x + l sin θ, l cos θ)`); θ = π hangs down.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CartPoleParams {
    /// Cart mass `M`, kg.
    pub cart_mass: f64,
    /// Pole mass `m`, kg.
    pub pole_mass: f64,
    /// Distance `l` from the pivot to the pole's centre of mass, m (half the length of a uniform pole).
    pub com_distance: f64,
    /// The pole's inertia about its centre of mass `I_c`, kg·m² (`m l² / 3` for a uniform pole of length `2 l`;
    /// 0 for a point mass).
    pub pole_inertia: f64,
    /// Gravitational acceleration `g`, m/s².
    pub gravity: f64,
    /// Largest force magnitude `F_max` on the cart, N; requests beyond it are applied as the limit.
    pub force_limit: f64,
}

impl CartPoleParams {
    /// Gymnasium's `CartPole-v1`: cart 1 kg, a uniform pole of 0.1 kg and half-length 0.5 m
    /// (`I_c = m l² / 3`), g = 9.8 m/s², force 10 N (Gymnasium applies exactly ±10 N; here it is the limit).
    ///
    /// Gymnasium's equations (Florian 2007, frictionless) are the ones of this model for that pole.
    pub const fn gymnasium() -> Self {
        Self {
            cart_mass: 1.0,
            pole_mass: 0.1,
            com_distance: 0.5,
            pole_inertia: 0.1 * 0.5 * 0.5 / 3.0,
            gravity: 9.8,
            force_limit: 10.0,
        }
    }

    /// The same cart-pole without a force limit (an unlimited actuator), for conservation checks.
    pub const fn unlimited(self) -> Self {
        Self {
            force_limit: f64::INFINITY,
            ..self
        }
    }

    /// The total mass `M + m`, kg.
    pub fn total_mass(&self) -> f64 {
        self.cart_mass + self.pole_mass
    }

    /// The pole's inertia about the pivot, `J = I_c + m l²`, kg·m².
    pub fn pivot_inertia(&self) -> f64 {
        self.pole_inertia + self.pole_mass * self.com_distance * self.com_distance
    }

    /// Checks that the set describes a physical cart-pole.
    ///
    /// # Errors
    /// [`ParamError`] naming the first offending field. The force limit may be infinite (an unlimited actuator).
    pub fn validate(&self) -> Result<(), ParamError> {
        let finite = [
            ("cart_mass", self.cart_mass),
            ("pole_mass", self.pole_mass),
            ("com_distance", self.com_distance),
            ("pole_inertia", self.pole_inertia),
            ("gravity", self.gravity),
        ];
        for (field, value) in finite {
            if !value.is_finite() {
                return Err(ParamError::NonFinite { field, value });
            }
        }
        for (field, value) in [
            ("cart_mass", self.cart_mass),
            ("pole_mass", self.pole_mass),
            ("com_distance", self.com_distance),
        ] {
            if value <= 0.0 {
                return Err(ParamError::NonPositive { field, value });
            }
        }
        for (field, value) in [
            ("pole_inertia", self.pole_inertia),
            ("gravity", self.gravity),
        ] {
            if value < 0.0 {
                return Err(ParamError::Negative { field, value });
            }
        }
        if self.force_limit.is_nan() {
            return Err(ParamError::NonFinite {
                field: "force_limit",
                value: self.force_limit,
            });
        }
        if self.force_limit <= 0.0 {
            return Err(ParamError::NonPositive {
                field: "force_limit",
                value: self.force_limit,
            });
        }
        Ok(())
    }
}
