//! The capacity schedule (`capacity.schedule`), a cap that falls linearly to `capacity.max_rules` during training,
//! and the one-time reduction by decisions (`capacity.consolidate`, `Learner::consolidate`).

mod common;

use cl_core::{
    Capacity, CapacitySchedule, ConfigError, Consolidate, Learner, LearnerConfig, Situation, Victim,
};
use common::*;

/// The problem of every case: 3 detectors (4, 4 and 3 features), 3 actions: 33 order-1 rules.
const ORDER1: usize = 33;

fn scheduled(max_rules: usize, schedule: Option<CapacitySchedule>) -> LearnerConfig {
    let mut c = LearnerConfig::recommended();
    c.generation.min_samples = 2;
    c.capacity = Some(Capacity {
        max_rules,
        victim: Victim::LeastSamples,
        candidates: 8,
        protect: None,
        subsume: None,
        dominated: None,
        schedule,
        consolidate: None,
        evict_order1: false,
        share: false,
    });
    c
}

/// Trains on a noisy reward table over the first two detectors; after every step checks that the set fits the
/// current cap and calls `at(step, rules, cap now)`.
fn train(l: &mut Learner, steps: usize, seed: u64, mut at: impl FnMut(u32, usize, Option<usize>)) {
    train_on_table(l, steps, seed, |l| {
        let now = l.capacity_now();
        assert!(
            l.rules_total() <= now.unwrap_or(usize::MAX),
            "step {}: {} rules above the cap {now:?}",
            l.steps(),
            l.rules_total()
        );
        at(l.steps(), l.rules_total(), now);
    });
}

fn new_learner(c: LearnerConfig) -> Learner {
    Learner::new(problem(&[4, 4, 3], 3, &[]), c.check().unwrap())
}

#[test]
fn the_cap_is_from_then_falls_linearly_to_max_rules_and_the_set_follows_it() {
    let max = ORDER1 + 40;
    let from = ORDER1 + 100;
    let schedule = CapacitySchedule {
        from: Some(from),
        start: 1000,
        end: 2000,
    };
    let mut l = new_learner(scheduled(max, Some(schedule)));
    let mut seen = Vec::new();
    train(&mut l, 3000, 7, |step, rules, now| {
        if [999, 1000, 1250, 1500, 1999, 2000, 3000].contains(&step) {
            seen.push((step, rules, now.unwrap()));
        }
    });
    // The known caps: from until start, then max + (from − max) · (end − t) / (end − start) rounded up.
    let caps: Vec<usize> = seen.iter().map(|s| s.2).collect();
    assert_eq!(
        caps,
        [from, from, max + 45, max + 30, max + 1, max, max],
        "{seen:?}"
    );
    // The set fills the larger cap before the fall, then follows the cap down: it holds exactly the cap.
    for &(step, rules, cap) in &seen {
        assert_eq!(rules, cap, "step {step}: {seen:?}");
    }
    assert_eq!(
        l.census().by_order[&1],
        ORDER1,
        "order-1 rules are never evicted"
    );
    assert!(l.counters().evictions > 0);
}

#[test]
fn without_from_the_set_grows_freely_then_falls_from_its_size_at_start() {
    let max = ORDER1 + 30;
    let schedule = CapacitySchedule {
        from: None,
        start: 1500,
        end: 2500,
    };
    let mut l = new_learner(scheduled(max, Some(schedule)));
    assert_eq!(l.capacity_now(), None);
    let mut at_start = 0;
    let mut before = Vec::new();
    let mut during = Vec::new();
    train(&mut l, 3000, 9, |step, rules, now| {
        if step < 1500 {
            assert_eq!(now, None, "no cap before start");
            before.push(rules);
        } else if step == 1500 {
            at_start = rules;
            assert_eq!(now, Some(rules), "the fall starts from the set's size");
        } else if step < 2500 {
            during.push((rules, now.unwrap()));
        } else {
            assert_eq!(now, Some(max));
            assert!(rules <= max);
        }
    });
    assert!(
        *before.last().unwrap() > max + 20,
        "the uncapped set grows beyond max_rules: {}",
        before.last().unwrap()
    );
    assert!(l.counters().evictions as usize >= at_start - max);
    // Halfway through the fall the cap is halfway between the size at start and max_rules.
    let half = during[499];
    assert_eq!(half.1, max + (at_start - max).div_ceil(2), "{half:?}");
    assert_eq!(l.rules_total(), max);
    assert_eq!(l.census().by_order[&1], ORDER1);
}

