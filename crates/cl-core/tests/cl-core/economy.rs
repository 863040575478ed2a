//! The rule-economy options: the capacity (eviction while generation goes on), error-triggered generation and the
//! checks of their fields.

mod common;

use cl_core::{
    Capacity, ConfigError, Dominated, ErrorScale, ErrorTrigger, Learner, LearnerConfig, Need,
    Parents, Protect, Subsume, Victim,
};
use common::*;

const VICTIMS: [Victim; 4] = [
    Victim::LeastSamples,
    Victim::LeastRecent,
    Victim::Redundant,
    Victim::Crowded,
];

fn capped(victim: Victim, max_rules: usize) -> LearnerConfig {
    let mut c = LearnerConfig::recommended();
    c.generation.min_samples = 2;
    c.capacity = Some(Capacity {
        max_rules,
        victim,
        candidates: 8,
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

/// Trains on a noisy reward table over the first two detectors, checking after every step that the cap holds.
fn train_checked(l: &mut Learner, steps: usize, seed: u64, cap: usize) {
    train_on_table(l, steps, seed, |l| {
        assert!(
            l.rules_total() <= cap,
            "{} rules above the cap {cap}",
            l.rules_total()
        );
    });
}

#[test]
fn the_capacity_is_never_exceeded_and_generation_goes_on() {
    let p = problem(&[4, 4, 3], 3, &[]);
    for victim in VICTIMS {
        let order1 = Learner::new(p.clone(), LearnerConfig::recommended().check().unwrap())
            .census()
            .by_order[&1];
        let cap = order1 + 40;
        let mut l = Learner::new(p.clone(), capped(victim, cap).check().unwrap());
        train_checked(&mut l, 3000, 7, cap);
        let c = l.counters();
        assert_eq!(
            l.rules_total(),
            cap,
            "{victim:?}: the set fills up to the cap"
        );
        assert!(c.evictions > 0, "{victim:?}: {c:?}");
        assert_eq!(
            c.rules_generated + c.rules_materialized,
            (cap - order1) as u64 + c.evictions,
            "{victim:?}: generation went on at the cap, every new rule replacing an evicted one"
        );
        // Order-1 rules are never evicted.
        assert_eq!(l.census().by_order[&1], order1, "{victim:?}");
    }
}

#[test]
fn the_stopping_cap_stops_where_the_capacity_evicts() {
    let p = problem(&[4, 4, 3], 3, &[]);
    let order1 = 11 * 3;
    let mut stop = LearnerConfig::recommended();
    stop.generation.min_samples = 2;
    stop.generation.max_rules = Some(order1 + 40);
    let mut l = Learner::new(p.clone(), stop.check().unwrap());
    train_checked(&mut l, 3000, 7, order1 + 40);
    assert_eq!(l.counters().evictions, 0);
    assert!(l.counters().generation_capped > 0);
    assert_eq!(
        l.counters().rules_generated + l.counters().rules_materialized,
        40
    );
}

#[test]
fn a_capacity_below_the_order_one_rules_refuses_every_new_rule() {
    let p = problem(&[3, 3], 2, &[]);
    let mut l = Learner::new(p.clone(), capped(Victim::LeastRecent, 5).check().unwrap());
    let order1 = l.rules_total();
    train_checked(&mut l, 500, 3, order1);
    assert_eq!(l.rules_total(), order1);
    assert_eq!(l.counters().evictions, 0);
    assert!(l.counters().generation_capped > 0);
}

/// The deterministic bandit: the reward is a function of the first detector's feature and the action only.
fn deterministic_events(trigger: Option<ErrorTrigger>, parents: Parents) -> (u64, usize) {
    let p = problem(&[4, 4, 4], 2, &[]);
    let mut c = LearnerConfig::recommended();
    c.target.gamma = 0.0;
    c.generation.trigger = trigger;
    c.generation.parents = parents;
    let mut l = Learner::new(p.clone(), c.check().unwrap());
    let mut r = rng(11);
    for _ in 0..4000 {
        let s = random_situation(&p, &mut r);
        let a = l.select(&s, &mut r).unwrap();
        let reward = f64::from(s.features()[0]) * 0.25 + a as f64;
        l.learn_terminal(&s, a, reward, &mut r).unwrap();
    }
    (l.counters().generation_events, l.rules_total())
}

#[test]
fn the_error_trigger_generates_only_where_predictions_are_wrong() {
    let (always, rules_always) = deterministic_events(None, Parents::Uniform);
    for scale in [ErrorScale::EmptyRule, ErrorScale::MeanError] {
        let trigger = |factor| {
            Some(ErrorTrigger {
                factor,
                views: 1,
                scale,
            })
        };
        // The order-1 rules of the first detector predict every reward exactly: once they compete, no error is
        // above any multiple of the average error, so generation stops early.
        let (triggered, rules) = deterministic_events(trigger(1.0), Parents::Uniform);
        assert!(
            triggered * 3 < always,
            "{scale:?}: {triggered} against {always}"
        );
        assert!(rules < rules_always, "{scale:?}");
        let (biased, _) = deterministic_events(trigger(1.0), Parents::Closer { scale });
        assert!(biased * 3 < always, "{scale:?}: {biased} against {always}");
    }
}

#[test]
fn the_trigger_makes_up_to_tau_views_per_error() {
    let p = problem(&[3, 3, 3, 3], 1, &[]);
    let events = |views| {
        let mut c = LearnerConfig::recommended();
        c.generation.min_samples = 1;
        c.generation.trigger = Some(ErrorTrigger {
            factor: 1e-9,
            views,
            scale: ErrorScale::MeanError,
        });
        let mut l = Learner::new(p.clone(), c.check().unwrap());
        let mut r = rng(5);
        let s = random_situation(&p, &mut r);
        // One step in a fresh situation: four used order-1 rules, six new pairs.
        l.learn_terminal(&s, 0, 1.0, &mut r).unwrap();
        l.counters().generation_events
    };
    assert_eq!(events(1), 1);
    assert_eq!(events(3), 3);
    assert_eq!(events(10), 6);
}

#[test]
fn economy_fields_are_checked_and_named() {
    let field = |c: LearnerConfig| match c.check() {
        Err(ConfigError::Field { field, .. }) => field,
        other => panic!("{other:?}"),
    };
    let mut c = capped(Victim::LeastRecent, 0);
    assert_eq!(field(c.clone()), "capacity.max_rules");
    c.capacity.as_mut().unwrap().max_rules = 10;
    c.capacity.as_mut().unwrap().candidates = 0;
    assert_eq!(field(c.clone()), "capacity.candidates");
    c.capacity.as_mut().unwrap().candidates = 8;
    c.generation.max_rules = Some(10);
    assert_eq!(field(c.clone()), "generation.max_rules");
    let trigger = |factor, views| {
        let mut c = LearnerConfig::recommended();
        c.generation.trigger = Some(ErrorTrigger {
            factor,
            views,
            scale: ErrorScale::EmptyRule,
        });
        c
    };
    assert_eq!(field(trigger(0.0, 1)), "generation.trigger.factor");
    assert_eq!(field(trigger(f64::NAN, 1)), "generation.trigger.factor");
    assert_eq!(field(trigger(1.0, 0)), "generation.trigger.views");
    let mut both = trigger(1.0, 1);
    both.generation.need = Some(Need {
        factor: 1.0,
        floor: 0.0,
    });
    assert_eq!(field(both), "generation.need.factor");
}

/// `capped(victim, max_rules)` with the given victim preferences.
fn preferring(
    victim: Victim,
    max_rules: usize,
    protect: Option<Protect>,
    subsume: Option<Subsume>,
    dominated: Option<Dominated>,
) -> LearnerConfig {
    let mut c = capped(victim, max_rules);
    let cap = c.capacity.as_mut().unwrap();
    (cap.protect, cap.subsume, cap.dominated) = (protect, subsume, dominated);
    c
}

#[test]
fn victim_preference_fields_are_checked_and_named() {
    let field = |c: LearnerConfig| match c.check() {
        Err(ConfigError::Field { field, .. }) => field,
        other => panic!("{other:?}"),
    };
    let v = Victim::LeastSamples;
    let protect = |samples, age| preferring(v, 99, Some(Protect { samples, age }), None, None);
    assert_eq!(field(protect(0, 10)), "capacity.protect.samples");
    assert_eq!(field(protect(3, 0)), "capacity.protect.age");
    let subsume = |min_samples, tolerance| {
        let s = Subsume {
            min_samples,
            tolerance,
        };
        preferring(v, 99, None, Some(s), None)
    };
    assert_eq!(field(subsume(0, 0.1)), "capacity.subsume.min_samples");
    assert_eq!(field(subsume(5, 0.0)), "capacity.subsume.tolerance");
    assert_eq!(
        field(subsume(5, f64::INFINITY)),
        "capacity.subsume.tolerance"
    );
    let dominated = |gap, min_samples| {
        let d = Dominated { gap, min_samples };
        preferring(v, 99, None, None, Some(d))
    };
    assert_eq!(field(dominated(-0.1, 2)), "capacity.dominated.gap");
    assert_eq!(field(dominated(f64::NAN, 2)), "capacity.dominated.gap");
    assert_eq!(field(dominated(0.5, 0)), "capacity.dominated.min_samples");
    assert!(
        preferring(
            v,
            99,
            Some(Protect::default()),
            Some(Subsume::default()),
            Some(Dominated::default())
        )
        .check()
        .is_ok()
    );
}

#[test]
fn victim_preferences_hold_the_capacity_and_the_order_one_rules() {
    let p = problem(&[4, 4, 3], 3, &[]);
    let order1 = Learner::new(p.clone(), LearnerConfig::recommended().check().unwrap())
        .census()
        .by_order[&1];
    let cap = order1 + 40;
    let protect = Some(Protect {
        samples: 3,
        age: 500,
    });
    let subsume = Some(Subsume {
        min_samples: 10,
        tolerance: 0.1,
    });
    let dominated = Some(Dominated {
        gap: 0.2,
        min_samples: 2,
    });
    for victim in VICTIMS {
        for (pr, su, dom) in [
            (protect, None, None),
            (None, subsume, None),
            (None, None, dominated),
            (protect, subsume, dominated),
        ] {
            let c = preferring(victim, cap, pr, su, dom);
            let mut l = Learner::new(p.clone(), c.check().unwrap());
            train_checked(&mut l, 3000, 7, cap);
            let n = l.counters();
            assert_eq!(
                l.rules_total(),
                cap,
                "{victim:?}: the set fills up to the cap"
            );
            assert!(n.evictions > 0, "{victim:?}: {n:?}");
            assert_eq!(
                l.census().by_order[&1],
                order1,
                "{victim:?}: no order-1 rule evicted"
            );
        }
    }
}

#[test]
fn victim_preferences_change_the_victims_and_stay_out_of_the_named_configurations() {
    for c in [
        LearnerConfig::recommended(),
        LearnerConfig::paper(),
        LearnerConfig::compact(),
    ] {
        let text = serde_json::to_string(&c).unwrap();
        assert!(
            !text.contains("protect") && !text.contains("subsume") && !text.contains("dominated"),
            "{text}"
        );
    }
    let text = r#"{"capacity": {"max_rules": 73, "victim": "least_samples", "protect": {"samples": 3},
        "subsume": {"tolerance": 0.1}, "dominated": {"gap": 0.25}}}"#;
    let c: LearnerConfig = serde_json::from_str(text).unwrap();
    let cap = c.capacity.as_ref().unwrap();
    assert_eq!(cap.protect.unwrap().age, u32::MAX);
    assert_eq!(cap.subsume.unwrap().min_samples, 20);
    assert_eq!(cap.dominated.unwrap().min_samples, 2);
    let back: LearnerConfig = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
    assert_eq!(back, c);
    // Protection keeps more young rules than the plain least-sampled victim does.
    let p = problem(&[4, 4, 3], 3, &[]);
    let young = |protect| {
        let c = preferring(Victim::LeastSamples, 73, protect, None, None);
        let mut l = Learner::new(p.clone(), c.check().unwrap());
        train_checked(&mut l, 3000, 7, 73);
        l.rules()
            .filter(|r| r.conditions.len() >= 2 && r.estimate.n() < 3)
            .count()
    };
    let protect = Protect {
        samples: 3,
        age: u32::MAX,
    };
    assert!(
        young(Some(protect)) > young(None),
        "{} against {}",
        young(Some(protect)),
        young(None)
    );
}

#[test]
fn economy_sections_round_trip_and_stay_out_of_the_named_configurations() {
    for c in [
        LearnerConfig::recommended(),
        LearnerConfig::paper(),
        LearnerConfig::compact(),
    ] {
        let text = serde_json::to_string(&c).unwrap();
        assert!(
            !text.contains("trigger") && !text.contains("parents"),
            "{text}"
        );
    }
    let text = r#"{"capacity": {"max_rules": 7457, "victim": "least_recent"},
        "generation": {"trigger": {"factor": 1.5, "views": 2, "scale": "mean_error"},
                       "parents": {"closer": {"scale": "empty_rule"}}}}"#;
    let c: LearnerConfig = serde_json::from_str(text).unwrap();
    assert_eq!(c.capacity.as_ref().unwrap().candidates, 16);
    assert_eq!(c.generation.trigger.as_ref().unwrap().views, 2);
    let back: LearnerConfig = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
    assert_eq!(back, c);
    let bad = serde_json::from_str::<LearnerConfig>(
        r#"{"capacity": {"max_rules": 9, "victim": "oldest"}}"#,
    )
    .unwrap_err()
    .to_string();
    assert!(bad.contains("oldest"), "{bad}");
}

