//! The posterior draws of equations 1 and 2, and the χ² and Student-t draws they are built on.
//!
//! Every draw takes its own `f` (the learner draws once per active rule, each rule with its own `f = n − 1`),
//! so the set-up is part of the cost of each draw: for the posterior draws (equations 1 and 2) it is read from
//! a table computed once for f ≤ 4095 by the same expressions, and computed on the spot above that.
//! The χ² draw is `2 · Γ(f/2)` by the method of Marsaglia & Tsang (2000), which needs one square root
//! and one division of set-up, one standard normal and one uniform per attempt (more than 95 % of the
//! attempts are accepted at every shape ≥ 1); χ²(1) is the square of a standard normal, and the other
//! shapes below 1 use the boost Γ(a) = Γ(a + 1) · U^{1/a}.
//! The t draw is `Z / sqrt(χ²(f) / f)` with an independent standard normal `Z`.
//! The standard normal is `rand_distr`'s ziggurat; the uniforms are drawn on the open interval (0, 1).
//! Both draws are exact: no approximation of the distributions is made at any `f`.

use rand::Rng;
use rand::distr::Open01;
use rand_distr::{Distribution, StandardNormal};

use crate::StatsError;
use crate::error::{finite, non_negative};

/// One standard normal draw.
#[inline(always)]
fn normal<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    StandardNormal.sample(rng)
}

/// One uniform draw on the open interval (0, 1).
#[inline(always)]
fn open01<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    Open01.sample(rng)
}

/// Γ(a, 1) for a shape `a ≥ 1`, by Marsaglia & Tsang (2000): d · w³ with `w` from [`marsaglia_tsang_w`].
///
/// The result is strictly positive.
#[inline]
fn gamma_large<R: Rng + ?Sized>(a: f64, rng: &mut R) -> f64 {
    let d = a - 1.0 / 3.0;
    let c = (1.0 / (9.0 * d)).sqrt();
    let w = marsaglia_tsang_w(d, c, rng);
    d * (w * w * w)
}

/// The accepted `w = 1 + c x > 0` of Marsaglia & Tsang's method, for d = a − 1/3 and c = 1/√(9d):
/// then d · w³ follows Γ(a, 1).
///
/// Inlined into every draw: the squeeze accepts most attempts (about 95 % of the learner's on the paper's task),
/// so the draw is one normal, one uniform and a few multiplications; the logarithmic test of the rest is out of
/// line ([`log_accepts`]).
#[inline(always)]
fn marsaglia_tsang_w<R: Rng + ?Sized>(d: f64, c: f64, rng: &mut R) -> f64 {
    loop {
        let x = normal(rng);
        let cx = c * x;
        if cx <= -1.0 {
            continue;
        }
        let w = 1.0 + cx;
        let u = open01(rng);
        let x2 = x * x;
        // The squeeze accepts almost every draw without a logarithm.
        if u < 1.0 - 0.0331 * x2 * x2 || log_accepts(u, x2, cx, d) {
            return w;
        }
    }
}

/// The logarithmic acceptance test of [`marsaglia_tsang_w`] for an attempt the squeeze did not accept:
/// ln u < x²/2 + d (1 − v + ln v), v = (1 + cx)³.
///
/// Written with `ln_1p` and the expansion of `1 − (1 + cx)³`, so that it keeps its relative accuracy at very
/// large shapes, where `c x` is tiny.
#[cold]
#[inline(never)]
fn log_accepts(u: f64, x2: f64, cx: f64, d: f64) -> bool {
    // 1 − v + ln v, without cancellation: 1 − (1 + cx)³ = −cx (3 + cx (3 + cx)).
    let one_minus_v = -cx * (3.0 + cx * (3.0 + cx));
    u.ln() < 0.5 * x2 + d * (one_minus_v + 3.0 * cx.ln_1p())
}

