//! The learning baselines of the suite on any task: tabular Q-learning over the task's complete situations, and
//! SARSA(λ) over a tile coding of the task's detectors. Both read only the task's `cl_core::Problem`, so every task
//! of the registry gets them without a line of its own.

use bench_base::BenchError;
use bench_base::rng::BenchRng;
use cl_compare::{Memory, MemoryKind};
use cl_core::{Discretizer, Problem};
use cl_experiment::agent_state::Resumable;
use cl_experiment::agents::AgentMemory;
use control_traits::{Agent, Controller, End, Transition};
use rand::SeedableRng;
use rl_baselines::{
    Dimension, LearningRate, NextStep, QLearning, QLearningConfig, QLearningState, SarsaLambda,
    SarsaLambdaConfig, SarsaLambdaState, Successor, TilingConfig, TraceKind,
};
use serde::{Deserialize, Serialize};

/// The largest complete table tabular Q is run with, in values (situations × actions): 8 MiB of `f64`.
pub const MAX_TABLE_VALUES: u128 = 1 << 20;

/// Tabular Q-learning's settings: the discount, the exploration rate and the step size.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QParams {
    /// The discount γ.
    pub gamma: f64,
    /// ε of the ε-greedy policy.
    pub epsilon: f64,
    /// A constant step size, or `None` for 1/visits of the cell (as on the arm).
    pub rate: Option<f64>,
}

impl QParams {
    /// The one setting the suite ran on every task before its tuning pass: γ = 0.99, ε = 0.1, step 1/visits.
    pub const UNTUNED: Self = Self {
        gamma: 0.99,
        epsilon: 0.1,
        rate: None,
    };

    /// The settings in a few words (the tuning tables' column).
    pub fn describe(&self) -> String {
        let rate = self
            .rate
            .map_or_else(|| "1/visits".to_string(), |a| a.to_string());
        format!("γ {}, ε {}, α {rate}", self.gamma, self.epsilon)
    }
}

/// SARSA(λ)'s settings: the tile coding, the step size (divided among the tilings), the trace decay, the
/// exploration and the discount.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SarsaParams {
    /// Tilings.
    pub tilings: usize,
    /// Tiles per dimension and tiling.
    pub tiles: usize,
    /// Step size of one update, shared among the tilings.
    pub alpha: f64,
    /// Trace decay λ.
    pub lambda: f64,
    /// ε of the ε-greedy policy.
    pub epsilon: f64,
    /// The discount γ.
    pub gamma: f64,
}

impl SarsaParams {
    /// The one setting the suite ran on every task before its tuning pass: 8 tilings of 10 tiles, α = 0.1,
    /// λ = 0.9, ε = 0.1, γ = 0.99 (a swing-up pays tens of periods after the pumping starts).
    pub const UNTUNED: Self = Self {
        tilings: 8,
        tiles: 10,
        alpha: 0.1,
        lambda: 0.9,
        epsilon: 0.1,
        gamma: 0.99,
    };

    /// The settings in a few words (the tuning tables' column).
    pub fn describe(&self) -> String {
        format!(
            "{} tilings × {} tiles, α {}, λ {}, ε {}, γ {}",
            self.tilings, self.tiles, self.alpha, self.lambda, self.epsilon, self.gamma
        )
    }
}

/// The complete situations of `problem`: the product of its detectors' feature counts (`None` for a problem with
/// exclusive detectors, which a product table does not describe).
pub fn situations(problem: &Problem) -> Option<u128> {
    problem.exclusive().is_empty().then(|| {
        problem
            .detectors()
            .iter()
            .map(|d| u128::from(d.features()))
            .product()
    })
}

/// The complete table's size of `problem`: situations × actions (the values a table holds), `None` as
/// [`situations`].
pub fn table_values(problem: &Problem) -> Option<u128> {
    situations(problem).map(|s| s * problem.num_actions() as u128)
}

/// Tabular Q-learning over the product of the task's detectors' features, ε-greedy.
#[derive(Clone, Debug)]
pub struct TableQ {
    q: QLearning,
    rng: BenchRng,
    problem: Problem,
}

