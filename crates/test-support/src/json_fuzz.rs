//! Adversarial edits of the JSON files the harness reads, shared by its file fuzz targets.
//!
//! A [`Mutation`] is one to four [`Edit`]s of the file's JSON value (a number replaced by an adversarial one, a value
//! by one of another type, a member or an element removed, an array cut short or an element repeated) and, in one
//! case of ten, a few changed bytes or a truncation of the text. A sealed file ([`bench_base::checksum`]) is sealed
//! again after the edits of its value, so that they reach the checks behind the checksum; the byte changes come after
//! the seal, as a corruption would.

use proptest::prelude::*;
use serde_json::{Number, Value};

/// The cases of a fuzz target: `PROPTEST_CASES` when it is set (the long run), else `default` (the normal test run).
pub fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(default)
}

/// Adversarial numbers that JSON can hold (non-finite ones become `null`).
fn number() -> impl Strategy<Value = Value> {
    let float = |f: f64| Number::from_f64(f).map_or(Value::Null, Value::Number);
    prop_oneof![
        Just(Value::from(0)),
        Just(Value::from(-1)),
        Just(Value::from(1)),
        Just(Value::from(u64::MAX)),
        Just(Value::from(i64::MIN)),
        Just(Value::from(1u64 << 53)),
        Just(float(-0.0)),
        Just(float(-1.5)),
        Just(float(1e308)),
        Just(float(-1e308)),
        Just(float(5e-324)),
        Just(float(0.5)),
        Just(Value::Null),
        any::<f64>().prop_map(float),
        any::<i64>().prop_map(Value::from),
        (0u64..1_000_000).prop_map(Value::from),
    ]
}

/// Adversarial values of any type.
fn value() -> impl Strategy<Value = Value> {
    prop_oneof![
        4 => number(),
        1 => any::<bool>().prop_map(Value::Bool),
        2 => "[a-z_|\n\\- ]{0,12}".prop_map(Value::String),
        1 => Just(Value::Array(vec![])),
        1 => Just(Value::Array(vec![Value::from(1.0); 3])),
        1 => Just(Value::Object(serde_json::Map::new())),
    ]
}

/// One edit of a JSON value; its `usize` picks the target among the value's current paths.
#[derive(Clone, Debug)]
pub enum Edit {
    /// A number (only numbers are targets) replaced by an adversarial one.
    Number(usize, Value),
    /// Any value replaced.
    Replace(usize, Value),
    /// A member or an element removed.
    Remove(usize),
    /// An array cut to at most this many elements.
    Truncate(usize, usize),
    /// An array's first element repeated at its end.
    Duplicate(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    let path = any::<usize>();
    prop_oneof![
        8 => (path, number()).prop_map(|(p, v)| Edit::Number(p, v)),
        3 => (path, value()).prop_map(|(p, v)| Edit::Replace(p, v)),
        2 => path.prop_map(Edit::Remove),
        1 => (path, 0usize..3).prop_map(|(p, n)| Edit::Truncate(p, n)),
        1 => path.prop_map(Edit::Duplicate),
    ]
}

/// A mutation of a file: edits of its value, then, rarely, of its bytes.
#[derive(Clone, Debug)]
pub struct Mutation {
    edits: Vec<Edit>,
    bytes: Option<Vec<(usize, u8)>>,
    cut: Option<usize>,
}

/// Mutations: one to four edits; in one case of ten changed bytes, in one of twenty a truncation.
pub fn mutation() -> impl Strategy<Value = Mutation> {
    (
        proptest::collection::vec(edit(), 1..5),
        proptest::option::weighted(
            0.1,
            proptest::collection::vec((any::<usize>(), any::<u8>()), 1..4),
        ),
        proptest::option::weighted(0.05, any::<usize>()),
    )
        .prop_map(|(edits, bytes, cut)| Mutation { edits, bytes, cut })
}

#[derive(Clone, Debug)]
enum Step {
    Key(String),
    Index(usize),
}

/// Every path of `v` (tables, arrays and leaves), and whether it holds a number.
fn paths(v: &Value, prefix: &mut Vec<Step>, out: &mut Vec<(Vec<Step>, bool)>) {
    out.push((prefix.clone(), v.is_number()));
    match v {
        Value::Object(m) => {
            for (k, child) in m {
                prefix.push(Step::Key(k.clone()));
                paths(child, prefix, out);
                prefix.pop();
            }
        }
        Value::Array(a) => {
            for (i, child) in a.iter().enumerate() {
                prefix.push(Step::Index(i));
                paths(child, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

fn at<'a>(v: &'a mut Value, path: &[Step]) -> Option<&'a mut Value> {
    path.iter().try_fold(v, |v, step| match (step, v) {
        (Step::Key(k), Value::Object(m)) => m.get_mut(k),
        (Step::Index(i), Value::Array(a)) => a.get_mut(*i),
        _ => None,
    })
}

/// Applies `e` to `v`.
fn apply(v: &mut Value, e: &Edit) {
    let mut all = Vec::new();
    paths(v, &mut Vec::new(), &mut all);
    let numbers: Vec<&Vec<Step>> = all.iter().filter(|p| p.1).map(|p| &p.0).collect();
    let pick = |i: usize| all[i % all.len()].0.clone();
    match e {
        Edit::Number(i, new) => {
            if !numbers.is_empty()
                && let Some(slot) = at(v, &numbers[i % numbers.len()].clone())
            {
                *slot = new.clone();
            }
        }
        Edit::Replace(i, new) => {
            if let Some(slot) = at(v, &pick(*i)) {
                *slot = new.clone();
            }
        }
        Edit::Remove(i) => {
            let path = pick(*i);
            if let Some((last, parent)) = path.split_last()
                && let Some(p) = at(v, parent)
            {
                match (last, p) {
                    (Step::Key(k), Value::Object(m)) => {
                        m.remove(k);
                    }
                    (Step::Index(i), Value::Array(a)) => {
                        a.remove(*i);
                    }
                    _ => {}
                }
            }
        }
        Edit::Truncate(i, n) => {
            if let Some(Value::Array(a)) = at(v, &pick(*i)) {
                a.truncate(*n);
            }
        }
        Edit::Duplicate(i) => {
            if let Some(Value::Array(a)) = at(v, &pick(*i))
                && let Some(first) = a.first().cloned()
            {
                a.push(first);
            }
        }
    }
}

/// `text` (a JSON file; `sealed` if it carries a checksum member) with the mutation `m` applied.
pub fn mutate(text: &str, m: &Mutation, sealed: bool) -> String {
    let object = if sealed {
        bench_base::checksum::unseal(text).expect("the fixture is sealed")
    } else {
        text.to_string()
    };
    let mut v: Value = serde_json::from_str(&object).expect("the fixture is JSON");
    for e in &m.edits {
        apply(&mut v, e);
    }
    let compact = serde_json::to_string(&v).unwrap();
    let text = if sealed {
        bench_base::checksum::seal(&compact)
    } else {
        compact
    };
    let mut bytes = text.into_bytes();
    for &(i, b) in m.bytes.iter().flatten() {
        if !bytes.is_empty() {
            let n = bytes.len();
            bytes[i % n] = b;
        }
    }
    if let Some(cut) = m.cut {
        bytes.truncate(cut % (bytes.len() + 1));
    }
    String::from_utf8_lossy(&bytes).into_owned()
}