/// χ²(f) for a finite `f > 0` (not checked here).
///
/// Strictly positive for `f ≥ 2`; for `f < 2` it is zero only by underflow or,
/// at `f = 1`, when the normal draw is exactly zero.
#[inline]
fn chi_squared<R: Rng + ?Sized>(f: f64, rng: &mut R) -> f64 {
    if f >= 2.0 {
        2.0 * gamma_large(0.5 * f, rng)
    } else if f == 1.0 {
        let z = normal(rng);
        z * z
    } else {
        // Γ(a) = Γ(a + 1) · U^{1/a} for a = f/2 < 1.
        let a = 0.5 * f;
        let u = open01(rng);
        2.0 * gamma_large(a + 1.0, rng) * u.powf(1.0 / a)
    }
}

/// χ²(f) for a finite `f > 0`, redrawn in the case of an exact zero.
///
/// The t and posterior draws divide by this value: the redraw keeps them finite.
/// For `f ≥ 1` a zero has probability 2⁻⁵² or less (an exact zero of the normal draw at `f = 1`,
/// none above), so the redraw does not change the law;
/// far below one degree of freedom, where `U^{2/f}` underflows, it conditions the t draw on being finite.
#[inline]
fn chi_squared_positive<R: Rng + ?Sized>(f: f64, rng: &mut R) -> f64 {
    loop {
        let x = chi_squared(f, rng);
        if x > 0.0 {
            return x;
        }
    }
}

/// The set-up of Marsaglia & Tsang's draw for χ²(f), f ≥ 2: d = f/2 − 1/3, c = 1/√(9d),
/// the scale f / (2d) of equation 1 and the scale f / (2d n) of equation 2 (n = f + 1).
#[derive(Clone, Copy, Debug)]
struct Setup {
    d: f64,
    c: f64,
    scale: f64,
    scale_mean: f64,
}

impl Setup {
    /// The set-up for `f ≥ 2`, computed on the spot (two divisions and a square root).
    #[inline(always)]
    fn of(f: f64) -> Self {
        let s = Self::unrooted(f);
        Self { c: s.c.sqrt(), ..s }
    }

    /// [`Setup::of`] in a constant: the same expressions, the square root by [`sqrt_const`] (bit for bit
    /// `f64::sqrt`, which is correctly rounded).
    const fn of_const(f: f64) -> Self {
        let s = Self::unrooted(f);
        Self {
            c: sqrt_const(s.c),
            ..s
        }
    }

    /// The set-up for `f ≥ 2` with `c` still squared (c² = 1/(9d)).
    #[inline(always)]
    const fn unrooted(f: f64) -> Self {
        let a = 0.5 * f;
        let d = a - 1.0 / 3.0;
        let inv_d = 1.0 / d;
        let scale = 0.5 * f * inv_d;
        Self {
            d,
            c: inv_d * (1.0 / 9.0),
            scale,
            scale_mean: scale / (f + 1.0),
        }
    }

    /// The unused entries of [`SETUPS`] (f = 0, 1).
    const ZERO: Self = Self {
        d: 0.0,
        c: 0.0,
        scale: 0.0,
        scale_mean: 0.0,
    };
}

/// The correctly rounded square root of a positive, normal, finite `x`, in a constant (`f64::sqrt` is not a
/// `const fn`): ⌊√(m · 2⁵⁶)⌋ of the mantissa `m` (with the exponent made even) in integers, which has the 53 bits
/// of the result and two more, rounded to nearest with the remainder as the sticky bit.
const fn sqrt_const(x: f64) -> f64 {
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i64;
    let mantissa = (bits & ((1u64 << 52) - 1)) | (1u64 << 52);
    // x = m · 2^e with e even.
    let mut e = biased - 1023 - 52;
    let mut m = mantissa as u128;
    if e & 1 != 0 {
        m <<= 1;
        e -= 1;
    }
    // √x = √(m · 2⁵⁶) · 2^(e/2 − 28), and ⌊√(m · 2⁵⁶)⌋ lies in [2⁵⁴, 2⁵⁵).
    let big = m << 56;
    let r = big.isqrt();
    let exact = r * r == big;
    let mut r53 = (r >> 2) as u64;
    let low = (r & 3) as u64;
    // To nearest, ties to even (a square root is never exactly halfway, but the rule is the general one).
    if low > 2 || (low == 2 && (!exact || r53 & 1 == 1)) {
        r53 += 1;
    }
    let mut exponent = e / 2 - 26;
    if r53 == 1u64 << 53 {
        r53 >>= 1;
        exponent += 1;
    }
    f64::from_bits((((exponent + 52 + 1023) as u64) << 52) | (r53 & ((1u64 << 52) - 1)))
}

