//! The rule store: a slab of rules and, per detector combination, an index from packed view to the rules of that view.
//!
//! A situation's active rules are found with one hash look-up per detector combination that holds rules
//! (at most 2^detectors − 1, 11 for the paper's problem), whatever the number of rules.
//! The rules of one view form a linked list sorted by action, so the active rules come out in a canonical order
//! (combination mask ascending, then action ascending) that does not depend on slot numbers or insertion order.

use cl_stats::Estimate;

use crate::hash::FixedMap;

/// The order (number of detectors) of every detector mask: a table, since `count_ones` is a software loop on the
/// baseline x86-64 target (no `popcnt`).
pub(crate) static ORDER: [u8; 256] = {
    let mut t = [0u8; 256];
    let mut m = 0;
    while m < 256 {
        t[m] = (m as u32).count_ones() as u8;
        m += 1;
    }
    t
};

/// The order of a detector mask (masks are below 256: at most 8 detectors).
#[inline]
pub(crate) fn order(mask: u16) -> u32 {
    u32::from(ORDER[usize::from(mask & 0xFF)])
}

/// No rule (end of a view's list, or an empty slot).
pub(crate) const NONE: u32 = u32::MAX;

/// A set of detector masks (each below 256), one bit per mask.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct MaskSet([u64; 4]);

impl MaskSet {
    /// The masks of `heads` ([`Store::heads`]).
    #[inline]
    pub fn of_heads(heads: &[(u16, u32)]) -> MaskSet {
        let mut set = MaskSet::default();
        for &(m, _) in heads {
            set.insert(m);
        }
        set
    }

    /// Adds `mask`.
    #[inline]
    pub fn insert(&mut self, mask: u16) {
        self.0[usize::from(mask >> 6) & 3] |= 1u64 << (mask & 63);
    }

    /// The masks of `self` that are not in `other`, ascending.
    pub fn difference(self, other: MaskSet) -> impl Iterator<Item = u16> {
        (0..4u16).flat_map(move |word| {
            let mut left = self.0[usize::from(word)] & !other.0[usize::from(word)];
            std::iter::from_fn(move || {
                (left != 0).then(|| {
                    let bit = left.trailing_zeros() as u16;
                    left &= left - 1;
                    word << 6 | bit
                })
            })
        })
    }
}

/// One partial rule r(v, a): its view (detector mask and packed features), its action and its statistics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rule {
    /// q, e², n (equations 1–4).
    pub est: Estimate,
    /// Packed feature indices of the view's detectors.
    pub key: u64,
    /// The learning step of the last update (habituation).
    pub last_used: u32,
    /// Habituation level h ≥ 0.
    pub habit: f32,
    /// Total weight W of the samples seen, each weighing 1/h (habituation); equals n without habituation.
    pub weight: f32,
    /// Detector subset of the view (bit i = detector i); 0 marks a free slot.
    pub mask: u16,
    /// The action index.
    pub action: u16,
}

impl Rule {
    /// The order of the rule's view (its number of features).
    #[inline]
    pub fn order(&self) -> u32 {
        order(self.mask)
    }
}

/// The fields of a rule read for every active rule of every step, kept apart from the statistics (hot/cold split):
/// finding the active rules and their winners reads 12 bytes per rule instead of a whole [`Rule`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Hot {
    /// Next rule of the same view (higher action), or [`NONE`].
    pub next: u32,
    /// The rule's sample count (a copy of `est.n()`).
    pub n: u32,
    /// Detector subset of the view; 0 marks a free slot.
    pub mask: u16,
    /// The action index.
    pub action: u16,
}

impl Hot {
    /// The order of the rule's view.
    #[inline]
    pub fn order(&self) -> u32 {
        order(self.mask)
    }
}

