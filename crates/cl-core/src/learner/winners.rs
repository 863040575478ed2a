//! Each action's winner among the active rules (equations 1 and 3): [`classify`] (no draw), then [`choose`]
//! (the draws of equation 1, or their deterministic counterpart).

use cl_stats::Estimate;

use crate::WinnerRule;
use crate::config::SelectionParams;
use crate::store::{Hot, NONE, Rule, Store, order};

/// The per-action result of winner selection.
#[derive(Debug, Clone, Copy)]
pub(super) struct Cand {
    /// The winner, or [`NONE`] when no active rule of the action has enough samples to compete.
    pub(super) rule: u32,
    /// The highest order among the competing rules (most-specific winner).
    pub(super) order: u32,
    /// Competing rules at that order (or all competing rules, dispersion winner).
    pub(super) ties: u32,
    /// The lowest dispersion score seen in the tie-break pass.
    pub(super) score: f64,
    /// The active rule of the action with the most samples (used when no rule competes).
    pub(super) fallback: u32,
    pub(super) fallback_n: u32,
    /// Detector masks of the competing rules ([`WinnerRule::Maximal`]), a 256-bit set.
    pub(super) masks: [u64; 4],
    /// The first tied rules at the highest order ([`WinnerRule::MostSpecific`]).
    pub(super) tied: [u32; TIED],
}

/// Tied rules remembered per action in the first pass of [`winners`]; more ties trigger a second pass.
pub(super) const TIED: usize = 4;

impl Cand {
    #[inline]
    pub(super) fn has_mask(&self, m: u16) -> bool {
        self.masks[usize::from(m >> 6)] & (1u64 << (m & 63)) != 0
    }

    /// Whether a competing rule's mask strictly includes `m` (masks within `full`).
    #[inline]
    pub(super) fn has_superset(&self, m: u16, full: u16) -> bool {
        let mut s = m;
        loop {
            s = (s + 1) | m;
            if s > full {
                return false;
            }
            if self.has_mask(s) {
                return true;
            }
        }
    }
}

impl Cand {
    pub(super) const EMPTY: Cand = Cand {
        rule: NONE,
        order: 0,
        ties: 0,
        score: f64::INFINITY,
        fallback: NONE,
        fallback_n: 0,
        masks: [0; 4],
        tied: [NONE; TIED],
    };
}

/// A competing rule, as collected by the first pass of [`winners`] for the passes that draw.
#[derive(Debug, Clone, Copy)]
pub(super) struct Comp {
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
    full: u16,
    cands: &mut [Cand],
    comp: &mut Vec<Comp>,
    draw: &mut D,
) {
    let plan = classify(store, active, config, full, cands, comp);
    choose(store, config, full, cands, comp, plan, draw);
}

/// The draws that [`choose`] has to make after [`classify`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Plan {
    /// No action has a choice: every winner is known.
    None,
    /// Draw among the tied rules remembered per action ([`WinnerRule::MostSpecific`]), action by action.
    Tied,
    /// Draw for every competing rule of an action with a choice, in canonical order.
    Pass,
}

/// The part of [`winners`] that makes no draw: which rules compete (into `comp`, unless the draws are among the
/// remembered ties), and per action the first candidate, the number of candidates and what they are; all of this
/// depends on the rules' sample counts only through the threshold `selection.min_samples`.
/// Also each action's fallback (its most-sampled active rule), read only by the target and `greedy`.
#[inline]
pub(super) fn classify(
    store: &Store,
    active: &[u32],
    config: &SelectionParams,
    full: u16,
    cands: &mut [Cand],
    comp: &mut Vec<Comp>,
) -> Plan {
    cands.fill(Cand::EMPTY);
    comp.clear();
    let min = config.min_samples;
    match config.winner {
        WinnerRule::Dispersion => classify_dispersion(store.hot(), active, min, cands, comp),
        WinnerRule::MostSpecific => classify_most_specific(store.hot(), active, min, cands, comp),
        WinnerRule::Maximal => classify_maximal(store.hot(), active, min, full, cands, comp),
    }
}

/// The competing rule `id` as [`Comp`].
#[inline]
fn comp_of(id: u32, r: &Hot) -> Comp {
    Comp {
        id,
        action: r.action,
        mask: r.mask,
    }
}

/// Keeps the active rule `id` as its action's fallback if it has more samples than the current one.
#[inline]
fn track_fallback(c: &mut Cand, id: u32, n: u32) {
    if c.fallback == NONE || n > c.fallback_n {
        c.fallback = id;
        c.fallback_n = n;
    }
}

/// [`classify`] for [`WinnerRule::Dispersion`]: every competing rule is a candidate; the first one wins unless a
/// draw beats it.
#[inline]
fn classify_dispersion(
    hot: &[Hot],
    active: &[u32],
    min: u32,
    cands: &mut [Cand],
    comp: &mut Vec<Comp>,
) -> Plan {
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
        comp.push(comp_of(id, r));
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
    Plan::Pass
}

