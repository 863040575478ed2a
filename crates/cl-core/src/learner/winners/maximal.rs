//! Specificity by inclusion: the competing rules whose view no other competing view of the same action strictly
//! includes are the candidates; the lowest dispersion drawn from equation 1 among them wins.

use super::{ActionWinner, Competitor, Draws, WinnerSelection, competitor, track_fallback};
use crate::store::{Hot, NONE};

/// [`WinnerRule::Maximal`](crate::WinnerRule::Maximal).
pub(in crate::learner) struct Maximal;

impl WinnerSelection for Maximal {
    #[inline]
    fn classify(
        hot: &[Hot],
        active: &[u32],
        min: u32,
        all_detectors: u16,
        winners: &mut [ActionWinner],
        competitors: &mut Vec<Competitor>,
    ) -> Draws {
        classify_rule(hot, active, min, all_detectors, winners, competitors)
    }

    #[inline(always)]
    fn candidate(c: &ActionWinner, mask: u16, all_detectors: u16) -> bool {
        !c.has_superset(mask, all_detectors)
    }
}

/// [`classify`] for [`WinnerRule::Maximal`]: the competing rules whose view no other competing view of the same
/// action strictly includes are the candidates.
#[inline]
fn classify_rule(
    hot: &[Hot],
    active: &[u32],
    min: u32,
    all_detectors: u16,
    cands: &mut [ActionWinner],
    comp: &mut Vec<Competitor>,
) -> Draws {
    for &id in active {
        let r = &hot[id as usize];
        let c = &mut cands[usize::from(r.action)];
        track_fallback(c, id, r.n);
        if r.n < min {
            continue;
        }
        comp.push(competitor(id, r));
        c.masks[usize::from(r.mask >> 6)] |= 1u64 << (r.mask & 63);
    }
    let mut any_ties = false;
    for &Competitor { id, action, mask } in comp.iter() {
        let c = &mut cands[usize::from(action)];
        if c.has_superset(mask, all_detectors) {
            continue;
        }
        if c.rule == NONE {
            c.rule = id;
        }
        c.ties += 1;
        any_ties |= c.ties > 1;
    }
    if any_ties {
        Draws::OverCompetitors
    } else {
        Draws::Nothing
    }
}