/// The rules and their index.
#[derive(Debug, Clone)]
pub(crate) struct Store {
    rules: Vec<Rule>,
    hot: Vec<Hot>,
    free: Vec<u32>,
    /// Per detector mask: packed view key → first rule of that view's list.
    views: Vec<FixedMap<u64, u32>>,
    /// Per detector mask: number of rules.
    counts: Vec<u32>,
    /// Masks holding at least one rule, ascending.
    live: Vec<u16>,
    total: usize,
}

impl Store {
    pub fn new(subsets: usize) -> Self {
        Store {
            rules: Vec::new(),
            hot: Vec::new(),
            free: Vec::new(),
            views: (0..subsets).map(|_| FixedMap::default()).collect(),
            counts: vec![0; subsets],
            live: Vec::new(),
            total: 0,
        }
    }

    #[inline]
    pub fn total(&self) -> usize {
        self.total
    }

    /// The slab of rules, by slot (a free slot has mask 0).
    #[inline]
    pub fn rules(&self) -> &[Rule] {
        &self.rules
    }

    /// The hot records, by slot.
    #[inline]
    pub fn hot(&self) -> &[Hot] {
        &self.hot
    }

    /// Per detector mask, the number of rules.
    #[inline]
    pub fn counts(&self) -> &[u32] {
        &self.counts
    }

    /// The masks holding at least one rule, ascending.
    #[inline]
    pub fn live(&self) -> &[u16] {
        &self.live
    }

    /// The first rule of view (mask, key), or [`NONE`].
    #[inline]
    pub fn head(&self, mask: u16, key: u64) -> u32 {
        self.views[usize::from(mask)]
            .get(&key)
            .copied()
            .unwrap_or(NONE)
    }

    /// The rule of view (mask, key) with `action`, or [`NONE`].
    #[inline]
    pub fn find(&self, mask: u16, key: u64, action: u16) -> u32 {
        self.in_list(self.head(mask, key), action)
    }

    /// The rule with `action` in the view's list that starts at `head`, or [`NONE`].
    #[inline]
    pub fn in_list(&self, head: u32, action: u16) -> u32 {
        let mut id = head;
        while id != NONE {
            let h = &self.hot[id as usize];
            if h.action == action {
                return id;
            }
            if h.action > action {
                return NONE;
            }
            id = h.next;
        }
        NONE
    }

    /// The rule with `action` in the list that starts at `head` of the view (`mask`, `key`), or [`NONE`], as
    /// [`Store::in_list`]; first tried at slot `head + action`, where a view whose rules were stored together for
    /// every action in order has it (the order-1 views of [`Learner::new`](crate::Learner::new)): that slot is the
    /// rule if it holds this view's rule with `action`, found without following the list.
    #[inline]
    pub fn in_view(&self, head: u32, mask: u16, key: u64, action: u16) -> u32 {
        let at = head as usize + usize::from(action);
        if let (Some(h), Some(r)) = (self.hot.get(at), self.rules.get(at))
            && h.mask == mask
            && h.action == action
            && r.key == key
        {
            return at as u32;
        }
        self.in_list(head, action)
    }

    /// Inserts a rule (which must not exist) with empty statistics; returns its slot.
    pub fn insert(&mut self, mask: u16, key: u64, action: u16, step: u32) -> u32 {
        let rule = Rule {
            est: Estimate::new(),
            key,
            last_used: step,
            habit: 0.0,
            weight: 0.0,
            mask,
            action,
        };
        let hot = Hot {
            next: NONE,
            n: 0,
            mask,
            action,
        };
        let id = match self.free.pop() {
            Some(id) => {
                self.rules[id as usize] = rule;
                self.hot[id as usize] = hot;
                id
            }
            None => {
                self.reserve_slot();
                self.rules.push(rule);
                self.hot.push(hot);
                (self.rules.len() - 1) as u32
            }
        };
        // Link into the view's list, sorted by action.
        let m = usize::from(mask);
        let head = self.views[m].get(&key).copied().unwrap_or(NONE);
        if head == NONE || self.hot[head as usize].action > action {
            self.hot[id as usize].next = head;
            self.views[m].insert(key, id);
        } else {
            let mut prev = head;
            loop {
                let nx = self.hot[prev as usize].next;
                if nx == NONE || self.hot[nx as usize].action > action {
                    self.hot[id as usize].next = nx;
                    self.hot[prev as usize].next = id;
                    break;
                }
                prev = nx;
            }
        }
        if self.counts[m] == 0 {
            let pos = self.live.partition_point(|&x| x < mask);
            self.live.insert(pos, mask);
        }
        self.counts[m] += 1;
        self.total += 1;
        id
    }

