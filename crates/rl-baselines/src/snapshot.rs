//! The learners' saved state, to continue a run exactly where it stopped: [`QLearningState`] and
//! [`SarsaLambdaState`], plain data that serde writes and reads, checked against their configuration on load.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::q_learning::{LearningRate, QLearning, QLearningConfig};
use crate::sarsa::{SarsaLambda, SarsaLambdaConfig};
use crate::traces::Traces;

/// Everything a [`QLearning`] learner holds: its configuration, its size, its table and its visit counts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct QLearningState {
    /// The configuration.
    pub config: QLearningConfig,
    /// The number of states.
    pub states: usize,
    /// The number of actions.
    pub actions: usize,
    /// The table, state-major.
    pub q: Vec<f64>,
    /// The updates per cell ([`LearningRate::Visits`]; empty otherwise).
    pub visits: Vec<u32>,
}

/// Everything a [`SarsaLambda`] learner holds: its configuration, its weights and its non-zero traces, in the
/// order it decays them (the tile coder and the buffers are rebuilt from the configuration).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SarsaLambdaState {
    /// The configuration.
    pub config: SarsaLambdaConfig,
    /// The number of actions.
    pub actions: usize,
    /// The weights, slot-major.
    pub weights: Vec<f64>,
    /// The `(weight, trace)` pairs of the non-zero traces.
    pub traces: Vec<(u32, f64)>,
    /// The capacity of the list of non-zero traces (the most it has held, as it grew), so a restored learner holds
    /// and reports ([`SarsaLambda::memory_bytes`]) what the saved one did; 0 in states saved without it.
    #[serde(default)]
    pub traces_capacity: usize,
}

fn state_error(field: &'static str, reason: String) -> ConfigError {
    ConfigError::State { field, reason }
}

fn finite_values(field: &'static str, values: &[f64]) -> Result<(), ConfigError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(state_error(field, format!("entry {i} is {}", values[i]))),
        None => Ok(()),
    }
}

impl QLearning {
    /// The learner's state, for [`QLearning::from_state`].
    pub fn state(&self) -> QLearningState {
        QLearningState {
            config: self.config,
            states: self.states,
            actions: self.actions,
            q: self.q.clone(),
            visits: self.visits.clone(),
        }
    }

    /// The learner `state` was saved from: it then chooses and learns as that learner would have.
    ///
    /// # Errors
    /// As [`QLearning::new`] for the configuration and the size; [`ConfigError::State`] for a table or visit
    /// counts of the wrong length, or a non-finite value.
    pub fn from_state(state: QLearningState) -> Result<Self, ConfigError> {
        let mut learner = Self::new(state.states, state.actions, state.config)?;
        if state.q.len() != learner.q.len() {
            let reason = format!("{} entries for {} cells", state.q.len(), learner.q.len());
            return Err(state_error("q", reason));
        }
        finite_values("q", &state.q)?;
        let visits = match state.config.rate {
            LearningRate::Visits => learner.q.len(),
            LearningRate::Constant(_) => 0,
        };
        if state.visits.len() != visits {
            let reason = format!(
                "{} entries where the rate needs {visits}",
                state.visits.len()
            );
            return Err(state_error("visits", reason));
        }
        // Into the learner's own allocations, so that it holds (and reports) what the saved learner did.
        learner.q.copy_from_slice(&state.q);
        learner.visits.copy_from_slice(&state.visits);
        Ok(learner)
    }
}

impl SarsaLambda {
    /// The learner's state, for [`SarsaLambda::from_state`].
    pub fn state(&self) -> SarsaLambdaState {
        SarsaLambdaState {
            config: self.config.clone(),
            actions: self.actions,
            weights: self.weights.clone(),
            traces: self.traces.active().to_vec(),
            traces_capacity: self.traces.capacity(),
        }
    }

    /// The learner `state` was saved from: it then chooses and learns as that learner would have.
    ///
    /// # Errors
    /// As [`SarsaLambda::new`] for the configuration; [`ConfigError::State`] for weights of the wrong length or not
    /// finite, or a trace of a weight out of range, listed twice, or not finite and positive.
    pub fn from_state(state: SarsaLambdaState) -> Result<Self, ConfigError> {
        let mut learner = Self::new(state.actions, state.config)?;
        let n = learner.weights.len();
        if state.weights.len() != n {
            let reason = format!("{} entries for {n} weights", state.weights.len());
            return Err(state_error("weights", reason));
        }
        finite_values("weights", &state.weights)?;
        learner.traces =
            Traces::from_active(n, state.traces, state.traces_capacity).ok_or_else(|| {
                let reason =
                    "a weight out of range or listed twice, or a trace not finite and positive";
                state_error("traces", reason.into())
            })?;
        // Into the learner's own allocations, so that it holds (and reports) what the saved learner did.
        learner.weights.copy_from_slice(&state.weights);
        Ok(learner)
    }
}

