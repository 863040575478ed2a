//! Same seed, same decisions and the same rule set; save then load gives a learner that continues identically.

mod common;

use cl_core::{Habituation, Learner, LearnerConfig};
use common::*;

fn configs() -> Vec<LearnerConfig> {
    let mut habituated = LearnerConfig::recommended();
    habituated.learning_rate.habituation = Some(Habituation { time: 20.0 });
    habituated.generation.max_rules = Some(3000);
    vec![
        LearnerConfig::paper(),
        LearnerConfig::recommended(),
        LearnerConfig::compact(),
        habituated,
    ]
}

#[test]
fn same_seed_same_decisions_and_rules() {
    for cfg in configs() {
        let run = |seed: u64| {
            let mut walk = Walk::new();
            let mut l = Learner::new(walk.problem.clone(), cfg.clone().check().unwrap());
            let mut r = rng(seed);
            let actions = train_walk(&mut l, &mut walk, 5_000, &mut r);
            (actions, l.to_json().unwrap(), l.rules_total())
        };
        let (a1, j1, n1) = run(11);
        let (a2, j2, n2) = run(11);
        assert_eq!(a1, a2);
        assert_eq!(j1, j2);
        assert!(n1 > 4 * 22 * 17, "no rule was generated: {n1}");
        let (a3, _, _) = run(12);
        assert_ne!(a1, a3, "another seed should give other decisions");
        assert_eq!(n1, n2);
    }
}

#[test]
fn save_load_continues_exactly() {
    for cfg in configs() {
        let mut walk = Walk::new();
        let mut l = Learner::new(walk.problem.clone(), cfg.clone().check().unwrap());
        let mut r = rng(5);
        train_walk(&mut l, &mut walk, 3_000, &mut r);
        let text = l.to_json().unwrap();
        let mut loaded = Learner::from_json(&text).unwrap();
        assert_eq!(
            loaded.to_json().unwrap(),
            text,
            "save, load, save is not a fixed point"
        );
        assert_eq!(loaded.census(), l.census());
        assert_eq!(loaded.counters(), l.counters());
        assert_eq!(loaded.config(), l.config());
        assert_eq!(loaded.problem(), l.problem());
        // Continue both with the same generator state and the same task state.
        let (mut r1, mut r2) = (r.clone(), r);
        let mut walk2 = Walk::new();
        walk2.clone_state(&walk);
        let a1 = train_walk(&mut l, &mut walk, 3_000, &mut r1);
        let a2 = train_walk(&mut loaded, &mut walk2, 3_000, &mut r2);
        assert_eq!(a1, a2, "a loaded learner decides differently");
        assert_eq!(l.to_json().unwrap(), loaded.to_json().unwrap());
        let s = walk.situation();
        assert_eq!(l.greedy(&s).unwrap(), loaded.greedy(&s).unwrap());
    }
}

/// `learn` for a situation other than the last selected one is correct: the cached active rules are not reused.
#[test]
fn learn_on_another_situation_than_the_selected_one() {
    for cfg in configs() {
        let mut walk = Walk::new();
        let mut l = Learner::new(walk.problem.clone(), cfg.clone().check().unwrap());
        let mut r = rng(9);
        train_walk(&mut l, &mut walk, 2_000, &mut r);
        let p = l.problem().clone();
        let s1 = p.situation_from_features(&[3, 4, 5, 6]).unwrap();
        let s2 = p.situation_from_features(&[10, 11, 12, 13]).unwrap();
        for _ in 0..10 {
            // `warm` selected in s1 (its cache holds s1's rules); `cold` has an empty cache (freshly loaded).
            let mut warm = l.clone();
            let mut cold = Learner::from_json(&l.to_json().unwrap()).unwrap();
            let (mut r1, mut r2) = (r.clone(), r.clone());
            let a = warm.select(&s1, &mut r1).unwrap();
            let b = cold.select(&s1, &mut r2).unwrap();
            assert_eq!(a, b);
            let cold = {
                let mut c = Learner::from_json(&cold.to_json().unwrap()).unwrap();
                c.learn(&s2, a, -0.5, &s1, &mut r2).unwrap();
                c
            };
            warm.learn(&s2, a, -0.5, &s1, &mut r1).unwrap();
            assert_eq!(warm.to_json().unwrap(), cold.to_json().unwrap());
            l = warm;
            r = r1;
        }
    }
}