#[test]
fn a_fixed_capacity_is_the_schedule_after_its_end() {
    // A schedule that ended before the first step is the fixed capacity, rule for rule.
    let max = ORDER1 + 40;
    let ended = CapacitySchedule {
        from: Some(max + 50),
        start: 0,
        end: 1,
    };
    let mut a = new_learner(scheduled(max, None));
    let mut b = new_learner(scheduled(max, Some(ended)));
    train(&mut a, 1500, 3, |_, _, _| {});
    train(&mut b, 1500, 3, |_, _, _| {});
    let rules = |l: &Learner| l.rules().map(|r| format!("{r:?}")).collect::<Vec<_>>();
    assert_eq!(rules(&a), rules(&b));
}

#[test]
fn the_file_keeps_the_size_the_cap_falls_from_once_it_falls() {
    let schedule = CapacitySchedule {
        from: None,
        start: 300,
        end: 900,
    };
    let mut l = new_learner(scheduled(ORDER1 + 20, Some(schedule)));
    train(&mut l, 299, 5, |_, _, _| {});
    assert!(!l.to_json().unwrap().contains("fall_from"));
    let mut size = 0;
    train(&mut l, 1, 5, |_, rules, _| size = rules);
    let v: serde_json::Value = serde_json::from_str(&l.to_json().unwrap()).unwrap();
    assert_eq!(v["slots"]["fall_from"], size);
    let loaded = Learner::from_json(&l.to_json().unwrap()).unwrap();
    assert_eq!(loaded.capacity_now(), l.capacity_now());
}

fn field(c: LearnerConfig) -> &'static str {
    match c.check() {
        Err(ConfigError::Field { field, .. }) => field,
        other => panic!("expected a field error, got {other:?}"),
    }
}

#[test]
fn schedule_fields_are_checked_and_named() {
    let with = |from, start, end| scheduled(100, Some(CapacitySchedule { from, start, end }));
    assert_eq!(field(with(Some(99), 0, 10)), "capacity.schedule.from");
    assert_eq!(field(with(None, 10, 10)), "capacity.schedule.end");
    assert_eq!(field(with(Some(200), 11, 10)), "capacity.schedule.end");
    assert!(with(Some(100), 0, 1).check().is_ok());
    assert!(with(None, 0, u32::MAX).check().is_ok());
}

#[test]
fn the_schedule_round_trips_and_stays_out_of_the_named_configurations() {
    for c in [
        LearnerConfig::paper(),
        LearnerConfig::recommended(),
        LearnerConfig::compact(),
        LearnerConfig::sample_efficient(),
    ] {
        assert!(c.capacity.as_ref().is_none_or(|c| c.schedule.is_none()));
        assert!(
            !serde_json::to_string(&c.capacity)
                .unwrap()
                .contains("schedule")
        );
    }
    let c = scheduled(
        7457,
        Some(CapacitySchedule {
            from: Some(15_000),
            start: 25_000,
            end: 45_000,
        }),
    );
    let back: LearnerConfig = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
    assert_eq!(back, c);
    // `from` may be left out (no cap before start); unknown fields are refused.
    let text = r#"{"capacity": {"max_rules": 7457, "victim": "least_samples", "schedule": {"start": 5, "end": 9}}}"#;
    let c: LearnerConfig = serde_json::from_str(text).unwrap();
    let s = c.capacity.unwrap().schedule.unwrap();
    assert_eq!((s.from, s.start, s.end), (None, 5, 9));
    let bad = r#"{"capacity": {"max_rules": 7, "victim": "least_samples", "schedule": {"start": 5, "end": 9, "to": 3}}}"#;
    assert!(serde_json::from_str::<LearnerConfig>(bad).is_err());
}

/// `n` situations of the problem drawn with `seed`.
fn situations(l: &Learner, n: usize, seed: u64) -> Vec<Situation> {
    let mut r = rng(seed);
    (0..n)
        .map(|_| random_situation(l.problem(), &mut r))
        .collect()
}