#[cfg(test)]
mod tests {
    use rand::rngs::Xoshiro256PlusPlus;
    use rand::{RngExt, SeedableRng};

    use super::*;
    use crate::{Dimension, NextStep, Successor, TilingConfig, TraceKind};

    fn sarsa_config() -> SarsaLambdaConfig {
        SarsaLambdaConfig {
            tiling: TilingConfig {
                dimensions: vec![Dimension {
                    low: -1.0,
                    high: 1.0,
                    tiles: 8,
                }],
                tilings: 4,
                slots: 256,
            },
            alpha: 0.5,
            lambda: 0.9,
            discount: 0.95,
            epsilon: 0.1,
            trace: TraceKind::Replacing,
            trace_cutoff: 1e-4,
            initial_value: 0.0,
        }
    }

    /// `steps` SARSA(λ) steps on a random walk, drawing from `rng`.
    fn sarsa_steps(l: &mut SarsaLambda, x: &mut f64, steps: usize, rng: &mut Xoshiro256PlusPlus) {
        for _ in 0..steps {
            let a = l.select(&[*x], rng).unwrap();
            let next = (*x + rng.random_range(-0.2..0.2)).clamp(-1.0, 1.0);
            let b = l.select(&[next], rng).unwrap();
            let step = NextStep {
                input: &[next],
                action: b,
            };
            l.learn(&[*x], a, -next.abs(), Successor::Continue(step))
                .unwrap();
            *x = next;
        }
    }

    #[test]
    fn a_saved_sarsa_learner_continues_exactly() {
        let (mut whole, mut rng, mut x) = (
            SarsaLambda::new(3, sarsa_config()).unwrap(),
            Xoshiro256PlusPlus::seed_from_u64(5),
            0.0,
        );
        sarsa_steps(&mut whole, &mut x, 50, &mut rng);
        assert!(whole.active_traces() > 0);
        let json = serde_json::to_string(&whole.state()).unwrap();
        let mut resumed = SarsaLambda::from_state(serde_json::from_str(&json).unwrap()).unwrap();
        let (mut rng2, mut x2) = (rng.clone(), x);
        sarsa_steps(&mut whole, &mut x, 50, &mut rng);
        sarsa_steps(&mut resumed, &mut x2, 50, &mut rng2);
        assert_eq!(resumed.state(), whole.state());
    }

    #[test]
    fn a_saved_q_table_continues_exactly_and_a_bad_state_is_refused() {
        let config = QLearningConfig {
            discount: 0.9,
            epsilon: 0.2,
            rate: LearningRate::Visits,
            initial_value: 0.0,
        };
        let mut q = QLearning::new(10, 3, config).unwrap();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
        let walk = |q: &mut QLearning, rng: &mut Xoshiro256PlusPlus| {
            for s in 0..40 {
                let a = q.select(s % 10, rng).unwrap();
                q.learn(s % 10, a, -1.0, Successor::Continue((s + 1) % 10))
                    .unwrap();
            }
        };
        walk(&mut q, &mut rng);
        let json = serde_json::to_string(&q.state()).unwrap();
        let mut resumed = QLearning::from_state(serde_json::from_str(&json).unwrap()).unwrap();
        let mut rng2 = rng.clone();
        walk(&mut q, &mut rng);
        walk(&mut resumed, &mut rng2);
        assert_eq!(resumed.state(), q.state());
        let mut bad = q.state();
        bad.q.pop();
        assert!(matches!(
            QLearning::from_state(bad),
            Err(ConfigError::State { field: "q", .. })
        ));
        let mut bad = q.state();
        bad.visits.clear();
        assert!(matches!(
            QLearning::from_state(bad),
            Err(ConfigError::State {
                field: "visits",
                ..
            })
        ));
        let mut bad = SarsaLambda::new(3, sarsa_config()).unwrap().state();
        bad.traces = vec![(1, 0.5), (1, 0.25)];
        assert!(matches!(
            SarsaLambda::from_state(bad),
            Err(ConfigError::State {
                field: "traces",
                ..
            })
        ));
        let mut bad = SarsaLambda::new(3, sarsa_config()).unwrap().state();
        bad.weights[0] = f64::NAN;
        assert!(matches!(
            SarsaLambda::from_state(bad),
            Err(ConfigError::State {
                field: "weights",
                ..
            })
        ));
    }
}
