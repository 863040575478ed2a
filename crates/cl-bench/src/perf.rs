//! The performance table of `cl-bench bench`, measured in one run.
//!
//! [`measure`] times, on the paper's task ([`TaskConfig::paper`]):
//!
//! - one plant control period (50 RK4 steps of the arm), under the voltages a training run chose;
//! - one training iteration (select, plant period, learn) for `recommended()` and `paper()`, continuing a
//!   training run of [`PerfConfig::train_iterations`] iterations, and its ratio to the plant period;
//! - one learner step (select + learn) with rule sets of the paper's size (≈ 7 500 rules), 10 × and 100 × that,
//!   and the ratios to the paper's size (the paper's task holds at most 404 668 rules, 54 ×: see [`Problem::possible_rules`](cl_core::Problem::possible_rules));
//! - one greedy evaluation on the fixed reference.
//!
//! The training iterations are those of the protocol ([`TrainingRun`], the `learning_task::Run` of the CL agent on the arm that the protocol runs): the same loop is timed that the reproduction runs.
//!
//! # Method
//!
//! Every figure is the fastest of several timed batches (a batch is [`PerfConfig::batch`] iterations).
//! On a shared machine a batch that was interrupted or waited for a core is slower, never faster,
//! so the fastest batch is the cost on an unloaded core; the median is kept beside it to show the load.
//! Figures that are compared (an iteration and the plant period; the three rule-set sizes) are measured in
//! alternating batches of the same run, so a change of load affects both sides of a ratio alike.
//! The plant batch replays, on a copy of the arm's state, the voltages that the training batch just chose:
//! both sides integrate the same motion.

use std::hint::black_box;
use std::time::{Duration, Instant};

use arm_task::config::TaskConfig;
use arm_task::task::Task;
use arm_task::training::{TrainingRun, evaluate_learner};
use bench_base::error::BenchError;
use bench_base::rng::{BenchRng, run_seeds};
use cl_core::{Learner, LearnerConfig, Problem, Situation};
use rand::{RngExt, SeedableRng};

pub use crate::perf_table::{PerfRow, PerfTable, Target};

/// The paper's rule count at the end of a run (≈ 7 500, section 4), the base of the rule-count scaling.
pub const PAPER_RULES: usize = 7_500;

/// What [`measure`] runs.
#[derive(Clone, Debug, PartialEq)]
pub struct PerfConfig {
    /// Training iterations before the iteration is timed (the paper's run: 50 000), so that the rule set has grown.
    pub train_iterations: u64,
    /// Iterations (or control periods, or learner steps) per timed batch.
    pub batch: usize,
    /// Timed batches per figure; the fastest is the figure.
    pub batches: usize,
    /// Rule-set sizes of the learner-step scaling; the first is the base of the ratios.
    pub rule_counts: Vec<usize>,
    /// Targets of the ratios of `rule_counts[1..]` to `rule_counts[0]` (2 at 10 ×, 3 at 100 ×).
    pub rule_ratio_targets: Vec<Option<f64>>,
    /// Evaluations timed (the fastest is the figure).
    pub evaluations: usize,
    /// Seed of the training runs, the rule-set fills and the walks.
    pub seed: u64,
}

impl PerfConfig {
    /// The full measurements: a 50 000-iteration run, rule sets of 7 500, 75 000 and 750 000 rules.
    ///
    /// It takes one to two minutes on one core (most of it building the largest rule set) and about 0.6 GB of memory.
    pub fn full() -> Self {
        Self {
            train_iterations: 50_000,
            batch: 500,
            batches: 40,
            rule_counts: vec![PAPER_RULES, 10 * PAPER_RULES, 100 * PAPER_RULES],
            rule_ratio_targets: vec![Some(2.0), Some(3.0)],
            evaluations: 5,
            seed: 2005,
        }
    }

    /// A run of a few seconds in a release build (10 000 iterations, 7 500 and 75 000 rules).
    pub fn quick() -> Self {
        Self {
            train_iterations: 10_000,
            batch: 250,
            batches: 20,
            rule_counts: vec![PAPER_RULES, 10 * PAPER_RULES],
            rule_ratio_targets: vec![Some(2.0)],
            evaluations: 3,
            ..Self::full()
        }
    }

