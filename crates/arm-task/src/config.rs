//! The harness's configuration: the task, the protocol and the learner, read from TOML and validated.
//!
//! Every table rejects unknown fields, and [`BenchConfig::validate`] checks every value's range,
//! naming the field (as a dotted TOML path), the value and the allowed range on error.
//! Every count, duration and size that bounds a loop or an allocation has an upper limit ([`crate::limits`]).
//! The embedded default ([`BenchConfig::paper`]) is the paper's experiment: Table 1's detectors and actions,
//! the 50 ms control period, the 1 ms integration step, 10 runs of 50 000 iterations, with the recommended learner.

use serde::{Deserialize, Serialize};

use cl_core::LearnerConfig;

use crate::error::BenchError;
use crate::limits::{
    MAX_ACCEPTABLE_FACTOR, MAX_ANGLE, MAX_CONTROL_PERIOD, MAX_DETECTOR_BOUND,
    MAX_EVAL_INTEGRATION_STEPS, MAX_EVAL_SEGMENTS, MAX_EVAL_STEPS, MAX_EVALUATIONS, MAX_FEATURES,
    MAX_INTEGRAL_PARAMETER, MAX_ITERATIONS, MAX_REWARD_WINDOWS, MAX_RUNS, MAX_SEGMENT_DURATION,
    MAX_SET_REFERENCES, MAX_STEEPNESS, MAX_SUBSTEPS, MAX_VOLTAGE, MIN_CONTROL_PERIOD,
    MIN_DETECTOR_SPAN, MIN_STEEPNESS, MIN_VOLTAGE, compact, count_in, in_range, num,
    positive_at_most,
};
use crate::observe::IntegralConfig;
use crate::reference::{ReferenceConfig, ReferenceSets, SeedSequence};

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

/// The training and evaluation protocol.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProtocolConfig {
    /// Training runs (the paper: 10).
    pub runs: usize,
    /// Iterations (control periods) per run (the paper: 50 000).
    pub iterations: u64,
    /// Iterations between evaluations on the reference; the last iteration is always evaluated.
    pub checkpoint_every: u64,
    /// Iterations per window of the reward curve (Figure 3).
    pub reward_window: u64,
    /// The master seed of every run seed.
    pub seed: u64,
    /// A checkpoint is "acceptable" when its mean MSE over runs is at most this factor times the PID's.
    pub acceptable_factor: f64,
}

impl ProtocolConfig {
    /// The paper's protocol: 10 runs of 50 000 iterations, evaluated every 5 000.
    pub fn paper() -> Self {
        Self {
            runs: 10,
            iterations: 50_000,
            checkpoint_every: 5_000,
            reward_window: 500,
            seed: 2005,
            acceptable_factor: 2.0,
        }
    }

