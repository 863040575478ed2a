//! The most specific (highest-order) competing rule wins; the dispersion drawn from equation 1 breaks ties at that
//! order. Its deterministic winners are also found straight from the store (`learner::specific`).

use super::super::specific::{Specific, most_specific};
use super::{ActionWinner, Competitor, Draws, TIED, WinnerSelection, competitor, track_fallback};
use crate::store::{Hot, MaskSet, NONE, Store, order};

/// [`WinnerRule::MostSpecific`](crate::WinnerRule::MostSpecific).
pub(in crate::learner) struct MostSpecific;

impl WinnerSelection for MostSpecific {
    #[inline]
    fn classify(
        hot: &[Hot],
        active: &[u32],
        min: u32,
        all_detectors: u16,
        winners: &mut [ActionWinner],
        competitors: &mut Vec<Competitor>,
    ) -> Draws {
        let _ = all_detectors;
        classify_rule(hot, active, min, winners, competitors)
    }

    /// The store's walk ranks each rule as it appends it.
    #[inline]
    fn active_classified(
        store: &Store,
        key: u64,
        key_bits: &[u64],
        min: u32,
        _: u16,
        active: &mut Vec<u32>,
        winners: &mut [ActionWinner],
        competitors: &mut Vec<Competitor>,
    ) -> (MaskSet, Draws) {
        let mut any_ties = false;
        let views = store.active_each(key, key_bits, active, |id, r, o| {
            rank(winners, id, r, o, min, &mut any_ties)
        });
        let plan = finish(store.hot(), active, min, winners, competitors, any_ties);
        (views, plan)
    }

    #[inline(always)]
    fn candidate(c: &ActionWinner, mask: u16, _: u16) -> bool {
        order(mask) == c.order
    }

    const SEARCHES_STORE: bool = true;

    #[inline]
    fn search(store: &Store, key: u64, key_bits: &[u64], min: u32, out: &mut [Specific]) {
        most_specific(store, key, key_bits, min, out);
    }
}

/// [`classify`] for [`WinnerRule::MostSpecific`]: the competing rules of the highest order are the candidates;
/// the first [`TIED`] of them are remembered, so that the draws need not walk the active rules again.
#[inline]
fn classify_rule(
    hot: &[Hot],
    active: &[u32],
    min: u32,
    cands: &mut [ActionWinner],
    comp: &mut Vec<Competitor>,
) -> Draws {
    let mut any_ties = false;
    for &id in active {
        let r = &hot[id as usize];
        rank(cands, id, r, r.order(), min, &mut any_ties);
    }
    finish(hot, active, min, cands, comp, any_ties)
}

/// The active rule `id` (hot record `r`, order `o`), met in canonical order, as a candidate of its action: it
/// replaces a candidate of a lower order, or ties with those of its order (`any_ties`).
#[inline(always)]
fn rank(cands: &mut [ActionWinner], id: u32, r: &Hot, o: u32, min: u32, any_ties: &mut bool) {
    if r.n < min {
        return;
    }
    let c = &mut cands[usize::from(r.action)];
    // An action without a candidate has order 0 ([`ActionWinner::EMPTY`]) and every rule an order ≥ 1, so this
    // also takes the first candidate.
    if o > c.order {
        c.rule = id;
        c.order = o;
        c.ties = 1;
        c.tied[0] = id;
    } else if o == c.order {
        if (c.ties as usize) < TIED {
            c.tied[c.ties as usize] = id;
        }
        c.ties += 1;
        *any_ties = true;
    }
}

/// After [`rank`] of every active rule: the fallbacks, the competitors if the draws need them, and the plan.
#[inline]
fn finish(
    hot: &[Hot],
    active: &[u32],
    min: u32,
    cands: &mut [ActionWinner],
    comp: &mut Vec<Competitor>,
    any_ties: bool,
) -> Draws {
    // The fallbacks only where no rule competes (rare once every action has been tried; read only then).
    if cands.iter().any(|c| c.rule == NONE) {
        for &id in active {
            let r = &hot[id as usize];
            let c = &mut cands[usize::from(r.action)];
            if c.rule == NONE {
                track_fallback(c, id, r.n);
            }
        }
    }
    if cands.iter().all(|c| c.ties as usize <= TIED) {
        // Every tie is remembered: draw among the tied rules only.
        return if any_ties {
            Draws::AmongTied
        } else {
            Draws::Nothing
        };
    }
    // More ties than remembered: the draws walk the competing rules.
    for &id in active {
        let r = &hot[id as usize];
        if r.n >= min {
            comp.push(competitor(id, r));
        }
    }
    if any_ties {
        Draws::OverCompetitors
    } else {
        Draws::Nothing
    }
}