impl TableQ {
    /// The agent of `params` on `problem`'s complete table, exploring with a generator seeded with `seed`.
    ///
    /// # Errors
    /// [`BenchError::Config`] when the table has more than [`MAX_TABLE_VALUES`] values; the learner's refusals.
    pub fn new(problem: &Problem, params: &QParams, seed: u64) -> Result<Self, BenchError> {
        let (Some(states), Some(values)) = (situations(problem), table_values(problem)) else {
            return Err(BenchError::config(
                "agent.q.table",
                "exclusive detectors",
                "a problem without exclusive detectors",
            ));
        };
        if values > MAX_TABLE_VALUES {
            return Err(BenchError::config(
                "agent.q.table",
                values,
                format!("at most {MAX_TABLE_VALUES} values (situations × actions)"),
            ));
        }
        let config = QLearningConfig {
            discount: params.gamma,
            epsilon: params.epsilon,
            rate: params
                .rate
                .map_or(LearningRate::Visits, LearningRate::Constant),
            initial_value: 0.0,
        };
        Ok(Self {
            q: QLearning::new(states as usize, problem.num_actions(), config)?,
            rng: BenchRng::seed_from_u64(seed),
            problem: problem.clone(),
        })
    }

    /// The cell of the detector values (detector-major mixed radix).
    fn state(&self, values: &[f64]) -> Result<usize, BenchError> {
        let mut cell = 0usize;
        for (d, &x) in self.problem.detectors().iter().zip(values) {
            cell = cell * usize::from(d.features()) + usize::from(d.feature(x)?);
        }
        Ok(cell)
    }
}

impl Controller<[f64]> for TableQ {
    type Action = usize;
    type Error = BenchError;
    fn act(&mut self, values: &[f64]) -> Result<usize, BenchError> {
        Ok(self.q.greedy(self.state(values)?)?)
    }
}

impl Agent<[f64]> for TableQ {
    fn explore(&mut self, values: &[f64]) -> Result<usize, BenchError> {
        let state = self.state(values)?;
        Ok(self.q.select(state, &mut self.rng)?)
    }

    fn learn(&mut self, t: Transition<'_, [f64], usize>) -> Result<(), BenchError> {
        let next = match t.end {
            End::Terminal => Successor::Terminal,
            End::Continues | End::TimeLimit => Successor::Continue(self.state(t.next)?),
        };
        let state = self.state(t.observation)?;
        self.q.learn(state, t.action, t.reward, next)?;
        Ok(())
    }
}

/// The saved state of a [`TableQ`] (the problem is the task's, given again on restore).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TableQState {
    q: QLearningState,
    rng: BenchRng,
}

impl<T: learning_task::LearningTask + ?Sized> Resumable<T> for TableQ {
    type State = TableQState;
    fn save(&self) -> TableQState {
        TableQState {
            q: self.q.state(),
            rng: self.rng.clone(),
        }
    }
    fn restore(task: &T, state: TableQState) -> Result<Self, BenchError> {
        let problem = task.problem();
        if (Some(state.q.states as u128), state.q.actions)
            != (situations(problem), problem.num_actions())
        {
            return Err(BenchError::config(
                "agent.q.states",
                format!("{} × {}", state.q.states, state.q.actions),
                "the task's complete situations × actions",
            ));
        }
        Ok(Self {
            q: QLearning::from_state(state.q)?,
            rng: state.rng,
            problem: problem.clone(),
        })
    }
}

impl AgentMemory for TableQ {
    fn memory(&self) -> Memory {
        Memory {
            kind: MemoryKind::Cells,
            count: self.q.cells() as u64,
            bytes: self.q.memory_bytes() as u64,
        }
    }
}

/// SARSA(λ) over a hashed tile coding of every detector of the task, each over its detector's range, on-policy.
#[derive(Clone, Debug)]
pub struct TileSarsa {
    sarsa: SarsaLambda,
    rng: BenchRng,
    pending: Option<usize>,
}

