//! ε-greedy action selection over a slice of action values, and the successor of a transition.

use rand::{Rng, RngExt};

/// What follows a transition: another state (or state–action pair) to bootstrap from, or the end of the episode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Successor<T> {
    /// The episode goes on from this successor; its value is bootstrapped.
    Continue(T),
    /// The transition ends the episode: the target is the reward alone.
    Terminal,
}

/// The first action of greatest value (the lowest index among ties); `values` must not be empty.
pub(crate) fn argmax_first(values: &[f64]) -> usize {
    let mut best = 0;
    for (a, &v) in values.iter().enumerate().skip(1) {
        if v > values[best] {
            best = a;
        }
    }
    best
}

/// An ε-greedy choice among `values.len()` actions.
///
/// With probability `epsilon` a uniformly random action, otherwise an action of greatest value, ties broken
/// uniformly at random (so that a table of equal initial values does not favour the first action).
/// The random stream: one uniform `f64` when `epsilon > 0`, then one uniform index when exploring or when
/// several actions tie; nothing else.
/// `values` must not be empty.
///
/// # Examples
///
/// ```
/// use rand::SeedableRng;
/// use rand::rngs::Xoshiro256PlusPlus;
/// use rl_baselines::epsilon_greedy;
///
/// let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
/// assert_eq!(epsilon_greedy(&[0.0, 2.0, 1.0], 0.0, &mut rng), 1);
/// ```
pub fn epsilon_greedy<R: Rng + ?Sized>(values: &[f64], epsilon: f64, rng: &mut R) -> usize {
    if epsilon > 0.0 && rng.random::<f64>() < epsilon {
        return rng.random_range(0..values.len());
    }
    let best = values[argmax_first(values)];
    let ties = values.iter().filter(|&&v| v == best).count();
    if ties == 1 {
        return argmax_first(values);
    }
    let pick = rng.random_range(0..ties);
    values
        .iter()
        .enumerate()
        .filter(|&(_, &v)| v == best)
        .nth(pick)
        .map_or(0, |(a, _)| a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::Xoshiro256PlusPlus;

    #[test]
    fn greedy_picks_the_largest_and_the_first_of_ties() {
        assert_eq!(argmax_first(&[1.0, 3.0, 3.0, 2.0]), 1);
        assert_eq!(argmax_first(&[5.0]), 0);
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        for _ in 0..100 {
            assert_eq!(epsilon_greedy(&[1.0, 3.0, 2.0], 0.0, &mut rng), 1);
        }
    }

    #[test]
    fn ties_are_broken_among_the_best_only_and_evenly() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(4);
        let mut counts = [0usize; 4];
        for _ in 0..4000 {
            counts[epsilon_greedy(&[1.0, 3.0, 0.0, 3.0], 0.0, &mut rng)] += 1;
        }
        assert_eq!(counts[0] + counts[2], 0);
        assert!(counts[1] > 1800 && counts[3] > 1800, "{counts:?}");
    }

    #[test]
    fn exploration_happens_at_rate_epsilon() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(5);
        let n = 20_000;
        // With epsilon = 0.3 over 4 actions, the worse actions are chosen with probability 0.3 * 3/4.
        let off = (0..n)
            .filter(|_| epsilon_greedy(&[0.0, 1.0, 0.0, 0.0], 0.3, &mut rng) != 1)
            .count();
        let rate = off as f64 / n as f64;
        assert!((rate - 0.225).abs() < 0.015, "{rate}");
    }
}
