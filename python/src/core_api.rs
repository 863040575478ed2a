//! Every use of `cl-core`'s API by the bindings, in one place: building a problem and a configuration, creating,
//! saving and loading a learner. The Python classes call only these functions and `Learner`'s own methods.

use cl_core::{Detector, Learner, LearnerConfig, Problem, ProblemError};
use serde_json::Value;

/// The named learner configurations.
pub const CONFIG_NAMES: [&str; 4] = ["paper", "recommended", "compact", "sample_efficient"];

/// The named configuration `name`.
///
/// # Errors
/// A message naming the allowed names when `name` is not one of them.
pub fn named_config(name: &str) -> Result<LearnerConfig, String> {
    match name {
        "paper" => Ok(LearnerConfig::paper()),
        "recommended" => Ok(LearnerConfig::recommended()),
        "compact" => Ok(LearnerConfig::compact()),
        "sample_efficient" => Ok(LearnerConfig::sample_efficient()),
        _ => Err(format!(
            "unknown learner configuration {name:?}: must be one of {}",
            CONFIG_NAMES.join(", ")
        )),
    }
}

/// The named configuration `name` with the fields of the JSON object `overrides` merged into its sections
/// (`{"selection": {"exploration": 0.05}}` replaces that one field), then checked.
///
/// # Errors
/// A message naming the unknown field, the value of the wrong type, or the field out of its range.
pub fn config(name: &str, overrides: Option<&str>) -> Result<LearnerConfig, String> {
    let base = named_config(name)?;
    let Some(text) = overrides else {
        base.check().map_err(|e| e.to_string())?;
        return Ok(base);
    };
    let mut value = serde_json::to_value(&base).map_err(|e| e.to_string())?;
    let patch: Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
    if !patch.is_object() {
        return Err("configuration overrides must be a mapping of section names to fields".into());
    }
    merge(&mut value, patch);
    let config: LearnerConfig =
        serde_json::from_value(value).map_err(|e| format!("config overrides: {e}"))?;
    config.check().map_err(|e| e.to_string())?;
    Ok(config)
}

/// Merges `patch` into `value`: mappings field by field, recursively; anything else replaces.
fn merge(value: &mut Value, patch: Value) {
    match (value, patch) {
        (Value::Object(fields), Value::Object(patch)) => {
            for (key, v) in patch {
                match fields.get_mut(&key) {
                    Some(existing) => merge(existing, v),
                    None => {
                        fields.insert(key, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

/// The configuration as JSON text (the form of the rule file).
pub fn config_json(config: &LearnerConfig) -> String {
    serde_json::to_string(config).unwrap_or_else(|_| "{}".into())
}

/// One detector of a problem, as given from Python: name, number of features and the range they divide evenly.
pub type DetectorArgs = (String, u16, f64, f64);

/// A problem of uniform detectors, action labels and exclusive detector pairs (by name).
///
/// # Errors
/// `cl-core`'s message for an invalid detector, action list or pair; a pair naming no detector is named with it.
pub fn problem(
    detectors: Vec<DetectorArgs>,
    actions: Vec<String>,
    exclusive: &[(String, String)],
) -> Result<Problem, String> {
    let detectors = detectors
        .into_iter()
        .map(|(name, features, lo, hi)| Detector::uniform(name, features, lo, hi))
        .collect::<Result<Vec<_>, ProblemError>>()
        .map_err(|e| e.to_string())?;
    let index = |name: &str| {
        detectors
            .iter()
            .position(|d| d.name() == name)
            .ok_or_else(|| format!("exclusive pair names `{name}`, which is not a detector"))
    };
    let pairs = exclusive
        .iter()
        .map(|(a, b)| Ok((index(a)?, index(b)?)))
        .collect::<Result<Vec<_>, String>>()?;
    Problem::new(detectors, actions, &pairs).map_err(|e| e.to_string())
}

/// A new learner.
///
/// # Errors
/// `cl-core`'s configuration error.
pub fn new_learner(
    problem: Problem,
    config: LearnerConfig,
) -> Result<Learner, cl_core::ConfigError> {
    Ok(Learner::new(problem, config.check()?))
}

/// The learner in the versioned rule-file format.
///
/// # Errors
/// `cl-core`'s persistence error.
pub fn to_json(learner: &Learner) -> Result<String, cl_core::PersistError> {
    learner.to_json()
}

/// A learner read from the versioned rule-file format.
///
/// # Errors
/// `cl-core`'s persistence error (corrupt text, another format or version, inconsistent content).
pub fn from_json(text: &str) -> Result<Learner, cl_core::PersistError> {
    Learner::from_json(text)
}