    /// The free slots, in the order they were freed: [`Store::insert`] takes the last one first.
    pub fn free_slots(&self) -> &[u32] {
        &self.free
    }

    /// Appends an empty slot to the slab, not on the free list (a loaded layout's hole; see [`Store::set_free`]).
    pub fn push_vacant(&mut self) {
        self.reserve_slot();
        self.rules.push(Rule {
            est: Estimate::new(),
            key: 0,
            last_used: 0,
            habit: 0.0,
            weight: 0.0,
            mask: 0,
            action: 0,
        });
        self.hot.push(Hot {
            next: NONE,
            n: 0,
            mask: 0,
            action: 0,
        });
    }

    /// Replaces the free list: `free` must list every empty slot once (a loaded layout).
    pub fn set_free(&mut self, free: Vec<u32>) {
        debug_assert!(free.iter().all(|&id| self.rules[id as usize].mask == 0));
        debug_assert_eq!(free.len() + self.total, self.rules.len());
        self.free = free;
    }

    /// Room for one more slot at the end of the slab.
    fn reserve_slot(&mut self) {
        if self.rules.len() == self.rules.capacity() {
            // Grow by 1.5× rather than 2× to bound the slab's slack (memory per rule, docs/algorithm.md).
            let extra = (self.rules.len() / 2).max(64);
            self.rules.reserve_exact(extra);
            self.hot.reserve_exact(extra);
        }
    }

    /// Sets the statistics of the rule in slot `id` (keeping the hot copy of n in step).
    #[inline]
    pub fn set_estimate(&mut self, id: u32, est: Estimate) {
        self.rules[id as usize].est = est;
        self.hot[id as usize].n = est.n();
    }

    /// Sets the habituation state of the rule in slot `id`: its level, the total weight of its samples and the step
    /// of its last update.
    #[inline]
    pub fn set_habituation(&mut self, id: u32, habit: f32, weight: f32, last_used: u32) {
        let r = &mut self.rules[id as usize];
        r.habit = habit;
        r.weight = weight;
        r.last_used = last_used;
    }

    /// Removes the rule in slot `id` (which must be live).
    pub fn remove(&mut self, id: u32) {
        let r = self.rules[id as usize];
        let h = self.hot[id as usize];
        let m = usize::from(r.mask);
        let head = self.views[m].get(&r.key).copied().unwrap_or(NONE);
        if head == id {
            if h.next == NONE {
                self.views[m].remove(&r.key);
            } else {
                self.views[m].insert(r.key, h.next);
            }
        } else {
            let mut prev = head;
            while prev != NONE {
                let nx = self.hot[prev as usize].next;
                if nx == id {
                    self.hot[prev as usize].next = h.next;
                    break;
                }
                prev = nx;
            }
        }
        self.rules[id as usize].mask = 0;
        self.hot[id as usize].mask = 0;
        self.hot[id as usize].next = NONE;
        self.free.push(id);
        self.counts[m] -= 1;
        self.total -= 1;
        if self.counts[m] == 0
            && let Ok(pos) = self.live.binary_search(&r.mask)
        {
            self.live.remove(pos);
        }
    }

    /// Appends the active rules of the situation with packed key `key` to `out`, in canonical order; returns the
    /// masks of the situation's views that hold rules.
    #[inline]
    pub fn active(&self, key: u64, key_bits: &[u64], out: &mut Vec<u32>) -> MaskSet {
        self.active_each(key, key_bits, out, |_, _, _| {})
    }

