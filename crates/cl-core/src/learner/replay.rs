//! Experience replay (ours, `replay` section): a bounded buffer of transitions, some of which are learned again
//! after each learning step with the current winners' values in their target. A replayed transition moves q only.

use cl_stats::Estimate;
use rand::Rng;

use super::specific::{Specific, winner_value};
use super::winners::{ActionWinner, Competitor, search, searches_store};
use super::{Learner, index};
use crate::TargetWinner;
use crate::config::ReplayParams;

/// The transitions of a replay batch read from the buffer at once.
const REPLAY_BATCH: usize = 4;

/// One transition as the learner saw it: the packed keys of its situations, the action and the reward.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Transition {
    /// The situation's key.
    pub key: u64,
    /// The action executed.
    pub action: u16,
    /// The reward received.
    pub reward: f64,
    /// The next situation's key; `None` for a terminal transition.
    pub next: Option<u64>,
}

/// A ring buffer of at most `capacity` transitions; when full, each new transition overwrites the oldest.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct ReplayBuffer {
    /// The transitions, in slot order.
    slots: Vec<Transition>,
    /// The slot written next once the buffer is full (the oldest transition).
    head: usize,
}

impl ReplayBuffer {
    /// A buffer with these slots and this head (as saved); `None` if the head is not a slot of a full buffer
    /// (or not 0 for a buffer that is not full) or there are more slots than `capacity`.
    pub(crate) fn from_slots(
        mut slots: Vec<Transition>,
        head: usize,
        capacity: usize,
    ) -> Option<Self> {
        let full = slots.len() == capacity;
        let head_ok = if full { head < capacity } else { head == 0 };
        if slots.len() > capacity || !head_ok {
            return None;
        }
        if !slots.is_empty() {
            // Allocated as `push` allocates it, the whole capacity at once: a restored learner holds (and reports in
            // `memory_bytes`) what the learner it was saved from does.
            slots.reserve_exact(capacity - slots.len());
        }
        Some(ReplayBuffer { slots, head })
    }

    /// Stores `t`, overwriting the oldest transition when `capacity` are held.
    pub(crate) fn push(&mut self, t: Transition, capacity: usize) {
        if self.slots.capacity() == 0 {
            // One allocation of the whole buffer: no growth by doubling past the capacity.
            self.slots.reserve_exact(capacity);
        }
        if self.slots.len() < capacity {
            self.slots.push(t);
        } else {
            self.slots[self.head] = t;
            self.head = (self.head + 1) % capacity;
        }
    }

    /// The number of transitions held.
    pub(crate) fn len(&self) -> usize {
        self.slots.len()
    }

    /// The transitions in slot order.
    pub(crate) fn slots(&self) -> &[Transition] {
        &self.slots
    }

    /// The slot written next once full.
    pub(crate) fn head(&self) -> usize {
        self.head
    }

    /// Bytes held by the buffer (by capacity).
    pub(crate) fn heap_bytes(&self) -> usize {
        self.slots.capacity() * std::mem::size_of::<Transition>()
    }
}

/// A replayed transition's buffers. The last target's winner candidates and competing rules stay in the learner's
/// own scratch buffers, where the next `select` reuses them.
/// Experience replay's state: its checked section, the buffer and the buffers of a replayed transition.
#[derive(Debug, Clone)]
pub(crate) struct Replayer {
    /// The replay section.
    params: ReplayParams,
    /// The transitions.
    pub(crate) buffer: ReplayBuffer,
    /// The buffers of a replayed transition, apart from those whose contents the next `select` reuses.
    scratch: ReplayScratch,
}

impl Replayer {
    /// An empty buffer for `actions` actions.
    pub(crate) fn new(params: ReplayParams, actions: usize) -> Self {
        Replayer {
            params,
            buffer: ReplayBuffer::default(),
            scratch: ReplayScratch::new(actions),
        }
    }
}

#[derive(Debug, Clone)]
struct ReplayScratch {
    active: Vec<u32>,
    cands: Vec<ActionWinner>,
    comp: Vec<Competitor>,
    /// The winners of the most-specific search, one per action.
    specific: Vec<Specific>,
}

