//! Experience replay and n-step targets: the buffer is bounded and deterministic, replayed samples move q only,
//! n-step targets have known answers on a chain, and both survive save and load exactly.

mod common;

use cl_core::{ConfigError, Learner, LearnerConfig, PersistError, Replay};
use common::*;
use proptest::prelude::*;
use rand::RngExt;

fn with_replay(capacity: usize, per_step: u32) -> LearnerConfig {
    let mut c = LearnerConfig::recommended();
    c.replay = Some(Replay {
        capacity,
        per_step,
        rate: 1.0,
        every: 1,
    });
    c
}

fn with_steps(mut c: LearnerConfig, steps: u32) -> LearnerConfig {
    c.target.steps = steps;
    c
}

/// A fixed sequence of transitions on a 2-detector, 3-action problem (the same for every learner).
fn transitions(seed: u64, len: usize) -> Vec<(Vec<u16>, usize, f64, Vec<u16>)> {
    let mut r = rng(seed);
    let mut s = vec![r.random_range(0..4u16), r.random_range(0..3u16)];
    (0..len)
        .map(|_| {
            let a = r.random_range(0..3usize);
            let reward = f64::from(s[0]) * 0.1 - a as f64 * 0.05 + r.random::<f64>() * 0.1;
            let next = vec![r.random_range(0..4u16), r.random_range(0..3u16)];
            let t = (s.clone(), a, reward, next.clone());
            s = next;
            t
        })
        .collect()
}

fn feed(l: &mut Learner, ts: &[(Vec<u16>, usize, f64, Vec<u16>)], seed: u64) {
    let p = l.problem().clone();
    let mut r = rng(seed);
    for (s, a, reward, next) in ts {
        l.learn(&situation(&p, s), *a, *reward, &situation(&p, next), &mut r)
            .unwrap();
    }
}

#[test]
fn replayed_samples_move_q_but_add_no_sample() {
    let p = problem(&[4, 3], 3, &[]);
    let ts = transitions(7, 600);
    // Generation off (the threshold is never met), so both learners have the same rules.
    let mut plain = LearnerConfig::recommended();
    plain.generation.min_samples = u32::MAX;
    let mut replay = with_replay(100, 4);
    replay.generation = plain.generation.clone();
    let mut a = Learner::new(p.clone(), plain.check().unwrap());
    let mut b = Learner::new(p, replay.check().unwrap());
    feed(&mut a, &ts, 1);
    feed(&mut b, &ts, 1);
    assert_eq!(b.counters().replayed, 4 * 600);
    assert_eq!(a.counters().updates, b.counters().updates);
    let mut moved = 0;
    for (x, y) in a.rules().zip(b.rules()) {
        assert_eq!((x.action, x.estimate.n()), (y.action, y.estimate.n()));
        moved += usize::from(x.estimate.q() != y.estimate.q());
    }
    assert!(moved > 0, "replay changed no q");
}

#[test]
fn the_buffer_is_bounded_and_replay_is_deterministic() {
    let p = problem(&[4, 3], 3, &[]);
    let cfg = with_replay(50, 3).check().unwrap();
    let run = |seed| {
        let mut l = Learner::new(p.clone(), cfg.clone());
        let mut r = rng(seed);
        train_bandit(&mut l, 400, &mut r, |f, a, r| {
            f64::from(f[0]) - a as f64 + r.random::<f64>()
        });
        l
    };
    let (x, y) = (run(3), run(3));
    assert_eq!(x.replay_len(), 50);
    assert_eq!(x.to_json().unwrap(), y.to_json().unwrap());
    assert_ne!(x.to_json().unwrap(), run(4).to_json().unwrap());
}

/// A chain 0 → 1 → 2 → 3 → terminal, one action, reward 1 on the last transition only.
fn chain_episode(l: &mut Learner) {
    let p = l.problem().clone();
    let mut r = rng(0);
    for i in 0..3u16 {
        let reward = 0.0;
        l.learn(
            &situation(&p, &[i]),
            0,
            reward,
            &situation(&p, &[i + 1]),
            &mut r,
        )
        .unwrap();
    }
    l.learn_terminal(&situation(&p, &[3]), 0, 1.0, &mut r)
        .unwrap();
}

fn chain_q(l: &Learner) -> Vec<f64> {
    let mut q: Vec<(u16, f64)> = l
        .rules()
        .map(|r| (r.conditions[0].feature, r.estimate.q()))
        .collect();
    q.sort_by_key(|x| x.0);
    q.into_iter().map(|x| x.1).collect()
}

