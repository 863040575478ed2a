//! Tile coding: several offset grids over a box of inputs, hashed into a fixed number of slots
//! (Sutton & Barto 2018, section 9.5.4).

use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, StepError, count_in, finite};

/// The largest number of slots of a tile coder's table.
pub const MAX_SLOTS: usize = 1 << 31;

/// One input dimension of a tile coder: its range and the number of tiles that cover it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dimension {
    /// The lower end of the range, in the input's unit. Inputs below it are clamped to it.
    pub low: f64,
    /// The upper end of the range, in the input's unit. Inputs above it are clamped to it.
    pub high: f64,
    /// The number of tiles of one tiling across the range, in [1, 65536]; a tile is `(high − low) / tiles` wide.
    pub tiles: usize,
}

/// The shape of a tile coder.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TilingConfig {
    /// The input dimensions, 1 to 16.
    pub dimensions: Vec<Dimension>,
    /// The number of tilings, each offset from the others, in [1, 1024].
    /// Sutton & Barto recommend a power of two at least four times the number of dimensions.
    pub tilings: usize,
    /// The number of slots the tiles are hashed into, in [1, 2³¹].
    pub slots: usize,
}

/// A tile coder: maps an input vector to one slot per tiling.
///
/// Tiling `t` (0 ≤ t < n) is the grid of tile widths `wᵢ = (highᵢ − lowᵢ) / tilesᵢ`, displaced along dimension `i`
/// by `t · (2i + 1) · wᵢ / n`: the asymmetric displacement vector (1, 3, 5, …) that Sutton & Barto (2018,
/// section 9.5.4) recommend, so that the tilings do not all shift along the diagonal.
/// An input, clamped to the box, is quantised to `qᵢ = ⌊(xᵢ − lowᵢ) n / wᵢ⌋` and lies in the tile of integer
/// coordinates `cᵢ = ⌊(qᵢ + t (2i + 1)) / n⌋` of tiling `t`, as in Sutton's `tiles3`.
/// Each tiling covers `tilesᵢ + 1` tiles per dimension.
///
/// The words `(t, c₀, c₁, …)` are hashed into a slot in `[0, slots)` by a fixed, portable function:
/// `h ← splitmix64(h ⊕ word)` for each word from `h = 0x243F6A8885A308D3`, then the slot `⌊h · slots / 2⁶⁴⌋`.
/// splitmix64 is Steele, Lea and Flood's finaliser (2014) with the golden-ratio increment.
/// The slots are the same on every platform, process and run.
///
/// # Examples
///
/// ```
/// use rl_baselines::{Dimension, TileCoder, TilingConfig};
///
/// let coder = TileCoder::new(&TilingConfig {
///     dimensions: vec![Dimension { low: 0.0, high: 1.0, tiles: 10 }],
///     tilings: 8,
///     slots: 4096,
/// })
/// .unwrap();
/// let mut here = [0; 8];
/// let mut near = [0; 8];
/// coder.tiles(&[0.50], &mut here).unwrap();
/// coder.tiles(&[0.51], &mut near).unwrap();
/// // 0.01 is a tenth of a tile: the two inputs differ in at most one tiling.
/// assert!(here.iter().zip(&near).filter(|(a, b)| a == b).count() >= 7);
/// ```
///
/// # References
///
/// R. S. Sutton and A. G. Barto (2018), *Reinforcement Learning: An Introduction*, 2nd ed., section 9.5.4;
/// G. L. Steele, D. Lea and C. H. Flood (2014), "Fast splittable pseudorandom number generators", OOPSLA.
#[derive(Debug, Clone, PartialEq)]
pub struct TileCoder {
    config: TilingConfig,
    /// `n / wᵢ` for each dimension: input units to quantisation steps.
    scale: Vec<f64>,
}

