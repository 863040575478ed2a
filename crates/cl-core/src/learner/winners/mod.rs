//! Each action's winner among the active rules (equations 1 and 3): [`classify`] (no draw), then [`choose`]
//! (the draws of equation 1, or their deterministic counterpart).
//!
//! Each [`WinnerRule`] is one module here implementing [`WinnerSelection`], named once in [`with_winner_rule!`];
//! `docs/algorithm.md` ("Adding a winner rule") walks through adding one.

mod dispersion;
mod maximal;
mod most_specific;

use cl_stats::Estimate;

use super::specific::Specific;
use crate::WinnerRule;
use crate::config::SelectionParams;
use crate::store::{Hot, NONE, Rule, Store};

/// One winner rule: which competing rules are an action's candidates, found without a draw ([`classify`]), and
/// which of them the draws of equation 1 visit ([`choose`]). Static dispatch through [`with_winner_rule!`].
pub(super) trait WinnerSelection {
    /// Fills `winners` (one per action, reset to [`ActionWinner::EMPTY`]) with each action's first candidate, its number of
    /// candidates (`ties`) and, if no rule of it competes, its fallback, and `competitors` (empty) with the competing rules (at least `min`
    /// samples) in canonical order, unless every draw is among the remembered ties; returns the draws to make.
    fn classify(
        hot: &[Hot],
        active: &[u32],
        min: u32,
        all_detectors: u16,
        winners: &mut [ActionWinner],
        competitors: &mut Vec<Competitor>,
    ) -> Draws;

    /// The classification of [`WinnerSelection::classify`] of the active rules of the situation whose views'
    /// first rules are `heads` ([`Store::heads`]): [`Store::list`] of those rules into `active`, then
    /// [`WinnerSelection::classify`]; returns the draws and whether `active` was listed.
    /// A winner rule may instead classify each rule as the store's walk meets it, or find the same classification
    /// from some of the views alone and leave `active` as it is (`false`: the caller lists it from `heads` when it
    /// needs it).
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn heads_classified(
        store: &Store,
        heads: &[(u16, u32)],
        min: u32,
        all_detectors: u16,
        active: &mut Vec<u32>,
        winners: &mut [ActionWinner],
        competitors: &mut Vec<Competitor>,
    ) -> (Draws, bool) {
        store.list(heads, active, |_, _, _| {});
        let plan = Self::classify(
            store.hot(),
            active,
            min,
            all_detectors,
            winners,
            competitors,
        );
        (plan, true)
    }

    /// Whether the competing rule with detector mask `mask` is a candidate of the action whose classification is
    /// `winner` (the filter of [`Draws::OverCompetitors`]'s draws).
    fn candidate(winner: &ActionWinner, mask: u16, all_detectors: u16) -> bool;

    /// Whether [`WinnerSelection::search`] finds the deterministic winners straight from the store (no active-rule
    /// list, no classification); the greedy policy, the replayed targets and the one-time reduction then use it.
    const SEARCHES_STORE: bool = false;

    /// The deterministic winners of the situation `key` straight from the store, one per action into `out`
    /// (called only when [`WinnerSelection::SEARCHES_STORE`]).
    fn search(_store: &Store, _key: u64, _key_bits: &[u64], _min: u32, _out: &mut [Specific]) {}
}

/// Runs `$body` with `$rule` the type of the [`WinnerSelection`] of `$winner` (a [`WinnerRule`]): the one place that
/// maps each variant to its module.
macro_rules! with_winner_rule {
    ($winner:expr, $rule:ident => $body:expr) => {
        match $winner {
            WinnerRule::Dispersion => {
                type $rule = dispersion::Dispersion;
                $body
            }
            WinnerRule::MostSpecific => {
                type $rule = most_specific::MostSpecific;
                $body
            }
            WinnerRule::Maximal => {
                type $rule = maximal::Maximal;
                $body
            }
        }
    };
}

/// Whether the winner rule `winner` finds its deterministic winners straight from the store
/// ([`WinnerSelection::SEARCHES_STORE`]).
#[inline]
pub(super) fn searches_store(winner: WinnerRule) -> bool {
    with_winner_rule!(winner, R => R::SEARCHES_STORE)
}