#[test]
fn n_step_targets_on_a_chain_have_known_answers() {
    let p = problem(&[4], 1, &[]);
    let gamma = LearnerConfig::recommended().target.gamma;
    let cases: [(u32, [f64; 4]); 3] = [
        // One step: after one episode only the last state knows the reward.
        (1, [0.0, 0.0, 0.0, 1.0]),
        // Two steps: state 2 sees it (γ), state 1's target ended at state 3, which had no sample yet.
        (2, [0.0, 0.0, gamma, 1.0]),
        // Four steps (the episode's length): every state learns its discounted return.
        (4, [gamma.powi(3), gamma.powi(2), gamma, 1.0]),
    ];
    for (steps, want) in cases {
        let mut l = Learner::new(
            p.clone(),
            with_steps(LearnerConfig::recommended(), steps)
                .check()
                .unwrap(),
        );
        chain_episode(&mut l);
        let q = chain_q(&l);
        for (s, (&got, &w)) in q.iter().zip(&want).enumerate() {
            assert!(
                (got - w).abs() < 1e-12,
                "steps {steps}, state {s}: {got} != {w}"
            );
        }
        assert_eq!(l.counters().steps, 4);
        assert_eq!(l.counters().updates, 4);
    }
}

#[test]
fn a_broken_trajectory_closes_the_waiting_transitions() {
    let p = problem(&[4], 1, &[]);
    let mut l = Learner::new(
        p.clone(),
        with_steps(LearnerConfig::recommended(), 3).check().unwrap(),
    );
    let mut r = rng(0);
    let s = |i: u16| situation(&p, &[i]);
    // 3 → 3 teaches state 3 the value 1 (a terminal transition).
    l.learn_terminal(&s(3), 0, 1.0, &mut r).unwrap();
    // 0 → 1 (reward 0.5) waits; the next transition starts at 2, not 1: 0 learns 0.5 alone (1 had no sample).
    l.learn(&s(0), 0, 0.5, &s(1), &mut r).unwrap();
    assert_eq!(chain_q(&l)[0], 0.0);
    l.learn(&s(2), 0, 0.0, &s(3), &mut r).unwrap();
    assert_eq!(chain_q(&l)[0], 0.5);
    // 2 → 3 waits; a terminal transition elsewhere closes it, bootstrapped on state 3: 0 + γ · 1.
    l.learn_terminal(&s(1), 0, 0.25, &mut r).unwrap();
    let gamma = l.config().target.gamma;
    assert_eq!(chain_q(&l)[2], gamma);
    assert_eq!(chain_q(&l)[1], 0.25);
}

/// The q of the rule of `state` and `action` on the one-detector chain problem.
fn q_of(l: &Learner, state: u16, action: usize) -> f64 {
    l.rules()
        .find(|r| r.conditions[0].feature == state && r.action == action)
        .map(|r| r.estimate.q())
        .unwrap()
}

/// States 1 and 2 of a 3-state, 2-action chain learn known values (action 0 is the better one in state 1), then
/// 0 → 1 (reward 1) and 1 → 2 (reward 2, by `second`) run with 2-step targets, γ = 0.5; the q state 0's action 0
/// learns.
fn two_step_after(watkins: bool, second: usize) -> f64 {
    let p = problem(&[3], 2, &[]);
    let mut c = with_steps(LearnerConfig::recommended(), 2);
    c.target.gamma = 0.5;
    c.target.watkins = watkins;
    let mut l = Learner::new(p.clone(), c.check().unwrap());
    let mut r = rng(3);
    let s = |i: u16| situation(&p, &[i]);
    for (state, action, value) in [(1, 0, 5.0), (1, 1, 1.0), (2, 0, 10.0), (2, 1, 4.0)] {
        l.learn_terminal(&s(state), action, value, &mut r).unwrap();
    }
    l.learn(&s(0), 0, 1.0, &s(1), &mut r).unwrap();
    assert_eq!(q_of(&l, 0, 0), 0.0, "the first transition waits");
    l.learn(&s(1), second, 2.0, &s(2), &mut r).unwrap();
    q_of(&l, 0, 0)
}

