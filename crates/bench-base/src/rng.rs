//! The random-number generator of the harness and the derivation of every seed from one master seed.
//!
//! Every random draw of the harness comes from [`BenchRng`], a portable, named generator (`Xoshiro256PlusPlus` of `rand`),
//! so a seed gives the same numbers on every platform and in every version that keeps the algorithm.
//! Run seeds are derived from the master seed with SplitMix64, which is simple enough to be re-implemented anywhere.

/// The generator used for every random draw of the harness.
pub type BenchRng = rand::rngs::Xoshiro256PlusPlus;

/// The generator's name as recorded in reports.
pub const GENERATOR: &str = "Xoshiro256PlusPlus (rand 0.10, seed_from_u64)";

/// One step of SplitMix64: advances `state` and returns the next output.
pub fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seeds of one training run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct RunSeeds {
    /// The run's seed, derived from the master seed.
    pub seed: u64,
    /// Seed of the run's training reference stream.
    pub reference_seed: u64,
    /// Seed of the learner's generator (exploration and equations 1–2).
    pub learner_seed: u64,
}

/// The seeds of run `k` (0-based) of a protocol with master seed `master`.
///
/// Run `k`'s seed is the `k`-th SplitMix64 output from state `master`; the reference and learner seeds are the first two SplitMix64 outputs from the run's seed.
/// Every learner configuration uses the same run seeds, so run `k` of each sees the same training stream.
pub fn run_seeds(master: u64, k: usize) -> RunSeeds {
    let mut state = master;
    let mut seed = 0;
    for _ in 0..=k {
        seed = splitmix64(&mut state);
    }
    let mut sub = seed;
    let reference_seed = splitmix64(&mut sub);
    let learner_seed = splitmix64(&mut sub);
    RunSeeds {
        seed,
        reference_seed,
        learner_seed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_first_outputs() {
        // Reference values of SplitMix64 from state 0 (Vigna's reference implementation).
        let mut s = 0;
        assert_eq!(splitmix64(&mut s), 0xE220_A839_7B1D_CDAF);
        assert_eq!(splitmix64(&mut s), 0x6E78_9E6A_A1B9_65F4);
    }

    #[test]
    fn run_seeds_are_distinct() {
        let seeds: Vec<_> = (0..10).map(|k| run_seeds(2005, k)).collect();
        for (i, a) in seeds.iter().enumerate() {
            for b in &seeds[i + 1..] {
                assert_ne!(a.seed, b.seed);
            }
            assert_ne!(a.reference_seed, a.learner_seed);
        }
    }
}