/// [`WinnerSelection::search`] of the winner rule `winner`.
#[inline]
pub(super) fn search(
    winner: WinnerRule,
    store: &Store,
    key: u64,
    key_bits: &[u64],
    min: u32,
    out: &mut [Specific],
) {
    with_winner_rule!(winner, R => R::search(store, key, key_bits, min, out))
}

/// The per-action result of winner selection.
#[derive(Debug, Clone, Copy)]
pub(super) struct ActionWinner {
    /// The winner, or [`NONE`] when no active rule of the action has enough samples to compete.
    pub(super) rule: u32,
    /// The highest order among the competing rules (most-specific winner).
    pub(super) order: u32,
    /// Competing rules at that order (or all competing rules, dispersion winner).
    pub(super) ties: u32,
    /// The lowest dispersion score seen in the tie-break pass.
    pub(super) score: f64,
    /// The active rule of the action with the most samples; read only when no rule of the action competes, and a
    /// winner rule may leave it unset otherwise.
    pub(super) fallback: u32,
    pub(super) fallback_n: u32,
    /// Detector masks of the competing rules ([`WinnerRule::Maximal`]), a 256-bit set.
    pub(super) masks: [u64; 4],
    /// The first tied rules at the highest order ([`WinnerRule::MostSpecific`]); the last entry is a sink that the
    /// search from the highest order writes instead of branching (never read).
    pub(super) tied: [u32; TIED + 1],
}

/// Tied rules remembered per action in the first pass of [`winners`]; more ties trigger a second pass.
pub(super) const TIED: usize = 4;

impl ActionWinner {
    #[inline]
    pub(super) fn has_mask(&self, m: u16) -> bool {
        self.masks[usize::from(m >> 6)] & (1u64 << (m & 63)) != 0
    }

    /// Whether a competing rule's mask strictly includes `m` (masks within `all_detectors`).
    #[inline]
    pub(super) fn has_superset(&self, m: u16, all_detectors: u16) -> bool {
        let mut s = m;
        loop {
            s = (s + 1) | m;
            if s > all_detectors {
                return false;
            }
            if self.has_mask(s) {
                return true;
            }
        }
    }
}

impl ActionWinner {
    pub(super) const EMPTY: ActionWinner = ActionWinner {
        rule: NONE,
        order: 0,
        ties: 0,
        score: f64::INFINITY,
        fallback: NONE,
        fallback_n: 0,
        masks: [0; 4],
        tied: [NONE; TIED + 1],
    };
}

/// A competing rule, as collected by the first pass of [`winners`] for the passes that draw.
#[derive(Debug, Clone, Copy)]
pub(super) struct Competitor {
    pub(super) id: u32,
    pub(super) action: u16,
    pub(super) mask: u16,
}

/// Fills `cands` (one per action) with each action's winner among `active`: [`classify`], then [`choose`].
///
/// `draw` gives a rule's dispersion: a draw of equation 1, or [`dispersion_upper`] (deterministic).
/// `comp` is scratch space (the competing rules in canonical order, so that the passes that draw do not walk
/// the non-competing rules again).
/// Rules compete from `selection.min_samples` samples;
/// among competitors, [`WinnerRule::Dispersion`] takes the lowest
/// dispersion, [`WinnerRule::MostSpecific`] the highest order with the lowest dispersion breaking ties,
/// [`WinnerRule::Maximal`] the rules whose view no other competing view includes, lowest dispersion among them.
/// A draw is made only where there is a choice; ties keep the earlier rule in canonical order (the more general).
#[allow(clippy::too_many_arguments)]
#[inline]
pub(super) fn winners<D: FnMut(&Estimate) -> f64>(
    store: &Store,
    active: &[u32],
    config: &SelectionParams,
    all_detectors: u16,
    cands: &mut [ActionWinner],
    comp: &mut Vec<Competitor>,
    draw: &mut D,
) {
    let plan = classify(store, active, config, all_detectors, cands, comp);
    choose(store, config, all_detectors, cands, comp, plan, draw);
}

