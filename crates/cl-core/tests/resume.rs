//! Save, load, continue: a learner loaded from its rule file at any step makes the decisions of the uninterrupted
//! learner and ends with the same rule file, byte for byte, for every named configuration and every option that
//! keeps run-level state (a capacity with each victim, the error trigger with each scale, the parents' bias,
//! replay, n-step targets).

mod common;

use cl_core::{
    Capacity, ErrorScale, ErrorTrigger, Learner, LearnerConfig, Parents, Problem, Victim,
};
use common::*;
use proptest::prelude::*;
use rand::RngExt;
use rand::rngs::Xoshiro256PlusPlus;

/// The problem of every case: 4 detectors (4, 3, 3 and 3 features), 3 actions: 39 order-1 rules.
fn small_problem() -> Problem {
    problem(&[4, 3, 3, 3], 3, &[])
}

/// `base` generating early (after 2 samples), with a capacity of 39 order-1 rules + 24, so evictions start within
/// the first hundred steps.
fn capped(base: LearnerConfig, victim: Victim) -> LearnerConfig {
    let mut c = base;
    c.generation.min_samples = 2;
    c.capacity = Some(Capacity {
        max_rules: 63,
        victim,
        candidates: 5,
    });
    c
}

fn trigger(scale: ErrorScale) -> Option<ErrorTrigger> {
    Some(ErrorTrigger {
        factor: 0.8,
        views: 2,
        scale,
    })
}

/// Every configuration under test, named.
fn cases() -> Vec<(String, LearnerConfig)> {
    let mut out: Vec<(String, LearnerConfig)> = vec![
        ("paper".into(), LearnerConfig::paper()),
        ("recommended".into(), LearnerConfig::recommended()),
        ("compact".into(), LearnerConfig::compact()),
        ("sample_efficient".into(), LearnerConfig::sample_efficient()),
    ];
    let mut n_step = LearnerConfig::sample_efficient();
    n_step.target.steps = 3;
    out.push(("sample_efficient, 3-step targets".into(), n_step));
    for victim in [
        Victim::LeastSamples,
        Victim::LeastRecent,
        Victim::Redundant,
        Victim::Crowded,
    ] {
        out.push((
            format!("compact, capacity 63, {victim:?}"),
            capped(LearnerConfig::compact(), victim),
        ));
    }
    for scale in [ErrorScale::EmptyRule, ErrorScale::MeanError] {
        let mut c = LearnerConfig::recommended();
        c.generation.trigger = trigger(scale);
        out.push((format!("error trigger, {scale:?}"), c));
        let mut c = LearnerConfig::recommended();
        c.generation.min_samples = 2;
        c.generation.parents = Parents::Closer { scale };
        out.push((format!("closer parents, {scale:?}"), c));
    }
    let mut all = capped(LearnerConfig::sample_efficient(), Victim::Crowded);
    all.target.steps = 2;
    all.generation.trigger = trigger(ErrorScale::MeanError);
    all.generation.parents = Parents::Closer {
        scale: ErrorScale::EmptyRule,
    };
    out.push(("capacity, trigger, closer, replay, 2-step".into(), all));
    out
}

/// A noisy task with a state: the reward table over the first two detectors and the action, the next situation a
/// function of the situation, the action and a draw.
struct Task {
    table: Vec<f64>,
    features: Vec<u16>,
}

impl Task {
    fn new(rng: &mut Xoshiro256PlusPlus) -> Self {
        Task {
            table: (0..4 * 3 * 3).map(|_| rng.random::<f64>()).collect(),
            features: vec![0, 0, 0, 0],
        }
    }

