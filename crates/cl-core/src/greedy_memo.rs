//! A memo of a learner's greedy action per situation, for evaluations that query the same situations again.
//!
//! [`Learner::greedy_clamped`] is a function of the learner and of the situation's packed key: it makes no draws and
//! changes nothing. While the learner is borrowed it cannot change, so a memo that borrows it may keep every
//! answer for as long as it lives, and the answers it gives are exactly [`Learner::greedy_clamped`]'s.
//! An evaluation over a reference meets far fewer distinct situations than samples, and the references of one
//! checkpoint's evaluations share most of them, so one memo serves all of them.

use std::collections::HashMap;

use crate::hash::FixedState;
use crate::{Learner, Situation};

/// Bytes one memo entry takes in its table (key, action, the table's control byte), rounded up.
const ENTRY_BYTES: usize = 16;

/// [`Learner::greedy_clamped`] with each situation's answer kept while the learner is borrowed.
///
/// At most [`GreedyMemo::capacity`] situations are kept; past that the others are answered by
/// [`Learner::greedy_clamped`] each time, so memory stays bounded whatever the problem's number of situations.
///
/// ```
/// use cl_core::{Detector, GreedyMemo, Learner, LearnerConfig, Problem};
///
/// let problem = Problem::new(vec![Detector::uniform("x", 4, 0.0, 1.0)?], vec!["a".into(), "b".into()], &[])?;
/// let learner = Learner::new(problem.clone(), LearnerConfig::recommended().check()?);
/// let mut memo = GreedyMemo::new(&learner);
/// let s = problem.situation(&[0.3])?;
/// assert_eq!(memo.greedy(&s), learner.greedy_clamped(&s));
/// assert_eq!(memo.greedy(&s), learner.greedy_clamped(&s));
/// assert_eq!((memo.len(), memo.hits(), memo.misses()), (1, 1, 1));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct GreedyMemo<'l> {
    learner: &'l Learner,
    actions: HashMap<u64, u16, FixedState>,
    capacity: usize,
    hits: u64,
    misses: u64,
}

impl<'l> GreedyMemo<'l> {
    /// Situations a memo keeps by default: 65 536 (about 1 MiB at most).
    pub const DEFAULT_CAPACITY: usize = 1 << 16;

    /// An empty memo of `learner`'s greedy policy, keeping at most [`GreedyMemo::DEFAULT_CAPACITY`] situations.
    pub fn new(learner: &'l Learner) -> Self {
        Self::with_capacity(learner, Self::DEFAULT_CAPACITY)
    }

    /// An empty memo keeping at most `capacity` situations (0: none, every query asks the learner).
    pub fn with_capacity(learner: &'l Learner, capacity: usize) -> Self {
        Self {
            learner,
            actions: HashMap::with_hasher(FixedState),
            capacity,
            hits: 0,
            misses: 0,
        }
    }