    /// The reduced protocol of `--quick` (CI, first contact).
    pub fn quick() -> Self {
        Self {
            runs: 4,
            iterations: 20_000,
            checkpoint_every: 5_000,
            reward_window: 500,
            seed: 2005,
            acceptable_factor: 2.0,
        }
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

/// Validates a learner configuration, naming a bad field as `<prefix>.<field>`.
///
/// # Errors
/// [`BenchError::Config`] naming the first field out of range.
pub fn validate_learner(prefix: &str, learner: &LearnerConfig) -> Result<(), BenchError> {
    learner.check().map(drop).map_err(|e| match e {
        cl_core::ConfigError::Field {
            field,
            value,
            allowed,
        } => BenchError::config(format!("{prefix}.{field}"), compact(&value), allowed),
        cl_core::ConfigError::Conflict { field, needs } => BenchError::config(
            format!("{prefix}.{field}"),
            "set",
            format!("left out unless {prefix}.{needs} is set"),
        ),
        other => BenchError::config(prefix, "?", other.to_string()),
    })
}

fn validate_reference(
    prefix: &str,
    r: &ReferenceConfig,
    task: &TaskConfig,
) -> Result<(), BenchError> {
    let control_period = task.control_period;
    let f = |name: &str| format!("{prefix}.{name}");
    in_range(
        &f("steepness"),
        r.steepness,
        MIN_STEEPNESS,
        MAX_STEEPNESS,
        " 1/s",
    )?;
    in_range(
        &f("duration_min"),
        r.duration_min,
        control_period,
        MAX_SEGMENT_DURATION,
        " s (at least task.control_period)",
    )?;
    below(
        &f("duration_max"),
        r.duration_min,
        r.duration_max,
        &f("duration_min"),
    )?;
    in_range(
        &f("duration_max"),
        r.duration_max,
        r.duration_min,
        MAX_SEGMENT_DURATION,
        " s",
    )?;
    for (name, v) in [
        ("target_min", r.target_min),
        ("target_max", r.target_max),
        ("start_angle", r.start_angle),
    ] {
        in_range(&f(name), v, -MAX_ANGLE, MAX_ANGLE, " rad")?;
    }
    below(
        &f("target_max"),
        r.target_min,
        r.target_max,
        &f("target_min"),
    )?;
    count_in(
        &f("eval_segments"),
        r.eval_segments as u64,
        1,
        MAX_EVAL_SEGMENTS as u64,
    )?;
    let steps = r.eval_segments as f64 * r.duration_max / control_period;
    let integration_steps = r.eval_segments as f64 * r.duration_max / task.integration_step;
    if steps > MAX_EVAL_STEPS || integration_steps > MAX_EVAL_INTEGRATION_STEPS {
        return Err(BenchError::config(
            f("eval_segments"),
            r.eval_segments,
            format!(
                "at most {} control periods and {} integration steps of evaluation ({} × duration_max: {} periods, {} steps): lower {} or {}",
                num(MAX_EVAL_STEPS),
                num(MAX_EVAL_INTEGRATION_STEPS),
                r.eval_segments,
                num(steps),
                num(integration_steps),
                f("eval_segments"),
                f("duration_max")
            ),
        ));
    }
    Ok(())
}

/// Checks the reference sets: bounded, non-empty test set, no seed shared between the sets or with the Figure 2 reference.
fn validate_sets(sets: &ReferenceSets, figure2_seed: u64) -> Result<(), BenchError> {
    let check = |name: &str, q: &SeedSequence, least: u64| {
        let field = format!("task.reference_sets.{name}");
        count_in(
            &format!("{field}.count"),
            q.count as u64,
            least,
            MAX_SET_REFERENCES as u64,
        )?;
        if q.first.checked_add(q.count as u64).is_none() {
            return Err(BenchError::config(
                format!("{field}.first"),
                q.first,
                format!("at most {} (u64::MAX − count)", u64::MAX - q.count as u64),
            ));
        }
        if q.contains(figure2_seed) {
            return Err(BenchError::config(
                format!("{field}.first"),
                q.first,
                format!("a sequence without task.reference.eval_seed = {figure2_seed}"),
            ));
        }
        Ok(())
    };
    check("tuning", &sets.tuning, 0)?;
    check("test", &sets.test, 1)?;
    if sets.tuning.overlaps(&sets.test) {
        return Err(BenchError::config(
            "task.reference_sets.test.first",
            sets.test.first,
            format!(
                "a sequence disjoint from the tuning seeds {}..{}",
                sets.tuning.first,
                sets.tuning.first + sets.tuning.count as u64
            ),
        ));
    }
    Ok(())
}

fn below(field: &str, lo: f64, hi: f64, lo_name: &str) -> Result<(), BenchError> {
    finite(lo_name, lo)?;
    finite(field, hi)?;
    if lo < hi {
        Ok(())
    } else {
        Err(BenchError::config(
            field,
            num(hi),
            format!("greater than {lo_name} = {}", num(lo)),
        ))
    }
}

fn finite(field: &str, v: f64) -> Result<(), BenchError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(BenchError::config(field, v, "a finite number"))
    }
}

impl ProtocolConfig {
    /// Checks every field, and that the run's reward curve and evaluations stay within their limits.
    ///
    /// # Errors
    /// [`BenchError::Config`] naming the first field out of range (and, for a count that is too large, which field to change).
    pub fn validate(&self) -> Result<(), BenchError> {
        count_in("protocol.runs", self.runs as u64, 1, MAX_RUNS as u64)?;
        count_in("protocol.iterations", self.iterations, 1, MAX_ITERATIONS)?;
        count_in(
            "protocol.checkpoint_every",
            self.checkpoint_every,
            1,
            u64::MAX,
        )?;
        if self.reward_window == 0 || self.reward_window > self.iterations {
            return Err(BenchError::config(
                "protocol.reward_window",
                self.reward_window,
                format!(
                    "an integer in 1..=protocol.iterations ({})",
                    self.iterations
                ),
            ));
        }
        let windows = self.iterations / self.reward_window;
        if windows > MAX_REWARD_WINDOWS {
            return Err(BenchError::config(
                "protocol.reward_window",
                self.reward_window,
                format!(
                    "at least protocol.iterations / {MAX_REWARD_WINDOWS} = {} (at most {MAX_REWARD_WINDOWS} reward windows): raise it or lower protocol.iterations",
                    self.iterations.div_ceil(MAX_REWARD_WINDOWS)
                ),
            ));
        }
        let evaluations = self.iterations / self.checkpoint_every;
        if evaluations > MAX_EVALUATIONS {
            return Err(BenchError::config(
                "protocol.checkpoint_every",
                self.checkpoint_every,
                format!(
                    "at least protocol.iterations / {MAX_EVALUATIONS} = {} (at most {MAX_EVALUATIONS} evaluations): raise it or lower protocol.iterations",
                    self.iterations.div_ceil(MAX_EVALUATIONS)
                ),
            ));
        }
        in_range(
            "protocol.acceptable_factor",
            self.acceptable_factor,
            1.0,
            MAX_ACCEPTABLE_FACTOR,
            "",
        )
    }
}