    /// `steps` steps of `l` from the task's current situation; the actions taken.
    fn run(&mut self, l: &mut Learner, steps: usize, rng: &mut Xoshiro256PlusPlus) -> Vec<usize> {
        let p = l.problem().clone();
        let mut actions = Vec::with_capacity(steps);
        for _ in 0..steps {
            let s = situation(&p, &self.features);
            let a = l.select(&s, rng).unwrap();
            let f = &self.features;
            let reward = self.table[(usize::from(f[0]) * 3 + usize::from(f[1])) * 3 + a]
                + (rng.random::<f64>() - 0.5) * 0.4;
            let jump = rng.random_range(0..3u16);
            self.features = vec![
                (f[0] + 1 + a as u16) % 4,
                (f[1] + jump) % 3,
                (f[2] + f[0] + jump) % 3,
                (f[3] + u16::from(reward > 0.5)) % 3,
            ];
            let next = situation(&p, &self.features);
            if rng.random::<f64>() < 0.05 {
                l.learn_terminal(&s, a, reward, rng).unwrap();
            } else {
                l.learn(&s, a, reward, &next, rng).unwrap();
            }
            actions.push(a);
        }
        actions
    }
}

/// Runs `config` for `first` steps, then `then` more, once uninterrupted and once saved and loaded in between;
/// an error describing the first difference.
fn compare(config: &LearnerConfig, seed: u64, first: usize, then: usize) -> Result<(), String> {
    let mut r = rng(seed);
    let mut task = Task::new(&mut r);
    let mut l = Learner::new(small_problem(), config.clone().check().unwrap());
    task.run(&mut l, first, &mut r);
    let saved = l.to_json().unwrap();
    let mut loaded = Learner::from_json(&saved).map_err(|e| format!("load: {e}"))?;
    if loaded.to_json().unwrap() != saved {
        return Err("save, load, save is not a fixed point".into());
    }
    let mut task2 = Task {
        table: task.table.clone(),
        features: task.features.clone(),
    };
    let mut r2 = r.clone();
    let a1 = task.run(&mut l, then, &mut r);
    let a2 = task2.run(&mut loaded, then, &mut r2);
    if let Some(k) = (0..then).find(|&k| a1[k] != a2[k]) {
        return Err(format!(
            "the loaded learner decides differently {k} steps after the save"
        ));
    }
    if l.to_json().unwrap() != loaded.to_json().unwrap() {
        return Err("the same decisions, but other rules or statistics".into());
    }
    Ok(())
}

#[test]
fn every_configuration_continues_exactly_after_save_and_load() {
    let mut failures = Vec::new();
    for (name, config) in cases() {
        for (seed, first) in [(3, 40), (1, 150), (2, 400)] {
            if let Err(e) = compare(&config, seed, first, 600) {
                failures.push(format!(
                    "{name}, seed {seed}, saved after {first} steps: {e}"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_cases_exercise_what_they_claim_and_other_files_do_not_change() {
    // The capped cases reach the capacity and evict before the save; their files keep the slot layout.
    let run = |config: LearnerConfig| {
        let mut r = rng(1);
        let mut task = Task::new(&mut r);
        let mut l = Learner::new(small_problem(), config.check().unwrap());
        task.run(&mut l, 150, &mut r);
        let text = l.to_json().unwrap();
        (l, text)
    };
    let (l, text) = run(capped(LearnerConfig::compact(), Victim::LeastSamples));
    assert!(l.counters().evictions > 0, "{:?}", l.counters());
    assert!(text.contains("\"slots\"") && text.contains("\"slot\""));
    assert!(!text.contains("\"errors\""));
    // The options that read the average error keep it.
    let mut c = LearnerConfig::recommended();
    c.generation.trigger = trigger(ErrorScale::MeanError);
    let (_, text) = run(c);
    assert!(text.contains("\"errors\"") && !text.contains("\"slots\""));
    // The named configurations without these options write neither.
    for config in [
        LearnerConfig::paper(),
        LearnerConfig::recommended(),
        LearnerConfig::sample_efficient(),
    ] {
        let (_, text) = run(config);
        assert!(!text.contains("\"slot") && !text.contains("\"errors\""));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn any_save_step_and_seed_continue_exactly(case in 0usize..15, seed in 0u64..1_000, first in 0usize..700) {
        let cases = cases();
        let (name, config) = &cases[case % cases.len()];
        if let Err(e) = compare(config, seed, first, 300) {
            prop_assert!(false, "{name}, seed {seed}, saved after {first} steps: {e}");
        }
    }
}