impl TileCoder {
    /// The tile coder of `config`.
    ///
    /// # Errors
    ///
    /// [`ConfigError`] naming the first bad field (`tiling.dimensions[i].low`, `….tiles`, `tiling.tilings`,
    /// `tiling.slots`, …), its value and its allowed range.
    pub fn new(config: &TilingConfig) -> Result<Self, ConfigError> {
        count_in(
            "tiling.dimensions.len",
            config.dimensions.len(),
            1,
            16,
            "[1, 16]",
        )?;
        count_in("tiling.tilings", config.tilings, 1, 1024, "[1, 1024]")?;
        count_in("tiling.slots", config.slots, 1, MAX_SLOTS, "[1, 2^31]")?;
        let mut scale = Vec::with_capacity(config.dimensions.len());
        for (i, d) in config.dimensions.iter().enumerate() {
            let field = format!("tiling.dimensions[{i}]");
            for (end, value) in [("low", d.low), ("high", d.high)] {
                if !value.is_finite() {
                    return Err(ConfigError::OutOfRange {
                        field: format!("{field}.{end}"),
                        value,
                        range: "finite",
                    });
                }
            }
            if d.low >= d.high {
                return Err(ConfigError::EmptyRange {
                    field,
                    low: d.low,
                    high: d.high,
                });
            }
            count_in(&format!("{field}.tiles"), d.tiles, 1, 1 << 16, "[1, 65536]")?;
            let width = (d.high - d.low) / d.tiles as f64;
            scale.push(config.tilings as f64 / width);
        }
        Ok(Self {
            config: config.clone(),
            scale,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &TilingConfig {
        &self.config
    }

    /// The number of tilings: the number of slots each input activates.
    pub fn tilings(&self) -> usize {
        self.config.tilings
    }

    /// The number of slots.
    pub fn slots(&self) -> usize {
        self.config.slots
    }

    /// The number of input dimensions.
    pub fn dimensions(&self) -> usize {
        self.config.dimensions.len()
    }

    /// Writes the slot of each tiling for `input` into `out` (`out[t]` for tiling `t`).
    ///
    /// # Errors
    ///
    /// [`StepError::WrongLength`] when `input` or `out` has the wrong length, [`StepError::NonFinite`] naming
    /// the component (`input[i]`) that is NaN or infinite.
    pub fn tiles(&self, input: &[f64], out: &mut [usize]) -> Result<(), StepError> {
        let dims = self.dimensions();
        if input.len() != dims {
            return Err(StepError::WrongLength {
                what: "input",
                got: input.len(),
                expected: dims,
            });
        }
        if out.len() != self.tilings() {
            return Err(StepError::WrongLength {
                what: "tile buffer",
                got: out.len(),
                expected: self.tilings(),
            });
        }
        let mut quantised = [0u64; 16];
        for (i, (&x, d)) in input.iter().zip(&self.config.dimensions).enumerate() {
            finite(|| format!("input[{i}]"), x)?;
            let clamped = x.clamp(d.low, d.high);
            quantised[i] = ((clamped - d.low) * self.scale[i]).floor().max(0.0) as u64;
        }
        let n = self.tilings() as u64;
        for (t, slot) in out.iter_mut().enumerate() {
            let t = t as u64;
            let mut h = hash_word(HASH_SEED, t);
            for (i, &q) in quantised[..dims].iter().enumerate() {
                let coordinate = (q + t * (2 * i as u64 + 1)) / n;
                h = hash_word(h, coordinate);
            }
            *slot = reduce(h, self.slots());
        }
        Ok(())
    }
}

/// The hash's starting state (the first fractional digits of π).
const HASH_SEED: u64 = 0x243F_6A88_85A3_08D3;

/// One step of the tile hash: `splitmix64(h ⊕ word)`.
#[inline]
fn hash_word(h: u64, word: u64) -> u64 {
    let mut z = (h ^ word).wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// `⌊h · n / 2⁶⁴⌋`: a hash onto `[0, n)` without a division (Lemire 2019).
#[inline]
fn reduce(h: u64, n: usize) -> usize {
    ((u128::from(h) * n as u128) >> 64) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_d(tiles: usize, tilings: usize) -> TilingConfig {
        TilingConfig {
            dimensions: vec![Dimension {
                low: 0.0,
                high: 1.0,
                tiles,
            }],
            tilings,
            slots: 1 << 20,
        }
    }

    #[test]
    fn reduce_covers_the_range() {
        assert_eq!(reduce(0, 10), 0);
        assert_eq!(reduce(u64::MAX, 10), 9);
        assert_eq!(reduce(1 << 63, 10), 5);
    }

    #[test]
    fn bad_tilings_name_the_field() {
        let mut c = one_d(4, 8);
        c.dimensions[0].high = -1.0;
        let err = TileCoder::new(&c).unwrap_err().to_string();
        assert!(
            err.contains("tiling.dimensions[0]: low = 0 must be below high = -1"),
            "{err}"
        );
        type Case = (fn(&mut TilingConfig), &'static str);
        let cases: &[Case] = &[
            (|c| c.tilings = 0, "tiling.tilings = 0"),
            (|c| c.slots = 0, "tiling.slots = 0"),
            (
                |c| c.dimensions[0].tiles = 0,
                "tiling.dimensions[0].tiles = 0",
            ),
            (
                |c| c.dimensions[0].low = f64::NAN,
                "tiling.dimensions[0].low = NaN",
            ),
            (|c| c.dimensions.clear(), "tiling.dimensions.len = 0"),
        ];
        for (edit, expect) in cases {
            let mut c = one_d(4, 8);
            edit(&mut c);
            let err = TileCoder::new(&c).unwrap_err().to_string();
            assert!(err.contains(expect), "{err:?} lacks {expect:?}");
        }
    }

    #[test]
    fn a_single_tiling_is_a_grid() {
        // One tiling of 4 tiles on [0, 1): inputs in the same quarter share their slot, others do not.
        let coder = TileCoder::new(&one_d(4, 1)).unwrap();
        let slot = |x: f64| {
            let mut out = [0];
            coder.tiles(&[x], &mut out).unwrap();
            out[0]
        };
        assert_eq!(slot(0.26), slot(0.49));
        assert_ne!(slot(0.24), slot(0.26));
        // Clamped: inputs outside the range land in the edge tiles.
        assert_eq!(slot(-3.0), slot(0.0));
        assert_eq!(slot(7.0), slot(1.0));
    }
}
