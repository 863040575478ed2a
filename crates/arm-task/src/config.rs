//! The harness's configuration: the task, the protocol and the learner, read from TOML and validated.
//!
//! Every table rejects unknown fields, and [`BenchConfig::validate`] checks every value's range,
//! naming the field (as a dotted TOML path), the value and the allowed range on error.
//! Every count, duration and size that bounds a loop or an allocation has an upper limit ([`crate::limits`]).
//! The embedded default ([`BenchConfig::paper`]) is the paper's experiment: Table 1's detectors and actions,
//! the 50 ms control period, the 1 ms integration step, 10 runs of 50 000 iterations, with the recommended learner.

use serde::{Deserialize, Serialize};

use cl_core::LearnerConfig;

mod validate;

pub use validate::validate_learner;

use crate::error::BenchError;
use crate::observe::IntegralConfig;
use crate::reference::{ReferenceConfig, ReferenceSets};
use bench_base::ProtocolConfig;

/// Which tracking quantity a detector measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Signal {
    /// The (wrapped) position error e_θ, rad.
    PositionError,
    /// The velocity error ė_θ, rad/s.
    VelocityError,
    /// The integral of the position error ∫e_θ, rad·s.
    IntegralError,
    /// The arm's angle θ wrapped to (−π, π], rad: not one of the paper's inputs, for experiments
    /// (the errors alone do not tell whether the arm is past the vertical, where gravity pulls the other way).
    Angle,
    /// The reference's velocity ω_r, rad/s: a feedforward signal, not one of the paper's inputs.
    ReferenceVelocity,
    /// The reference's acceleration (the backward difference of ω_r over one period), rad/s²: a feedforward signal,
    /// not one of the paper's inputs. A run resumed from a checkpoint sees 0 at its first sample.
    ReferenceAcceleration,
}

/// One detector of the learner (a row of Table 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectorSpec {
    /// Name, used in the rule census (Table 2) and in rule listings.
    pub name: String,
    /// What it measures.
    pub signal: Signal,
    /// Number of features (uniform bins).
    pub features: u16,
    /// Lower end of the range; values below fall into the first feature.
    pub min: f64,
    /// Upper end of the range; values above fall into the last feature.
    pub max: f64,
}

/// The tracking task: plant sampling, actions, detectors, reference and integral.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskConfig {
    /// Control (sample) period T_s, s: one learning iteration (the paper: 50 ms).
    pub control_period: f64,
    /// Integration step of the plant, s (the paper: 1 ms); the control period must be a whole number of steps.
    pub integration_step: f64,
    /// The actions are `actions` voltages evenly spaced over ±`voltage_limit`, V (the paper: ±48 V).
    pub voltage_limit: f64,
    /// Number of actions (the paper: 17, 6 V apart).
    pub actions: u16,
    /// Wrap the position error to (−π, π] (the link has no joint limits).
    pub wrap_position_error: bool,
    /// The reference trajectory: the evaluation reference, and the training stream unless `training_reference` is given.
    pub reference: ReferenceConfig,
    /// A different distribution for the training stream (its `eval_segments` and `eval_seed` are unused); `None`: the same as `reference`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub training_reference: Option<ReferenceConfig>,
    /// The held-out evaluation references: the tuning set and the test set (default: [`ReferenceSets::paper`]).
    #[serde(default)]
    pub reference_sets: ReferenceSets,
    /// The integral of the position error.
    pub integral: IntegralConfig,
    /// The learner's detectors, in order (Table 1).
    pub detectors: Vec<DetectorSpec>,
    /// Pairs of detectors (by name) that no rule combines (the paper's two position detectors).
    #[serde(deserialize_with = "exclusive_pairs")]
    pub exclusive: Vec<[String; 2]>,
}

