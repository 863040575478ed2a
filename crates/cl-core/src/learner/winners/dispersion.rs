//! The paper's winner rule (section 2): every competing rule is a candidate; the lowest dispersion drawn from
//! equation 1 wins.

use super::{ActionWinner, Competitor, Draws, WinnerSelection, competitor, track_fallback};
use crate::store::{Hot, NONE};

/// [`WinnerRule::Dispersion`](crate::WinnerRule::Dispersion).
pub(in crate::learner) struct Dispersion;

impl WinnerSelection for Dispersion {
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

    #[inline(always)]
    fn candidate(_: &ActionWinner, _: u16, _: u16) -> bool {
        true
    }
}

/// [`classify`] for [`WinnerRule::Dispersion`]: every competing rule is a candidate; the first one wins unless a
/// draw beats it.
#[inline]
fn classify_rule(
    hot: &[Hot],
    active: &[u32],
    min: u32,
    cands: &mut [ActionWinner],
    comp: &mut Vec<Competitor>,
) -> Draws {
    for &id in active {
        let r = &hot[id as usize];
        let c = &mut cands[usize::from(r.action)];
        if r.n < min {
            continue;
        }
        if c.rule == NONE {
            c.rule = id;
        }
        c.ties += 1;
        comp.push(competitor(id, r));
    }
    // The fallbacks only where there is no competitor (rare once every action has been tried).
    if cands.iter().any(|c| c.rule == NONE) {
        for &id in active {
            let r = &hot[id as usize];
            let c = &mut cands[usize::from(r.action)];
            if c.rule == NONE {
                track_fallback(c, id, r.n);
            }
        }
    }
    Draws::OverCompetitors
}
