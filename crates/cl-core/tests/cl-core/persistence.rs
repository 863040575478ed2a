//! The rule file: bad files give a clear `PersistError`, never a panic (a table of cases and a fuzz test);
//! version-1 files still load; a version-2 file whose content changed is refused by its checksum.

mod common;

use cl_core::{Learner, LearnerConfig, PersistError};

/// A version-1 rule file (flat configuration, no checksum): a bandit learner after 400 steps.
const V1: &str = include_str!("fixtures/rules-v1.json");
use common::*;
use proptest::prelude::*;

/// A small trained learner's rule file, with generated rules.
fn sample_file() -> String {
    let p = problem(&[3, 3, 2], 2, &[(1, 2)]);
    let mut l = Learner::new(p, bandit(LearnerConfig::recommended()).check().unwrap());
    let mut r = rng(3);
    train_bandit(&mut l, 3_000, &mut r, |f, a, _| {
        f64::from(f[0]) * 0.1 + a as f64 * 0.01
    });
    assert!(l.rules_total() > 3 * 8 * 2 / 2, "rules were generated");
    l.to_json().unwrap()
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap()
}

/// The index of the first generated (order ≥ 2) rule.
fn generated(v: &serde_json::Value) -> usize {
    v["rules"]
        .as_array()
        .unwrap()
        .iter()
        .position(|r| {
            r["features"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|x| !x.is_null())
                .count()
                >= 2
        })
        .expect("a generated rule")
}

#[test]
fn version_1_files_and_configurations_still_load() {
    // Version-1 files were written when `recommended()` explored with ε = 0.15.
    let mut then = LearnerConfig::recommended();
    then.selection.exploration = 0.15;
    let l = Learner::from_json(V1).unwrap();
    assert_eq!(l.config(), &bandit(then.clone()));
    assert_eq!(l.steps(), 400);
    // Saved again, it is a version-2 file that loads into the same learner.
    let v2 = l.to_json().unwrap();
    assert_eq!(json(&v2)["version"], 2);
    let again = Learner::from_json(&v2).unwrap();
    assert_eq!(again.to_json().unwrap(), v2);
    // The flat configurations of version-1 reports: `config::legacy`'s unit test.
}

#[test]
fn changed_version_2_files_are_refused() {
    let text = sample_file();
    Learner::from_json(&text).unwrap();
    // One flipped bit at a time, over the whole file: refused, or (a flip that keeps the meaning, such as `e` to
    // `E` in a number) loaded into the very same learner.
    let mut refused = 0;
    for i in 0..text.len() {
        let mut bytes = text.clone().into_bytes();
        bytes[i] ^= 1 << (i % 7);
        let Ok(flipped) = String::from_utf8(bytes) else {
            continue;
        };
        match Learner::from_json(&flipped) {
            Err(_) => refused += 1,
            Ok(l) => assert_eq!(
                l.to_json().unwrap(),
                text,
                "flip at byte {i} changed the learner"
            ),
        }
    }
    assert!(refused > text.len() / 2);
    // A changed value with valid JSON around it is refused by the checksum, which the message names.
    let changed = text.replacen("\"steps\": 3000,", "\"steps\": 2999,", 1);
    assert!(changed != text, "the edit did not apply");
    let err = Learner::from_json(&changed).unwrap_err();
    assert!(matches!(err, PersistError::Checksum { .. }), "{err}");
    assert!(err.to_string().contains("checksum"));
    // Whitespace is free.
    let compact = serde_json::to_string(&json(&text)).unwrap();
    assert!(compact.len() < text.len());
    let reordered = Learner::from_json(&compact);
    assert!(reordered.is_ok() || matches!(reordered, Err(PersistError::Checksum { .. })));
}