    /// The learner.
    pub fn learner(&self) -> &'l Learner {
        self.learner
    }

    /// [`Learner::greedy_clamped`] in `situation`: the kept answer if there is one, else the learner's, kept if there is room.
    pub fn greedy(&mut self, situation: &Situation) -> usize {
        let problem = self.learner.problem();
        let key = problem
            .key(situation)
            .unwrap_or_else(|| problem.key_lenient(situation));
        if let Some(&a) = self.actions.get(&key) {
            self.hits += 1;
            return usize::from(a);
        }
        self.misses += 1;
        let a = self.learner.greedy_clamped(situation);
        if self.actions.len() < self.capacity {
            // Actions are fewer than `MAX_ACTIONS`, which fits a u16.
            self.actions.insert(key, a as u16);
        }
        a
    }

    /// Situations kept.
    pub fn len(&self) -> usize {
        self.actions.len()
    }

    /// Whether no situation is kept.
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }

    /// The most situations the memo keeps.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Queries answered from the memo.
    pub fn hits(&self) -> u64 {
        self.hits
    }

    /// Queries answered by the learner.
    pub fn misses(&self) -> u64 {
        self.misses
    }

    /// Bytes the memo's table holds (its allocated slots), an estimate of its heap memory.
    pub fn memory_bytes(&self) -> usize {
        self.actions.capacity() * ENTRY_BYTES
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand::rngs::Xoshiro256PlusPlus;

    use super::*;
    use crate::{Detector, LearnerConfig, Problem};

    /// Two detectors on [0, 1] with `x` and `y` features, three actions.
    fn problem(x: u16, y: u16) -> Problem {
        let detectors = vec![
            Detector::uniform("x", x, 0.0, 1.0).unwrap(),
            Detector::uniform("y", y, 0.0, 1.0).unwrap(),
        ];
        Problem::new(detectors, vec!["a".into(), "b".into(), "c".into()], &[]).unwrap()
    }

    /// A learner trained on a two-detector problem where the better action depends on both detectors.
    fn trained(config: LearnerConfig) -> (Problem, Learner) {
        let problem = problem(6, 5);
        let mut learner = Learner::new(problem.clone(), config.check().unwrap());
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
        for t in 0..6_000u32 {
            let (x, y) = (f64::from(t % 6) / 6.0 + 0.05, f64::from(t % 5) / 5.0 + 0.05);
            let s = problem.situation(&[x, y]).unwrap();
            let a = learner.select(&s, &mut rng).unwrap();
            let best = usize::from(x > 0.5) + usize::from(y > 0.5);
            let reward = if a == best { 1.0 } else { -0.5 };
            learner.learn(&s, a, reward, &s, &mut rng).unwrap();
        }
        (problem, learner)
    }

    fn every_situation(problem: &Problem) -> Vec<Situation> {
        (0..6u16)
            .flat_map(|i| (0..5u16).map(move |j| [i, j]))
            .map(|f| problem.situation_from_features(&f).unwrap())
            .collect()
    }

    #[test]
    fn the_memo_answers_what_the_learner_answers_in_every_situation_for_every_named_configuration()
    {
        for config in [
            LearnerConfig::paper(),
            LearnerConfig::recommended(),
            LearnerConfig::compact(),
        ] {
            let (problem, learner) = trained(config);
            let situations = every_situation(&problem);
            let mut memo = GreedyMemo::new(&learner);
            for round in 0..3 {
                for s in &situations {
                    assert_eq!(memo.greedy(s), learner.greedy_clamped(s), "round {round}");
                }
            }
            let answers: std::collections::BTreeSet<usize> =
                situations.iter().map(|s| memo.greedy(s)).collect();
            assert!(answers.len() > 1, "the policy depends on the situation");
            assert_eq!(memo.len(), situations.len());
            assert_eq!(memo.misses(), situations.len() as u64);
            assert_eq!(memo.hits(), 3 * situations.len() as u64);
            assert!(memo.memory_bytes() >= memo.len() * ENTRY_BYTES);
        }
    }

    #[test]
    fn a_full_memo_keeps_no_more_and_still_answers_exactly() {
        let (problem, learner) = trained(LearnerConfig::recommended());
        let situations = every_situation(&problem);
        let mut memo = GreedyMemo::with_capacity(&learner, 4);
        for s in situations.iter().chain(&situations) {
            assert_eq!(memo.greedy(s), learner.greedy_clamped(s));
        }
        assert_eq!(memo.len(), 4);
        assert_eq!(memo.hits(), 4);
        let mut none = GreedyMemo::with_capacity(&learner, 0);
        assert_eq!(
            none.greedy(&situations[3]),
            learner.greedy_clamped(&situations[3])
        );
        assert!(none.is_empty() && none.capacity() == 0);
    }

    #[test]
    fn a_situation_of_another_problem_is_answered_as_the_learner_answers_it() {
        let (_, learner) = trained(LearnerConfig::recommended());
        let other = problem(9, 9);
        let mut memo = GreedyMemo::new(&learner);
        for f in [[8u16, 8], [7, 0], [0, 6]] {
            let s = other.situation_from_features(&f).unwrap();
            assert_eq!(memo.greedy(&s), learner.greedy_clamped(&s));
            assert_eq!(memo.greedy(&s), learner.greedy_clamped(&s));
        }
    }
}