    /// A tiny run that exercises every measurement (tests and doc examples; its figures mean little).
    #[cfg_attr(
        not(test),
        allow(dead_code, reason = "the perf_table bench's check run")
    )]
    pub fn smoke() -> Self {
        Self {
            train_iterations: 200,
            batch: 20,
            batches: 2,
            rule_counts: vec![2_000, 3_000],
            rule_ratio_targets: vec![None],
            evaluations: 1,
            ..Self::full()
        }
    }

    /// Checks the fields.
    ///
    /// # Errors
    /// [`BenchError::Config`] naming the first bad field.
    pub fn validate(&self) -> Result<(), BenchError> {
        let bad = |field: &str, value: String, allowed: &str| {
            Err(BenchError::Config {
                field: format!("perf.{field}"),
                value,
                allowed: allowed.into(),
            })
        };
        if self.batch == 0 {
            return bad("batch", "0".into(), "at least 1");
        }
        if self.batches == 0 {
            return bad("batches", "0".into(), "at least 1");
        }
        if self.evaluations == 0 {
            return bad("evaluations", "0".into(), "at least 1");
        }
        if self.rule_counts.is_empty() || self.rule_counts.contains(&0) {
            return bad(
                "rule_counts",
                format!("{:?}", self.rule_counts),
                "one or more sizes, each at least 1",
            );
        }
        if self.rule_ratio_targets.len() + 1 != self.rule_counts.len() {
            return bad(
                "rule_ratio_targets",
                format!("{} targets", self.rule_ratio_targets.len()),
                "one target (or none) per size after the first",
            );
        }
        if let Some(t) = self
            .rule_ratio_targets
            .iter()
            .flatten()
            .find(|t| !(t.is_finite() && **t > 0.0))
        {
            return bad("rule_ratio_targets", t.to_string(), "finite and > 0");
        }
        Ok(())
    }
}

/// Batch times of one measured thing: the fastest and the median, per item, in seconds.
#[derive(Clone, Debug, Default)]
struct Timings {
    per_item: Vec<f64>,
}

impl Timings {
    fn push(&mut self, elapsed: Duration, items: usize) {
        self.per_item
            .push(elapsed.as_secs_f64() / items.max(1) as f64);
    }

    fn best(&self) -> f64 {
        self.per_item.iter().copied().fold(f64::INFINITY, f64::min)
    }

    fn median(&self) -> f64 {
        let mut v = self.per_item.clone();
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    }

    fn row(&self, what: String, scale: f64, unit: &'static str, target: Option<f64>) -> PerfRow {
        PerfRow {
            what,
            figure: self.best() * scale,
            median: Some(self.median() * scale),
            unit,
            target: target.map(|value| Target { value }),
        }
    }
}

/// A ratio row.
fn ratio_row(what: String, num: &Timings, den: &Timings, target: Option<f64>) -> PerfRow {
    PerfRow {
        what,
        figure: num.best() / den.best(),
        median: None,
        unit: "×",
        target: target.map(|value| Target { value }),
    }
}

/// One training iteration of `run`; returns the voltage held over the period.
fn iterate(task: &Task, run: &mut TrainingRun<'_>) -> Result<f64, BenchError> {
    let state = run.state();
    let step = run.iterate().map_err(|e| BenchError::Diverged {
        config: "perf".into(),
        run: 0,
        iteration: run.done(),
        state: format!("theta = {} rad, omega = {} rad/s", state.theta, state.omega),
        source: Box::new(e),
    })?;
    Ok(task.voltages()[step.action])
}

/// Times `batches` interleaved batches of training iterations and of the same batches' plant periods alone.
fn iteration_and_plant(
    task: &Task,
    learner: &LearnerConfig,
    config: &PerfConfig,
) -> Result<(Timings, Timings, Learner), BenchError> {
    let mut run = TrainingRun::new(task, learner, run_seeds(config.seed, 0))?;
    for _ in 0..config.train_iterations {
        iterate(task, &mut run)?;
    }
    let mut volts = Vec::with_capacity(config.batch);
    let (mut iter_t, mut plant_t) = (Timings::default(), Timings::default());
    for _ in 0..config.batches {
        volts.clear();
        let start_state = run.state();
        let t0 = Instant::now();
        for _ in 0..config.batch {
            volts.push(iterate(task, &mut run)?);
        }
        iter_t.push(t0.elapsed(), config.batch);
        let mut state = start_state;
        let t0 = Instant::now();
        for &v in &volts {
            task.advance(black_box(&mut state), black_box(v))
                .map_err(arm_task::error::ArmError::from)?;
        }
        plant_t.push(t0.elapsed(), config.batch);
        black_box(state);
    }
    Ok((iter_t, plant_t, run.into_learner()))
}