/// The SARSA(λ) of `params` over a tile coding of `problem`'s detectors: one dimension per detector over its range.
pub fn sarsa_config(problem: &Problem, params: &SarsaParams) -> SarsaLambdaConfig {
    let dimensions = problem
        .detectors()
        .iter()
        .map(|d| {
            let (low, high) = match d.discretizer() {
                Discretizer::Uniform { min, max } => (*min, *max),
                Discretizer::Breakpoints(b) => (b[0], b[b.len() - 1]),
                _ => (0.0, 1.0),
            };
            Dimension {
                low,
                high,
                tiles: params.tiles,
            }
        })
        .collect();
    SarsaLambdaConfig {
        tiling: TilingConfig {
            dimensions,
            tilings: params.tilings,
            slots: 1 << 16,
        },
        alpha: params.alpha,
        lambda: params.lambda,
        discount: params.gamma,
        epsilon: params.epsilon,
        trace: TraceKind::Replacing,
        trace_cutoff: 0.01,
        initial_value: 0.0,
    }
}

impl TileSarsa {
    /// The agent of `params` on `problem`'s detectors, exploring with a generator seeded with `seed`.
    ///
    /// # Errors
    /// The learner's refusals of the configuration.
    pub fn new(problem: &Problem, params: &SarsaParams, seed: u64) -> Result<Self, BenchError> {
        Ok(Self {
            sarsa: SarsaLambda::new(problem.num_actions(), sarsa_config(problem, params))?,
            rng: BenchRng::seed_from_u64(seed),
            pending: None,
        })
    }
}

impl Controller<[f64]> for TileSarsa {
    type Action = usize;
    type Error = BenchError;
    fn act(&mut self, values: &[f64]) -> Result<usize, BenchError> {
        Ok(self.sarsa.greedy(values)?)
    }
}

impl Agent<[f64]> for TileSarsa {
    fn explore(&mut self, values: &[f64]) -> Result<usize, BenchError> {
        if let Some(a) = self.pending.take() {
            return Ok(a);
        }
        Ok(self.sarsa.select(values, &mut self.rng)?)
    }

    /// One SARSA(λ) update: no bootstrap into a terminal observation; at a time limit a bootstrap from the next
    /// input's selected action, then the traces are dropped and the next episode selects afresh.
    fn learn(&mut self, t: Transition<'_, [f64], usize>) -> Result<(), BenchError> {
        if t.end == End::Terminal {
            self.pending = None;
            self.sarsa
                .learn(t.observation, t.action, t.reward, Successor::Terminal)?;
            self.sarsa.reset_traces();
            return Ok(());
        }
        let next_action = self.sarsa.select(t.next, &mut self.rng)?;
        let next = NextStep {
            input: t.next,
            action: next_action,
        };
        self.sarsa
            .learn(t.observation, t.action, t.reward, Successor::Continue(next))?;
        if t.end.ends() {
            self.sarsa.reset_traces();
            self.pending = None;
        } else {
            self.pending = Some(next_action);
        }
        Ok(())
    }
}

/// The saved state of a [`TileSarsa`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TileSarsaState {
    sarsa: SarsaLambdaState,
    rng: BenchRng,
    pending: Option<usize>,
}

impl<T: learning_task::LearningTask + ?Sized> Resumable<T> for TileSarsa {
    type State = TileSarsaState;
    fn save(&self) -> TileSarsaState {
        TileSarsaState {
            sarsa: self.sarsa.state(),
            rng: self.rng.clone(),
            pending: self.pending,
        }
    }
    fn restore(task: &T, state: TileSarsaState) -> Result<Self, BenchError> {
        let actions = task.problem().num_actions();
        if state.sarsa.actions != actions || state.pending.is_some_and(|a| a >= actions) {
            return Err(BenchError::config(
                "agent.sarsa.actions",
                state.sarsa.actions,
                format!("the task's {actions} actions, and a pending action below it"),
            ));
        }
        Ok(Self {
            sarsa: SarsaLambda::from_state(state.sarsa)?,
            rng: state.rng,
            pending: state.pending,
        })
    }
}

impl AgentMemory for TileSarsa {
    /// The weights and their bytes (the traces' buffers, whose capacity depends on the run's history and not on
    /// what the agent has learned, are not counted, so that a resumed run reports what an uninterrupted one does).
    fn memory(&self) -> Memory {
        let weights = self.sarsa.weights();
        Memory {
            kind: MemoryKind::Weights,
            count: weights as u64,
            bytes: (weights * std::mem::size_of::<f64>()) as u64,
        }
    }
}
