//! Save, load, continue: a learner loaded from its rule file at any step makes the decisions of the uninterrupted
//! learner and ends with the same rule file, byte for byte, for every named configuration and every option that
//! keeps run-level state (a capacity with each victim, the error trigger with each scale, the parents' bias,
//! replay, n-step targets, a capacity schedule, a one-time reduction).

mod common;

use cl_core::{
    Capacity, CapacitySchedule, Consolidate, Dominated, ErrorScale, ErrorTrigger, Learner,
    LearnerConfig, Parents, PersistError, Problem, Protect, Pruning, Replay, Subsume, Victim,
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
        protect: None,
        subsume: None,
        dominated: None,
        schedule: None,
        consolidate: None,
        evict_order1: false,
        share: false,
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

/// A capacity that pruning keeps the set below, so that its layout has free slots, and the error trigger.
fn pruned_with_trigger() -> LearnerConfig {
    let mut c = capped(LearnerConfig::compact(), Victim::LeastRecent);
    c.capacity.as_mut().unwrap().max_rules = 1_000;
    c.generation.trigger = trigger(ErrorScale::MeanError);
    c.pruning = Some(Pruning {
        min_samples: 3,
        age: 16,
    });
    c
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
    // Elimination and pruning leave free slots, which the capacity's layout keeps.
    out.push((
        "paper, capacity 63, LeastRecent".into(),
        capped(LearnerConfig::paper(), Victim::LeastRecent),
    ));
    out.push((
        "capacity 1000, pruning, error trigger".into(),
        pruned_with_trigger(),
    ));
    let mut all = capped(LearnerConfig::sample_efficient(), Victim::Crowded);
    all.target.steps = 2;
    all.generation.trigger = trigger(ErrorScale::MeanError);
    all.generation.parents = Parents::Closer {
        scale: ErrorScale::EmptyRule,
    };
    out.push(("capacity, trigger, closer, replay, 2-step".into(), all));
    // The victim preferences read only each rule's statistics and last update, which the file holds.
    let mut tiers = capped(LearnerConfig::compact(), Victim::LeastSamples);
    let capacity = tiers.capacity.as_mut().unwrap();
    capacity.protect = Some(Protect { samples: 2, age: 8 });
    capacity.subsume = Some(Subsume {
        min_samples: 4,
        tolerance: 0.1,
    });
    capacity.dominated = Some(Dominated {
        gap: 0.3,
        min_samples: 2,
    });
    out.push((
        "compact, capacity 63, every victim preference".into(),
        tiers,
    ));
    // Replay after every third step: whether a step replays follows from the saved step count.
    let mut sparse = capped(LearnerConfig::compact(), Victim::LeastSamples);
    sparse.replay = Some(Replay {
        per_step: 1,
        every: 3,
        ..Replay::default()
    });
    out.push(("compact, capacity 63, replay every 3rd step".into(), sparse));
    // A capacity schedule: without `from` the file keeps the rule count the cap falls from; saves before, during
    // and after the fall.
    for (from, start, end) in [(None, 120, 420), (Some(90), 60, 300)] {
        let mut c = capped(LearnerConfig::compact(), Victim::LeastSamples);
        c.capacity.as_mut().unwrap().schedule = Some(CapacitySchedule { from, start, end });
        out.push((
            format!("compact, capacity 63 from {from:?} over steps {start}-{end}"),
            c,
        ));
    }
    // A one-time reduction: the file keeps the situations it counts decisions in until its step.
    let mut c = capped(LearnerConfig::compact(), Victim::LeastSamples);
    c.capacity.as_mut().unwrap().consolidate = Some(Consolidate {
        from: None,
        step: 500,
        situations: 200,
    });
    out.push((
        "compact, capacity 63 reduced by decisions at step 500".into(),
        c,
    ));
    // Evictable order-1 rules: a capacity below the 39 order-1 rules, so the saved set lacks some of them.
    let mut general = capped(LearnerConfig::compact(), Victim::LeastSamples);
    let capacity = general.capacity.as_mut().unwrap();
    capacity.max_rules = 30;
    capacity.evict_order1 = true;
    out.push((
        "compact, capacity 30, order-1 rules evictable".into(),
        general,
    ));
    // Shares learned from use: the decisions per combination are run-level state the file keeps.
    let mut share = capped(LearnerConfig::compact(), Victim::LeastSamples);
    share.capacity.as_mut().unwrap().share = true;
    out.push(("compact, capacity 63, shares from use".into(), share));
    let mut watkins = LearnerConfig::sample_efficient();
    watkins.target.steps = 3;
    watkins.target.watkins = true;
    out.push(("sample_efficient, 3-step Watkins targets".into(), watkins));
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
    #![proptest_config(ProptestConfig { cases: proptest_cases(48), ..ProptestConfig::default() })]

    #[test]
    fn any_save_step_and_seed_continue_exactly(case in 0usize..21, seed in 0u64..1_000, first in 0usize..700) {
        let cases = cases();
        let (name, config) = &cases[case % cases.len()];
        if let Err(e) = compare(config, seed, first, 300) {
            prop_assert!(false, "{name}, seed {seed}, saved after {first} steps: {e}");
        }
    }
}

/// A file of a learner with a capacity, pruning (so that its layout has free slots) and the error trigger.
fn layout_file() -> serde_json::Value {
    let c = pruned_with_trigger();
    let mut r = rng(4);
    let mut task = Task::new(&mut r);
    let mut l = Learner::new(small_problem(), c.check().unwrap());
    task.run(&mut l, 100, &mut r);
    // Run on to a step at which pruning has left free slots that generation has not filled again.
    for _ in 0..2_000 {
        task.run(&mut l, 1, &mut r);
        let v: serde_json::Value = serde_json::from_str(&l.to_json().unwrap()).unwrap();
        if !v["slots"]["free"].as_array().unwrap().is_empty() {
            return v;
        }
    }
    panic!("the layout never had a free slot: {:?}", l.counters());
}

#[test]
fn a_file_without_the_layout_and_the_errors_loads_into_the_canonical_layout() {
    let mut v = layout_file();
    let object = v.as_object_mut().unwrap();
    object.remove("slots");
    object.remove("errors");
    for rule in v["rules"].as_array_mut().unwrap() {
        rule.as_object_mut().unwrap().remove("slot");
    }
    let l = Learner::from_json(&recheck(v.clone())).unwrap();
    // The rules fill the first slots in canonical (file) order, the hand is at slot 0, the error track is empty.
    let again: serde_json::Value = serde_json::from_str(&l.to_json().unwrap()).unwrap();
    let rules = again["rules"].as_array().unwrap();
    for (k, rule) in rules.iter().enumerate() {
        assert_eq!(rule["slot"], k, "rule {k}");
    }
    assert_eq!(again["slots"], serde_json::json!({ "hand": 0, "free": [] }));
    assert_eq!(again["errors"]["count"], 0);
    assert_eq!(again["errors"]["empty_rule"]["n"], 0);
    assert_eq!(
        again["rules"].as_array().unwrap().len(),
        v["rules"].as_array().unwrap().len()
    );
}

#[test]
fn a_corrupt_layout_or_error_track_is_refused_naming_the_field() {
    let v = layout_file();
    let n = v["rules"].as_array().unwrap().len() + v["slots"]["free"].as_array().unwrap().len();
    let slot0 = v["rules"][0]["slot"].clone();
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "hand beyond the slots",
            Box::new(move |v| v["slots"]["hand"] = (n + 1).into()),
            "slots.hand",
        ),
        (
            "slot out of range",
            Box::new(move |v| v["rules"][0]["slot"] = n.into()),
            "rules[0].slot",
        ),
        (
            "duplicate slot",
            Box::new(move |v| v["rules"][1]["slot"] = slot0.clone()),
            "slot already taken by rules[0]",
        ),
        (
            "a free slot holding a rule",
            {
                let slot0 = v["rules"][0]["slot"].clone();
                Box::new(move |v| v["slots"]["free"][0] = slot0.clone())
            },
            "slots.free[0]",
        ),
        (
            "free slot out of range",
            Box::new(move |v| v["slots"]["free"][0] = (n + 5).into()),
            "slots.free[0]",
        ),
        (
            "a rule without its slot",
            Box::new(|v| drop(v["rules"][2].as_object_mut().unwrap().remove("slot"))),
            "rules[2].slot is missing",
        ),
        (
            "slots without the slots field",
            Box::new(|v| drop(v.as_object_mut().unwrap().remove("slots"))),
            "rules[0].slot",
        ),
        (
            "NaN mean error",
            Box::new(|v| v["errors"]["mean_error"] = serde_json::Value::Null),
            "errors.mean_error",
        ),
        (
            "negative mean error",
            Box::new(|v| v["errors"]["mean_error"] = (-0.5).into()),
            "errors.mean_error",
        ),
        (
            "a mean of no error",
            Box::new(|v| v["errors"]["count"] = 0.into()),
            "errors.count = 0",
        ),
        (
            "NaN in the empty rule",
            Box::new(|v| v["errors"]["empty_rule"]["q"] = serde_json::Value::Null),
            "errors.empty_rule",
        ),
        (
            "negative e2 of the empty rule",
            Box::new(|v| v["errors"]["empty_rule"]["e2"] = (-1.0).into()),
            "errors.empty_rule",
        ),
    ];
    for (what, edit, needle) in &cases {
        let mut bad = v.clone();
        edit(&mut bad);
        match Learner::from_json(&recheck(bad)) {
            Err(PersistError::Inconsistent(msg)) => {
                assert!(
                    msg.contains(needle),
                    "{what}: {msg:?} does not name {needle:?}"
                )
            }
            other => panic!("{what}: {other:?}"),
        }
    }
    // An unknown field in the new objects is refused by the parser.
    let mut bad = v.clone();
    bad["slots"]["extra"] = 1.into();
    bad["checksum"] = "fnv1a64:0000000000000000".into();
    match Learner::from_json(&bad.to_string()) {
        Err(PersistError::Json(e)) => assert!(e.to_string().contains("unknown field"), "{e}"),
        other => panic!("{other:?}"),
    }
}