impl TaskConfig {
    /// Table 1 with the decided integral range (±0.0025 rad·s), the calibrated reference (trained on targets within ±1.5 rad, evaluated within ±1 rad) and the wrapped error.
    pub fn paper() -> Self {
        use std::f64::consts::PI;
        let d = |name: &str, signal, min: f64, max: f64| DetectorSpec {
            name: name.into(),
            signal,
            features: 22,
            min,
            max,
        };
        Self {
            control_period: 0.05,
            integration_step: 0.001,
            voltage_limit: 48.0,
            actions: 17,
            wrap_position_error: true,
            reference: ReferenceConfig::paper(),
            training_reference: Some(ReferenceConfig::training()),
            reference_sets: ReferenceSets::paper(),
            integral: IntegralConfig::recommended(),
            detectors: vec![
                d("e_theta0", Signal::PositionError, -PI / 8.0, PI / 8.0),
                d("e_theta", Signal::PositionError, -PI / 2.0, PI / 2.0),
                d("e_theta_dot", Signal::VelocityError, -5.0, 5.0),
                d("e_theta_int", Signal::IntegralError, -0.0025, 0.0025),
            ],
            exclusive: vec![["e_theta0".into(), "e_theta".into()]],
        }
    }

    /// [`TaskConfig::paper`] with a fifth detector, `e_theta00`: the position error over ±π/32 rad in 22 features
    /// (0.0071 rad each, a fifth of `e_theta0`'s), exclusive with both position detectors, for the task of
    /// `LearnerConfig::sample_efficient()`. Not Table 1: finer features where the holds' ripple is.
    pub fn sample_efficient() -> Self {
        use std::f64::consts::PI;
        let mut task = Self::paper();
        task.detectors.push(DetectorSpec {
            name: "e_theta00".into(),
            signal: Signal::PositionError,
            features: 22,
            min: -PI / 32.0,
            max: PI / 32.0,
        });
        task.exclusive.push(["e_theta0".into(), "e_theta00".into()]);
        task.exclusive.push(["e_theta".into(), "e_theta00".into()]);
        task
    }

    /// The action voltages, V: `actions` values evenly spaced from −`voltage_limit` to +`voltage_limit`.
    pub fn action_voltages(&self) -> Vec<f64> {
        let n = usize::from(self.actions.max(2));
        (0..n)
            .map(|i| self.voltage_limit * (2.0 * i as f64 / (n - 1) as f64 - 1.0))
            .collect()
    }

    /// Integration steps per control period.
    pub fn substeps(&self) -> usize {
        (self.control_period / self.integration_step).round() as usize
    }
}

/// A complete configuration of `cl-bench train`: task, protocol and one learner.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BenchConfig {
    /// The training and evaluation protocol.
    pub protocol: ProtocolConfig,
    /// The tracking task.
    pub task: TaskConfig,
    /// The learner (`cl-core`'s configuration).
    pub learner: LearnerConfig,
}

impl BenchConfig {
    /// The embedded default: the paper's task and protocol with the recommended learner.
    pub fn paper() -> Self {
        Self {
            protocol: ProtocolConfig::paper(),
            task: TaskConfig::paper(),
            learner: LearnerConfig::recommended(),
        }
    }

    /// Parses and validates a TOML configuration.
    ///
    /// # Errors
    /// [`BenchError::ConfigParse`] for malformed TOML, an unknown field or a wrong type;
    /// [`BenchError::Config`] naming the first value out of range.
    pub fn from_toml(text: &str) -> Result<Self, BenchError> {
        let cfg: Self = toml::from_str(text)?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// The configuration as TOML.
    ///
    /// # Errors
    /// [`BenchError::ConfigWrite`] if serialization fails (it does not for a valid configuration).
    pub fn to_toml(&self) -> Result<String, BenchError> {
        Ok(toml::to_string(self)?)
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`BenchError::Config`] naming the first field out of range.
    pub fn validate(&self) -> Result<(), BenchError> {
        self.protocol.validate()?;
        self.task.validate()?;
        validate_learner("learner", &self.learner)
    }
}

/// Reads `task.exclusive` as pairs, refusing a list of any other length (rather than cutting it to two names).
fn exclusive_pairs<'de, D>(d: D) -> Result<Vec<[String; 2]>, D::Error>
where
    D: serde::Deserializer<'de>,
{
    let lists: Vec<Vec<String>> = Vec::deserialize(d)?;
    lists
        .into_iter()
        .enumerate()
        .map(|(i, list)| {
            <[String; 2]>::try_from(list).map_err(|list| {
                serde::de::Error::custom(format!(
                    "task.exclusive[{i}] names {} detectors ({list:?}); an exclusive pair names exactly two",
                    list.len()
                ))
            })
        })
        .collect()
}

#[cfg(test)]
mod tests;