impl ReplayScratch {
    fn new(actions: usize) -> Self {
        ReplayScratch {
            active: Vec::new(),
            cands: vec![ActionWinner::EMPTY; actions],
            comp: Vec::new(),
            specific: vec![Specific::EMPTY; actions],
        }
    }
}

impl Learner {
    /// Stores the transition just learned and, after every `replay.every`-th learning step (by the learner's
    /// step count), replays `replay.per_step` transitions drawn uniformly (with replacement) from the buffer, the
    /// new one included.
    pub(super) fn remember_and_replay<R: Rng + ?Sized>(
        &mut self,
        replayer: &mut Replayer,
        key: u64,
        action: u16,
        reward: f64,
        next: Option<u64>,
        rng: &mut R,
    ) {
        let p = replayer.params;
        let t = Transition {
            key,
            action,
            reward,
            next,
        };
        replayer.buffer.push(t, p.capacity);
        if !self.step.is_multiple_of(p.every) {
            return;
        }
        if !self.replay_draws() {
            // The replayed targets draw nothing, so the slots can be drawn first: the transitions of a batch are
            // read together (their cache misses overlap) and the random stream is the same.
            let mut left = p.per_step as usize;
            while left > 0 {
                let mut batch = [t; REPLAY_BATCH];
                let len = left.min(REPLAY_BATCH);
                for b in &mut batch[..len] {
                    *b = replayer.buffer.slots()[index(rng, replayer.buffer.len())];
                }
                for b in &batch[..len] {
                    self.replay_one(&mut replayer.scratch, *b, p.rate, rng);
                }
                left -= len;
            }
            return;
        }
        for _ in 0..p.per_step {
            let t = replayer.buffer.slots()[index(rng, replayer.buffer.len())];
            self.replay_one(&mut replayer.scratch, t, p.rate, rng);
        }
    }

    /// Whether a replayed target may draw: unless its winners are [`TargetWinner::Deterministic`].
    fn replay_draws(&self) -> bool {
        self.config.params.target.winner != TargetWinner::Deterministic
    }

    /// Learns `t` again: its target (equation 3) with the current winners of its next situation, and each used rule
    /// with a sample moved towards it by `rate` / (1 + n), q only (n and e² unchanged). Neither the rule set nor
    /// any sample count changes, so the cached active rules and their classification stay valid.
    fn replay_one<R: Rng + ?Sized>(
        &mut self,
        scratch: &mut ReplayScratch,
        t: Transition,
        rate: f64,
        rng: &mut R,
    ) {
        let best = match t.next {
            Some(next) => self.replay_best(scratch, next, rng),
            None => f64::NEG_INFINITY,
        };
        let target = self.discounted(t.reward, best);
        let mut active = std::mem::take(&mut scratch.active);
        self.store
            .active_with_action(t.key, self.problem.key_bits_all(), t.action, &mut active);
        for &id in &active {
            if self.store.hot()[id as usize].n == 0 {
                continue;
            }
            let est = self.store.rules()[id as usize].est;
            let alpha = rate / (1.0 + f64::from(est.n()));
            let q = est.q() + alpha * (target - est.q());
            if let Ok(moved) = Estimate::from_parts(q, est.e2(), est.n()) {
                self.store.set_estimate(id, moved);
            }
        }
        self.counters.replayed += 1;
        scratch.active = active;
    }

    /// The max over actions of the q of the winners in the situation `next` (equation 3's second term), −∞ when no
    /// winner has a sample; the deterministic most-specific winners come from the search of `specific`.
    fn replay_best<R: Rng + ?Sized>(
        &mut self,
        scratch: &mut ReplayScratch,
        next: u64,
        rng: &mut R,
    ) -> f64 {
        let p = &self.config.params.selection;
        if searches_store(p.winner) && !self.replay_draws() {
            let mut winners = std::mem::take(&mut scratch.specific);
            let bits = self.problem.key_bits_all();
            search(
                p.winner,
                &self.store,
                next,
                bits,
                p.min_samples,
                &mut winners,
            );
            let rules = self.store.rules();
            let best = winners.iter().fold(f64::NEG_INFINITY, |best, c| {
                best.max(winner_value(rules, c.rule, c.fallback, c.fallback_n, 0.0))
            });
            scratch.specific = winners;
            return best;
        }
        let mut active = std::mem::take(&mut scratch.active);
        self.store
            .active(next, self.problem.key_bits_all(), &mut active);
        self.swap_replay_scratch(scratch);
        let best = self.best_winner_value(&active, rng);
        self.swap_replay_scratch(scratch);
        scratch.active = active;
        best
    }