#[test]
fn eviction_is_deterministic_for_a_seed() {
    let p = problem(&[4, 4, 3], 3, &[]);
    let listing = |victim| {
        let mut l = Learner::new(p.clone(), capped(victim, 33 + 40).check().unwrap());
        train_checked(&mut l, 2000, 9, 33 + 40);
        assert!(l.counters().evictions > 0);
        l.rules()
            .map(|r| (r.to_string(), r.estimate.n(), r.estimate.q().to_bits()))
            .collect::<Vec<_>>()
    };
    for victim in VICTIMS {
        assert_eq!(listing(victim), listing(victim), "{victim:?}");
    }
}

#[test]
fn evictable_order_one_rules_make_room_below_their_number_and_come_back_at_their_use() {
    // 3 + 3 features × 2 actions: 12 order-1 rules, a capacity of 10.
    let p = problem(&[3, 3], 2, &[]);
    let cap = 10;
    let run = |evictable: bool| {
        let mut c = capped(Victim::LeastSamples, cap);
        c.capacity.as_mut().unwrap().evict_order1 = evictable;
        let mut l = Learner::new(p.clone(), c.check().unwrap());
        let mut r = rng(5);
        let mut s = random_situation(&p, &mut r);
        for _ in 0..2000 {
            let a = l.select(&s, &mut r).unwrap();
            let f = s.features();
            let reward = f64::from(f[0]) - f64::from(f[1]) * f64::from(a as u16);
            let next = random_situation(&p, &mut r);
            l.learn(&s, a, reward, &next, &mut r).unwrap();
            s = next;
        }
        l
    };
    // Without the option the order-1 rules fill more than the capacity: no specific rule is ever stored.
    let fixed = run(false);
    assert_eq!(fixed.rules_total(), 12);
    assert_eq!(fixed.counters().rules_generated, 0);
    assert!(fixed.counters().generation_capped > 0);
    // With it new rules take order-1 rules' places, and the set stays within the capacity.
    let mut l = run(true);
    assert!(l.rules_total() <= cap, "{} rules", l.rules_total());
    assert!(l.census().by_order[&1] < 12, "{:?}", l.census());
    assert!(l.counters().rules_generated > 0);
    assert!(l.counters().evictions > 0);
    // An order-1 rule missing now is stored again at its action's next use there, with that step's target.
    let present = |l: &Learner, d: usize, f: u16, a: usize| {
        l.rules()
            .find(|r| {
                r.order == 1
                    && r.action == a
                    && r.conditions[0].detector == d
                    && r.conditions[0].feature == f
            })
            .map(|r| r.estimate)
    };
    let (d, f, a) = (0..2)
        .flat_map(|d| (0..3u16).flat_map(move |f| (0..2).map(move |a| (d, f, a))))
        .find(|&(d, f, a)| present(&l, d, f, a).is_none())
        .expect("some order-1 rule is evicted");
    let mut features = [0u16, 0];
    features[d] = f;
    let s = situation(&p, &features);
    let mut r = rng(6);
    l.learn_terminal(&s, a, -0.25, &mut r).unwrap();
    let est = present(&l, d, f, a).expect("stored again at its use");
    assert_eq!((est.n(), est.q()), (1, -0.25));
    assert!(l.rules_total() <= cap);
}