/// A random situation of `problem`.
fn random_situation(problem: &Problem, rng: &mut BenchRng) -> Result<Situation, BenchError> {
    let f: Vec<u16> = problem
        .detectors()
        .iter()
        .map(|d| rng.random_range(0..d.features()))
        .collect();
    Ok(problem.situation_from_features(&f)?)
}

/// A learner under `config` with about `rules` rules (capped there so that the size stays put while it is timed).
///
/// The rules are grown on random situations and random rewards with generation after one sample, rules for
/// every action of a new view and no elimination, as `crates/cl-core/benches/step.rs` does; then the same
/// rule set is reloaded under `config` with `generation.max_rules` at its size.
fn filled_learner(
    problem: &Problem,
    config: &LearnerConfig,
    rules: usize,
    seed: u64,
) -> Result<Learner, BenchError> {
    let actions = problem.num_actions();
    let mut fill = LearnerConfig::recommended();
    fill.generation.min_samples = 1;
    fill.generation.rules = cl_core::NewViewRules::AllActions;
    fill.generation.max_rules = Some(rules);
    fill.elimination = cl_core::Elimination::Off;
    let mut l = Learner::new(problem.clone(), fill.check()?);
    let mut rng = BenchRng::seed_from_u64(seed);
    let mut s = random_situation(problem, &mut rng)?;
    let mut stalled = 0u32;
    while l.rules_total() + actions <= rules && stalled < 10_000 {
        let before = l.rules_total();
        let a = l.select(&s, &mut rng).unwrap();
        let next = random_situation(problem, &mut rng)?;
        l.learn(&s, a, -rng.random::<f64>(), &next, &mut rng)?;
        s = next;
        stalled = if l.rules_total() == before {
            stalled + 1
        } else {
            0
        };
    }
    let mut cfg = config.clone();
    cfg.generation.max_rules = Some(l.rules_total());
    Ok(l.with_config(cfg.check()?)?)
}

/// A random walk in feature space (each detector's feature moves by −1, 0 or +1 per step), as a tracking task moves.
fn walk(problem: &Problem, len: usize, seed: u64) -> Result<Vec<Situation>, BenchError> {
    let mut rng = BenchRng::seed_from_u64(seed);
    let mut f: Vec<i32> = problem
        .detectors()
        .iter()
        .map(|d| i32::from(d.features() / 2))
        .collect();
    (0..len)
        .map(|_| {
            for (x, d) in f.iter_mut().zip(problem.detectors()) {
                *x = (*x + rng.random_range(-1..=1)).clamp(0, i32::from(d.features()) - 1);
            }
            let g: Vec<u16> = f.iter().map(|&x| x as u16).collect();
            Ok(problem.situation_from_features(&g)?)
        })
        .collect()
}

/// Times learner steps (select + learn on a walk, reward −0.1) at each rule-set size, in alternating batches.
fn step_scaling(task: &Task, config: &PerfConfig) -> Result<Vec<(usize, Timings)>, BenchError> {
    let problem = task.problem();
    let learner_config = LearnerConfig::recommended();
    let mut learners = config
        .rule_counts
        .iter()
        .map(|&n| filled_learner(problem, &learner_config, n, config.seed))
        .collect::<Result<Vec<_>, _>>()?;
    let len = 4096;
    let sits = walk(problem, len, config.seed ^ 0x3A1C)?;
    let mut rng = BenchRng::seed_from_u64(config.seed ^ 0x57E9);
    let mut timings = vec![Timings::default(); learners.len()];
    let mut pos = vec![0usize; learners.len()];
    for _ in 0..config.batches {
        for ((l, t), i) in learners.iter_mut().zip(&mut timings).zip(&mut pos) {
            let t0 = Instant::now();
            for _ in 0..config.batch {
                let (s, next) = (&sits[*i % len], &sits[(*i + 1) % len]);
                let a = l.select(black_box(s), &mut rng).unwrap();
                l.learn(s, a, -0.1, next, &mut rng)?;
                *i += 1;
            }
            t.push(t0.elapsed(), config.batch);
        }
    }
    Ok(learners
        .iter()
        .map(Learner::rules_total)
        .zip(timings)
        .collect())
}