    /// Exchanges the winner buffers of the learner's scratch with replay's.
    fn swap_replay_scratch(&mut self, scratch: &mut ReplayScratch) {
        std::mem::swap(&mut self.scratch.cands, &mut scratch.cands);
        std::mem::swap(&mut self.scratch.comp, &mut scratch.comp);
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand::rngs::Xoshiro256PlusPlus;

    use crate::{Detector, Learner, LearnerConfig, Problem, Replay};

    #[test]
    fn a_transition_takes_40_bytes_and_the_buffer_its_capacity() {
        assert_eq!(std::mem::size_of::<super::Transition>(), 40);
        let mut b = super::ReplayBuffer::default();
        let t = super::Transition {
            key: 1,
            action: 0,
            reward: 0.0,
            next: None,
        };
        for _ in 0..30 {
            b.push(t, 20);
        }
        assert_eq!((b.len(), b.head(), b.heap_bytes()), (20, 10, 20 * 40));
    }

    #[test]
    fn the_used_rules_of_an_action_are_the_active_rules_with_that_action() {
        let p = Problem::new(
            vec![
                Detector::uniform("x", 3, 0.0, 3.0).unwrap(),
                Detector::uniform("y", 2, 0.0, 2.0).unwrap(),
            ],
            vec!["a".into(), "b".into(), "c".into()],
            &[],
        )
        .unwrap();
        let mut c = LearnerConfig::recommended();
        c.generation.min_samples = 1;
        let mut l = Learner::new(p.clone(), c.check().unwrap());
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(4);
        let s = |x: f64, y: f64| p.situation(&[x, y]).unwrap();
        for k in 0..300 {
            let (x, y) = ((k % 3) as f64, (k / 3 % 2) as f64);
            let a = l.select(&s(x, y), &mut rng).unwrap();
            l.learn(&s(x, y), a, x - y, &s(y, x % 2.0), &mut rng)
                .unwrap();
        }
        assert!(l.census().by_order.get(&2).is_some_and(|&n| n > 0));
        let (mut all, mut some) = (Vec::new(), Vec::new());
        for x in 0..3 {
            for y in 0..2 {
                let key = p.key(&s(f64::from(x), f64::from(y))).unwrap();
                l.store.active(key, p.key_bits_all(), &mut all);
                for a in 0..3u16 {
                    l.store
                        .active_with_action(key, p.key_bits_all(), a, &mut some);
                    let want: Vec<u32> = all
                        .iter()
                        .copied()
                        .filter(|&id| l.store.hot()[id as usize].action == a)
                        .collect();
                    assert_eq!(some, want);
                }
            }
        }
    }

    #[test]
    fn one_replayed_transition_moves_q_only() {
        let p = Problem::new(
            vec![Detector::uniform("x", 3, 0.0, 3.0).unwrap()],
            vec!["a".into(), "b".into()],
            &[],
        )
        .unwrap();
        let mut c = LearnerConfig::recommended();
        c.replay = Some(Replay::default());
        let mut l = Learner::new(p.clone(), c.check().unwrap());
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
        let s = |x: f64| p.situation(&[x]).unwrap();
        for k in 0..30 {
            let x = (k % 3) as f64;
            l.learn(&s(x), k % 2, x - 1.0, &s((x + 1.0) % 3.0), &mut rng)
                .unwrap();
        }
        let before: Vec<_> = l.store.rules().iter().map(|r| r.est).collect();
        let mut replayer = l.replay.take().unwrap();
        let t = replayer.buffer.slots()[0];
        l.replay_one(&mut replayer.scratch, t, 1.0, &mut rng);
        let mut moved = 0;
        for (b, r) in before.iter().zip(l.store.rules()) {
            assert_eq!((b.n(), b.e2().to_bits()), (r.est.n(), r.est.e2().to_bits()));
            moved += usize::from(b.q() != r.est.q());
        }
        assert!(moved > 0);
    }
}
