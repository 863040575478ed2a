//! The learning baselines of `rl-baselines` as [`Agent`]s of the tracking task: tabular Q-learning over the
//! complete situations and SARSA(λ) over tile-coded errors ([docs/baselines.md](../../docs/baselines.md)).
//!
//! Both observe the task's detector values (one per detector, in detector order), the numbers CL's detectors
//! discretize, and choose an action index, so they train through the one training loop (`learning_task::Run`, as [`crate::agents::Values`]) on the same
//! training streams as CL and are evaluated through [`Task::evaluate_on`](arm_task::task::Task::evaluate_on).
//! The reward and γ are the CL learner's ([`Shared::of`]); each baseline's exploration ε is its own, chosen on the
//! tuning references with its other hyper-parameters ([`Q_EPSILON`], [`SARSA_EPSILON`]).

use cl_core::{Detector, LearnerConfig};
use control_traits::{Agent, Controller, End, Transition};
use rand::SeedableRng;
use rl_baselines::{
    Dimension, LearningRate, NextStep, QLearning, QLearningConfig, SarsaLambda, SarsaLambdaConfig,
    StateSpace, StepError, Successor, TilingConfig, TraceKind,
};

use arm_task::config::{Signal, TaskConfig};
use bench_base::error::BenchError;
use bench_base::rng::BenchRng;

/// The learning rate of tabular Q-learning on the arm, α = 1/(1 + n): chosen on the tuning references
/// (`cl-bench tune-baselines`; the grid and its scores are in docs/experiments.md).
pub const Q_RATE: LearningRate = LearningRate::Visits;
/// The exploration probability ε of tabular Q-learning on the arm (at every budget), chosen on the tuning references.
pub const Q_EPSILON: f64 = 0.05;
/// The step size α of SARSA(λ) on the arm, chosen on the tuning references.
pub const SARSA_ALPHA: f64 = 0.2;
/// The trace decay λ of SARSA(λ) on the arm, chosen on the tuning references.
pub const SARSA_LAMBDA: f64 = 0.5;
/// The number of tilings of SARSA(λ) on the arm, chosen on the tuning references.
pub const SARSA_TILINGS: usize = 8;
/// The exploration probability ε of SARSA(λ) on the arm, chosen on the tuning references.
pub const SARSA_EPSILON: f64 = 0.15;
/// Tiles per input dimension of one tiling, fixed before tuning.
pub const SARSA_TILES: usize = 10;
/// Slots of the hashed weight table (per action), fixed before tuning: the memory is a stated quantity.
pub const SARSA_SLOTS: usize = 1 << 14;
/// Traces below this value are dropped.
pub const SARSA_TRACE_CUTOFF: f64 = 0.01;

/// What the baselines share with the CL learner: the discount γ, part of the task's objective (the reward is the
/// task's too). The exploration ε is not shared: it is a hyper-parameter of each learner ([`QTuning`], [`SarsaTuning`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shared {
    /// The discount γ (the CL learner's `target.gamma`).
    pub discount: f64,
}

impl Shared {
    /// γ of the CL learner `learner`.
    pub fn of(learner: &LearnerConfig) -> Self {
        Self {
            discount: learner.target.gamma,
        }
    }
}

/// The hyper-parameters of tabular Q-learning that are tuned on the arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QTuning {
    /// The learning rate.
    pub rate: LearningRate,
    /// The probability ε of a random action.
    pub epsilon: f64,
}

impl QTuning {
    /// The named defaults: [`Q_RATE`], [`Q_EPSILON`].
    pub const CHOSEN: Self = Self {
        rate: Q_RATE,
        epsilon: Q_EPSILON,
    };
}

/// The complete situations of a task: one state per combination of one feature of each group of exclusive
/// detectors and one feature of every other detector.
///
/// In a group (detectors linked by exclusive pairs, in declaration order), the first detector whose range holds
/// the value gives the feature, offset by the feature counts of the detectors before it; when none holds it,
/// the last detector's (edge) feature. On the arm the position group is the fine detector inside its range and
/// the coarse one outside: 22 + 22 = 44 features, so 44 · 22 · 22 = 21 296 states and, with 17 actions, the
/// 362 032 situation–action cells [`cl_core::Problem::situations_total`] counts.
#[derive(Clone, Debug)]
pub struct CompleteSituations {
    groups: Vec<Vec<(usize, f64, f64)>>,
    detectors: Vec<Detector>,
    space: StateSpace,
}

