//! Small problems with known answers: a categorizable bandit, a conjunction, a chain MDP with known Q-values,
//! and the stale-rule trap of READING.md in miniature.

mod common;

use cl_core::{
    Elimination, Learner, LearnerConfig, Need, NewViewRules, RedundancyTest, WinnerRule,
};
use common::*;
use rand::RngExt;

fn configs() -> Vec<(&'static str, LearnerConfig)> {
    vec![
        ("paper", LearnerConfig::paper()),
        ("recommended", LearnerConfig::recommended()),
        ("compact", LearnerConfig::compact()),
        // The completions that keep rules over irrelevant detectors out (docs/algorithm.md).
        ("lean", {
            let mut c = LearnerConfig::recommended();
            c.selection.winner = WinnerRule::Maximal;
            c.elimination = Elimination::Remove {
                test: RedundancyTest::default(),
                untested_siblings: true,
            };
            c
        }),
        // Need-driven generation and materialization (docs/algorithm.md): passes the bandit, costs on the task.
        // Both need-driven configurations were measured with `recommended()`'s former ε = 0.15 and keep it (at 0.4
        // `need` solves the bandit on 1 of 5 seeds, docs/experiments.md).
        ("need", {
            let mut c = LearnerConfig::recommended();
            c.selection.exploration = 0.15;
            c.generation.need = Some(Need {
                factor: 1.0,
                floor: 0.05,
            });
            c.generation.rules = NewViewRules::OnFirstUse { only_on_need: true };
            c
        }),
        // The need-driven generation measured on the task at no loss (docs/algorithm.md): the bandit grows.
        ("need_task", {
            let mut c = LearnerConfig::recommended();
            c.selection.exploration = 0.15;
            c.generation.need = Some(Need {
                factor: 0.5,
                floor: 0.02,
            });
            c
        }),
    ]
}

/// Rules of order ≥ 2 whose view includes detector `d1` or `d2` (the irrelevant ones).
fn irrelevant_rules(l: &Learner) -> usize {
    l.rules()
        .filter(|r| r.order >= 2 && r.conditions.iter().any(|c| c.detector != 0))
        .count()
}

/// The configurations whose bandit learner still grows rules over the irrelevant detectors (measured, recorded in
/// docs/algorithm.md): generating every action's rules lets untested rules accumulate, and a need floor below the
/// bandit's noise (`need_task`) does not stop it.
const GROWS_IRRELEVANT_RULES: [&str; 3] = ["recommended", "compact", "need_task"];

/// Seeds of the bandit test.
const SEEDS: u64 = 5;

/// Trains the bandit (three detectors, only d0 matters: action d0 pays 1, the others 0, plus uniform noise of
/// ±0.1) on every seed: (seeds whose greedy action is right in all 48 cells, mean number of rules of order ≥ 2
/// over an irrelevant detector, of 264 possible = 3 actions × (12 + 12 + 16 + 48) views).
fn bandit_outcome(name: &str, cfg: &LearnerConfig) -> (u64, f64) {
    let mut solved = 0;
    let mut irrelevant = 0;
    for seed in 0..SEEDS {
        let p = problem(&[3, 4, 4], 3, &[]);
        let mut l = Learner::new(p.clone(), bandit(cfg.clone()).check().unwrap());
        let mut r = rng(seed);
        train_bandit(&mut l, 20_000, &mut r, |f, a, r| {
            f64::from(u8::from(a == usize::from(f[0]))) + (r.random::<f64>() - 0.5) * 0.2
        });
        let cells = all_situations(&p);
        let good = cells
            .iter()
            .filter(|s| l.greedy(s).unwrap() == usize::from(s.features()[0]))
            .count();
        solved += u64::from(good == cells.len());
        irrelevant += irrelevant_rules(&l);
        println!("{name} seed {seed}: {good}/{} cells", cells.len());
    }
    (solved, irrelevant as f64 / SEEDS as f64)
}

/// Every configuration solves the bandit; those not listed in [`GROWS_IRRELEVANT_RULES`] also keep (almost) every
/// rule over the irrelevant detectors out, as the categorization should.
#[test]
fn categorizable_bandit() {
    for (name, cfg) in configs() {
        let (solved, mean) = bandit_outcome(name, &cfg);
        // Every seed but at most one finds the best action in every one of the 48 cells.
        assert!(solved >= SEEDS - 1, "{name}: solved {solved}/{SEEDS}");
        println!("{name}: mean {mean} rules over an irrelevant detector (of 264 possible)");
        if !GROWS_IRRELEVANT_RULES.contains(&name) {
            assert!(
                mean < 0.2 * 264.0,
                "{name} grows rules over irrelevant detectors: {mean}"
            );
        }
    }
}