/// [`classify`] for [`WinnerRule::MostSpecific`]: the competing rules of the highest order are the candidates;
/// the first [`TIED`] of them are remembered, so that the draws need not walk the active rules again.
#[inline]
fn classify_most_specific(
    hot: &[Hot],
    active: &[u32],
    min: u32,
    cands: &mut [Cand],
    comp: &mut Vec<Comp>,
) -> Plan {
    let mut any_ties = false;
    for &id in active {
        let r = &hot[id as usize];
        let c = &mut cands[usize::from(r.action)];
        track_fallback(c, id, r.n);
        if r.n < min {
            continue;
        }
        let o = r.order();
        if c.rule == NONE || o > c.order {
            c.rule = id;
            c.order = o;
            c.ties = 1;
            c.tied[0] = id;
        } else if o == c.order {
            if (c.ties as usize) < TIED {
                c.tied[c.ties as usize] = id;
            }
            c.ties += 1;
            any_ties = true;
        }
    }
    if cands.iter().all(|c| c.ties as usize <= TIED) {
        // Every tie is remembered: draw among the tied rules only.
        return if any_ties { Plan::Tied } else { Plan::None };
    }
    // More ties than remembered: the draws walk the competing rules.
    for &id in active {
        let r = &hot[id as usize];
        if r.n >= min {
            comp.push(comp_of(id, r));
        }
    }
    if any_ties { Plan::Pass } else { Plan::None }
}

/// [`classify`] for [`WinnerRule::Maximal`]: the competing rules whose view no other competing view of the same
/// action strictly includes are the candidates.
#[inline]
fn classify_maximal(
    hot: &[Hot],
    active: &[u32],
    min: u32,
    full: u16,
    cands: &mut [Cand],
    comp: &mut Vec<Comp>,
) -> Plan {
    for &id in active {
        let r = &hot[id as usize];
        let c = &mut cands[usize::from(r.action)];
        track_fallback(c, id, r.n);
        if r.n < min {
            continue;
        }
        comp.push(comp_of(id, r));
        c.masks[usize::from(r.mask >> 6)] |= 1u64 << (r.mask & 63);
    }
    let mut any_ties = false;
    for &Comp { id, action, mask } in comp.iter() {
        let c = &mut cands[usize::from(action)];
        if c.has_superset(mask, full) {
            continue;
        }
        if c.rule == NONE {
            c.rule = id;
        }
        c.ties += 1;
        any_ties |= c.ties > 1;
    }
    if any_ties { Plan::Pass } else { Plan::None }
}

/// The part of [`winners`] that draws: the dispersion of every candidate of an action with a choice, lowest wins
/// (the first candidate on equal draws). `draw` may return any increasing function of the dispersion: the learner
/// draws its square (`Estimate::sample_dispersion_squared`, the same draw of equation 1 without square roots).
#[inline]
pub(super) fn choose<D: FnMut(&Estimate) -> f64>(
    store: &Store,
    config: &SelectionParams,
    full: u16,
    cands: &mut [Cand],
    comp: &[Comp],
    plan: Plan,
    draw: &mut D,
) {
    let rules = store.rules();
    match plan {
        Plan::None => {}
        Plan::Tied => {
            for c in cands.iter_mut().filter(|c| c.ties >= 2) {
                for &id in &c.tied[..c.ties as usize] {
                    let s = draw(&rules[id as usize].est);
                    if s < c.score {
                        c.score = s;
                        c.rule = id;
                    }
                }
            }
        }
        // One loop per winner rule, so that the lowest-dispersion loop tests nothing but the number of candidates.
        Plan::Pass => match config.winner {
            WinnerRule::Dispersion => draw_pass(rules, comp, cands, draw, |_, _| true),
            WinnerRule::MostSpecific => {
                draw_pass(rules, comp, cands, draw, |c, m| order(m) == c.order)
            }
            WinnerRule::Maximal => {
                draw_pass(rules, comp, cands, draw, |c, m| !c.has_superset(m, full))
            }
        },
    }
}

/// The draws of [`Plan::Pass`]: every competing rule of an action with a choice that `candidate` (given the action's
/// [`Cand`] and the rule's mask) accepts, in canonical order.
#[inline(always)]
pub(super) fn draw_pass<D: FnMut(&Estimate) -> f64>(
    rules: &[Rule],
    comp: &[Comp],
    cands: &mut [Cand],
    draw: &mut D,
    candidate: impl Fn(&Cand, u16) -> bool,
) {
    for &Comp { id, action, mask } in comp {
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

/// [`upper_cube`] for n = 0 … [`UPPER_TABLE`] − 1, built on first use.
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
            // The bound computed in full, as `dispersion_upper` defines it.
            let f = f64::from(n.saturating_sub(1).max(1));
            let h = 2.0 / (9.0 * f);
            let c = (1.0 - h - 1.644_853_626_951_472_2 * h.sqrt()).max(1e-4);
            let want = e.e2() / (c * c * c);
            assert_eq!(dispersion_upper(&e).to_bits(), want.to_bits(), "n = {n}");
        }
    }
}
