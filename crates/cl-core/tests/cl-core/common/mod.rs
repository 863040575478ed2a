//! Shared helpers of the public-API tests: small problems and training loops.

#![allow(dead_code)]

use cl_core::{Detector, Learner, LearnerConfig, PersistError, Problem, Situation};
use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;
use rand::{Rng, RngExt};

/// The number of cases of a property test: `PROPTEST_CASES` when set (a longer run, `docs/reliability.md`), else
/// `default`, the bounded number every run of the test suite draws.
pub fn proptest_cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(default)
}

/// The generator of every test, seeded.
pub fn rng(seed: u64) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(seed)
}

/// A problem of detectors named `d0, d1, …` with the given feature counts over [0, features), and `actions` actions.
pub fn problem(features: &[u16], actions: usize, exclusive: &[(usize, usize)]) -> Problem {
    let detectors = features
        .iter()
        .enumerate()
        .map(|(i, &f)| Detector::uniform(format!("d{i}"), f, 0.0, f64::from(f)).unwrap())
        .collect();
    let actions = (0..actions).map(|a| format!("a{a}")).collect();
    Problem::new(detectors, actions, exclusive).unwrap()
}

/// A situation from feature indices.
pub fn situation(p: &Problem, features: &[u16]) -> Situation {
    p.situation_from_features(features).unwrap()
}

/// A uniformly random situation.
pub fn random_situation<R: Rng>(p: &Problem, rng: &mut R) -> Situation {
    let f: Vec<u16> = p
        .detectors()
        .iter()
        .map(|d| rng.random_range(0..d.features()))
        .collect();
    situation(p, &f)
}

/// Trains a contextual bandit: i.i.d. random situations, `reward(features, action, rng)`, next = the next situation.
pub fn train_bandit<R: Rng>(
    learner: &mut Learner,
    steps: usize,
    rng: &mut R,
    mut reward: impl FnMut(&[u16], usize, &mut R) -> f64,
) {
    let p = learner.problem().clone();
    let mut s = random_situation(&p, rng);
    for _ in 0..steps {
        let a = learner.select(&s, rng).unwrap();
        let r = reward(s.features(), a, rng);
        let next = random_situation(&p, rng);
        learner.learn(&s, a, r, &next, rng).unwrap();
        s = next;
    }
}

/// Every situation of a problem (all feature combinations).
pub fn all_situations(p: &Problem) -> Vec<Situation> {
    let mut out = vec![Vec::new()];
    for d in p.detectors() {
        out = out
            .into_iter()
            .flat_map(|prefix: Vec<u16>| {
                (0..d.features()).map(move |j| {
                    let mut v = prefix.clone();
                    v.push(j);
                    v
                })
            })
            .collect();
    }
    out.iter().map(|f| situation(p, f)).collect()
}

/// The configuration of a bandit test: `base` with γ = 0.
pub fn bandit(mut base: LearnerConfig) -> LearnerConfig {
    base.target.gamma = 0.0;
    base
}

/// A synthetic tracking task shaped like the paper's: 4 detectors of 22 features (a fine and a coarse position error,
/// exclusive; a velocity; an integral), 17 actions; a point mass pushed by the action, reward −|error|.
pub struct Walk {
    pub problem: Problem,
    pos: f64,
    vel: f64,
    int: f64,
    target: f64,
}

impl Walk {
    pub fn new() -> Self {
        let d = |n: &str, r: f64| Detector::uniform(n, 22, -r, r).unwrap();
        let problem = Problem::new(
            vec![d("e0", 0.4), d("e", 1.6), d("de", 5.0), d("ie", 0.5)],
            (0..17).map(|a| format!("{} V", 6 * a - 48)).collect(),
            &[(0, 1)],
        )
        .unwrap();
        Walk {
            problem,
            pos: 0.0,
            vel: 0.0,
            int: 0.0,
            target: 0.0,
        }
    }

    /// Copies another walk's state.
    pub fn clone_state(&mut self, other: &Walk) {
        (self.pos, self.vel, self.int, self.target) =
            (other.pos, other.vel, other.int, other.target);
    }

    /// The current situation.
    pub fn situation(&self) -> Situation {
        let e = self.target - self.pos;
        self.problem
            .situation(&[e, e, -self.vel, self.int])
            .unwrap()
    }

    /// Applies action `a` for one period; returns the reward.
    pub fn step<R: Rng>(&mut self, a: usize, rng: &mut R) -> f64 {
        let u = (a as f64 - 8.0) / 8.0;
        self.vel = 0.8 * self.vel + 0.5 * u - 0.1 * self.pos.cos();
        self.pos += 0.05 * self.vel;
        if rng.random::<f64>() < 0.01 {
            self.target = rng.random_range(-1.0..1.0);
        }
        let e = self.target - self.pos;
        self.int = (self.int + 0.05 * e).clamp(-0.5, 0.5);
        -e.abs()
    }
}

/// Trains `steps` steps on the walk; returns the actions taken.
pub fn train_walk<R: Rng>(
    learner: &mut Learner,
    walk: &mut Walk,
    steps: usize,
    rng: &mut R,
) -> Vec<usize> {
    let mut actions = Vec::with_capacity(steps);
    let mut s = walk.situation();
    for _ in 0..steps {
        let a = learner.select(&s, rng).unwrap();
        let r = walk.step(a, rng);
        let next = walk.situation();
        learner.learn(&s, a, r, &next, rng).unwrap();
        actions.push(a);
        s = next;
    }
    actions
}

/// The file with its checksum recomputed after an edit (so that the check under test is another than the checksum).
pub fn recheck(mut v: serde_json::Value) -> String {
    v["checksum"] = "fnv1a64:0000000000000000".into();
    let text = v.to_string();
    match Learner::from_json(&text) {
        Err(PersistError::Checksum { computed, .. }) => {
            v["checksum"] = computed.into();
            v.to_string()
        }
        other => panic!("expected a checksum error, got {other:?}"),
    }
}

/// Trains `l` for `steps` steps on a noisy reward table over the first two detectors (drawn from `seed`), random
/// situations in turn, calling `after(l)` after every learning step.
pub fn train_on_table(l: &mut Learner, steps: usize, seed: u64, mut after: impl FnMut(&Learner)) {
    let mut r = rng(seed);
    let table: Vec<f64> = (0..64 * 4).map(|_| r.random::<f64>()).collect();
    let p = l.problem().clone();
    let mut s = random_situation(&p, &mut r);
    for _ in 0..steps {
        let a = l.select(&s, &mut r).unwrap();
        let f = s.features();
        let reward = table[(usize::from(f[0]) * 8 + usize::from(f[1])) * 4 + a]
            + (r.random::<f64>() - 0.5) * 0.3;
        let next = random_situation(&p, &mut r);
        l.learn(&s, a, reward, &next, &mut r).unwrap();
        after(l);
        s = next;
    }
}