/// Runs the measurements on the paper's task and returns them as a table.
///
/// Rows, in order: the plant period and the training iteration of `recommended()` (with its ratio to the plant period),
/// the same for `paper()`, the learner step at each of [`PerfConfig::rule_counts`] with the ratios to the first size,
/// and one greedy evaluation on the reference with the `recommended()` learner trained for the iteration rows.
/// Targets: plant period ≤ 1.5 µs, iteration ≤ 6 × the plant period, step ratios ≤ 2 × and ≤ 3 ×
/// (from [`PerfConfig::rule_ratio_targets`]).
///
/// # Errors
/// [`BenchError::Config`] for an invalid `config`; [`BenchError::Diverged`], [`BenchError::Simulation`] or a learner's error if the
/// task or the learner fails (which would be a bug: the paper's task does not diverge).
pub fn measure(config: &PerfConfig) -> Result<PerfTable, BenchError> {
    config.validate()?;
    let task = Task::new(TaskConfig::paper())?;
    let (mut rows, trained) = iteration_rows(&task, config)?;
    rows.extend(step_rows(&task, config)?);
    if let Some(learner) = trained {
        rows.push(evaluation_row(&task, &learner, config)?);
    }
    let method = format!(
        "Fastest of {} batches of {} (median beside it); ratios from batches alternated in the same run; seed {}.",
        config.batches, config.batch, config.seed
    );
    Ok(PerfTable { rows, method })
}

/// The plant period, the training iteration and their ratio for `recommended()` and `paper()`,
/// and the learner `recommended()` trained (for the evaluation row).
fn iteration_rows(
    task: &Task,
    config: &PerfConfig,
) -> Result<(Vec<PerfRow>, Option<Learner>), BenchError> {
    let mut rows = Vec::new();
    let mut trained = None;
    // The ratio's target: 3 × for the recommended learner, 6 × for the literal reading, whose draws of equation 1
    // for every competing rule the golden reports fix (docs/performance.md).
    for (name, learner, ratio_target) in [
        ("recommended()", LearnerConfig::recommended(), 3.0),
        ("paper()", LearnerConfig::paper(), 6.0),
    ] {
        let (iter_t, plant_t, trained_learner) = iteration_and_plant(task, &learner, config)?;
        let rules = trained_learner.rules_total();
        rows.push(plant_t.row(
            format!("plant control period (50 RK4 steps), beside `{name}`"),
            1e9,
            "ns",
            Some(1500.0),
        ));
        rows.push(iter_t.row(
            format!(
                "training iteration `{name}` after {} iterations ({rules} rules)",
                config.train_iterations
            ),
            1e6,
            "µs",
            None,
        ));
        rows.push(ratio_row(
            format!("training iteration `{name}` / plant period"),
            &iter_t,
            &plant_t,
            Some(ratio_target),
        ));
        trained.get_or_insert(trained_learner);
    }
    Ok((rows, trained))
}

/// The learner step at each rule-set size, and the ratios of the larger sizes to the first.
fn step_rows(task: &Task, config: &PerfConfig) -> Result<Vec<PerfRow>, BenchError> {
    let mut rows = Vec::new();
    let steps = step_scaling(task, config)?;
    let possible = task.problem().possible_rules();
    for ((rules, t), requested) in steps.iter().zip(&config.rule_counts) {
        let note = if (*requested as u128) > possible {
            format!(
                " (requested {requested}: every one of the problem's {possible} possible rules)"
            )
        } else {
            String::new()
        };
        rows.push(t.row(
            format!("learner step `recommended()` (select + learn), {rules} rules{note}"),
            1e6,
            "µs",
            None,
        ));
    }
    for ((rules, t), target) in steps.iter().skip(1).zip(&config.rule_ratio_targets) {
        rows.push(ratio_row(
            format!("learner step, {rules} / {} rules", steps[0].0),
            t,
            &steps[0].1,
            *target,
        ));
    }
    Ok(rows)
}