#[test]
fn watkins_targets_on_a_chain_cut_the_return_at_an_exploratory_action() {
    // The greedy action 0 in state 1: the full 2-step return 1 + 0.5 · 2 + 0.25 · max(10, 4).
    assert_eq!(two_step_after(true, 0), 4.5);
    assert_eq!(two_step_after(false, 0), 4.5);
    // The exploratory action 1 (q 1 < 5): cut before it, 1 + 0.5 · max(5, 1); uncorrected, the full return.
    assert_eq!(two_step_after(true, 1), 3.5);
    assert_eq!(two_step_after(false, 1), 4.5);
}

#[test]
fn watkins_needs_n_step_targets() {
    let mut c = LearnerConfig::recommended();
    c.target.watkins = true;
    match c.check() {
        Err(ConfigError::Field { field, .. }) => assert_eq!(field, "target.watkins"),
        other => panic!("{other:?}"),
    }
    c.target.steps = 3;
    assert!(c.check().is_ok());
    let text = serde_json::to_string(&LearnerConfig::recommended()).unwrap();
    assert!(!text.contains("watkins"), "{text}");
}

#[test]
fn save_and_load_continue_exactly_with_replay_and_n_step_targets() {
    for watkins in [false, true] {
        let mut cfg = with_steps(with_replay(300, 4), 3);
        cfg.target.watkins = watkins;
        save_and_load_continue_exactly(cfg);
    }
}

fn save_and_load_continue_exactly(cfg: LearnerConfig) {
    let p = problem(&[4, 3, 2], 3, &[]);
    let mut l = Learner::new(p.clone(), cfg.check().unwrap());
    let mut r = rng(11);
    let reward = |f: &[u16], a: usize, r: &mut rand::rngs::Xoshiro256PlusPlus| {
        f64::from(f[0] + f[2]) * 0.2 - a as f64 * 0.1 + r.random::<f64>() * 0.1
    };
    train_walk_like(&mut l, 500, &mut r, reward);
    let saved = l.to_json().unwrap();
    assert!(saved.contains("\"memory\""));
    let mut loaded = Learner::from_json(&saved).unwrap();
    assert_eq!(loaded.to_json().unwrap(), saved);
    let mut r2 = r.clone();
    train_walk_like(&mut l, 500, &mut r, reward);
    train_walk_like(&mut loaded, 500, &mut r2, reward);
    assert_eq!(loaded.to_json().unwrap(), l.to_json().unwrap());
}

/// Trains along one trajectory (each transition starts where the last ended), so n-step transitions wait.
fn train_walk_like<R: rand::Rng>(
    l: &mut Learner,
    steps: usize,
    rng: &mut R,
    mut reward: impl FnMut(&[u16], usize, &mut R) -> f64,
) {
    let p = l.problem().clone();
    let mut s = situation(&p, &[0, 0, 0]);
    for _ in 0..steps {
        let a = l.select(&s, rng).unwrap();
        let r = reward(s.features(), a, rng);
        let f: Vec<u16> = s.features().to_vec();
        let next = situation(
            &p,
            &[(f[0] + 1 + a as u16) % 4, (f[1] + 1) % 3, (f[2] + f[0]) % 2],
        );
        l.learn(&s, a, r, &next, rng).unwrap();
        s = next;
    }
}