#[test]
fn the_budget_options_stay_out_of_the_named_configurations_and_round_trip() {
    for c in [
        LearnerConfig::recommended(),
        LearnerConfig::paper(),
        LearnerConfig::compact(),
    ] {
        let text = serde_json::to_string(&c).unwrap();
        assert!(
            !text.contains("evict_order1") && !text.contains("share"),
            "{text}"
        );
        // Only `compact()` compares the greedy actions at the highest order.
        assert_eq!(
            text.contains("same_order"),
            c == LearnerConfig::compact(),
            "{text}"
        );
    }
    let text = r#"{"capacity": {"max_rules": 73, "victim": "least_samples", "evict_order1": true, "share": true}}"#;
    let c: LearnerConfig = serde_json::from_str(text).unwrap();
    let cap = c.capacity.as_ref().unwrap();
    assert!(cap.evict_order1 && cap.share);
    let back: LearnerConfig = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
    assert_eq!(back, c);
    assert!(c.check().is_ok());
    let bad = r#"{"capacity": {"max_rules": 73, "victim": "least_samples", "share": 1}}"#;
    assert!(serde_json::from_str::<LearnerConfig>(bad).is_err());
    // The evaluation's comparison at the highest order: default off, round-trips.
    let c: LearnerConfig = serde_json::from_str(r#"{"evaluation": {"same_order": true}}"#).unwrap();
    assert!(c.evaluation.same_order && c.evaluation.lower_bound == 1.0);
    let back: LearnerConfig = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
    assert_eq!(back, c);
    assert!(!LearnerConfig::default().evaluation.same_order);
}
