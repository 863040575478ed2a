//! The tile coder's invariants: one slot per tiling, shared slots for near inputs, none for far ones,
//! and slots that are the same in every process and on every platform.

use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use rl_baselines::{Dimension, MAX_SLOTS, StepError, TileCoder, TilingConfig};

const TILINGS: usize = 8;

/// Three dimensions over different ranges, 10 tiles each, hashed into the largest table, 2^31 slots, so that
/// hash collisions (probability 2^-31 for each pair of distinct tiles) do not blur what the tiles share.
fn coder() -> TileCoder {
    let d = |low: f64, high: f64| Dimension {
        low,
        high,
        tiles: 10,
    };
    TileCoder::new(&TilingConfig {
        dimensions: vec![d(-1.0, 1.0), d(-5.0, 5.0), d(0.0, 0.01)],
        tilings: TILINGS,
        slots: MAX_SLOTS,
    })
    .unwrap()
}

fn tiles(c: &TileCoder, x: &[f64]) -> Vec<usize> {
    let mut out = vec![0; c.tilings()];
    c.tiles(x, &mut out).unwrap();
    out
}

fn random_input(rng: &mut Xoshiro256PlusPlus) -> [f64; 3] {
    [
        rng.random_range(-1.0..1.0),
        rng.random_range(-5.0..5.0),
        rng.random_range(0.0..0.01),
    ]
}

fn shared(a: &[usize], b: &[usize]) -> usize {
    a.iter().filter(|s| b.contains(s)).count()
}

#[test]
fn each_input_activates_exactly_one_distinct_slot_per_tiling() {
    let c = coder();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    for _ in 0..2000 {
        let mut t = tiles(&c, &random_input(&mut rng));
        assert_eq!(t.len(), TILINGS);
        t.sort_unstable();
        t.dedup();
        assert_eq!(t.len(), TILINGS);
        assert!(t.iter().all(|&s| s < c.slots()));
    }
}

#[test]
fn inputs_closer_than_a_tile_over_tilings_share_all_but_one_slot() {
    let c = coder();
    let widths = [0.2, 1.0, 0.001];
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
    for _ in 0..2000 {
        let x = random_input(&mut rng);
        for (d, w) in widths.iter().enumerate() {
            let mut y = x;
            y[d] += 0.99 * w / TILINGS as f64;
            if y[d] > [1.0, 5.0, 0.01][d] {
                continue;
            }
            let n = shared(&tiles(&c, &x), &tiles(&c, &y));
            assert!(n >= TILINGS - 1, "dimension {d}: {x:?} and {y:?} share {n}");
        }
    }
}

#[test]
fn inputs_farther_than_a_tile_along_a_dimension_share_no_slot() {
    let c = coder();
    let widths = [0.2, 1.0, 0.001];
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    for _ in 0..2000 {
        let x = random_input(&mut rng);
        for (d, w) in widths.iter().enumerate() {
            let mut y = x;
            y[d] -= 1.01 * w;
            if y[d] < [-1.0, -5.0, 0.0][d] {
                continue;
            }
            let n = shared(&tiles(&c, &x), &tiles(&c, &y));
            assert_eq!(n, 0, "dimension {d}: {x:?} and {y:?}");
        }
    }
}

#[test]
fn sharing_falls_linearly_with_distance() {
    // Along one dimension, inputs k/8 of a tile apart share 8 - k of the 8 tilings.
    let c = coder();
    let x = [0.013, 0.3, 0.004];
    for k in 0..=8 {
        let y = [x[0] + k as f64 * 0.2 / 8.0 + 1e-9, x[1], x[2]];
        let n = shared(&tiles(&c, &x), &tiles(&c, &y));
        assert!(
            n == 8 - k || n + 1 == 8 - k,
            "{k}/8 of a tile apart: {n} shared"
        );
    }
}

#[test]
fn slots_are_fixed_across_processes_and_platforms() {
    // Pinned values: a change of the hash, the offsets or the quantisation changes them.
    let c = coder();
    assert_eq!(tiles(&c, &[0.1, -2.0, 0.005]), EXPECTED);
    assert_eq!(tiles(&coder(), &[0.1, -2.0, 0.005]), EXPECTED);
}

const EXPECTED: [usize; TILINGS] = [
    223_275_382,
    359_611_065,
    1_127_716_923,
    1_491_435_381,
    1_733_596_028,
    822_390_510,
    556_494_924,
    449_562_222,
];

#[test]
fn bad_inputs_are_named() {
    let c = coder();
    let mut out = vec![0; TILINGS];
    match c.tiles(&[0.0, f64::NAN, 0.0], &mut out) {
        Err(StepError::NonFinite { what, value }) => assert!(what == "input[1]" && value.is_nan()),
        other => panic!("expected a NonFinite error, got {other:?}"),
    }
    assert_eq!(
        c.tiles(&[0.0, 0.0], &mut out),
        Err(StepError::WrongLength {
            what: "input",
            got: 2,
            expected: 3
        })
    );
    assert!(matches!(
        c.tiles(&[0.0; 3], &mut out[..3]),
        Err(StepError::WrongLength {
            what: "tile buffer",
            ..
        })
    ));
}
