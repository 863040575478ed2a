//! The learners' settings of the suite: a CL setting ([`ClSetting`], the recommended learner with its discount and
//! exploration chosen per task), tabular Q's ([`QParams`]) and SARSA(λ)'s ([`SarsaParams`]); a task's [`Presets`]
//! (one of each, chosen on its tuning cases by `cargo xtask suite --tune`, carried by its entry of the registry);
//! and the grid agent of any setting ([`Setting::agent`]), the one place the suite's runs and its tuning runs build
//! a learner from.

use bench_base::BenchError;
use cl_compare::cl_agent;
use cl_core::LearnerConfig;
use cl_experiment::agents::Values;
use cl_experiment::run_file::ResumableTask;
use cl_sweep::grid::{GridAgent, agent};
use serde::{Deserialize, Serialize};

pub use crate::agents::{QParams, SarsaParams};
use crate::agents::{TableQ, TileSarsa};

/// A CL learner of the suite: `LearnerConfig::recommended()` with its discount and its exploration rate set.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClSetting {
    /// The discount γ of the learner's targets (`Target::gamma`).
    pub gamma: f64,
    /// The probability of a uniform action in training (`Selection::exploration`).
    pub exploration: f64,
}

impl ClSetting {
    /// `LearnerConfig::recommended()` itself (γ = 0.7, ε = 0.4, chosen on the arm's tuning references).
    pub const RECOMMENDED: Self = Self {
        gamma: 0.7,
        exploration: 0.4,
    };

    /// The learner's configuration.
    pub fn config(&self) -> LearnerConfig {
        let mut config = LearnerConfig::recommended();
        config.target.gamma = self.gamma;
        config.selection.exploration = self.exploration;
        config
    }

    /// The settings in a few words (the tuning tables' column).
    pub fn describe(&self) -> String {
        format!("recommended, γ {}, ε {}", self.gamma, self.exploration)
    }
}

/// The learners a task's rows are trained with: one setting per family, chosen on the task's tuning cases.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Presets {
    /// The CL learner (`cl-tuned`).
    pub cl: ClSetting,
    /// Tabular Q (`q-tuned`), `None` on a task whose complete table does not fit the suite's limit.
    pub q: Option<QParams>,
    /// SARSA(λ) with tile coding (`sarsa-tuned`).
    pub sarsa: SarsaParams,
}

/// A learner's family and its settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Setting {
    /// A CL learner.
    Cl(ClSetting),
    /// Tabular Q-learning over the complete table.
    Q(QParams),
    /// SARSA(λ) over a tile coding.
    Sarsa(SarsaParams),
}

impl Setting {
    /// The family's name: `cl`, `q` or `sarsa`.
    pub fn family(&self) -> &'static str {
        match self {
            Self::Cl(_) => "cl",
            Self::Q(_) => "q",
            Self::Sarsa(_) => "sarsa",
        }
    }

    /// The settings in a few words.
    pub fn describe(&self) -> String {
        match self {
            Self::Cl(c) => c.describe(),
            Self::Q(q) => q.describe(),
            Self::Sarsa(s) => s.describe(),
        }
    }

    /// The grid agent `name` of this setting on a task of type `T`.
    pub fn agent<T>(&self, name: &str) -> Box<dyn GridAgent<T>>
    where
        T: ResumableTask<EvalError = BenchError> + 'static,
    {
        match *self {
            Self::Cl(c) => {
                let config = c.config();
                agent(name, move |t: &T, s| cl_agent(t, &config, s))
            }
            Self::Q(q) => agent(name, move |t: &T, s| {
                Ok(Values(TableQ::new(t.problem(), &q, s.learner_seed)?))
            }),
            Self::Sarsa(p) => agent(name, move |t: &T, s| {
                Ok(Values(TileSarsa::new(t.problem(), &p, s.learner_seed)?))
            }),
        }
    }
}

/// The CL settings the tuning pass tries on every task: γ ∈ {0.7, 0.9, 0.99} × ε ∈ {0.15, 0.4} on the
/// recommended learner (γ 0.7, ε 0.4 is `recommended()` itself).
pub fn cl_grid() -> Vec<ClSetting> {
    let mut grid = Vec::new();
    for gamma in [0.7, 0.9, 0.99] {
        for exploration in [0.15, 0.4] {
            grid.push(ClSetting { gamma, exploration });
        }
    }
    grid
}

/// The tabular Q settings the tuning pass tries where the table fits: γ ∈ {0.9, 0.99} × the step size
/// ∈ {1/visits, 0.1}, ε = 0.1 (γ 0.99 with 1/visits is [`QParams::UNTUNED`]).
pub fn q_grid() -> Vec<QParams> {
    let mut grid = Vec::new();
    for gamma in [0.9, 0.99] {
        for rate in [None, Some(0.1)] {
            grid.push(QParams {
                gamma,
                epsilon: 0.1,
                rate,
            });
        }
    }
    grid
}

/// The SARSA(λ) settings the tuning pass tries on every task: γ ∈ {0.95, 0.99} × α ∈ {0.05, 0.1, 0.2}, the
/// other settings [`SarsaParams::UNTUNED`]'s (γ 0.99, α 0.1 is that setting).
pub fn sarsa_grid() -> Vec<SarsaParams> {
    let mut grid = Vec::new();
    for gamma in [0.95, 0.99] {
        for alpha in [0.05, 0.1, 0.2] {
            grid.push(SarsaParams {
                alpha,
                gamma,
                ..SarsaParams::UNTUNED
            });
        }
    }
    grid
}
