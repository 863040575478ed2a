//! The validation of the configuration: every field's range, named as a dotted TOML path with its value and the
//! allowed range on error ([`BenchConfig::validate`](super::BenchConfig::validate)).

use cl_core::LearnerConfig;

use super::TaskConfig;
use crate::error::BenchError;
use crate::limits::{
    MAX_ANGLE, MAX_CONTROL_PERIOD, MAX_DETECTOR_BOUND, MAX_EVAL_INTEGRATION_STEPS,
    MAX_EVAL_SEGMENTS, MAX_EVAL_STEPS, MAX_FEATURES, MAX_INTEGRAL_PARAMETER, MAX_SEGMENT_DURATION,
    MAX_SET_REFERENCES, MAX_STEEPNESS, MAX_SUBSTEPS, MAX_VOLTAGE, MIN_CONTROL_PERIOD,
    MIN_DETECTOR_SPAN, MIN_STEEPNESS, MIN_VOLTAGE, compact, count_in, in_range, num,
    positive_at_most,
};
use crate::reference::{ReferenceConfig, ReferenceSets, SeedSequence};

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