/// The draws that [`choose`] has to make after [`classify`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Draws {
    /// No action has a choice: every winner is known.
    Nothing,
    /// Draw among the tied rules remembered per action ([`WinnerRule::MostSpecific`]), action by action.
    AmongTied,
    /// Draw for every competing rule of an action with a choice that the rule's filter accepts, in canonical order.
    OverCompetitors,
}

/// The part of [`winners`] that makes no draw: which rules compete (into `comp`, unless the draws are among the
/// remembered ties), and per action the first candidate, the number of candidates and what they are; all of this
/// depends on the rules' sample counts only through the threshold `selection.min_samples`.
/// Also the fallback (its most-sampled active rule) of each action without a competitor, read only by the target and
/// `greedy`.
#[inline]
pub(super) fn classify(
    store: &Store,
    active: &[u32],
    config: &SelectionParams,
    all_detectors: u16,
    cands: &mut [ActionWinner],
    comp: &mut Vec<Competitor>,
) -> Draws {
    cands.fill(ActionWinner::EMPTY);
    comp.clear();
    let min = config.min_samples;
    with_winner_rule!(config.winner, R => R::classify(store.hot(), active, min, all_detectors, cands, comp))
}

/// The active rules of the situation whose views' first rules are `heads` ([`Store::heads`]) classified as
/// [`classify`] classifies them; returns the draws and whether `active` now lists those rules (otherwise it is
/// left as it was, and [`Store::list`] of `heads` gives them).
#[inline]
pub(super) fn heads_classified(
    store: &Store,
    heads: &[(u16, u32)],
    config: &SelectionParams,
    all_detectors: u16,
    active: &mut Vec<u32>,
    cands: &mut [ActionWinner],
    comp: &mut Vec<Competitor>,
) -> (Draws, bool) {
    cands.fill(ActionWinner::EMPTY);
    comp.clear();
    let min = config.min_samples;
    with_winner_rule!(config.winner, R => {
        R::heads_classified(store, heads, min, all_detectors, active, cands, comp)
    })
}

/// The competing rule `id` as [`Competitor`].
#[inline]
pub(super) fn competitor(id: u32, r: &Hot) -> Competitor {
    Competitor {
        id,
        action: r.action,
        mask: r.mask,
    }
}

/// Keeps the active rule `id` as its action's fallback if it has more samples than the current one.
#[inline]
pub(super) fn track_fallback(c: &mut ActionWinner, id: u32, n: u32) {
    if c.fallback == NONE || n > c.fallback_n {
        c.fallback = id;
        c.fallback_n = n;
    }
}

/// The part of [`winners`] that draws: the dispersion of every candidate of an action with a choice, lowest wins
/// (the first candidate on equal draws). `draw` may return any increasing function of the dispersion: the learner
/// draws its square (`Estimate::sample_dispersion_squared`, the same draw of equation 1 without square roots).
#[inline]
pub(super) fn choose<D: FnMut(&Estimate) -> f64>(
    store: &Store,
    config: &SelectionParams,
    all_detectors: u16,
    cands: &mut [ActionWinner],
    comp: &[Competitor],
    plan: Draws,
    draw: &mut D,
) {
    let rules = store.rules();
    match plan {
        Draws::Nothing => {}
        Draws::AmongTied => {
            each_with_choice(cands, |c| {
                // The lowest draw so far in registers, kept by selects: which draw is lower is a coin flip that
                // a branch would mispredict half of the time.
                let (mut score, mut rule) = (c.score, c.rule);
                for &id in &c.tied[..c.ties as usize] {
                    let s = draw(&rules[id as usize].est);
                    let lower = s < score;
                    score = std::hint::select_unpredictable(lower, s, score);
                    rule = std::hint::select_unpredictable(lower, id, rule);
                }
                c.score = score;
                c.rule = rule;
            });
        }
        // One loop per winner rule, so that the lowest-dispersion loop tests nothing but the number of candidates.
        Draws::OverCompetitors => with_winner_rule!(config.winner, R => {
            draw_pass(rules, comp, cands, draw, |c, m| R::candidate(c, m, all_detectors))
        }),
    }
}

