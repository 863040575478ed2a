//! Parameter sets: the motor ([`MotorParams`]) and the arm it drives ([`ArmParams`]).
//!
//! All quantities are SI: Ω, N·m/A, kg·m², N·m, kg, m, m/s², V, rad/s.
//! The named constructors hold the values used by the reproduction; `docs/plant.md` gives their sources.

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, non_negative, positive};

/// Seconds per minute over radians per revolution: multiply rad/s by this to get rpm.
const RPM_PER_RAD_S: f64 = 60.0 / (2.0 * std::f64::consts::PI);

/// A brushed DC motor, in maxon's catalogue symbols.
///
/// Armature inductance is neglected, as in equation 6.
///
/// # References
///
/// Agostini & Celaya (2005), equations 5 and 6: `R`, `k_M`, `J_R` and `M_R`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotorParams {
    /// Terminal resistance `R`, Ω.
    pub terminal_resistance: f64,
    /// Torque constant `k_M`, N·m/A (equal to the back-EMF constant in V·s/rad).
    pub torque_constant: f64,
    /// Rotor inertia `J_R`, kg·m².
    pub rotor_inertia: f64,
    /// Coulomb friction torque `M_R` at the motor shaft, N·m.
    /// Zero turns friction off.
    pub friction_torque: f64,
    /// Nominal (winding) voltage, V.
    /// Not used by the dynamics; it is the voltage of the catalogue figures checked by [`MotorParams::stall_torque`] and friends.
    pub nominal_voltage: f64,
}

impl MotorParams {
    /// The stand-in for the paper's "Maxon 118800": a maxon RE 40 (Ø40 mm, graphite brushes, 150 W), 48 V winding.
    ///
    /// The paper's order number is not in any catalogue text available to this project.
    /// The ±48 V action range points to a 48 V winding of a graphite-brush maxon motor of the 70–150 W class,
    /// and the RE 40 48 V winding (order number 148867) is used in its place.
    /// Values (catalogue figures as recalled, see `docs/plant.md` for the cross-checks):
    ///
    /// | field | value | catalogue line |
    /// |---|---|---|
    /// | `terminal_resistance` | 1.16 Ω | terminal resistance |
    /// | `torque_constant` | 60.3 mN·m/A | torque constant (speed constant 158 rpm/V) |
    /// | `rotor_inertia` | 142 g·cm² | rotor inertia (134 g·cm² in older editions) |
    /// | `friction_torque` | 4.16 mN·m | `k_M` × no-load current 69 mA |
    /// | `nominal_voltage` | 48 V | nominal voltage |
    ///
    /// # Examples
    ///
    /// ```
    /// let m = plant_dcmotor::MotorParams::maxon_re40_48v();
    /// // Stall torque k_M U / R: the catalogue says 2 500 mN·m.
    /// assert!((m.stall_torque(48.0) - 2.50).abs() < 0.01);
    /// ```
    pub fn maxon_re40_48v() -> Self {
        let torque_constant = 60.3e-3;
        Self {
            terminal_resistance: 1.16,
            torque_constant,
            rotor_inertia: 142e-7,
            friction_torque: torque_constant * 69e-3,
            nominal_voltage: 48.0,
        }
    }

    /// Checks every field; the error names the first bad one, prefixed with `motor.`.
    ///
    /// # Errors
    ///
    /// [`ParamError::NonFinite`] for NaN or infinite fields,
    /// [`ParamError::NonPositive`] for a resistance, constant, inertia or nominal voltage ≤ 0,
    /// [`ParamError::Negative`] for a negative friction torque.
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("motor.terminal_resistance", self.terminal_resistance)?;
        positive("motor.torque_constant", self.torque_constant)?;
        positive("motor.rotor_inertia", self.rotor_inertia)?;
        non_negative("motor.friction_torque", self.friction_torque)?;
        positive("motor.nominal_voltage", self.nominal_voltage)?;
        Ok(())
    }

    /// Stall torque `k_M U / R` at terminal voltage `u`, N·m.
    pub fn stall_torque(&self, u: f64) -> f64 {
        self.torque_constant * u / self.terminal_resistance
    }

    /// Starting (stall) current `U / R` at terminal voltage `u`, A.
    pub fn starting_current(&self, u: f64) -> f64 {
        u / self.terminal_resistance
    }

    /// Speed constant `1 / k_M`, in the catalogue's unit rpm/V.
    pub fn speed_constant_rpm_per_volt(&self) -> f64 {
        RPM_PER_RAD_S / self.torque_constant
    }

    /// No-load speed of the unloaded motor at terminal voltage `u`, rad/s: `(U − R M_R / k_M) / k_M`.
    pub fn no_load_speed(&self, u: f64) -> f64 {
        (u - self.terminal_resistance * self.friction_torque / self.torque_constant)
            / self.torque_constant
    }

    /// No-load current `M_R / k_M`, A.
    pub fn no_load_current(&self) -> f64 {
        self.friction_torque / self.torque_constant
    }

    /// Mechanical time constant of the unloaded motor `R J_R / k_M²`, s.
    pub fn mechanical_time_constant(&self) -> f64 {
        self.terminal_resistance * self.rotor_inertia
            / (self.torque_constant * self.torque_constant)
    }
}

