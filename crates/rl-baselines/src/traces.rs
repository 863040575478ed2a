//! Sparse eligibility traces: the list of weights whose trace is above a cut-off, with an index into it.

use serde::{Deserialize, Serialize};

/// How the trace of an active feature is raised.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TraceKind {
    /// `z ← 1` (Singh & Sutton 1996): a trace never exceeds 1.
    Replacing,
    /// `z ← z + 1`: a feature active on consecutive steps accumulates, up to `1 / (1 − γλ)`.
    Accumulating,
}

/// Marks a weight that has no entry in the active list.
const NONE: u32 = u32::MAX;

/// The non-zero traces of a weight table, kept as a list so that decaying them costs the list's length, not the
/// table's.
#[derive(Debug, Clone)]
pub(crate) struct Traces {
    /// `(weight, trace)` pairs, every trace at or above the cut-off after each decay.
    active: Vec<(u32, f64)>,
    /// For each weight, its position in `active`, or [`NONE`].
    position: Vec<u32>,
}

impl Traces {
    /// No traces, for a table of `weights` weights (fewer than `u32::MAX`).
    pub(crate) fn new(weights: usize) -> Self {
        Self {
            active: Vec::new(),
            position: vec![NONE; weights],
        }
    }

    /// Raises the trace of `weight` as `kind` says; returns its previous value (`None` when it had no entry),
    /// for [`Traces::undo_raise`].
    pub(crate) fn raise(&mut self, weight: usize, kind: TraceKind) -> Option<f64> {
        match self.position[weight] {
            NONE => {
                self.position[weight] = self.active.len() as u32;
                self.active.push((weight as u32, 1.0));
                None
            }
            at => {
                let z = &mut self.active[at as usize].1;
                let previous = *z;
                *z = match kind {
                    TraceKind::Replacing => 1.0,
                    TraceKind::Accumulating => previous + 1.0,
                };
                Some(previous)
            }
        }
    }

    /// Undoes the last [`Traces::raise`] not yet undone, of `weight`, which returned `previous`.
    /// Undoing raises in the reverse order restores the traces exactly.
    pub(crate) fn undo_raise(&mut self, weight: usize, previous: Option<f64>) {
        match previous {
            Some(z) => self.active[self.position[weight] as usize].1 = z,
            None => {
                self.active.pop();
                self.position[weight] = NONE;
            }
        }
    }

    /// The active `(weight, trace)` pairs.
    pub(crate) fn active(&self) -> &[(u32, f64)] {
        &self.active
    }

    /// Adds `step · z` to the weight of every trace `z`.
    pub(crate) fn apply(&self, weights: &mut [f64], step: f64) {
        for &(w, z) in &self.active {
            weights[w as usize] += step * z;
        }
    }

    /// Adds `step · z` to the weight of every trace `z`, then multiplies the trace by `factor` and drops it if it
    /// falls below `cutoff`: [`Traces::apply`] and the decay in one pass over the list.
    pub(crate) fn apply_and_decay(
        &mut self,
        weights: &mut [f64],
        step: f64,
        factor: f64,
        cutoff: f64,
    ) {
        let mut i = 0;
        // A removal moves the last, not yet visited, entry to `i`, which is visited next.
        while i < self.active.len() {
            let (w, z) = &mut self.active[i];
            weights[*w as usize] += step * *z;
            *z *= factor;
            if *z < cutoff {
                self.remove_at(i);
            } else {
                i += 1;
            }
        }
    }

    /// The traces `active`, in this order, of a table of `weights` weights, their list of `capacity` (as it had
    /// grown); `None` if a weight is out of range or listed twice, a trace is not finite and positive, or the
    /// capacity is more than the list can have grown to.
    pub(crate) fn from_active(
        weights: usize,
        active: Vec<(u32, f64)>,
        capacity: usize,
    ) -> Option<Self> {
        // The list as it had grown (it never holds more than one entry per weight, so it never grew past twice that).
        if capacity > 2 * weights.max(4) {
            return None;
        }
        let mut grown = Vec::with_capacity(capacity.max(active.len()));
        grown.extend_from_slice(&active);
        let active = grown;
        let mut position = vec![NONE; weights];
        for (i, &(w, z)) in active.iter().enumerate() {
            let slot = position.get_mut(w as usize)?;
            if *slot != NONE || !(z.is_finite() && z > 0.0) {
                return None;
            }
            *slot = i as u32;
        }
        Some(Self { active, position })
    }