/// Calls `f` on the winner of each action with a choice (two candidates or more), in ascending action order.
/// Which actions have one is gathered into a bit set first, 64 actions at a time, and the set's bits are then
/// visited: the walk does not branch on each action, whose having a choice is data, not pattern.
#[inline(always)]
fn each_with_choice(cands: &mut [ActionWinner], mut f: impl FnMut(&mut ActionWinner)) {
    for chunk in cands.chunks_mut(64) {
        let mut bits = 0u64;
        for (i, c) in chunk.iter().enumerate() {
            bits |= u64::from(c.ties >= 2) << i;
        }
        while bits != 0 {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            f(&mut chunk[i]);
        }
    }
}

/// The draws of [`Draws::OverCompetitors`]: every competing rule of an action with a choice that `candidate` (given the action's
/// [`ActionWinner`] and the rule's mask) accepts, in canonical order.
#[inline(always)]
pub(super) fn draw_pass<D: FnMut(&Estimate) -> f64>(
    rules: &[Rule],
    comp: &[Competitor],
    cands: &mut [ActionWinner],
    draw: &mut D,
    candidate: impl Fn(&ActionWinner, u16) -> bool,
) {
    for &Competitor { id, action, mask } in comp {
        let c = &mut cands[usize::from(action)];
        if c.ties < 2 || !candidate(c, mask) {
            continue;
        }
        let s = draw(&rules[id as usize].est);
        if s < c.score {
            c.score = s;
            c.rule = id;
        }
    }
}

/// The deterministic counterpart of equation 1's draw: the upper 95 % confidence bound of the variance,
/// e² · f / χ²₀.₀₅(f), f = n − 1, with the Wilson–Hilferty approximation of the χ² quantile.
///
/// A rule with few samples is not trusted to be precise: two samples that happen to agree do not make a winner.
/// The divisor c³ is read from a table for the common sample counts (the same expression, computed once).
#[inline]
pub(super) fn dispersion_upper(e: &Estimate) -> f64 {
    let n = e.n();
    let cube = match upper_cubes().get(n as usize) {
        Some(&cube) => cube,
        None => upper_cube(n),
    };
    e.e2() / cube
}

/// The divisor of [`dispersion_upper`] for `n` samples: c³, c = 1 − h − z₀.₀₅ √h, h = 2/(9f), f = max(n − 1, 1).
fn upper_cube(n: u32) -> f64 {
    let f = f64::from(n.saturating_sub(1).max(1));
    let h = 2.0 / (9.0 * f);
    let c = (1.0 - h - 1.644_853_626_951_472_2 * h.sqrt()).max(1e-4);
    c * c * c
}

/// Sample counts below this read [`upper_cube`] from the table (16 KiB).
const UPPER_TABLE: u32 = 2048;

/// [`upper_cube`] for n = 0 … [`UPPER_TABLE`] − 1, built on first use (inlined: after the first use, one load and
/// one test instead of a call per bound).
#[inline]
fn upper_cubes() -> &'static [f64] {
    static TABLE: std::sync::OnceLock<Box<[f64]>> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| (0..UPPER_TABLE).map(upper_cube).collect())
}

#[cfg(test)]
mod tests {
    use cl_stats::Estimate;

    use super::{UPPER_TABLE, dispersion_upper};

    #[test]
    fn the_table_of_the_upper_bound_holds_the_computed_divisors() {
        for n in (0..UPPER_TABLE + 40).chain([50_000, u32::MAX]) {
            let e2 = if n < 2 { 0.0 } else { 0.37 + f64::from(n % 7) };
            let e = Estimate::from_parts(-1.5, e2, n).unwrap();
            // The bound computed in all_detectors, as `dispersion_upper` defines it.
            let f = f64::from(n.saturating_sub(1).max(1));
            let h = 2.0 / (9.0 * f);
            let c = (1.0 - h - 1.644_853_626_951_472_2 * h.sqrt()).max(1e-4);
            let want = e.e2() / (c * c * c);
            assert_eq!(dispersion_upper(&e).to_bits(), want.to_bits(), "n = {n}");
        }
    }
}