/// The single rotational link of the paper's section 3, its load, gearbox, motor and actuator.
///
/// The angle θ is measured from the horizontal, positive upwards; gravity pulls with `m l g cos θ`.
///
/// # References
///
/// Agostini & Celaya (2005), section 3, equations 5 and 6.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArmParams {
    /// Load mass `m`, kg, a point mass at the end of the link.
    pub mass: f64,
    /// Link length `l`, m: distance from the joint to the load.
    pub length: f64,
    /// Gear ratio `n` (motor turns per joint turn), dimensionless.
    pub gear_ratio: f64,
    /// Gravitational acceleration `g`, m/s². Zero turns gravity off.
    pub gravity: f64,
    /// The motor.
    pub motor: MotorParams,
    /// Actuator limit, V: requests are clipped to `±voltage_limit` (see [`Arm::saturate`](crate::Arm::saturate)).
    pub voltage_limit: f64,
    /// Half-width of the Karnopp stick band in joint velocity, rad/s.
    /// While `|θ̇|` is below it and the applied torque is inside `±n M_R`, the arm sticks (`θ̇ = 0` exactly).
    /// Zero leaves only the zero-crossing tests, which stop an arm whose θ̇ reaches zero within a step
    /// (see the crate documentation).
    pub stick_velocity: f64,
    /// Whether the back-EMF term `−k_M n θ̇` of equation 6 is present.
    /// Always `true` for the real motor; `false` gives the conservative system used to check energy conservation.
    pub back_emf: bool,
}

impl ArmParams {
    /// The arm of the paper: m = 10 kg at l = 0.5 m, n = 100, g = 9.81 m/s², the [`MotorParams::maxon_re40_48v`] stand-in,
    /// ±48 V actuator, a stick band of 1e-3 rad/s, back-EMF on.
    ///
    /// The stick band is our choice (the paper is silent): it is about three times the largest velocity change
    /// one 1 ms step can make while the applied torque is inside the friction band (`2 n M_R dt / J` ≈ 3.2e-4 rad/s),
    /// so a decelerating arm cannot jump over it, and far below any speed a controller cares about.
    ///
    /// # Examples
    ///
    /// ```
    /// let p = plant_dcmotor::ArmParams::paper();
    /// assert!((p.mass * p.length * p.gravity - 49.05).abs() < 1e-12);
    /// ```
    pub fn paper() -> Self {
        Self {
            mass: 10.0,
            length: 0.5,
            gear_ratio: 100.0,
            gravity: 9.81,
            motor: MotorParams::maxon_re40_48v(),
            voltage_limit: 48.0,
            stick_velocity: 1e-3,
            back_emf: true,
        }
    }

    /// Checks every field; the error names the first bad one.
    ///
    /// # Errors
    ///
    /// [`ParamError::NonFinite`] for NaN or infinite fields,
    /// [`ParamError::NonPositive`] for a mass, length, gear ratio or voltage limit ≤ 0 (and the motor's positive fields),
    /// [`ParamError::Negative`] for negative gravity, friction or stick band.
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("mass", self.mass)?;
        positive("length", self.length)?;
        positive("gear_ratio", self.gear_ratio)?;
        non_negative("gravity", self.gravity)?;
        self.motor.validate()?;
        positive("voltage_limit", self.voltage_limit)?;
        non_negative("stick_velocity", self.stick_velocity)?;
        Ok(())
    }

    /// Inertia seen at the joint, `n² J_R + m l²`, kg·m² (the coefficient of θ̈ in equation 5).
    pub fn joint_inertia(&self) -> f64 {
        self.gear_ratio * self.gear_ratio * self.motor.rotor_inertia
            + self.mass * self.length * self.length
    }

    /// The same parameters with gravity and friction off (`g = 0`, `M_R = 0`): the linear first-order velocity plant.
    pub fn without_gravity_and_friction(mut self) -> Self {
        self.gravity = 0.0;
        self.motor.friction_torque = 0.0;
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Relative difference.
    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn stand_in_motor_is_self_consistent() {
        let m = MotorParams::maxon_re40_48v();
        // Catalogue lines of the RE 40 48 V winding (as recalled) against what the four model numbers imply.
        let checks = [
            ("stall torque 2 500 mN·m", m.stall_torque(48.0), 2.50, 0.005),
            (
                "starting current 41.4 A",
                m.starting_current(48.0),
                41.4,
                0.005,
            ),
            (
                "speed constant 158 rpm/V",
                m.speed_constant_rpm_per_volt(),
                158.0,
                0.005,
            ),
            (
                "no-load speed 7 580 rpm",
                m.no_load_speed(48.0) * RPM_PER_RAD_S,
                7580.0,
                0.005,
            ),
            ("no-load current 69 mA", m.no_load_current(), 0.069, 1e-9),
            (
                "mechanical time constant 4.67 ms",
                m.mechanical_time_constant(),
                4.67e-3,
                0.04,
            ),
        ];
        for (what, got, want, tol) in checks {
            assert!(
                rel(got, want) <= tol,
                "{what}: got {got}, off by {:.2} %",
                100.0 * rel(got, want)
            );
        }
    }

    #[test]
    fn paper_arm_figures() {
        let p = ArmParams::paper();
        let kn = p.motor.torque_constant * p.gear_ratio;
        let tau = p.motor.terminal_resistance * p.joint_inertia() / (kn * kn);
        assert!(
            rel(tau, 0.084) < 0.01,
            "loaded mechanical time constant {tau}"
        );
        assert!(rel(p.joint_inertia(), 2.642) < 1e-9);
        assert_eq!(p.validate(), Ok(()));
        assert_eq!(p.without_gravity_and_friction().gravity, 0.0);
    }
}
