//! The named configurations: each [`Preset`] is a learner configuration of `cl-core` together with the task it was
//! chosen on. This is the one list: `cl-bench train --learner`, `cl-bench config --learner`, a sweep's
//! `learners[i].preset` and the comparison's CL rows all read it, so a preset's name gives the same learner on the
//! same task wherever it is used.

use std::fmt;
use std::str::FromStr;

use cl_core::LearnerConfig;
use serde::{Deserialize, Serialize};

use crate::config::{BenchConfig, TaskConfig};
use crate::error::BenchError;

/// A named learner configuration and its task.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// `LearnerConfig::recommended()` on [`TaskConfig::paper`]: the project's recommended learner (the headline).
    Recommended,
    /// `LearnerConfig::paper()` on [`TaskConfig::paper`]: the literal reading of the paper.
    Paper,
    /// `LearnerConfig::compact()` on [`TaskConfig::paper`]: the recommended learner with at most the paper's 7 457
    /// rules (eviction at a capacity; the greedy at the highest order).
    Compact,
    /// `LearnerConfig::sample_efficient()` on [`TaskConfig::sample_efficient`] (the fifth, finer position
    /// detector): the recommended learner with experience replay, γ = 0.8 and ε = 0.35.
    SampleEfficient,
}

impl Preset {
    /// Every preset, in the order the commands list them.
    pub const ALL: [Self; 4] = [
        Self::Recommended,
        Self::Paper,
        Self::Compact,
        Self::SampleEfficient,
    ];

    /// The preset's name in files (`sample_efficient`); [`Preset::from_str`] also takes the command line's
    /// spelling with `-` (`sample-efficient`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Recommended => "recommended",
            Self::Paper => "paper",
            Self::Compact => "compact",
            Self::SampleEfficient => "sample_efficient",
        }
    }

    /// The preset's name on the command line (`sample-efficient`).
    pub fn flag_name(self) -> &'static str {
        match self {
            Self::SampleEfficient => "sample-efficient",
            other => other.name(),
        }
    }

    /// The preset in one line (the command line's help).
    pub fn summary(self) -> &'static str {
        match self {
            Self::Recommended => "The project's recommended learner (the headline).",
            Self::Paper => "The literal reading of the paper.",
            Self::Compact => {
                "The recommended learner with at most the paper's 7 457 rules (eviction at a capacity; the greedy at the highest order)."
            }
            Self::SampleEfficient => {
                "The recommended learner with experience replay, γ = 0.8 and ε = 0.35 (more learning per iteration), on its task with a fifth, finer position detector."
            }
        }
    }

    /// The learner configuration.
    pub fn learner(self) -> LearnerConfig {
        match self {
            Self::Recommended => LearnerConfig::recommended(),
            Self::Paper => LearnerConfig::paper(),
            Self::Compact => LearnerConfig::compact(),
            Self::SampleEfficient => LearnerConfig::sample_efficient(),
        }
    }

    /// The task the learner was chosen on.
    pub fn task(self) -> TaskConfig {
        match self {
            Self::SampleEfficient => TaskConfig::sample_efficient(),
            Self::Recommended | Self::Paper | Self::Compact => TaskConfig::paper(),
        }
    }

    /// What the task is, in words (for the commands that say which task they use).
    pub fn task_description(self) -> &'static str {
        match self {
            Self::SampleEfficient => {
                "the paper's task with the fifth, finer position detector (TaskConfig::sample_efficient)"
            }
            Self::Recommended | Self::Paper | Self::Compact => {
                "the paper's task (TaskConfig::paper)"
            }
        }
    }

    /// [`BenchConfig::paper`]'s protocol with this preset's task and learner.
    pub fn bench_config(self) -> BenchConfig {
        BenchConfig {
            task: self.task(),
            learner: self.learner(),
            ..BenchConfig::paper()
        }
    }
}

impl fmt::Display for Preset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Preset {
    type Err = BenchError;

    /// The preset named `name`, spelled with `_` or `-`.
    fn from_str(name: &str) -> Result<Self, BenchError> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == name || p.flag_name() == name)
            .ok_or_else(|| {
                let names: Vec<_> = Self::ALL.iter().map(|p| p.flag_name()).collect();
                BenchError::config("preset", name, format!("one of {}", names.join(", ")))
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_parses_from_both_spellings_and_an_unknown_name_is_refused() {
        for p in Preset::ALL {
            assert_eq!(p.name().parse::<Preset>().unwrap(), p);
            assert_eq!(p.flag_name().parse::<Preset>().unwrap(), p);
            let json = serde_json::to_string(&p).unwrap();
            assert_eq!(json, format!("\"{}\"", p.name()));
        }
        let e = "sample efficient"
            .parse::<Preset>()
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("sample-efficient") && e.contains("`preset`"),
            "{e}"
        );
    }

    #[test]
    fn the_sample_efficient_preset_carries_its_own_task() {
        let p = Preset::SampleEfficient;
        assert_eq!(p.task(), TaskConfig::sample_efficient());
        assert_eq!(p.learner(), LearnerConfig::sample_efficient());
        assert_eq!(p.task().detectors.len(), 5);
        for p in [Preset::Recommended, Preset::Paper, Preset::Compact] {
            assert_eq!(p.task(), TaskConfig::paper());
        }
        let cfg = p.bench_config();
        cfg.validate().unwrap();
        assert_eq!((cfg.task, cfg.learner), (p.task(), p.learner()));
    }
}