    /// [`Store::active`], calling `visit` with each rule's slot, hot record and order as the walk appends it (a
    /// caller that reads every active rule reads it here, while the record is at hand, instead of in a second
    /// pass; the order is that of the view, found once per view).
    #[inline(always)]
    pub fn active_each(
        &self,
        key: u64,
        key_bits: &[u64],
        out: &mut Vec<u32>,
        mut visit: impl FnMut(u32, &Hot, u32),
    ) -> MaskSet {
        out.clear();
        let mut views = MaskSet::default();
        // The views' look-ups are independent of each other: made first, a chunk at a time, their cache misses
        // overlap instead of each waiting for the previous view's list to be walked.
        let mut heads = [NONE; 16];
        for chunk in self.live.chunks(heads.len()) {
            for (head, &m) in heads.iter_mut().zip(chunk) {
                *head = self.head(m, key & key_bits[usize::from(m)]);
            }
            for (&head, &m) in heads.iter().zip(chunk) {
                let mut id = head;
                if id != NONE {
                    views.insert(m);
                }
                let o = order(m);
                while id != NONE {
                    out.push(id);
                    let h = &self.hot[id as usize];
                    visit(id, h, o);
                    id = h.next;
                }
            }
        }
        views
    }

    /// The first rule of each view of the situation with packed key `key` that holds rules, as (mask, slot) in
    /// ascending mask order, into `out`. The look-ups are independent of each other, so their cache misses overlap.
    #[inline]
    pub fn heads(&self, key: u64, key_bits: &[u64], out: &mut Vec<(u16, u32)>) {
        out.clear();
        for &m in &self.live {
            let head = self.head(m, key & key_bits[usize::from(m)]);
            if head != NONE {
                out.push((m, head));
            }
        }
    }

    /// The rules of the views whose first rules are `heads` ([`Store::heads`]) into `out`, in canonical order,
    /// calling `visit` as [`Store::active_each`] does.
    #[inline(always)]
    pub fn list(
        &self,
        heads: &[(u16, u32)],
        out: &mut Vec<u32>,
        mut visit: impl FnMut(u32, &Hot, u32),
    ) {
        out.clear();
        for &(m, head) in heads {
            let o = order(m);
            let mut id = head;
            while id != NONE {
                out.push(id);
                let h = &self.hot[id as usize];
                visit(id, h, o);
                id = h.next;
            }
        }
    }

    /// Appends the active rules with action `a` of the situation with packed key `key` to `out`, in canonical order:
    /// those of [`Store::active`] with that action, each view's list walked only up to `a` (it is sorted by action).
    ///
    /// Every view is looked up first, then the lists are walked side by side, one rule of each per round: the
    /// look-ups and the lists are independent, so their cache misses overlap instead of following one another.
    #[inline]
    pub fn active_with_action(&self, key: u64, key_bits: &[u64], a: u16, out: &mut Vec<u32>) {
        out.clear();
        out.extend(
            self.live
                .iter()
                .map(|&m| self.head(m, key & key_bits[usize::from(m)])),
        );
        // Each cursor ends on its view's rule with action `a` or on NONE.
        let mut moved = true;
        while moved {
            moved = false;
            for id in out.iter_mut().filter(|id| **id != NONE) {
                let h = &self.hot[*id as usize];
                if h.action < a {
                    *id = h.next;
                    moved |= h.next != NONE;
                } else if h.action > a {
                    *id = NONE;
                }
            }
        }
        out.retain(|&id| id != NONE);
    }

    /// Live slots in canonical order: (order, mask, key, action).
    pub fn canonical_ids(&self) -> Vec<u32> {
        let mut ids: Vec<u32> = (0..self.rules.len() as u32)
            .filter(|&i| self.rules[i as usize].mask != 0)
            .collect();
        ids.sort_unstable_by_key(|&i| {
            let r = &self.rules[i as usize];
            (r.order(), r.mask, r.key, r.action)
        });
        ids
    }

