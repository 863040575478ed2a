//! A fuzz target over the configuration: generated TOML, from the embedded configuration with fields replaced
//! by adversarial values, removed, added or retyped, and with bytes of the text changed, is read, validated and
//! driven to the start of a run (the task built, one training iteration, its checkpoint serialized).
//! Each case must end, within a time limit, in a run or a typed error: never a panic, an abort or a hang.
//!
//! The normal test run tries 256 cases; `PROPTEST_CASES=100000 cargo test --release -p cl-experiment --test cl-experiment config_fuzz`
//! is the long run (see `docs/reliability.md`).

use std::sync::mpsc;
use std::time::Duration;

use arm_task::config::BenchConfig;
use arm_task::task::Task;
use cl_experiment::protocol::{RunOptions, Silent, run_protocol};
use proptest::prelude::*;
use toml::Value;

/// The longest a case may take before it counts as a hang.
const CASE_LIMIT: Duration = Duration::from_secs(20);

/// The embedded configuration as a TOML value.
fn paper() -> Value {
    let text = BenchConfig::paper().to_toml().unwrap();
    toml::from_str(&text).unwrap()
}

/// Every leaf of `v` (and every table and array), as a path of keys and indices.
fn paths(v: &Value, prefix: &mut Vec<Step>, out: &mut Vec<Vec<Step>>) {
    out.push(prefix.clone());
    match v {
        Value::Table(t) => {
            for (k, child) in t {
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

#[derive(Clone, Debug)]
enum Step {
    Key(String),
    Index(usize),
}

fn at<'a>(v: &'a mut Value, path: &[Step]) -> Option<&'a mut Value> {
    path.iter().try_fold(v, |v, step| match (step, v) {
        (Step::Key(k), Value::Table(t)) => t.get_mut(k),
        (Step::Index(i), Value::Array(a)) => a.get_mut(*i),
        _ => None,
    })
}

/// Adversarial numbers: extremes, non-finite, tiny, huge and ordinary.
fn floats() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(-0.0),
        Just(-1.0),
        Just(1e308),
        Just(-1e308),
        Just(1.7e308),
        Just(-1.7e308),
        Just(f64::MAX),
        Just(f64::MIN_POSITIVE),
        Just(1e-300),
        Just(5e-324),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(1e7),
        Just(1e12),
        any::<f64>(),
        -10.0..10.0f64,
    ]
}

/// Adversarial integers.
fn ints() -> impl Strategy<Value = i64> {
    prop_oneof![
        Just(0i64),
        Just(1),
        Just(2),
        Just(-1),
        Just(i64::MAX),
        Just(i64::MIN),
        Just(1_000_000_000_000),
        Just(65_536),
        Just(4097),
        any::<i64>(),
        0..100_000i64,
    ]
}

/// Adversarial replacement values of any type: numbers, wrong types, empty and long containers.
fn adversarial() -> impl Strategy<Value = Value> {
    prop_oneof![
        4 => floats().prop_map(Value::Float),
        4 => ints().prop_map(Value::Integer),
        1 => any::<bool>().prop_map(Value::Boolean),
        1 => "[a-z_+ ]{0,12}".prop_map(Value::String),
        1 => Just(Value::Array(vec![])),
        1 => Just(Value::Array(vec![Value::String("e_theta".into()); 3])),
        1 => Just(Value::Table(toml::Table::new())),
    ]
}

#[derive(Clone, Debug)]
enum Edit {
    /// A number of the same type (a float for a float, an integer for an integer); other leaves are left.
    Number(usize, f64, i64),
    Replace(usize, Value),
    Remove(usize),
    Add(usize, String, Value),
    Duplicate(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    let path = any::<usize>();
    prop_oneof![
        12 => (path, floats(), ints()).prop_map(|(p, f, i)| Edit::Number(p, f, i)),
        2 => (path, adversarial()).prop_map(|(p, v)| Edit::Replace(p, v)),
        1 => path.prop_map(Edit::Remove),
        1 => (path, "[a-z_]{1,10}", adversarial()).prop_map(|(p, k, v)| Edit::Add(p, k, v)),
        1 => path.prop_map(Edit::Duplicate),
    ]
}

/// Applies `e` to `v`, choosing the target among its current paths.
fn apply(v: &mut Value, e: &Edit) {
    let mut all = Vec::new();
    paths(v, &mut Vec::new(), &mut all);
    let pick = |i: usize| all[i % all.len()].clone();
    match e {
        Edit::Number(i, f, n) => match at(v, &pick(*i)) {
            Some(slot @ Value::Float(_)) => *slot = Value::Float(*f),
            Some(slot @ Value::Integer(_)) => *slot = Value::Integer(*n),
            _ => {}
        },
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
                    (Step::Key(k), Value::Table(t)) => {
                        t.remove(k);
                    }
                    (Step::Index(i), Value::Array(a)) => {
                        a.remove(*i);
                    }
                    _ => {}
                }
            }
        }
        Edit::Add(i, key, new) => {
            if let Some(Value::Table(t)) = at(v, &pick(*i)) {
                t.insert(key.clone(), new.clone());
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

/// Reads, validates and starts a run of the configuration `text`: the outcome, or `Err` for a typed refusal.
fn drive(text: &str) -> Result<(), String> {
    let cfg = BenchConfig::from_toml(text).map_err(|e| e.to_string())?;
    let task = Task::new(cfg.task.clone()).map_err(|e| e.to_string())?;
    let mut protocol = cfg.protocol.clone();
    protocol.runs = 1;
    if protocol.iterations < 2 {
        // One iteration is the whole run, with its final evaluation: the start is the task, built above.
        return Ok(());
    }
    let options = RunOptions {
        stop_after: Some(1),
        ..RunOptions::default()
    };
    let outcome = run_protocol(&task, "fuzz", &cfg.learner, &protocol, options, &Silent);
    if outcome.stopped == [0] {
        Ok(())
    } else {
        Err(format!("{:?}", outcome.failed))
    }
}

/// [`drive`] on another thread, failing the case if it takes longer than [`CASE_LIMIT`].
fn drive_in_time(text: String) -> Result<Result<(), String>, TestCaseError> {
    let (send, receive) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = send.send(drive(&text));
    });
    match receive.recv_timeout(CASE_LIMIT) {
        Ok(outcome) => Ok(outcome),
        Err(mpsc::RecvTimeoutError::Timeout) => Err(TestCaseError::fail(
            "the case did not finish in time (a hang)",
        )),
        Err(mpsc::RecvTimeoutError::Disconnected) => Err(TestCaseError::fail("the case panicked")),
    }
}

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(256)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn generated_configurations_reach_the_run_or_a_typed_error(
        edits in proptest::collection::vec(edit(), 1..5),
        bytes in proptest::option::weighted(0.1, proptest::collection::vec((any::<usize>(), any::<u8>()), 1..3)),
    ) {
        let mut v = paper();
        for e in &edits {
            apply(&mut v, e);
        }
        let mut text = toml::to_string(&v).unwrap_or_default().into_bytes();
        for (i, b) in bytes.unwrap_or_default() {
            if !text.is_empty() {
                let at = i % text.len();
                text[at] = b;
            }
        }
        let text = String::from_utf8_lossy(&text).into_owned();
        if let Err(message) = drive_in_time(text)? {
            prop_assert!(!message.is_empty() && message.len() < 4000, "{message}");
        }
    }
}

#[test]
fn the_embedded_configuration_reaches_the_run() {
    let text = toml::to_string(&paper()).unwrap();
    assert_eq!(drive(&text), Ok(()));
}