/// Largest number of degrees of freedom whose [`Setup`] is precomputed (a table of 128 KiB, computed at compile time).
///
/// Most of the learner's rules have few samples (f = n − 1 small), but the ones that win most are sampled
/// hundreds to thousands of times; above this the set-up is computed per draw (two divisions and a square root).
const TABLE_MAX_F: u64 = 4095;

/// [`Setup::of`] for f = 0 … [`TABLE_MAX_F`], computed at compile time by the same expressions
/// ([`Setup::of_const`], so bit for bit the same); entries 0 and 1 are unused.
///
/// A constant array, so that a draw reads its set-up at a fixed address, with no check of a lazy initialization,
/// and the index (checked against the table's range by the caller) needs no second check.
static SETUPS: [Setup; TABLE_MAX_F as usize + 1] = {
    let mut table = [Setup::ZERO; TABLE_MAX_F as usize + 1];
    let mut f = 2;
    while f < table.len() {
        table[f] = Setup::of_const(f as f64);
        f += 1;
    }
    table
};

/// sqrt(k2 · scale / (2 d w³ / f)) = sqrt(k2 · scale) / (w √w) with `w` from the Marsaglia–Tsang draw of `s`,
/// or its square `k2 · scale / w³` when `SQUARE` (no square root).
///
/// With `scale` = f/(2d) this is sqrt(k2 · f / χ²(f)); see [`root_k2_f_over_chi_squared`].
#[inline(always)]
fn root_large<const SQUARE: bool, R: Rng + ?Sized>(
    s: &Setup,
    scale: f64,
    k2: f64,
    rng: &mut R,
) -> f64 {
    let kk = k2 * scale;
    if SQUARE {
        let w = marsaglia_tsang_w(s.d, s.c, rng);
        return kk / (w * w * w);
    }
    let k = if kk.is_finite() {
        kk.sqrt()
    } else {
        k2.sqrt() * scale.sqrt()
    };
    let w = marsaglia_tsang_w(s.d, s.c, rng);
    k / (w * w.sqrt())
}

/// sqrt(k2 · f / χ²(f)) for a finite `f > 0` and a finite `k2 ≥ 0`: the common core of equations 1 and 2;
/// with `SQUARE`, its square `k2 · f / χ²(f)` from the same draw, without square roots.
///
/// The root is finite, and positive for `k2 > 0` (an exact zero of χ² is redrawn, as in [`chi_squared_positive`]);
/// the square is positive too, and `+∞` only where `k2 · f / χ²` overflows (`k2` near `f64::MAX`).
/// It consumes the random stream exactly as `chi_squared_positive(f)` does and equals
/// `(k2 * f / chi_squared_positive(f)).sqrt()` up to rounding, but it is arranged so that little
/// arithmetic waits on the random draw:
/// for f ≥ 2, χ² = 2 d w³ with w = 1 + c x from the Marsaglia–Tsang draw, so the result is K / (w √w)
/// with K = sqrt(k2 · f / (2d)) computed from `f` alone, alongside the normal draw;
/// for f = 1, χ² = z², so the result is sqrt(k2) / |z|.
#[inline]
fn root_k2_f_over_chi_squared<const SQUARE: bool, R: Rng + ?Sized>(
    f: f64,
    k2: f64,
    rng: &mut R,
) -> f64 {
    if f >= 2.0 {
        let s = Setup::of(f);
        root_large::<SQUARE, R>(&s, s.scale, k2, rng)
    } else if f == 1.0 {
        loop {
            let z = normal(rng);
            if z != 0.0 {
                break if SQUARE {
                    k2 / (z * z)
                } else {
                    k2.sqrt() / z.abs()
                };
            }
        }
    } else {
        let ratio = f / chi_squared_positive(f, rng);
        let s2 = k2 * ratio;
        if SQUARE {
            s2
        } else if s2.is_finite() {
            s2.sqrt()
        } else {
            k2.sqrt() * ratio.sqrt()
        }
    }
}

