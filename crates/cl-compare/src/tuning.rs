//! The choice of the baselines' hyper-parameters on the tuning references only: a small grid, a few runs each,
//! scored by the IQM of the ratios to the ZN PID on the tuning references. No test reference is evaluated.

use rayon::prelude::*;
use rl_baselines::LearningRate;
use serde::{Deserialize, Serialize};

use arm_task::config::TaskConfig;
use arm_task::reference::{Reference, SetName};
use arm_task::task::Task;
use bench_base::error::{BenchError, chain};
use cl_experiment::baseline_agents::{QTuning, SarsaTuning};
use cl_results::held_out::{BootstrapRecord, ScoredRun, SetReport, SetRow};

use super::CompareSpec;
use super::method::{FixedMethod, LearnerMethod, Learning, ZnPid};
use super::train::train;

/// The master seed of the tuning runs: not the comparison's, so that the parameters are not fitted to the
/// comparison's training streams either.
pub const TUNING_SEED: u64 = 1;

/// The exploration probabilities ε of the grid, crossed with each method's other hyper-parameters.
pub const EPSILONS: [f64; 5] = [0.05, 0.1, 0.15, 0.25, 0.4];

/// The grid: Q-learning's rate (five constants and 1/(1 + n)) × ε (6 × 5); SARSA(λ)'s α × λ × tilings × ε
/// (4 × 2 × 2 × 5).
pub fn grid() -> Vec<LearnerMethod> {
    let mut grid = Vec::new();
    let rates = [0.05, 0.1, 0.2, 0.5, 1.0]
        .map(|alpha| (LearningRate::Constant(alpha), format!("{alpha}")))
        .into_iter()
        .chain([(LearningRate::Visits, "1/(1+n)".to_string())]);
    for (rate, alpha) in rates {
        for epsilon in EPSILONS {
            let name = format!("q alpha={alpha} epsilon={epsilon}");
            let t = QTuning { rate, epsilon };
            grid.push(LearnerMethod::new(&name, &name, Learning::Q(t), 1));
        }
    }
    for alpha in [0.1, 0.2, 0.4, 0.8] {
        for lambda in [0.5, 0.9] {
            for tilings in [4, 8] {
                for epsilon in EPSILONS {
                    let name = format!(
                        "sarsa alpha={alpha} lambda={lambda} tilings={tilings} epsilon={epsilon}"
                    );
                    let t = SarsaTuning {
                        alpha,
                        lambda,
                        tilings,
                        epsilon,
                    };
                    grid.push(LearnerMethod::new(&name, &name, Learning::Sarsa(t), 1));
                }
            }
        }
    }
    grid
}

/// Runs per candidate of the grid that chose the baselines' parameters (`cl-bench tune-baselines`' default).
pub const GRID_RUNS: u64 = 10;

/// Iterations per run of that grid (the comparison's budget).
pub const GRID_ITERATIONS: u64 = 50_000;

/// The plant steps the grid spent choosing the parameters of the candidates `of` selects: [`GRID_RUNS`] runs of
/// [`GRID_ITERATIONS`] per candidate, each then evaluated on every reference of the tuning set.
pub fn grid_steps(task: &TaskConfig, of: impl Fn(&Learning) -> bool) -> u64 {
    let evaluation = set_steps(task, SetName::Tuning);
    let candidates = grid().iter().filter(|m| of(&m.learning)).count() as u64;
    candidates * GRID_RUNS * (GRID_ITERATIONS + evaluation)
}

/// The plant steps of one evaluation of every reference of `set`.
pub fn set_steps(task: &TaskConfig, set: SetName) -> u64 {
    task.reference_sets
        .seeds(set)
        .seeds()
        .map(|seed| {
            Reference::evaluation_with_seed(&task.reference, seed).steps(task.control_period) as u64
        })
        .sum()
}

