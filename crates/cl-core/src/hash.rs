//! A fixed, portable hasher for the rule index.
//!
//! `std`'s default `RandomState` is seeded per process, so the iteration order of a `HashMap` built with it
//! differs from run to run.
//! The rule index never iterates its maps for a decision or an output, but a fixed hasher also makes every
//! memory layout and timing reproducible, and it is faster for the `u64` keys used here.

use std::hash::{BuildHasher, Hasher};

/// A `BuildHasher` whose hashers start from a fixed state: the same key hashes the same in every process.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct FixedState;

impl BuildHasher for FixedState {
    type Hasher = SplitMixHasher;
    #[inline]
    fn build_hasher(&self) -> SplitMixHasher {
        SplitMixHasher(0x243F_6A88_85A3_08D3)
    }
}

/// Folds written words with the splitmix64 finalizer (full avalanche, so both the low bits used for the
/// bucket and the high bits used for the control byte are well mixed).
#[derive(Debug, Clone, Copy)]
pub(crate) struct SplitMixHasher(u64);

#[inline]
pub(crate) fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Hasher for SplitMixHasher {
    #[inline]
    fn finish(&self) -> u64 {
        self.0
    }
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
    }
    #[inline]
    fn write_u64(&mut self, i: u64) {
        self.0 = splitmix64(self.0 ^ i);
    }
}

/// A `HashMap` with the fixed hasher.
pub(crate) type FixedMap<K, V> = std::collections::HashMap<K, V, FixedState>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_key_same_hash_pinned() {
        // Pinned values: a change here changes every index layout (not the decisions, which never depend on it).
        // splitmix64's first output from state 0 (the published reference value).
        assert_eq!(splitmix64(0), 0xE220_A839_7B1D_CDAF);
        // A u64 key hashes to splitmix64 of the fixed seed xor the key, the same in every process (no random state).
        let h = |k: u64| FixedState.hash_one(k);
        const SEED: u64 = 0x243F_6A88_85A3_08D3;
        assert_eq!(h(0), splitmix64(SEED));
        assert_eq!(h(12_345), splitmix64(SEED ^ 12_345));
        // Keys that differ only in high bits (packed feature indices) spread over the low bits the map uses.
        let low: std::collections::HashSet<u64> = (0..1024u64).map(|k| h(k << 40) & 1023).collect();
        assert!(low.len() > 600, "{} distinct low-bit patterns", low.len());
    }
}