impl TaskConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`BenchError::Config`] naming the first field out of range.
    pub fn validate(&self) -> Result<(), BenchError> {
        self.validate_timing()?;
        in_range(
            "task.voltage_limit",
            self.voltage_limit,
            MIN_VOLTAGE,
            MAX_VOLTAGE,
            " V",
        )?;
        count_in("task.actions", u64::from(self.actions), 2, 256)?;
        validate_reference("task.reference", &self.reference, self)?;
        if let Some(t) = &self.training_reference {
            validate_reference("task.training_reference", t, self)?;
        }
        validate_sets(&self.reference_sets, self.reference.eval_seed)?;
        if let Some(c) = self.integral.clamp {
            positive_at_most("task.integral.clamp", c, MAX_INTEGRAL_PARAMETER, " rad·s")?;
        }
        in_range(
            "task.integral.leak",
            self.integral.leak,
            0.0,
            MAX_INTEGRAL_PARAMETER,
            " 1/s",
        )?;
        self.validate_detectors()?;
        self.validate_exclusive()
    }

    fn validate_timing(&self) -> Result<(), BenchError> {
        in_range(
            "task.control_period",
            self.control_period,
            MIN_CONTROL_PERIOD,
            MAX_CONTROL_PERIOD,
            " s",
        )?;
        positive_at_most(
            "task.integration_step",
            self.integration_step,
            self.control_period,
            " s (task.control_period)",
        )?;
        let ratio = self.control_period / self.integration_step;
        if ratio < 1.0 - 1e-9
            || (ratio - ratio.round()).abs() > 1e-6 * ratio
            || ratio > MAX_SUBSTEPS
        {
            return Err(BenchError::config(
                "task.integration_step",
                num(self.integration_step),
                format!(
                    "a divisor of task.control_period = {} (a whole number of steps, at most {})",
                    num(self.control_period),
                    num(MAX_SUBSTEPS)
                ),
            ));
        }
        Ok(())
    }

    fn validate_detectors(&self) -> Result<(), BenchError> {
        if self.detectors.is_empty() || self.detectors.len() > cl_core::MAX_DETECTORS {
            return Err(BenchError::config(
                "task.detectors",
                self.detectors.len(),
                format!("between 1 and {} detectors", cl_core::MAX_DETECTORS),
            ));
        }
        for (i, d) in self.detectors.iter().enumerate() {
            let f = |name: &str| format!("task.detectors[{i}].{name}");
            if d.name.trim().is_empty() || d.name.contains('+') {
                return Err(BenchError::config(
                    f("name"),
                    format!("{:?}", d.name),
                    "a non-empty name without `+`",
                ));
            }
            if self.detectors[..i].iter().any(|o| o.name == d.name) {
                return Err(BenchError::config(
                    f("name"),
                    format!("{:?}", d.name),
                    "a name not used by another detector",
                ));
            }
            count_in(
                &f("features"),
                u64::from(d.features),
                1,
                u64::from(MAX_FEATURES),
            )?;
            in_range(
                &f("min"),
                d.min,
                -MAX_DETECTOR_BOUND,
                MAX_DETECTOR_BOUND,
                "",
            )?;
            in_range(
                &f("max"),
                d.max,
                -MAX_DETECTOR_BOUND,
                MAX_DETECTOR_BOUND,
                "",
            )?;
            if d.max - d.min < MIN_DETECTOR_SPAN {
                return Err(BenchError::config(
                    f("max"),
                    num(d.max),
                    format!(
                        "at least {} = {} + {}",
                        f("min"),
                        num(d.min),
                        num(MIN_DETECTOR_SPAN)
                    ),
                ));
            }
        }
        Ok(())
    }

    fn validate_exclusive(&self) -> Result<(), BenchError> {
        for (i, pair) in self.exclusive.iter().enumerate() {
            for name in pair {
                if !self.detectors.iter().any(|d| &d.name == name) {
                    return Err(BenchError::config(
                        format!("task.exclusive[{i}]"),
                        format!("{name:?}"),
                        "the name of a declared detector",
                    ));
                }
            }
            if pair[0] == pair[1] {
                return Err(BenchError::config(
                    format!("task.exclusive[{i}]"),
                    format!("{:?}", pair[0]),
                    "two different detectors",
                ));
            }
        }
        Ok(())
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