    /// Bytes held by the store's containers (capacities, not lengths), index included.
    pub fn heap_bytes(&self) -> usize {
        let slab = self.rules.capacity() * std::mem::size_of::<Rule>()
            + self.hot.capacity() * std::mem::size_of::<Hot>();
        let free = self.free.capacity() * std::mem::size_of::<u32>();
        // hashbrown: one (key, value) slot and one control byte per bucket, plus a group of control bytes.
        let entry = std::mem::size_of::<(u64, u32)>() + 1;
        let maps: usize = self
            .views
            .iter()
            .map(|m| {
                if m.capacity() == 0 {
                    0
                } else {
                    buckets(m.capacity()) * entry + 16
                }
            })
            .sum();
        let fixed = self.views.capacity() * std::mem::size_of::<FixedMap<u64, u32>>()
            + self.counts.capacity() * 4
            + self.live.capacity() * 2;
        slab + free + maps + fixed
    }
}

/// hashbrown's bucket count for a reported capacity (capacity = 7/8 of the buckets from 8 buckets up).
fn buckets(capacity: usize) -> usize {
    if capacity < 8 {
        (capacity + 1).next_power_of_two()
    } else {
        (capacity * 8 / 7).next_power_of_two()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn record_sizes_behind_the_memory_figures() {
        // docs/algorithm.md derives the bytes per rule from these sizes.
        assert_eq!(std::mem::size_of::<Rule>(), 48);
        assert_eq!(std::mem::size_of::<Hot>(), 12);
    }

    #[test]
    fn insert_find_remove_keep_lists_sorted() {
        let mut s = Store::new(4);
        let ids: Vec<u32> = [2u16, 0, 1].iter().map(|&a| s.insert(3, 5, a, 0)).collect();
        let mut out = Vec::new();
        s.active(5, &[0, 0, 0, u64::MAX], &mut out);
        let actions: Vec<u16> = out.iter().map(|&i| s.hot[i as usize].action).collect();
        assert_eq!(actions, vec![0, 1, 2]);
        assert_eq!(s.find(3, 5, 1), ids[2]);
        s.remove(ids[2]);
        assert_eq!(s.find(3, 5, 1), NONE);
        assert_eq!(s.find(3, 5, 2), ids[0]);
        assert_eq!(s.total(), 2);
        s.remove(ids[0]);
        s.remove(ids[1]);
        assert!(s.live.is_empty());
        assert_eq!(s.head(3, 5), NONE);
    }

    /// `in_view` finds what `in_list` finds: in views stored together for every action (found at their place), and
    /// after a removal and the reuse of the freed slot by another view (found by the list, or not at all).
    #[test]
    fn in_view_finds_the_rule_of_in_list() {
        let mut s = Store::new(2);
        for key in 0..3u64 {
            for a in 0..4u16 {
                s.insert(1, key, a, 0);
            }
        }
        let check = |s: &Store| {
            for key in 0..4u64 {
                let head = s.head(1, key);
                for a in 0..5u16 {
                    assert_eq!(s.in_view(head, 1, key, a), s.in_list(head, a), "{key} {a}");
                }
            }
        };
        check(&s);
        // Key 1 loses its action 2; the freed slot goes to key 3, action 2, right after key 1's action 1.
        let gone = s.find(1, 1, 2);
        s.remove(gone);
        assert_eq!(s.insert(1, 3, 2, 0), gone);
        check(&s);
        assert_eq!(s.in_view(s.head(1, 1), 1, 1, 2), NONE);
        assert_eq!(s.in_view(s.head(1, 3), 1, 3, 2), gone);
        // Key 0 loses its action 0: its list starts at action 1, and `head + action` is past its rule.
        s.remove(s.find(1, 0, 0));
        check(&s);
    }
}