/// The greedy evaluation of `learner` on the reference.
fn evaluation_row(
    task: &Task,
    learner: &Learner,
    config: &PerfConfig,
) -> Result<PerfRow, BenchError> {
    let mut eval_t = Timings::default();
    let mut periods = 0;
    for _ in 0..config.evaluations {
        let t0 = Instant::now();
        let ev = evaluate_learner(task, learner)?;
        eval_t.push(t0.elapsed(), 1);
        periods = ev.trace.len().saturating_sub(1);
    }
    Ok(eval_t.row(
        format!("greedy evaluation on the reference ({periods} periods, trained `recommended()`)"),
        1e3,
        "ms",
        None,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An edit of a valid configuration.
    type Edit = fn(&mut PerfConfig);

    #[test]
    fn invalid_configs_name_the_field() {
        let cases: [(Edit, &str); 6] = [
            (|c| c.batch = 0, "perf.batch"),
            (|c| c.batches = 0, "perf.batches"),
            (|c| c.evaluations = 0, "perf.evaluations"),
            (|c| c.rule_counts.clear(), "perf.rule_counts"),
            (
                |c| c.rule_ratio_targets.push(None),
                "perf.rule_ratio_targets",
            ),
            (
                |c| c.rule_ratio_targets[0] = Some(f64::NAN),
                "perf.rule_ratio_targets",
            ),
        ];
        for (edit, field) in cases {
            let mut c = PerfConfig::quick();
            edit(&mut c);
            match c.validate() {
                Err(BenchError::Config { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: {other:?}"),
            }
        }
        for c in [PerfConfig::full(), PerfConfig::quick(), PerfConfig::smoke()] {
            assert!(c.validate().is_ok());
        }
    }

    #[test]
    fn rows_pass_against_their_targets_and_print() {
        let row = |figure: f64, target: Option<f64>| PerfRow {
            what: "x".into(),
            figure,
            median: None,
            unit: "×",
            target: target.map(|value| Target { value }),
        };
        assert_eq!(row(1.0, Some(2.0)).pass(), Some(true));
        assert_eq!(row(2.0, Some(2.0)).pass(), Some(true));
        assert_eq!(row(2.5, Some(2.0)).pass(), Some(false));
        assert_eq!(row(2.5, None).pass(), None);
        let table = PerfTable {
            rows: vec![row(1.0, Some(2.0)), row(3.0, Some(2.0))],
            method: "m".into(),
        };
        assert!(!table.all_pass());
        let md = table.to_string();
        assert!(md.starts_with("| what | figure |"), "{md}");
        assert!(md.contains("| x | 3.00 × |  | ≤ 2.00 × | **no** |"), "{md}");
    }

    #[test]
    fn timings_best_and_median() {
        let mut t = Timings::default();
        for ms in [5, 1, 3] {
            t.push(Duration::from_millis(ms), 10);
        }
        assert!((t.best() - 1e-4).abs() < 1e-12);
        assert!((t.median() - 3e-4).abs() < 1e-12);
    }

    #[test]
    fn the_paper_task_holds_404_668_rules() {
        let task = Task::new(TaskConfig::paper()).unwrap();
        assert_eq!(
            task.problem().possible_rules(),
            17 * (4 * 22 + 5 * 22 * 22 + 2 * 22 * 22 * 22)
        );
    }

    #[test]
    fn filled_learner_reaches_its_size_and_keeps_it() {
        let task = Task::new(TaskConfig::paper()).unwrap();
        // The learner starts with every order-1 rule (4 · 22 · 17 = 1 496); a generation adds one view's 17 rules.
        let l = filled_learner(task.problem(), &LearnerConfig::recommended(), 3_000, 1).unwrap();
        assert!(
            (3_000 - task.problem().num_actions()..=3_000).contains(&l.rules_total()),
            "{}",
            l.rules_total()
        );
        assert_eq!(l.config().generation.max_rules, Some(l.rules_total()));
    }

    #[test]
    fn smoke_measure_fills_every_row() {
        let table = measure(&PerfConfig::smoke()).unwrap();
        // 2 × (plant, iteration, ratio) + 2 sizes + 1 ratio + evaluation.
        assert_eq!(table.rows.len(), 10);
        assert!(
            table
                .rows
                .iter()
                .all(|r| r.figure.is_finite() && r.figure > 0.0)
        );
        assert_eq!(table.rows.iter().filter(|r| r.target.is_some()).count(), 4);
    }
}
