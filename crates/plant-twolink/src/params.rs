//! The physical parameters and their named set.

use crate::error::ParamError;

/// One rigid link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link {
    /// Mass, kg.
    pub mass: f64,
    /// Length from its joint to the next joint (or the tip), m.
    pub length: f64,
    /// Distance from its joint to its centre of mass, m (between 0 and `length`).
    pub com_distance: f64,
    /// Inertia about its centre of mass, perpendicular to the plane, kg·m².
    pub inertia: f64,
    /// Viscous friction at its joint, N·m·s/rad.
    pub friction: f64,
    /// Largest torque magnitude its joint's actuator gives, N·m.
    pub torque_limit: f64,
}

impl Link {
    /// A uniform rod of `mass` and `length` (centre at the middle, inertia `m l² / 12`), frictionless, with the given
    /// torque limit.
    pub const fn uniform_rod(mass: f64, length: f64, torque_limit: f64) -> Self {
        Self {
            mass,
            length,
            com_distance: 0.5 * length,
            inertia: mass * length * length / 12.0,
            friction: 0.0,
            torque_limit,
        }
    }
}

/// A two-link planar arm moving in a vertical plane.
///
/// Joint 1 is fixed; `q₁` is link 1's angle from the horizontal (positive upwards, counter-clockwise), `q₂` link 2's
/// angle relative to link 1. Gravity acts along −y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoLinkParams {
    /// Link 1 (from the base) and link 2.
    pub links: [Link; 2],
    /// Gravitational acceleration, m/s².
    pub gravity: f64,
}

impl TwoLinkParams {
    /// A human-arm-sized pair of uniform rods: upper link 2 kg and 0.5 m, lower link 1 kg and 0.4 m,
    /// g = 9.81 m/s², joint friction 0.1 and 0.05 N·m·s/rad, torque limits 40 and 20 N·m (the gravity torques at
    /// joint 1 with the arm stretched out horizontally are 13.7 N·m, so the limits leave room to accelerate).
    pub const fn standard() -> Self {
        let mut upper = Link::uniform_rod(2.0, 0.5, 40.0);
        upper.friction = 0.1;
        let mut lower = Link::uniform_rod(1.0, 0.4, 20.0);
        lower.friction = 0.05;
        Self {
            links: [upper, lower],
            gravity: 9.81,
        }
    }

    /// The same arm without friction and without torque limits, for conservation checks.
    pub const fn conservative(self) -> Self {
        let mut out = self;
        let mut i = 0;
        while i < 2 {
            out.links[i].friction = 0.0;
            out.links[i].torque_limit = f64::INFINITY;
            i += 1;
        }
        out
    }

    /// Checks that the set describes a physical arm.
    ///
    /// # Errors
    /// [`ParamError`] naming the first offending field. Torque limits may be infinite.
    pub fn validate(&self) -> Result<(), ParamError> {
        if !self.gravity.is_finite() {
            return Err(ParamError::NonFinite {
                field: "gravity",
                value: self.gravity,
            });
        }
        if self.gravity < 0.0 {
            return Err(ParamError::Negative {
                field: "gravity",
                value: self.gravity,
            });
        }
        const NAMES: [[&str; 6]; 2] = [
            [
                "links[0].mass",
                "links[0].length",
                "links[0].com_distance",
                "links[0].inertia",
                "links[0].friction",
                "links[0].torque_limit",
            ],
            [
                "links[1].mass",
                "links[1].length",
                "links[1].com_distance",
                "links[1].inertia",
                "links[1].friction",
                "links[1].torque_limit",
            ],
        ];
        for (link, names) in self.links.iter().zip(NAMES) {
            let values = [
                link.mass,
                link.length,
                link.com_distance,
                link.inertia,
                link.friction,
                link.torque_limit,
            ];
            for (field, value) in names.into_iter().zip(values).take(5) {
                if !value.is_finite() {
                    return Err(ParamError::NonFinite { field, value });
                }
            }
            if link.torque_limit.is_nan() {
                return Err(ParamError::NonFinite {
                    field: names[5],
                    value: link.torque_limit,
                });
            }
            for (field, value) in [
                (names[0], link.mass),
                (names[1], link.length),
                (names[5], link.torque_limit),
            ] {
                if value <= 0.0 {
                    return Err(ParamError::NonPositive { field, value });
                }
            }
            for (field, value) in [(names[3], link.inertia), (names[4], link.friction)] {
                if value < 0.0 {
                    return Err(ParamError::Negative { field, value });
                }
            }
            if !(0.0..=link.length).contains(&link.com_distance) {
                return Err(ParamError::CentreOutsideLink {
                    field: names[2],
                    value: link.com_distance,
                    length: link.length,
                });
            }
        }
        // det M(q) ≥ (m₁ l_c1² + I₁)(m₂ l_c2² + I₂) + m₂ l₁² I₂, and M₂₂ = m₂ l_c2² + I₂.
        let [a, b] = self.links;
        let own = [
            a.mass * a.com_distance * a.com_distance + a.inertia,
            b.mass * b.com_distance * b.com_distance + b.inertia,
        ];
        if own[1] <= 0.0 || own[0] * own[1] + b.mass * a.length * a.length * b.inertia <= 0.0 {
            return Err(ParamError::SingularMassMatrix);
        }
        Ok(())
    }
}