impl CompleteSituations {
    /// The complete situations of `task`'s detectors and exclusive pairs.
    ///
    /// # Errors
    /// [`BenchError::Problem`] for a detector `cl-core` refuses; [`BenchError::BaselineConfig`] for a state space
    /// too large.
    pub fn new(task: &TaskConfig) -> Result<Self, BenchError> {
        let detectors = task
            .detectors
            .iter()
            .map(|d| Detector::uniform(d.name.clone(), d.features, d.min, d.max))
            .collect::<Result<Vec<_>, _>>()?;
        let index = |name: &str| task.detectors.iter().position(|d| d.name == name);
        let mut group: Vec<usize> = (0..detectors.len()).collect();
        for [a, b] in &task.exclusive {
            if let (Some(i), Some(j)) = (index(a), index(b)) {
                let (root_i, root_j) = (group[i], group[j]);
                let root = root_i.min(root_j);
                for g in group.iter_mut().filter(|g| **g == root_i || **g == root_j) {
                    *g = root;
                }
            }
        }
        let mut groups: Vec<Vec<(usize, f64, f64)>> = Vec::new();
        let mut roots: Vec<usize> = Vec::new();
        for (i, d) in task.detectors.iter().enumerate() {
            match roots.iter().position(|&r| r == group[i]) {
                Some(g) => groups[g].push((i, d.min, d.max)),
                None => {
                    roots.push(group[i]);
                    groups.push(vec![(i, d.min, d.max)]);
                }
            }
        }
        let sizes = groups
            .iter()
            .map(|g| {
                g.iter()
                    .map(|&(i, ..)| usize::from(detectors[i].features()))
                    .sum()
            })
            .collect();
        Ok(Self {
            groups,
            detectors,
            space: StateSpace::new(sizes)?,
        })
    }

    /// The state space: one feature count per group.
    pub fn space(&self) -> &StateSpace {
        &self.space
    }

    /// The state of the detector values `values` (one per detector, in detector order).
    ///
    /// # Errors
    /// [`BenchError::Baseline`] for a wrong number of values; [`BenchError::Problem`] naming the detector whose
    /// value is not finite.
    pub fn state(&self, values: &[f64]) -> Result<usize, BenchError> {
        if values.len() != self.detectors.len() {
            return Err(StepError::WrongLength {
                what: "detector values",
                got: values.len(),
                expected: self.detectors.len(),
            }
            .into());
        }
        let mut features = vec![0usize; self.groups.len()];
        for (g, members) in self.groups.iter().enumerate() {
            let mut offset = 0;
            for (m, &(i, low, high)) in members.iter().enumerate() {
                let x = values[i];
                let feature = usize::from(self.detectors[i].feature(x)?);
                if (low..=high).contains(&x) || m + 1 == members.len() {
                    features[g] = offset + feature;
                    break;
                }
                offset += usize::from(self.detectors[i].features());
            }
        }
        Ok(self.space.index(&features)?)
    }
}

/// Tabular Q-learning over the task's [`CompleteSituations`] as an agent of detector values.
#[derive(Clone, Debug)]
pub struct QAgent {
    pub(crate) situations: CompleteSituations,
    pub(crate) q: QLearning,
    pub(crate) rng: BenchRng,
}

impl QAgent {
    /// The configuration on the arm: γ of the CL learner, the rate and ε of `tuning`, a zero initial table.
    pub fn config(shared: Shared, tuning: QTuning) -> QLearningConfig {
        QLearningConfig {
            discount: shared.discount,
            epsilon: tuning.epsilon,
            rate: tuning.rate,
            initial_value: 0.0,
        }
    }

    /// Q-learning with `config` on `task`'s complete situations, exploring with a generator seeded with `seed`.
    ///
    /// # Errors
    /// As [`CompleteSituations::new`]; [`BenchError::BaselineConfig`] for a refused configuration.
    pub fn new(task: &TaskConfig, config: QLearningConfig, seed: u64) -> Result<Self, BenchError> {
        let situations = CompleteSituations::new(task)?;
        let q = QLearning::new(
            situations.space().states(),
            usize::from(task.actions),
            config,
        )?;
        Ok(Self {
            situations,
            q,
            rng: BenchRng::seed_from_u64(seed),
        })
    }

    /// The learner.
    pub fn learner(&self) -> &QLearning {
        &self.q
    }
}

impl Controller<[f64]> for QAgent {
    type Action = usize;
    type Error = BenchError;

    fn act(&mut self, values: &[f64]) -> Result<usize, BenchError> {
        Ok(self.q.greedy(self.situations.state(values)?)?)
    }
}