/// One candidate's score on the tuning references.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// The candidate.
    pub name: String,
    /// IQM of the tuning-set ratios to the ZN PID, with its interval (`None` if every run failed).
    pub iqm: Option<eval_stats::Estimate>,
    /// Mean of the same ratios.
    pub mean: Option<f64>,
    /// Failed runs.
    pub failed: usize,
}

/// Scores every candidate of `grid` over `runs` runs of `spec.iterations` under [`TUNING_SEED`], on the tuning set.
///
/// # Errors
/// As [`ZnPid::tune`], or the statistics' error.
pub fn score(
    spec: &CompareSpec,
    grid: &[LearnerMethod],
    runs: usize,
) -> Result<Vec<Candidate>, BenchError> {
    let task = Task::new(spec.task.clone())?;
    let pid: Vec<f64> = ZnPid::tune(&task)?
        .evaluate(&task, SetName::Tuning)?
        .evaluations
        .iter()
        .map(|e| e.mse)
        .collect();
    let jobs: Vec<(usize, usize)> = (0..grid.len())
        .flat_map(|m| (0..runs).map(move |k| (m, k)))
        .collect();
    let results: Vec<Result<Vec<f64>, String>> = jobs
        .par_iter()
        .map(|&(m, k)| {
            train(
                &task,
                &grid[m],
                &spec.shared,
                (TUNING_SEED, k),
                &[spec.iterations],
                SetName::Tuning,
            )
            .map(|r| r.scores.tuning)
            .map_err(|e| chain(&e))
        })
        .collect();
    let b = BootstrapRecord::new(TUNING_SEED).bootstrap()?;
    let seeds: Vec<u64> = spec
        .task
        .reference_sets
        .seeds(SetName::Tuning)
        .seeds()
        .collect();
    let mut results = results.into_iter();
    grid.iter()
        .map(|m| {
            let mine: Vec<_> = results.by_ref().take(runs).collect();
            let failed = mine.iter().filter(|r| r.is_err()).count();
            let rows = mine
                .into_iter()
                .filter_map(Result::ok)
                .enumerate()
                .map(|(run, mse)| SetRow {
                    source: ScoredRun {
                        master_seed: TUNING_SEED,
                        run,
                    },
                    mse,
                })
                .collect();
            let r = SetReport::summarize(
                SetName::Tuning,
                seeds.clone(),
                pid.clone(),
                rows,
                failed,
                &b,
            )?;
            Ok(Candidate {
                name: m.name.clone(),
                iqm: r.summary.map(|s| s.iqm),
                mean: r.summary.map(|s| s.mean.point),
                failed,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use cl_experiment::baseline_agents::{Q_EPSILON, SARSA_EPSILON};

    #[test]
    fn the_grid_crosses_every_epsilon_with_each_methods_parameters_and_holds_the_chosen_ones() {
        let grid = grid();
        let q: Vec<QTuning> = grid
            .iter()
            .filter_map(|m| match m.learning {
                Learning::Q(t) => Some(t),
                _ => None,
            })
            .collect();
        let sarsa: Vec<SarsaTuning> = grid
            .iter()
            .filter_map(|m| match m.learning {
                Learning::Sarsa(t) => Some(t),
                _ => None,
            })
            .collect();
        assert_eq!((q.len(), sarsa.len()), (6 * 5, 16 * 5));
        for e in EPSILONS {
            assert_eq!(q.iter().filter(|t| t.epsilon == e).count(), 6);
            assert_eq!(sarsa.iter().filter(|t| t.epsilon == e).count(), 16);
        }
        assert!(q.contains(&QTuning::CHOSEN) && sarsa.contains(&SarsaTuning::CHOSEN));
        assert!(EPSILONS.contains(&Q_EPSILON) && EPSILONS.contains(&SARSA_EPSILON));
        let mut names: Vec<&str> = grid.iter().map(|m| m.name.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), grid.len(), "every candidate has its own name");
    }
}