/// sqrt(e² · f / χ²(f)) (`mean == false`, equation 1) or sqrt((e²/n) · f / χ²(f)) (`mean == true`, equation 2)
/// at f = n − 1 for a count `n ≥ 2`, with the set-up from [`SETUPS`] for 2 ≤ f ≤ [`TABLE_MAX_F`];
/// squared when `SQUARE`.
///
/// Same draws and same stream as [`root_k2_f_over_chi_squared`]; the 1/n of equation 2 is folded into the scale.
///
/// The table's path is inlined into the caller, the others (f = 1 and f above the table) are out of line.
#[inline(always)]
fn root_over_chi_squared_n<const SQUARE: bool, R: Rng + ?Sized>(
    n: u64,
    e2: f64,
    mean: bool,
    rng: &mut R,
) -> f64 {
    let f = n - 1;
    if (2..=TABLE_MAX_F).contains(&f) {
        let s = &SETUPS[f as usize];
        root_large::<SQUARE, R>(s, if mean { s.scale_mean } else { s.scale }, e2, rng)
    } else {
        root_off_table::<SQUARE, R>(n, e2, mean, rng)
    }
}

/// [`root_over_chi_squared_n`] for f = n − 1 outside the table (f = 1, or f above [`TABLE_MAX_F`]): the set-up
/// computed on the spot.
#[inline(never)]
fn root_off_table<const SQUARE: bool, R: Rng + ?Sized>(
    n: u64,
    e2: f64,
    mean: bool,
    rng: &mut R,
) -> f64 {
    let f = (n - 1) as f64;
    if mean {
        root_k2_f_over_chi_squared::<SQUARE, R>(f, e2 / n as f64, rng)
    } else {
        root_k2_f_over_chi_squared::<SQUARE, R>(f, e2, rng)
    }
}

/// Whether `f` is a valid number of degrees of freedom: positive and finite.
#[inline(always)]
fn valid_df(f: f64) -> bool {
    f > 0.0 && f.is_finite()
}

/// One draw of a χ² variable with `f` degrees of freedom.
///
/// Returns `None` when `f` is not a positive finite number.
/// The draw is exact at every `f`: 2 · Γ(f/2) by Marsaglia & Tsang for f ≥ 2, Z² for f = 1,
/// and Γ(a + 1) · U^{1/a} for the other f < 2.
///
/// # Examples
///
/// ```
/// use cl_stats::sample_chi_squared;
/// use rand::SeedableRng;
/// use rand::rngs::Xoshiro256PlusPlus;
///
/// let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
/// assert!(sample_chi_squared(4.0, &mut rng).is_some_and(|x| x > 0.0));
/// assert_eq!(sample_chi_squared(0.0, &mut rng), None);
/// assert_eq!(sample_chi_squared(f64::NAN, &mut rng), None);
/// ```
///
/// # References
///
/// G. Marsaglia and W. W. Tsang (2000), "A simple method for generating gamma variables",
/// ACM Transactions on Mathematical Software 26(3), 363–372.
#[inline]
pub fn sample_chi_squared<R: Rng + ?Sized>(f: f64, rng: &mut R) -> Option<f64> {
    valid_df(f).then(|| chi_squared(f, rng))
}