/// The wanted behaviour for the configurations of [`GROWS_IRRELEVANT_RULES`]: fewer than a fifth of the possible
/// rules over the irrelevant detectors. A measured limitation (they grow about 250 of 264), so ignored; run it with
/// `cargo test -p cl-core --release --test cl-core known_answers -- --ignored` to see whether a change fixes it.
#[test]
#[ignore = "measured limitation: generating every action's rules grows rules over irrelevant detectors"]
fn categorizable_bandit_keeps_irrelevant_rules_out_everywhere() {
    for (name, cfg) in configs() {
        if GROWS_IRRELEVANT_RULES.contains(&name) {
            let (_, mean) = bandit_outcome(name, &cfg);
            assert!(
                mean < 0.2 * 264.0,
                "{name} grows rules over irrelevant detectors: {mean}"
            );
        }
    }
}

/// Only the conjunction of d0 and d1 predicts the reward (the best action is d0 XOR d1); d2 is noise.
#[test]
fn conjunction_needs_order_2_rules() {
    for (name, cfg) in configs() {
        for seed in 0..5 {
            let p = problem(&[2, 2, 2], 2, &[]);
            let mut l = Learner::new(p.clone(), bandit(cfg.clone()).check().unwrap());
            let mut r = rng(100 + seed);
            train_bandit(&mut l, 20_000, &mut r, |f, a, r| {
                f64::from(u8::from(a == usize::from(f[0] ^ f[1]))) + (r.random::<f64>() - 0.5) * 0.2
            });
            for s in all_situations(&p) {
                let f = s.features();
                assert_eq!(
                    l.greedy(&s).unwrap(),
                    usize::from(f[0] ^ f[1]),
                    "{name} seed {seed} cell {f:?}"
                );
            }
            let pair = l
                .rules()
                .filter(|r| r.detectors == "d0+d1" || r.detectors == "d0+d1+d2")
                .filter(|r| r.estimate.n() >= 2)
                .count();
            assert!(
                pair >= 4,
                "{name} seed {seed}: only {pair} sampled rules over d0+d1"
            );
        }
    }
}

/// Q* of the chain: states 0..6, actions left (0) and right (1); reward 1 for moving right from state 4 or 5;
/// after each move, with probability `jump` the next state is uniformly random instead.
fn chain_q(gamma: f64, jump: f64) -> Vec<[f64; 2]> {
    let n = 6;
    let mut q = vec![[0.0f64; 2]; n];
    for _ in 0..2000 {
        let v: Vec<f64> = q.iter().map(|x| x[0].max(x[1])).collect();
        let mean_v = v.iter().sum::<f64>() / n as f64;
        for (s, qs) in q.iter_mut().enumerate() {
            for (a, qa) in qs.iter_mut().enumerate() {
                let (s2, r) = chain_step(s, a);
                *qa = r + gamma * ((1.0 - jump) * v[s2] + jump * mean_v);
            }
        }
    }
    q
}

fn chain_step(s: usize, a: usize) -> (usize, f64) {
    if a == 1 {
        ((s + 1).min(5), if s >= 4 { 1.0 } else { 0.0 })
    } else {
        (s.saturating_sub(1), 0.0)
    }
}

/// A chain MDP whose Q-values are known: every rule is order 1 (one detector), so the winners are the table.
#[test]
fn chain_mdp_converges_to_known_q() {
    const JUMP: f64 = 0.2;
    for (name, cfg) in configs() {
        let q_star = chain_q(cfg.target.gamma, JUMP);
        let p = problem(&[6], 2, &[]);
        let mut l = Learner::new(p.clone(), cfg.clone().check().unwrap());
        let mut r = rng(7);
        let mut s = 0usize;
        for _ in 0..100_000 {
            let sit = situation(&p, &[s as u16]);
            let a = l.select(&sit, &mut r).unwrap();
            let (mut s2, reward) = chain_step(s, a);
            if r.random::<f64>() < JUMP {
                s2 = r.random_range(0..6);
            }
            l.learn(&sit, a, reward, &situation(&p, &[s2 as u16]), &mut r)
                .unwrap();
            s = s2;
        }
        // With α = 1/(1 + n), Q-learning's error decays only like n^-(1-γ) (Szepesvári 1997): every target since the
        // start, early bootstrapped ones included, keeps weight 1/n. The bound allows 2 × that rate (the constant
        // depends on how the states are visited, hence on ε: 1.5 sufficed at ε = 0.1, at ε = 0.15 one rule needs 1.71).
        let mut worst = 0.0f64;
        for rule in l.rules() {
            let st = usize::from(rule.conditions[0].feature);
            // Without ε-exploration (paper) the non-greedy action is rarely tried: only the greedy action's q is checked.
            if cfg.selection.exploration == 0.0 && rule.action != 1 {
                continue;
            }
            let q = q_star[st][rule.action];
            let rel = (rule.estimate.q() - q).abs() / q.abs();
            let bound = 2.0 * f64::from(rule.estimate.n()).powf(-(1.0 - cfg.target.gamma));
            println!(
                "{name}: state {st} action {} q {:.4} Q* {q:.4} n {} relative error {rel:.4} (bound {bound:.4})",
                rule.action,
                rule.estimate.q(),
                rule.estimate.n()
            );
            assert!(
                rel < bound,
                "{name}: state {st} action {}: relative error {rel}",
                rule.action
            );
            worst = worst.max(rel);
        }
        println!(
            "{name}: worst relative error of q against Q* = {worst:.4} (gamma {})",
            cfg.target.gamma
        );
        // The greedy policy is the optimal one (move right everywhere).
        for st in 0..6u16 {
            assert_eq!(
                l.greedy(&situation(&p, &[st])).unwrap(),
                1,
                "{name}: state {st}"
            );
        }
    }
}