#[test]
fn consolidation_keeps_every_greedy_choice_in_its_situations_where_the_victim_does_not() {
    // Uncapped until step 2 999, then reduced to max at step 3 000: by decisions, or by the victim in one step.
    let kept = situations(&new_learner(LearnerConfig::recommended()), 20, 1);
    let mut big = LearnerConfig::recommended();
    big.generation.min_samples = 2;
    let mut l = new_learner(big);
    train(&mut l, 3000, 4, |_, _, _| {});
    let before: Vec<usize> = kept.iter().map(|s| l.greedy(s).unwrap()).collect();
    // 20 situations × 3 actions: at most 60 winners of order ≥ 2 decide the greedy choices in them.
    let max = ORDER1 + 60;
    let total = l.rules_total();
    assert!(total > max + 100, "{total} rules");
    let mut by_decisions = l.clone();
    assert_eq!(by_decisions.consolidate(max, &kept).unwrap(), total - max);
    assert_eq!(by_decisions.rules_total(), max);
    assert_eq!(by_decisions.census().by_order[&1], ORDER1);
    let after: Vec<usize> = kept
        .iter()
        .map(|s| by_decisions.greedy(s).unwrap())
        .collect();
    assert_eq!(
        after, before,
        "only rules that decide nothing in the kept situations go"
    );
    // The least-sampled victim, reducing the same set to the same size, changes some of those choices.
    let mut by_victim = l.clone();
    by_victim.consolidate(max, &[]).unwrap();
    assert_eq!(by_victim.rules_total(), max);
    let victim: Vec<usize> = kept.iter().map(|s| by_victim.greedy(s).unwrap()).collect();
    assert_ne!(
        victim, before,
        "without decisions, the reduction changes greedy choices"
    );
}

#[test]
fn the_configured_reduction_happens_once_at_its_step() {
    let max = ORDER1 + 30;
    let mut c = scheduled(max, None);
    c.capacity.as_mut().unwrap().consolidate = Some(Consolidate {
        from: None,
        step: 1500,
        situations: 400,
    });
    let mut l = new_learner(c);
    let mut at_step = 0;
    let mut peak = 0;
    train(&mut l, 2500, 6, |step, rules, now| {
        if step < 1500 {
            assert_eq!(now, None);
            peak = peak.max(rules);
        } else {
            assert_eq!(now, Some(max));
            if step == 1500 {
                at_step = rules;
            }
        }
    });
    assert!(
        peak > max + 50,
        "the set grows freely before the step: {peak}"
    );
    assert_eq!(at_step, max, "reduced to max_rules at the step");
    assert_eq!(l.rules_total(), max);
    assert!(
        !l.to_json().unwrap().contains("\"recent\""),
        "nothing kept after the step"
    );
}

#[test]
fn consolidation_fields_are_checked_and_named() {
    let with = |from, step, situations| {
        let mut c = scheduled(100, None);
        c.capacity.as_mut().unwrap().consolidate = Some(Consolidate {
            from,
            step,
            situations,
        });
        c
    };
    assert_eq!(field(with(Some(99), 10, 5)), "capacity.consolidate.from");
    assert_eq!(field(with(None, 0, 5)), "capacity.consolidate.step");
    assert_eq!(field(with(None, 10, 0)), "capacity.consolidate.situations");
    assert_eq!(
        field(with(None, 10, 1_000_001)),
        "capacity.consolidate.situations"
    );
    let mut both = with(None, 10, 5);
    both.capacity.as_mut().unwrap().schedule = Some(CapacitySchedule {
        from: None,
        start: 1,
        end: 2,
    });
    assert_eq!(field(both), "capacity.consolidate.step");
    assert!(with(Some(100), 1, 1).check().is_ok());
    let text = r#"{"capacity": {"max_rules": 7457, "victim": "least_samples", "consolidate": {"step": 50000}}}"#;
    let c: LearnerConfig = serde_json::from_str(text).unwrap();
    let k = c.capacity.as_ref().unwrap().consolidate.unwrap();
    assert_eq!((k.from, k.step, k.situations), (None, 50_000, 5_000));
    let back: LearnerConfig = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
    assert_eq!(back, c);
}