#[test]
fn a_corrupt_memory_field_is_refused_with_its_place() {
    let p = problem(&[4, 3, 2], 3, &[]);
    let mut l = Learner::new(p, with_steps(with_replay(40, 2), 3).check().unwrap());
    let mut r = rng(5);
    train_walk_like(&mut l, 100, &mut r, |f, a, _| f64::from(f[0]) - a as f64);
    let mut v: serde_json::Value = serde_json::from_str(&l.to_json().unwrap()).unwrap();
    let t = v["memory"]["replay"]["transitions"][3]
        .as_str()
        .unwrap()
        .to_string();
    v["memory"]["replay"]["transitions"][3] = format!("9{t}").into();
    let text = recheck(v);
    match Learner::from_json(&text) {
        Err(PersistError::Inconsistent(msg)) => {
            assert!(msg.contains("memory.replay.transitions[3]"), "{msg}")
        }
        other => panic!("{other:?}"),
    }
    // More waiting transitions than the target's steps allow.
    let mut v: serde_json::Value = serde_json::from_str(&l.to_json().unwrap()).unwrap();
    let w = v["memory"]["waiting"][0].clone();
    v["memory"]["waiting"].as_array_mut().unwrap().push(w);
    match Learner::from_json(&recheck(v)) {
        Err(PersistError::Inconsistent(msg)) => assert!(msg.contains("memory.waiting"), "{msg}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn replay_every_round_trips_and_is_written_only_when_not_one() {
    let mut c = with_replay(100, 2);
    let text = serde_json::to_string(&c).unwrap();
    assert!(!text.contains("every"), "{text}");
    c.replay.as_mut().unwrap().every = 3;
    let text = serde_json::to_string(&c).unwrap();
    assert!(text.contains("\"every\":3"), "{text}");
    let back: LearnerConfig = serde_json::from_str(&text).unwrap();
    assert_eq!(back, c);
    let back: Replay = serde_json::from_str(r#"{"per_step": 1, "every": 4}"#).unwrap();
    assert_eq!((back.per_step, back.every, back.capacity), (1, 4, 50_000));
    assert!(LearnerConfig::paper().replay.is_none());
}

#[test]
fn bad_replay_and_step_values_name_their_field() {
    let field = |c: LearnerConfig| match c.check() {
        Err(ConfigError::Field { field, .. }) => field,
        other => panic!("{other:?}"),
    };
    assert_eq!(field(with_replay(0, 4)), "replay.capacity");
    assert_eq!(field(with_replay(10, 0)), "replay.per_step");
    assert_eq!(field(with_replay(10, 65)), "replay.per_step");
    for every in [0, 65_537] {
        let mut c = with_replay(10, 1);
        c.replay.as_mut().unwrap().every = every;
        assert_eq!(field(c), "replay.every");
    }
    let mut c = with_replay(10, 1);
    c.replay.as_mut().unwrap().rate = 0.0;
    assert_eq!(field(c), "replay.rate");
    assert_eq!(
        field(with_steps(LearnerConfig::recommended(), 0)),
        "target.steps"
    );
    assert_eq!(
        field(with_steps(LearnerConfig::recommended(), 17)),
        "target.steps"
    );
}

#[test]
fn the_named_configurations_serialize_without_the_new_fields() {
    for c in [LearnerConfig::recommended(), LearnerConfig::paper()] {
        let text = serde_json::to_string(&c).unwrap();
        assert!(
            !text.contains("replay") && !text.contains("steps"),
            "{text}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: proptest_cases(24), ..ProptestConfig::default() })]

    /// Whatever the capacity and the number of steps, the buffer holds min(steps, capacity) transitions, and
    /// replayed samples never count: the sample counts sum to the real updates.
    #[test]
    fn the_buffer_holds_at_most_its_capacity_and_replay_adds_no_samples(
        capacity in 1usize..80,
        per_step in 1u32..6,
        steps in 1usize..300,
        seed in any::<u64>(),
    ) {
        let p = problem(&[3, 3], 2, &[]);
        let mut l = Learner::new(p, with_replay(capacity, per_step).check().unwrap());
        let mut r = rng(seed);
        train_bandit(&mut l, steps, &mut r, |f, a, r| f64::from(f[1]) * 0.3 - a as f64 * 0.2 + r.random::<f64>());
        prop_assert_eq!(l.replay_len(), steps.min(capacity));
        prop_assert_eq!(l.counters().replayed, u64::from(per_step) * steps as u64);
        let n: u64 = l.rules().map(|r| u64::from(r.estimate.n())).sum();
        prop_assert_eq!(n, l.counters().updates);
    }

    /// With `every = k` a batch follows only the steps whose count is a multiple of k: ⌊steps / k⌋ batches, and
    /// every step's transition is still stored.
    #[test]
    fn replay_every_k_steps_replays_one_batch_per_k_steps(
        capacity in 1usize..80,
        per_step in 1u32..4,
        every in 1u32..7,
        steps in 1usize..300,
        seed in any::<u64>(),
    ) {
        let p = problem(&[3, 3], 2, &[]);
        let mut c = with_replay(capacity, per_step);
        c.replay.as_mut().unwrap().every = every;
        let mut l = Learner::new(p, c.check().unwrap());
        let mut r = rng(seed);
        train_bandit(&mut l, steps, &mut r, |f, a, r| f64::from(f[1]) * 0.3 - a as f64 * 0.2 + r.random::<f64>());
        prop_assert_eq!(l.replay_len(), steps.min(capacity));
        prop_assert_eq!(l.counters().replayed, u64::from(per_step) * (steps as u64 / u64::from(every)));
        let n: u64 = l.rules().map(|r| u64::from(r.estimate.n())).sum();
        prop_assert_eq!(n, l.counters().updates);
    }
}