/// The stale-rule trap in miniature: in cell (0, 0) the best action (2, reward 1) is not the one its general rules
/// favour: action 0 pays 0.6 everywhere, action 1 pays 0.3 everywhere, action 2 pays −1 outside cell (0, 0).
/// Its order-1 rules (x = 0 or y = 0) average −0.75 for action 2, so it looks worse than action 0 in that cell.
#[test]
fn stale_rule_trap() {
    const SEEDS: u64 = 6;
    let reward = |f: &[u16], a: usize, r: &mut rand::rngs::Xoshiro256PlusPlus| {
        let base = match a {
            0 => 0.6,
            1 => 0.3,
            _ => {
                if f[0] == 0 && f[1] == 0 {
                    1.0
                } else {
                    -1.0
                }
            }
        };
        base + (r.random::<f64>() - 0.5) * 0.1
    };
    for (name, cfg) in configs() {
        let mut found = 0;
        let mut others_wrong = 0;
        for seed in 0..SEEDS {
            let p = problem(&[8, 8], 3, &[]);
            let mut l = Learner::new(p.clone(), bandit(cfg.clone()).check().unwrap());
            let mut r = rng(200 + seed);
            train_bandit(&mut l, 30_000, &mut r, reward);
            let trap = situation(&p, &[0, 0]);
            found += usize::from(l.greedy(&trap).unwrap() == 2);
            // Everywhere else action 0 is best (asserted for recommended() and compact(), counted for the others).
            for s in all_situations(&p).iter().filter(|s| s.features() != [0, 0]) {
                let wrong = l.greedy(s).unwrap() != 0;
                others_wrong += usize::from(wrong);
                assert!(
                    !(wrong && (name == "recommended" || name == "compact")),
                    "{name} seed {seed} cell {:?}",
                    s.features()
                );
            }
        }
        println!("{name}: {others_wrong} wrong cells outside the trap over {SEEDS} seeds");
        println!("{name}: best action of the trap cell found in {found}/{SEEDS} seeds");
        // recommended() and compact() must find it; paper() and lean are recorded in docs/algorithm.md.
        // lean: when action 0's specific rule is found redundant (it pays 0.6 everywhere), its untested
        // siblings go with it, action 2's among them, before action 2 was tried often enough in the cell.
        if name == "recommended" || name == "compact" {
            assert_eq!(found as u64, SEEDS, "{name} falls into the trap");
        }
    }
}

/// An episodic chain s0 → s1 → end with rewards 0 then 1: at the end the target is the reward alone, so s1's rules
/// learn 1 and s0's learn γ · 1 (all but the first target, made before s1 had a sample).
#[test]
fn terminal_transitions_end_the_bootstrap() {
    let p = problem(&[2], 1, &[]);
    let cfg = LearnerConfig::recommended();
    let gamma = cfg.target.gamma;
    let mut l = Learner::new(p.clone(), cfg.check().unwrap());
    let mut r = rng(4);
    let (s0, s1) = (situation(&p, &[0]), situation(&p, &[1]));
    const EPISODES: u32 = 200;
    for _ in 0..EPISODES {
        let a = l.select(&s0, &mut r).unwrap();
        l.learn(&s0, a, 0.0, &s1, &mut r).unwrap();
        let a = l.select(&s1, &mut r).unwrap();
        l.learn_terminal(&s1, a, 1.0, &mut r).unwrap();
    }
    let q = |f: u16| {
        l.rules()
            .find(|x| x.conditions[0].feature == f)
            .unwrap()
            .estimate
            .q()
    };
    assert_eq!(q(1), 1.0);
    let want = gamma * f64::from(EPISODES - 1) / f64::from(EPISODES);
    assert!((q(0) - want).abs() < 1e-9, "{} against {want}", q(0));
}
