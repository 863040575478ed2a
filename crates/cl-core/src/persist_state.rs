//! The `slots` and `errors` fields of a rule file and each rule's `slot`: the run-level state that a learner with a
//! capacity or an option reading the average error needs to continue exactly.
//!
//! ```text
//! "rules": [ { "features": [...], ..., "slot": 12 }, ... ],
//! "slots": { "hand": 37, "free": [40, 3] },
//! "errors": { "empty_rule": { "q": -0.31, "e2": 0.02, "n": 1200 }, "mean_error": 0.12, "count": 1187 }
//! ```
//!
//! - With a capacity ([`crate::Capacity`]) eviction's rotating hand walks the rule slots, so the file keeps the
//!   slot layout: every rule's `slot`, the empty slots in `slots.free` (in the order they were freed: the last one
//!   is filled first) and the next slot the hand examines, `slots.hand`. The rules stay in canonical order. Under a
//!   [`crate::CapacitySchedule`] without `from` whose cap has begun to fall, `slots.fall_from` keeps the rule count
//!   it falls from.
//! - With `capacity.share` the `slots` field also keeps the decisions counted per detector combination
//!   (`slots.wins`, indexed by the combination's mask).
//! - With the error trigger, the parents' bias or the crowding victim the file keeps the empty rule and the running
//!   mean error (`errors`: its statistics, the mean and how many errors it averages).
//!
//! Each is written only when the configuration uses it, so other learners' files do not change. A file without
//! them loads as before they existed: the rules in canonical order in the first slots, the hand at slot 0, the
//! empty rule and the mean error empty.

use serde::{Deserialize, Deserializer, Serialize};

use cl_stats::Estimate;

use crate::learner::ErrorTrack;
use crate::{Learner, PersistError};

/// The `slots` field: the next slot eviction examines and the empty slots.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SlotsRepr {
    hand: usize,
    free: Vec<u32>,
    /// The rule count at which a capacity schedule without `from` began to fall, once it has.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fall_from: Option<usize>,
    /// Per detector combination (indexed by its mask), the decisions counted by `capacity.share`; written only
    /// with that option.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    wins: Vec<u64>,
}

/// The `errors` field: the empty rule and the running mean error. A `null` number reads as NaN, refused with
/// its field named.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ErrorsRepr {
    empty_rule: EmptyRuleRepr,
    #[serde(deserialize_with = "number_or_null")]
    mean_error: f64,
    count: u64,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct EmptyRuleRepr {
    #[serde(deserialize_with = "number_or_null")]
    q: f64,
    #[serde(deserialize_with = "number_or_null")]
    e2: f64,
    n: u32,
}

/// A number, or NaN for `null` (how JSON writes a non-finite number), for the check to name the field.
fn number_or_null<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

impl Learner {
    /// Whether the file keeps the slot layout: eviction walks the slots only under a capacity.
    pub(crate) fn saves_slots(&self) -> bool {
        self.config.params.budget.capacity().is_some()
    }

    /// The `slots` field, `None` when the configuration has no capacity.
    pub(crate) fn slots_repr(&self) -> Option<SlotsRepr> {
        let state = self.capacity.as_ref()?;
        self.saves_slots().then(|| SlotsRepr {
            hand: state.hand,
            free: self.store.free_slots().to_vec(),
            fall_from: state.fall_from,
            wins: state.view_wins.clone(),
        })
    }

    /// The `errors` field, `None` when no option reads the empty rule or the mean error.
    pub(crate) fn errors_repr(&self) -> Option<ErrorsRepr> {
        self.errors.as_ref().map(|track| {
            let (empty, mean_error, count) = track.parts();
            ErrorsRepr {
                empty_rule: EmptyRuleRepr {
                    q: empty.q(),
                    e2: empty.e2(),
                    n: empty.n(),
                },
                mean_error,
                count,
            }
        })
    }