#[test]
fn bad_files_are_refused_with_a_clear_error() {
    // The loader's checks, on a version-1 file (no checksum to refuse the edits first).
    let text = V1.to_string();
    type Edit = fn(&mut serde_json::Value);
    let cases: &[(&str, Edit, &str)] = &[
        (
            "wrong format",
            |v| v["format"] = "other/rules".into(),
            "format",
        ),
        ("wrong version", |v| v["version"] = 3.into(), "version 3"),
        (
            "missing version",
            |v| drop(v.as_object_mut().unwrap().remove("version")),
            "version 0",
        ),
        ("unknown field", |v| v["extra"] = 1.into(), "unknown field"),
        ("bad config", |v| v["config"]["gamma"] = 1.5.into(), "gamma"),
        (
            "bad problem",
            |v| v["problem"]["detectors"][0]["features"] = 0.into(),
            "features",
        ),
        (
            "duplicate rule",
            |v| {
                let r = v["rules"][0].clone();
                v["rules"].as_array_mut().unwrap().push(r);
            },
            "duplicate",
        ),
        (
            "feature out of range",
            |v| v["rules"][0]["features"][0] = 7.into(),
            "out of range",
        ),
        (
            "too few features",
            |v| drop(v["rules"][0]["features"].as_array_mut().unwrap().pop()),
            "features",
        ),
        (
            "action out of range",
            |v| v["rules"][0]["action"] = 9.into(),
            "action 9",
        ),
        ("negative e2", |v| v["rules"][0]["e2"] = (-1.0).into(), "e2"),
        (
            "missing order-1 rule",
            |v| drop(v["rules"].as_array_mut().unwrap().remove(0)),
            "order-1",
        ),
        (
            "exclusive detectors combined",
            |v| {
                let k = generated(v);
                v["rules"][k]["features"] = serde_json::json!([null, 0, 0]);
            },
            "exclusive",
        ),
        (
            "empty view",
            |v| v["rules"][0]["features"] = serde_json::json!([null, null, null]),
            "empty",
        ),
        (
            "last use in the future",
            |v| v["rules"][0]["last_used"] = 1_000_000.into(),
            "last_used",
        ),
        (
            "negative habit",
            |v| v["rules"][0]["habit"] = (-1.0).into(),
            "habit",
        ),
        (
            "probability above 1",
            |v| v["generation_probabilities"][0]["p"] = 2.0.into(),
            "probability",
        ),
        (
            "probability missing",
            |v| drop(v["generation_probabilities"].as_array_mut().unwrap().pop()),
            "missing",
        ),
        (
            "unknown combination",
            |v| v["generation_probabilities"][0]["detectors"] = "d1+d2".into(),
            "unknown",
        ),
    ];
    for (what, edit, needle) in cases {
        let mut v = json(&text);
        edit(&mut v);
        let bad = serde_json::to_string(&v).unwrap();
        match Learner::from_json(&bad) {
            Ok(_) => panic!("{what}: accepted"),
            Err(e) => {
                let msg = e.to_string();
                assert!(
                    msg.contains(needle),
                    "{what}: message {msg:?} does not mention {needle:?}"
                );
            }
        }
    }
    // Non-finite statistics cannot be written in JSON; an overflowing number is refused by the parser.
    let overflow = text.replacen("\"q\": ", "\"q\": 1e999, \"_\": ", 1);
    assert!(matches!(
        Learner::from_json(&overflow),
        Err(PersistError::Json(_))
    ));
    // Truncation anywhere is an error.
    for cut in [0, 1, text.len() / 3, text.len() / 2, text.len() - 2] {
        assert!(
            Learner::from_json(&text[..cut]).is_err(),
            "truncated at {cut}"
        );
    }
    assert!(matches!(
        Learner::from_json("[]"),
        Err(PersistError::Json(_))
    ));
    assert!(matches!(
        Learner::from_json("{}"),
        Err(PersistError::Format(_))
    ));
    // The file itself loads.
    Learner::from_json(&text).unwrap();
}

proptest! {
    // 256 cases in the normal test run; `PROPTEST_CASES` sets the long run's (docs/reliability.md).
    #![proptest_config(ProptestConfig { cases: proptest_cases(256), ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = Learner::from_json(&text);
    }

    #[test]
    fn mutated_files_never_panic(edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>(), 0u8..3), 1..6)) {
        let mut bytes = SAMPLE.with(|s| s.clone()).into_bytes();
        for (at, byte, kind) in edits {
            if bytes.is_empty() {
                break;
            }
            let i = at.index(bytes.len());
            match kind {
                0 => bytes[i] = byte,
                1 => bytes.truncate(i),
                _ => {
                    let end = (i + usize::from(byte)).min(bytes.len());
                    bytes.drain(i..end);
                }
            }
        }
        let text = String::from_utf8_lossy(&bytes);
        if let Ok(l) = Learner::from_json(&text) {
            // Whatever loads is a valid learner: it saves and loads again.
            let again = l.to_json().unwrap();
            prop_assert!(Learner::from_json(&again).is_ok());
        }
    }
}

thread_local! {
    static SAMPLE: String = V1.to_string();
}