impl Agent<[f64]> for QAgent {
    fn explore(&mut self, values: &[f64]) -> Result<usize, BenchError> {
        let s = self.situations.state(values)?;
        Ok(self.q.select(s, &mut self.rng)?)
    }

    /// One Q-learning update; into a terminal observation without bootstrapping ([`Successor::Terminal`]).
    fn learn(&mut self, t: Transition<'_, [f64], usize>) -> Result<(), BenchError> {
        let s = self.situations.state(t.observation)?;
        let next = match t.end {
            End::Terminal => Successor::Terminal,
            End::Continues | End::TimeLimit => Successor::Continue(self.situations.state(t.next)?),
        };
        self.q.learn(s, t.action, t.reward, next)?;
        Ok(())
    }
}

/// The hyper-parameters of SARSA(λ) that are tuned on the arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SarsaTuning {
    /// The step size α.
    pub alpha: f64,
    /// The trace decay λ.
    pub lambda: f64,
    /// The number of tilings.
    pub tilings: usize,
    /// The probability ε of a random action.
    pub epsilon: f64,
}

impl SarsaTuning {
    /// The named defaults: [`SARSA_ALPHA`], [`SARSA_LAMBDA`], [`SARSA_TILINGS`], [`SARSA_EPSILON`].
    pub const CHOSEN: Self = Self {
        alpha: SARSA_ALPHA,
        lambda: SARSA_LAMBDA,
        tilings: SARSA_TILINGS,
        epsilon: SARSA_EPSILON,
    };
}

/// SARSA(λ) over tile-coded (e_θ, ė_θ, ∫e_θ) as an agent of detector values.
///
/// Each input is the value of the widest-range detector of its signal, tiled over that detector's range, so that
/// the inputs are scaled as CL's coarse detectors scale them. On-policy: [`Agent::learn`] selects the next action
/// for the next input, and the following [`Agent::explore`] returns it.
#[derive(Clone, Debug)]
pub struct SarsaAgent {
    pub(crate) inputs: [usize; 3],
    pub(crate) sarsa: SarsaLambda,
    pub(crate) rng: BenchRng,
    buffer: [f64; 3],
    next_buffer: [f64; 3],
    pub(crate) pending: Option<usize>,
}

impl SarsaAgent {
    /// The configuration on `task`: γ of the CL learner, `tuning` (α, λ, tilings, ε), [`SARSA_TILES`] tiles per dimension,
    /// [`SARSA_SLOTS`] slots, replacing traces, a zero initial value; and which detector feeds each input.
    ///
    /// # Errors
    /// [`BenchError::Config`] if the task has no detector of the position, velocity or integral error.
    pub fn config(
        task: &TaskConfig,
        shared: Shared,
        tuning: SarsaTuning,
    ) -> Result<(SarsaLambdaConfig, [usize; 3]), BenchError> {
        let signals = [
            Signal::PositionError,
            Signal::VelocityError,
            Signal::IntegralError,
        ];
        let mut inputs = [0usize; 3];
        let mut dimensions = Vec::with_capacity(3);
        for (slot, signal) in inputs.iter_mut().zip(signals) {
            let widest = task
                .detectors
                .iter()
                .enumerate()
                .filter(|(_, d)| d.signal == signal)
                .max_by(|(_, a), (_, b)| (a.max - a.min).total_cmp(&(b.max - b.min)))
                .ok_or_else(|| {
                    BenchError::config(
                        "task.detectors",
                        format!("{signal:?}"),
                        "a detector of each of the position, velocity and integral errors",
                    )
                })?;
            *slot = widest.0;
            dimensions.push(Dimension {
                low: widest.1.min,
                high: widest.1.max,
                tiles: SARSA_TILES,
            });
        }
        let config = SarsaLambdaConfig {
            tiling: TilingConfig {
                dimensions,
                tilings: tuning.tilings,
                slots: SARSA_SLOTS,
            },
            alpha: tuning.alpha,
            lambda: tuning.lambda,
            discount: shared.discount,
            epsilon: tuning.epsilon,
            trace: TraceKind::Replacing,
            trace_cutoff: SARSA_TRACE_CUTOFF,
            initial_value: 0.0,
        };
        Ok((config, inputs))
    }

    /// SARSA(λ) with `config`, reading detector `inputs[i]` as input `i`, exploring with a generator seeded with `seed`.
    ///
    /// # Errors
    /// [`BenchError::BaselineConfig`] for a refused configuration.
    pub fn new(
        config: SarsaLambdaConfig,
        inputs: [usize; 3],
        actions: usize,
        seed: u64,
    ) -> Result<Self, BenchError> {
        Ok(Self {
            inputs,
            sarsa: SarsaLambda::new(actions, config)?,
            rng: BenchRng::seed_from_u64(seed),
            buffer: [0.0; 3],
            next_buffer: [0.0; 3],
            pending: None,
        })
    }