    /// Drops every trace.
    pub(crate) fn clear(&mut self) {
        for &(w, _) in &self.active {
            self.position[w as usize] = NONE;
        }
        self.active.clear();
    }

    /// The capacity of the active list.
    pub(crate) fn capacity(&self) -> usize {
        self.active.capacity()
    }

    /// The bytes held: the active list's capacity and the position index.
    pub(crate) fn memory_bytes(&self) -> usize {
        self.active.capacity() * std::mem::size_of::<(u32, f64)>()
            + self.position.capacity() * std::mem::size_of::<u32>()
    }

    fn remove_at(&mut self, i: usize) {
        let (gone, _) = self.active.swap_remove(i);
        self.position[gone as usize] = NONE;
        if let Some(&(moved, _)) = self.active.get(i) {
            self.position[moved as usize] = i as u32;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn consistent(t: &Traces) -> bool {
        let listed = t
            .active
            .iter()
            .enumerate()
            .all(|(i, &(w, _))| t.position[w as usize] == i as u32);
        let indexed = t.position.iter().filter(|&&p| p != NONE).count() == t.active.len();
        listed && indexed
    }

    #[test]
    fn raise_decay_and_cut() {
        let mut t = Traces::new(10);
        assert_eq!(t.raise(3, TraceKind::Accumulating), None);
        assert_eq!(t.raise(3, TraceKind::Accumulating), Some(1.0));
        t.raise(7, TraceKind::Replacing);
        t.raise(7, TraceKind::Replacing);
        assert_eq!(t.active(), &[(3, 2.0), (7, 1.0)]);
        t.apply_and_decay(&mut [0.0; 10], 0.0, 0.5, 0.3);
        assert_eq!(t.active(), &[(3, 1.0), (7, 0.5)]);
        t.apply_and_decay(&mut [0.0; 10], 0.0, 0.5, 0.3);
        // 7's trace, 0.25, falls below the cut-off and is dropped; 3 stays.
        assert_eq!(t.active(), &[(3, 0.5)]);
        assert!(consistent(&t));
        t.raise(1, TraceKind::Replacing);
        t.apply_and_decay(&mut [0.0; 10], 0.0, 0.5, 0.3);
        assert_eq!(t.active(), &[(1, 0.5)]);
        assert!(consistent(&t));
        t.clear();
        assert!(t.active().is_empty() && consistent(&t));
    }

    #[test]
    fn apply_and_decay_updates_each_traced_weight_once() {
        let mut t = Traces::new(4);
        for w in [0, 1, 2, 3] {
            t.raise(w, TraceKind::Replacing);
        }
        t.apply_and_decay(&mut [0.0; 4], 0.0, 0.5, 0.1);
        t.raise(1, TraceKind::Replacing);
        t.raise(3, TraceKind::Replacing);
        // Traces 0.5, 1, 0.5, 1: the 0.5 entries fall below the cut-off 0.3 and are swapped out mid-pass.
        let mut w = [0.0; 4];
        t.apply_and_decay(&mut w, 2.0, 0.5, 0.3);
        assert_eq!(w, [1.0, 2.0, 1.0, 2.0]);
        let mut left: Vec<_> = t.active().to_vec();
        left.sort_by_key(|&(w, _)| w);
        assert_eq!(left, [(1, 0.5), (3, 0.5)]);
        assert!(consistent(&t));
    }

    #[test]
    fn undoing_raises_in_reverse_restores_the_traces() {
        let mut t = Traces::new(10);
        t.raise(2, TraceKind::Accumulating);
        t.raise(5, TraceKind::Accumulating);
        let before = t.active().to_vec();
        let raised: Vec<_> = [5, 8, 8, 2]
            .iter()
            .map(|&w| (w, t.raise(w, TraceKind::Accumulating)))
            .collect();
        assert_eq!(t.active(), &[(2, 2.0), (5, 2.0), (8, 2.0)]);
        for &(w, previous) in raised.iter().rev() {
            t.undo_raise(w, previous);
        }
        assert_eq!(t.active(), &before[..]);
        assert!(consistent(&t));
    }
}
