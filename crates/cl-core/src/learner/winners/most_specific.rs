//! The most specific (highest-order) competing rule wins; the dispersion drawn from equation 1 breaks ties at that
//! order. Its deterministic winners are also found straight from the store (`learner::specific`).

use std::hint::select_unpredictable;

use super::super::specific::{Specific, most_specific};
use super::{ActionWinner, Competitor, Draws, TIED, WinnerSelection, competitor, track_fallback};
use crate::store::{Hot, NONE, Store, order};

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

    /// The views that can hold the winners are visited from the highest order down ([`search_heads`]); the active
    /// rules are not listed.
    #[inline]
    fn heads_classified(
        store: &Store,
        heads: &[(u16, u32)],
        min: u32,
        _: u16,
        _: &mut Vec<u32>,
        winners: &mut [ActionWinner],
        competitors: &mut Vec<Competitor>,
    ) -> (Draws, bool) {
        (
            search_heads(store.hot(), heads, min, winners, competitors),
            false,
        )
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

/// [`classify_rule`]'s candidates and fallbacks from the views `heads` ([`Store::heads`]) of a situation, visited from
/// the highest order down (ascending masks within an order) and no further than the first order at which every
/// action has a competing rule: lower orders cannot change those candidates, and an action's ties at its highest
/// order come in canonical order (ascending masks). The fallbacks of the actions left without a competitor (the
/// views were then all visited) come from a second walk in canonical order, as in `finish`; so do the competing
/// rules when an action has more ties than [`TIED`] (its draws walk them in canonical order). Returns the plan of
/// draws.
#[inline]
fn search_heads(
    hot: &[Hot],
    heads: &[(u16, u32)],
    min: u32,
    cands: &mut [ActionWinner],
    comp: &mut Vec<Competitor>,
) -> Draws {
    let mut missing = cands.len();
    let top = heads.iter().map(|&(m, _)| order(m)).max().unwrap_or(0);
    for o in (1..=top).rev() {
        if missing == 0 {
            break;
        }
        for &(_, head) in heads.iter().filter(|&&(m, _)| order(m) == o) {
            missing -= walk_view(hot, head, o, min, cands);
        }
    }
    // The first candidate is the winner until the draws break its ties; in the same pass, whether some action has
    // a choice, and whether some has more ties than remembered.
    let (mut choice, mut over) = (false, false);
    for c in cands.iter_mut() {
        c.rule = c.tied[0];
        choice |= c.ties >= 2;
        over |= c.ties as usize > TIED;
    }
    if missing > 0 {
        for &(_, head) in heads {
            let mut id = head;
            while id != NONE {
                let h = &hot[id as usize];
                let c = &mut cands[usize::from(h.action)];
                if c.rule == NONE {
                    track_fallback(c, id, h.n);
                }
                id = h.next;
            }
        }
    }
    if over {
        // More ties than remembered: the draws walk the competing rules, listed in canonical order.
        for &(_, head) in heads {
            let mut id = head;
            while id != NONE {
                let h = &hot[id as usize];
                if h.n >= min {
                    comp.push(competitor(id, h));
                }
                id = h.next;
            }
        }
        return Draws::OverCompetitors;
    }
    if choice {
        Draws::AmongTied
    } else {
        Draws::Nothing
    }
}

/// One view's list (from its first rule `head`, of order `o`) in [`search_heads`]; returns how many actions it
/// gave their first candidate. Out of line, so that the walk keeps its few values in registers: inlined into the
/// search, the loop spilled and reloaded a dozen of them per rule.
#[inline(never)]
fn walk_view(hot: &[Hot], head: u32, o: u32, min: u32, cands: &mut [ActionWinner]) -> usize {
    let mut first = 0;
    let mut id = head;
    while id != NONE {
        let h = &hot[id as usize];
        // Orders come down, so an action's candidates are those of the first order it competes at: a competing
        // rule counts when its action has no candidate yet (order 0) or has its candidates at this order, that is
        // when the action's order is not above this one. Whether it counts is data, not pattern, so it is applied
        // by selects: a rule that does not count writes the sink of `tied`. An action without a candidate has no
        // ties, so its first rule goes to `tied[0]`, the winner's place.
        let c = &mut cands[usize::from(h.action)];
        let counts = (h.n >= min) & (c.order <= o);
        first += usize::from(counts & (c.order == 0));
        let slot = select_unpredictable(counts, (c.ties as usize).min(TIED), TIED);
        c.tied[slot] = id;
        c.ties += u32::from(counts);
        c.order = select_unpredictable(counts, o, c.order);
        id = h.next;
    }
    first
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

#[cfg(test)]
mod tests {
    use rand::rngs::Xoshiro256PlusPlus;
    use rand::{RngExt, SeedableRng};

    use super::{TIED, classify_rule, search_heads};
    use crate::learner::winners::{ActionWinner, Competitor, Draws};
    use crate::store::NONE;
    use crate::{Detector, Learner, LearnerConfig, Problem};

    /// The classification of [`search_heads`] against [`classify_rule`] on the listed active rules, at every
    /// situation of `l`'s five-detector problem: the same candidates, ties, tied rules and fallbacks, and the same
    /// draws and competing rules. Returns how many situations had more ties than remembered.
    fn assert_same_classification(l: &Learner) -> usize {
        let p = l.problem();
        let (bits, min, actions) = (
            p.key_bits_all(),
            l.config.params.selection.min_samples,
            p.num_actions(),
        );
        let (mut heads, mut active, mut comp) = (Vec::new(), Vec::new(), Vec::new());
        let mut over = 0;
        for code in 0..3u16.pow(5) {
            let f: Vec<u16> = (0..5).map(|i| code / 3u16.pow(i) % 3).collect();
            let key = p.key(&p.situation_from_features(&f).unwrap()).unwrap();
            l.store.heads(key, bits, &mut heads);
            l.store.list(&heads, &mut active, |_, _, _| {});
            let mut want = vec![ActionWinner::EMPTY; actions];
            comp.clear();
            let plan = classify_rule(l.store.hot(), &active, min, &mut want, &mut comp);
            let mut got = vec![ActionWinner::EMPTY; actions];
            let mut got_comp = Vec::new();
            let found = search_heads(l.store.hot(), &heads, min, &mut got, &mut got_comp);
            // The whole list's plan may be `AmongTied` where ties at a lower order were overtaken (no action left
            // with a choice, so no draw either way).
            let ties = want.iter().any(|c| c.ties >= 2);
            if found == Draws::OverCompetitors {
                over += 1;
                assert_eq!(plan, Draws::OverCompetitors, "{f:?}");
                let ids = |c: &[Competitor]| {
                    c.iter()
                        .map(|c| (c.id, c.action, c.mask))
                        .collect::<Vec<_>>()
                };
                assert_eq!(ids(&comp), ids(&got_comp), "{f:?}");
            } else if ties {
                assert_eq!((plan, found), (Draws::AmongTied, Draws::AmongTied), "{f:?}");
            } else {
                assert_eq!(found, Draws::Nothing, "{f:?}");
                assert_ne!(plan, Draws::OverCompetitors, "{f:?}");
            }
            for (w, g) in want.iter().zip(&got) {
                assert_eq!(
                    (w.rule, w.order, w.ties),
                    (g.rule, g.order, g.ties),
                    "{f:?}"
                );
                let n = (w.ties as usize).min(TIED);
                assert_eq!(w.tied[..n], g.tied[..n], "{f:?}");
                if w.rule == NONE {
                    assert_eq!(
                        (w.fallback, w.fallback_n),
                        (g.fallback, g.fallback_n),
                        "{f:?}"
                    );
                }
            }
        }
        over
    }

    #[test]
    fn the_search_from_the_highest_order_classifies_as_the_whole_list() {
        let d = |n: &str| Detector::uniform(n, 3, 0.0, 3.0).unwrap();
        let p = Problem::new(
            vec![d("u"), d("v"), d("w"), d("x"), d("y")],
            (0..4).map(|a| format!("a{a}")).collect(),
            &[],
        )
        .unwrap();
        for (seed, min_samples) in [(0, 2), (1, 3), (2, 2)] {
            let mut c = LearnerConfig::recommended();
            c.generation.min_samples = 2;
            c.selection.min_samples = min_samples;
            let mut l = Learner::new(p.clone(), c.check().unwrap());
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
            let mut f = [1i32; 5];
            let situation = |f: &[i32; 5]| {
                let f: Vec<u16> = f.iter().map(|&x| x as u16).collect();
                p.situation_from_features(&f).unwrap()
            };
            let mut s = situation(&f);
            let mut over = 0;
            for step in 0..3_000 {
                for x in &mut f {
                    *x = (*x + rng.random_range(-1..=1)).clamp(0, 2);
                }
                let next = situation(&f);
                let a = l.select(&s, &mut rng).unwrap();
                let reward = -f64::from(f[0].abs_diff(1)) - rng.random::<f64>();
                l.learn(&s, a, reward, &next, &mut rng).unwrap();
                s = next;
                if matches!(step, 0 | 10 | 50 | 200) || step % 700 == 699 {
                    over += assert_same_classification(&l);
                }
            }
            assert!(
                over > 0,
                "no situation with more ties than remembered (seed {seed})"
            );
        }
    }
}