thread_local! {
    static LAYOUT: serde_json::Value = layout_file();
}

proptest! {
    #![proptest_config(ProptestConfig { cases: proptest_cases(64), ..ProptestConfig::default() })]

    /// Slots, free entries and the hand set to arbitrary numbers (checksum recomputed): a typed error or a learner
    /// that saves, loads and steps again; never a panic.
    #[test]
    fn arbitrary_slot_numbers_never_panic(edits in proptest::collection::vec((0u8..3, any::<prop::sample::Index>(), 0u64..200), 1..4)) {
        let mut v = LAYOUT.with(|v| v.clone());
        for (what, at, value) in edits {
            let rules = v["rules"].as_array().unwrap().len();
            let free = v["slots"]["free"].as_array().unwrap().len();
            match what {
                0 => v["rules"][at.index(rules)]["slot"] = value.into(),
                1 => v["slots"]["free"][at.index(free)] = value.into(),
                _ => v["slots"]["hand"] = value.into(),
            }
        }
        match Learner::from_json(&recheck(v)) {
            Err(e) => prop_assert!(matches!(e, PersistError::Inconsistent(_)), "{e}"),
            Ok(mut l) => {
                let again = Learner::from_json(&l.to_json().unwrap()).unwrap();
                prop_assert_eq!(again.to_json().unwrap(), l.to_json().unwrap());
                let mut r = rng(1);
                let mut task = Task::new(&mut r);
                task.run(&mut l, 200, &mut r);
            }
        }
    }
}