    /// The learner.
    pub fn learner(&self) -> &SarsaLambda {
        &self.sarsa
    }

    fn read(inputs: [usize; 3], values: &[f64], out: &mut [f64; 3]) -> Result<(), BenchError> {
        for (o, &i) in out.iter_mut().zip(&inputs) {
            *o = *values.get(i).ok_or(StepError::WrongLength {
                what: "detector values",
                got: values.len(),
                expected: inputs.iter().max().map_or(0, |m| m + 1),
            })?;
        }
        Ok(())
    }
}

impl Controller<[f64]> for SarsaAgent {
    type Action = usize;
    type Error = BenchError;

    fn act(&mut self, values: &[f64]) -> Result<usize, BenchError> {
        Self::read(self.inputs, values, &mut self.buffer)?;
        Ok(self.sarsa.greedy(&self.buffer)?)
    }
}

impl Agent<[f64]> for SarsaAgent {
    fn explore(&mut self, values: &[f64]) -> Result<usize, BenchError> {
        if let Some(a) = self.pending.take() {
            return Ok(a);
        }
        Self::read(self.inputs, values, &mut self.buffer)?;
        Ok(self.sarsa.select(&self.buffer, &mut self.rng)?)
    }

    /// One SARSA(λ) update. Into a terminal observation it does not bootstrap ([`Successor::Terminal`]); at a
    /// time limit it bootstraps from the next input's selected action and then drops the traces; after either the
    /// next [`Agent::explore`] selects afresh (the first action of a new episode).
    fn learn(&mut self, t: Transition<'_, [f64], usize>) -> Result<(), BenchError> {
        Self::read(self.inputs, t.observation, &mut self.buffer)?;
        if t.end == End::Terminal {
            self.pending = None;
            self.sarsa
                .learn(&self.buffer, t.action, t.reward, Successor::Terminal)?;
            return Ok(());
        }
        Self::read(self.inputs, t.next, &mut self.next_buffer)?;
        let next_action = self.sarsa.select(&self.next_buffer, &mut self.rng)?;
        let next = NextStep {
            input: &self.next_buffer,
            action: next_action,
        };
        self.sarsa
            .learn(&self.buffer, t.action, t.reward, Successor::Continue(next))?;
        if t.end.ends() {
            self.sarsa.reset_traces();
            self.pending = None;
        } else {
            self.pending = Some(next_action);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_arm_has_21_296_complete_situations_and_362_032_cells() {
        let task = TaskConfig::paper();
        let s = CompleteSituations::new(&task).unwrap();
        assert_eq!(s.space().sizes(), &[44, 22, 22]);
        let q = QAgent::new(
            &task,
            QAgent::config(Shared::of(&LearnerConfig::recommended()), QTuning::CHOSEN),
            1,
        )
        .unwrap();
        assert_eq!(q.learner().cells(), 362_032);
    }

    #[test]
    fn the_fine_detector_gives_the_feature_inside_its_range_and_the_coarse_one_outside() {
        let s = CompleteSituations::new(&TaskConfig::paper()).unwrap();
        let at = |e: f64| s.space().features(s.state(&[e, e, 0.0, 0.0]).unwrap())[0];
        // Inside ±π/8 the fine detector's 22 features (0..22), outside the coarse detector's (22..44).
        assert!(at(0.0) < 22 && at(0.39) < 22 && at(-0.39) < 22);
        assert_eq!(at(-0.39), 0);
        assert!(at(0.4) >= 22 && at(-1.5) >= 22);
        assert_eq!(at(-1.6), 22, "below the coarse range: its first feature");
        assert_eq!(at(1.6), 43);
        assert!(matches!(
            s.state(&[f64::NAN; 4]),
            Err(BenchError::Problem(_))
        ));
    }

    #[test]
    fn sarsa_reads_the_coarse_position_velocity_and_integral_detectors() {
        let task = TaskConfig::paper();
        let shared = Shared::of(&LearnerConfig::recommended());
        let (config, inputs) = SarsaAgent::config(&task, shared, SarsaTuning::CHOSEN).unwrap();
        assert_eq!(inputs, [1, 2, 3]);
        assert_eq!(
            config.tiling.dimensions[0].high,
            std::f64::consts::FRAC_PI_2
        );
        assert_eq!((config.discount, config.epsilon), (0.7, SARSA_EPSILON));
        let mut cut = task.clone();
        cut.detectors.truncate(2);
        assert!(matches!(
            SarsaAgent::config(&cut, shared, SarsaTuning::CHOSEN),
            Err(BenchError::Config { .. })
        ));
    }

    #[test]
    fn the_baselines_explore_with_their_own_epsilon_and_share_only_the_discount() {
        let task = TaskConfig::paper();
        let mut cl = LearnerConfig::recommended();
        cl.selection.exploration = 0.9;
        cl.target.gamma = 0.6;
        let shared = Shared::of(&cl);
        let q = QAgent::config(shared, QTuning::CHOSEN);
        assert_eq!((q.discount, q.epsilon, q.rate), (0.6, Q_EPSILON, Q_RATE));
        let (s, _) = SarsaAgent::config(&task, shared, SarsaTuning::CHOSEN).unwrap();
        assert_eq!((s.discount, s.epsilon), (0.6, SARSA_EPSILON));
        let own = SarsaTuning {
            epsilon: 0.25,
            ..SarsaTuning::CHOSEN
        };
        assert_eq!(
            SarsaAgent::config(&task, shared, own).unwrap().0.epsilon,
            0.25
        );
    }

    #[test]
    fn sarsa_explores_the_action_it_bootstrapped_from() {
        let task = TaskConfig::paper();
        let shared = Shared::of(&LearnerConfig::recommended());
        let (config, inputs) = SarsaAgent::config(&task, shared, SarsaTuning::CHOSEN).unwrap();
        let mut agent = SarsaAgent::new(config, inputs, 17, 3).unwrap();
        let (x, y) = ([0.0, 0.1, 1.0, 0.0], [0.0, 0.2, 0.5, 0.001]);
        let a = agent.explore(&x).unwrap();
        agent
            .learn(Transition {
                observation: &x[..],
                action: a,
                reward: -0.1,
                next: &y[..],
                end: End::Continues,
            })
            .unwrap();
        let pending = agent.pending.unwrap();
        assert_eq!(agent.explore(&y).unwrap(), pending);
        assert!(agent.pending.is_none());
    }

    #[test]
    fn q_learning_does_not_bootstrap_from_a_terminal_observation() {
        let task = TaskConfig::paper();
        let config = QAgent::config(Shared::of(&LearnerConfig::recommended()), QTuning::CHOSEN);
        let (x, y) = ([0.0, 0.1, 1.0, 0.0], [0.0, 0.2, 0.5, 0.001]);
        let value_after = |end: End| {
            let mut agent = QAgent::new(&task, config, 1).unwrap();
            let into_y = |agent: &mut QAgent| {
                let t = Transition {
                    observation: &y[..],
                    action: 0,
                    reward: 4.0,
                    next: &y[..],
                    end: End::Terminal,
                };
                agent.learn(t).unwrap();
            };
            into_y(&mut agent);
            let t = Transition {
                observation: &x[..],
                action: 3,
                reward: -1.0,
                next: &y[..],
                end,
            };
            agent.learn(t).unwrap();
            let s = agent.situations.state(&x).unwrap();
            agent.learner().value(s, 3).unwrap()
        };
        let (terminal, continuing) = (value_after(End::Terminal), value_after(End::Continues));
        assert!(
            terminal < 0.0 && continuing > terminal,
            "{terminal} {continuing}"
        );
        assert_eq!(
            value_after(End::TimeLimit),
            continuing,
            "a time limit bootstraps"
        );
    }

    #[test]
    fn sarsa_starts_afresh_after_an_episode_ends_or_is_cut() {
        let task = TaskConfig::paper();
        let shared = Shared::of(&LearnerConfig::recommended());
        let (config, inputs) = SarsaAgent::config(&task, shared, SarsaTuning::CHOSEN).unwrap();
        let (x, y) = ([0.0, 0.1, 1.0, 0.0], [0.0, 0.2, 0.5, 0.001]);
        for end in [End::Continues, End::Terminal, End::TimeLimit] {
            let mut agent = SarsaAgent::new(config.clone(), inputs, 17, 3).unwrap();
            let a = agent.explore(&x).unwrap();
            let t = Transition {
                observation: &x[..],
                action: a,
                reward: -0.1,
                next: &y[..],
                end,
            };
            agent.learn(t).unwrap();
            assert_eq!(agent.pending.is_some(), !end.ends(), "{end:?}");
            assert_eq!(agent.learner().active_traces() > 0, !end.ends(), "{end:?}");
        }
    }
}