/// One draw of a Student-t variable with `f` degrees of freedom, as Z / sqrt(χ²(f) / f).
///
/// Returns `None` when `f` is not a positive finite number.
/// The draw is always finite: an exact zero of the χ² draw (probability ≤ 2⁻⁵² for `f ≥ 1`) is redrawn.
///
/// # Examples
///
/// ```
/// use cl_stats::sample_student_t;
/// use rand::SeedableRng;
/// use rand::rngs::Xoshiro256PlusPlus;
///
/// let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
/// assert!(sample_student_t(1.0, &mut rng).is_some_and(f64::is_finite));
/// assert_eq!(sample_student_t(-1.0, &mut rng), None);
/// ```
#[inline]
pub fn sample_student_t<R: Rng + ?Sized>(f: f64, rng: &mut R) -> Option<f64> {
    valid_df(f).then(|| student_t(f, rng))
}

/// Student-t on a valid `f`.
#[inline]
fn student_t<R: Rng + ?Sized>(f: f64, rng: &mut R) -> f64 {
    let z = normal(rng);
    z * root_k2_f_over_chi_squared::<false, R>(f, 1.0, rng)
}

/// Equation 1: a dispersion σ ~ sqrt(e² · f / χ²(f)), f = n − 1.
///
/// `e2` is the unbiased sample variance of the `n` observed values (see [`crate::Estimate::e2`]).
/// This is the posterior of the standard deviation of a normal sample under the reference prior:
/// e² · f / σ² follows χ²(f).
///
/// Returns `Ok(None)` for `n < 2`: with no degree of freedom there is no dispersion to draw.
/// With `e2 = 0` the draw is exactly 0; otherwise it is positive and finite.
///
/// # Errors
///
/// [`StatsError::NonFinite`] or [`StatsError::Negative`] when `e2` is not a finite non-negative number.
///
/// # Examples
///
/// ```
/// use cl_stats::{StatsError, sample_dispersion};
/// use rand::SeedableRng;
/// use rand::rngs::Xoshiro256PlusPlus;
///
/// let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
/// assert!(sample_dispersion(2.0, 20, &mut rng)?.is_some_and(|s| s > 0.0));
/// assert_eq!(sample_dispersion(2.0, 1, &mut rng)?, None);
/// assert_eq!(sample_dispersion(0.0, 20, &mut rng)?, Some(0.0));
/// assert!(matches!(sample_dispersion(-1.0, 20, &mut rng), Err(StatsError::Negative { name: "e2", .. })));
/// # Ok::<(), StatsError>(())
/// ```
///
/// # References
///
/// Agostini & Celaya (2005), equation 1.
pub fn sample_dispersion<R: Rng + ?Sized>(
    e2: f64,
    n: u64,
    rng: &mut R,
) -> Result<Option<f64>, StatsError> {
    non_negative("e2", e2)?;
    Ok(dispersion::<false, R>(e2, n, rng))
}

/// Equation 2: a mean μ ~ q + t(f) · sqrt(e² / n), f = n − 1.
///
/// This is the posterior of the mean of a normal sample under the reference prior:
/// (μ − q) / sqrt(e² / n) follows t(f).
/// Returns `Ok(None)` for `n < 2`. With `e2 = 0` the draw is exactly `q`.
/// The draw is finite unless the exact value exceeds the range of `f64` (`|q|` near `f64::MAX`).
///
/// # Errors
///
/// [`StatsError::NonFinite`] when `q` is not finite; as [`sample_dispersion`] for `e2`.
///
/// # Examples
///
/// ```
/// use cl_stats::{StatsError, sample_mean};
/// use rand::SeedableRng;
/// use rand::rngs::Xoshiro256PlusPlus;
///
/// let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
/// assert!(sample_mean(-0.5, 0.04, 20, &mut rng)?.is_some_and(f64::is_finite));
/// assert_eq!(sample_mean(-0.5, 0.0, 20, &mut rng)?, Some(-0.5));
/// assert_eq!(sample_mean(-0.5, 0.04, 0, &mut rng)?, None);
/// assert!(matches!(sample_mean(f64::NAN, 0.04, 20, &mut rng), Err(StatsError::NonFinite { name: "q", .. })));
/// # Ok::<(), StatsError>(())
/// ```
///
/// # References
///
/// Agostini & Celaya (2005), equation 2.
pub fn sample_mean<R: Rng + ?Sized>(
    q: f64,
    e2: f64,
    n: u64,
    rng: &mut R,
) -> Result<Option<f64>, StatsError> {
    finite("q", q)?;
    non_negative("e2", e2)?;
    Ok(mean(q, e2, n, rng))
}