    /// Restores the `errors` field, checked.
    pub(crate) fn load_errors(&mut self, errors: Option<&ErrorsRepr>) -> Result<(), PersistError> {
        let Some(e) = errors else {
            return Ok(());
        };
        let r = &e.empty_rule;
        let empty = Estimate::from_parts(r.q, r.e2, r.n)
            .map_err(|err| PersistError::Inconsistent(format!("errors.empty_rule: {err}")))?;
        if !(e.mean_error.is_finite() && e.mean_error >= 0.0) {
            return bad(format!(
                "errors.mean_error = {} must be finite and >= 0",
                e.mean_error
            ));
        }
        if e.count == 0 && e.mean_error != 0.0 {
            return bad(format!(
                "errors.mean_error = {} with errors.count = 0 (no error recorded) must be 0",
                e.mean_error
            ));
        }
        // Kept only when an option reads it (as it is written only then).
        if let Some(track) = self.errors.as_mut() {
            *track = ErrorTrack::from_parts(empty, e.mean_error, e.count);
        }
        Ok(())
    }

    /// Restores the free list, the hand and the decisions per combination after the rules were put in their
    /// slots; a file without `slots.wins` starts the counts at 0.
    ///
    /// # Errors
    /// [`PersistError::Inconsistent`] when `slots.wins` is given without `capacity.share` or with a length other
    /// than the number of detector combinations.
    pub(crate) fn load_slots(&mut self, slots: Option<&SlotsRepr>) -> Result<(), PersistError> {
        if let Some(s) = slots {
            self.store.set_free(s.free.clone());
            let needed = self.capacity.as_ref().map_or(0, |c| c.view_wins.len());
            if !s.wins.is_empty() && s.wins.len() != needed {
                return bad(format!(
                    "slots.wins has {} entries, the configuration needs {} (one per detector combination with capacity.share, none without)",
                    s.wins.len(),
                    needed
                ));
            }
            if let Some(state) = self.capacity.as_mut() {
                state.hand = s.hand;
                state.fall_from = s.fall_from;
                if !s.wins.is_empty() {
                    state.view_wins.clone_from(&s.wins);
                }
            }
        }
        Ok(())
    }
}

/// Per slot, the index of the rule in it (`None`: an empty slot), from each rule's `slot` and the `slots` field,
/// checked: every slot below rules + free holds one rule or is listed free once, the hand is at most the slot count.
/// Without a `slots` field the rules fill the first slots in file order.
pub(crate) fn slot_order(
    rule_slots: &[Option<u32>],
    slots: Option<&SlotsRepr>,
) -> Result<Vec<Option<usize>>, PersistError> {
    let Some(s) = slots else {
        if let Some(k) = rule_slots.iter().position(Option::is_some) {
            return bad(format!(
                "rules[{k}].slot: given, but the file has no slots field"
            ));
        }
        return Ok((0..rule_slots.len()).map(Some).collect());
    };
    let n = rule_slots.len() + s.free.len();
    if s.hand > n {
        return bad(format!(
            "slots.hand = {} is beyond the {n} slots (rules + slots.free)",
            s.hand
        ));
    }
    // Per slot: who claimed it, rule k as k and free entry i as rules + i.
    let rules = rule_slots.len();
    let name = |owner: usize| match owner.checked_sub(rules) {
        None => format!("rules[{owner}]"),
        Some(i) => format!("slots.free[{i}]"),
    };
    let mut holder = vec![usize::MAX; n];
    let claimed = rule_slots
        .iter()
        .copied()
        .chain(s.free.iter().map(|&f| Some(f)));
    for (owner, slot) in claimed.enumerate() {
        // The field that names the slot: `rules[k].slot` or `slots.free[i]`.
        let field = || {
            let suffix = if owner < rules { ".slot" } else { "" };
            format!("{}{suffix}", name(owner))
        };
        let Some(slot) = slot else {
            return bad(format!(
                "{} is missing (the file has a slots field)",
                field()
            ));
        };
        let Some(h) = holder.get_mut(slot as usize) else {
            return bad(format!(
                "{} = {slot} is out of range (the file has {n} slots: rules + slots.free)",
                field()
            ));
        };
        if *h != usize::MAX {
            return bad(format!(
                "{} = {slot}: slot already taken by {}",
                field(),
                name(*h)
            ));
        }
        *h = owner;
    }
    let order = holder
        .into_iter()
        .map(|owner| (owner < rules).then_some(owner))
        .collect();
    Ok(order)
}

fn bad<T>(msg: String) -> Result<T, PersistError> {
    Err(PersistError::Inconsistent(msg))
}