/// Equation 1 on validated input: the one place where equation 1 is computed.
///
/// The dispersion σ, or with `SQUARE` its square σ² from the same draw (no square roots: the learner compares
/// dispersions, and squares order them the same way).
#[inline]
pub(crate) fn dispersion<const SQUARE: bool, R: Rng + ?Sized>(
    e2: f64,
    n: u64,
    rng: &mut R,
) -> Option<f64> {
    if n < 2 {
        return None;
    }
    if e2 == 0.0 {
        return Some(0.0);
    }
    Some(root_over_chi_squared_n::<SQUARE, R>(n, e2, false, rng))
}

/// Equation 2 on validated input: the one place where equation 2 is computed.
#[inline]
pub(crate) fn mean<R: Rng + ?Sized>(q: f64, e2: f64, n: u64, rng: &mut R) -> Option<f64> {
    if n < 2 {
        return None;
    }
    if e2 == 0.0 {
        return Some(q);
    }
    // t(f) · sqrt(e²/n) = Z · sqrt((e²/n) · f / χ²(f)), with Z drawn first as in `student_t`.
    let z = normal(rng);
    Some(q + z * root_over_chi_squared_n::<false, R>(n, e2, true, rng))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::Xoshiro256PlusPlus;

    /// The table of set-ups gives bit for bit the draws of the set-up computed per draw, from the same stream,
    /// and both agree with the direct formula sqrt(k2 · f / χ²(f)) on k2 = e² and k2 = e²/n.
    #[test]
    fn table_setup_matches_the_computed_one() {
        for n in 2..=TABLE_MAX_F + 8 {
            for e2 in [1e-300, 0.04, 1e300] {
                for mean in [false, true] {
                    let (mut a, mut b, mut c) = (
                        Xoshiro256PlusPlus::seed_from_u64(n),
                        Xoshiro256PlusPlus::seed_from_u64(n),
                        Xoshiro256PlusPlus::seed_from_u64(n),
                    );
                    let f = (n - 1) as f64;
                    for _ in 0..20 {
                        let got = root_over_chi_squared_n::<false, _>(n, e2, mean, &mut a);
                        let setup = Setup::of(f);
                        let scale = if mean { setup.scale_mean } else { setup.scale };
                        let k2 = if mean { e2 / n as f64 } else { e2 };
                        let expect = if (2..=TABLE_MAX_F).contains(&(n - 1)) {
                            root_large::<false, _>(&setup, scale, e2, &mut b)
                        } else {
                            root_k2_f_over_chi_squared::<false, _>(f, k2, &mut b)
                        };
                        assert_eq!(got.to_bits(), expect.to_bits(), "n {n}, e2 {e2}");
                        let direct = k2.sqrt() * (f / chi_squared_positive(f, &mut c)).sqrt();
                        assert!(
                            (got / direct - 1.0).abs() < 1e-13,
                            "n {n}, e2 {e2}: {got} vs {direct}"
                        );
                    }
                    assert_eq!(a, b, "n {n}: the two consume the stream differently");
                }
            }
        }
    }

    /// Every entry of the table is bit for bit the set-up computed at run time, and the constant square root is
    /// `f64::sqrt` on every positive normal number tried (powers of two, their neighbours, a pseudo-random spread).
    #[test]
    fn the_constant_table_is_the_run_time_set_up() {
        for (f, s) in SETUPS.iter().enumerate().skip(2) {
            let t = Setup::of(f as f64);
            let (a, b) = (
                [s.d, s.c, s.scale, s.scale_mean],
                [t.d, t.c, t.scale, t.scale_mean],
            );
            assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "f {f}");
        }
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        let spread = (0..200_000).map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            f64::from_bits((x & 0x7fef_ffff_ffff_ffff) | 0x0010_0000_0000_0000)
        });
        let edges = (-1022..1024).flat_map(|e| {
            let p = 2f64.powi(e);
            [
                p,
                f64::from_bits(p.to_bits() + 1),
                f64::from_bits(p.to_bits() - 1),
            ]
        });
        for v in spread.chain(edges).chain([f64::MAX, f64::MIN_POSITIVE]) {
            if v.is_normal() && v > 0.0 {
                assert_eq!(sqrt_const(v).to_bits(), v.sqrt().to_bits(), "{v:e}");
            }
        }
    }

    /// The squared draw is the square of the root's draw, from the same stream, at every path (table, computed
    /// set-up, f = 1, f < 2) and for equations 1 and 2's scales.
    #[test]
    fn squared_draw_is_the_square_of_the_root() {
        for n in [2u64, 3, 20, 256, 4096, 4097, 100_000] {
            for e2 in [1e-300, 0.04, 7.0, 1e300] {
                for mean in [false, true] {
                    let (mut a, mut b) = (
                        Xoshiro256PlusPlus::seed_from_u64(n),
                        Xoshiro256PlusPlus::seed_from_u64(n),
                    );
                    for _ in 0..50 {
                        let root = root_over_chi_squared_n::<false, _>(n, e2, mean, &mut a);
                        let square = root_over_chi_squared_n::<true, _>(n, e2, mean, &mut b);
                        if (root * root).is_finite() && root * root > f64::MIN_POSITIVE {
                            assert!(
                                (square / (root * root) - 1.0).abs() < 1e-14,
                                "n {n}, e2 {e2}: {square} vs {root}²"
                            );
                        }
                    }
                    assert_eq!(a, b, "n {n}: the two consume the stream differently");
                }
            }
        }
        for f in [0.5, 1.0, 1.5] {
            let (mut a, mut b) = (
                Xoshiro256PlusPlus::seed_from_u64(9),
                Xoshiro256PlusPlus::seed_from_u64(9),
            );
            for _ in 0..50 {
                let root = root_k2_f_over_chi_squared::<false, _>(f, 0.3, &mut a);
                let square = root_k2_f_over_chi_squared::<true, _>(f, 0.3, &mut b);
                if (root * root).is_finite() && root * root > f64::MIN_POSITIVE {
                    assert!((square / (root * root) - 1.0).abs() < 1e-14, "f {f}");
                }
            }
            assert_eq!(a, b, "f {f}");
        }
    }

    /// The shared core equals sqrt(k2 · f / χ²(f)) computed from the χ² draw of the same stream.
    #[test]
    fn root_core_matches_the_direct_formula() {
        for f in [0.5, 1.0, 1.5, 2.0, 4.0, 19.0, 999.0, 4.0e9] {
            for k2 in [1e-300, 0.04, 1.0, 1e300] {
                let (mut a, mut b) = (
                    Xoshiro256PlusPlus::seed_from_u64(11),
                    Xoshiro256PlusPlus::seed_from_u64(11),
                );
                for _ in 0..100 {
                    let got = root_k2_f_over_chi_squared::<false, _>(f, k2, &mut a);
                    let chi2 = chi_squared_positive(f, &mut b);
                    let expect = k2.sqrt() * (f / chi2).sqrt();
                    assert!(
                        (got / expect - 1.0).abs() < 1e-13,
                        "f {f}, k2 {k2}: {got} vs {expect}"
                    );
                }
                assert_eq!(a, b, "f {f}: the two consume the stream differently");
            }
        }
    }
}
