//! Fuzz targets over an external method's file (`compare --external`), read where the comparison reads it.
//!
//! Each case mutates a valid file (`test_support::json_fuzz`) and reads it. It must end in a clear error naming the
//! file, or in a row that passes the checks the comparison's table relies on: never a panic, and never a figure no
//! run can give. The normal test run tries a few dozen cases; `PROPTEST_CASES=N` is the long run
//! (`docs/reliability.md`).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use bench_base::error::chain;
use cl_compare::ExternalMethod;
use proptest::prelude::*;
use test_support::json_fuzz::{Mutation, cases, mutate, mutation};

/// A fresh, empty scratch directory for `name`, removed with the guard returned with it.
fn scratch(name: &str) -> (tempfile::TempDir, PathBuf) {
    test_support::scratch("cl-external-fuzz", name)
}

/// An edit of a file's JSON value, for the regression tests.
type JsonEdit = fn(&mut serde_json::Value);

/// The committed DQN file, read back as the comparison it was made for.
fn dqn() -> &'static (String, ExternalMethod) {
    static F: OnceLock<(String, ExternalMethod)> = OnceLock::new();
    F.get_or_init(|| {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results/deep-rl/dqn.json");
        let text = std::fs::read_to_string(&path).unwrap();
        let m = ExternalMethod::read(&path).unwrap();
        (text, m)
    })
}

/// Reads and checks a mutated external file against the comparison of the committed one.
fn external_mutated(m: &Mutation) -> Result<(), TestCaseError> {
    let (text, ours) = dqn();
    let (_dir_guard, dir) = scratch("external");
    let path = dir.join("method.json");
    std::fs::write(&path, mutate(text, m, false)).unwrap();
    let tuning = ours.tuning.as_ref().unwrap();
    let outcome = ExternalMethod::read(&path).and_then(|e| {
        e.check(
            (&ours.test.reference_seeds, Some(&ours.test.pid_mse)),
            (&tuning.reference_seeds, Some(&tuning.pid_mse)),
            &["cl", "zn_pid"],
        )
        .map(|()| e)
    });
    match outcome {
        Err(e) => {
            let message = chain(&e);
            prop_assert!(message.contains("method.json"), "no file named: {message}");
        }
        Ok(e) => {
            prop_assert!(
                e.cpu_seconds_per_run.is_finite() && e.cpu_seconds_per_run >= 0.0,
                "a CPU time of {} s was accepted",
                e.cpu_seconds_per_run
            );
            prop_assert!(e.steps >= 1, "a method of 0 training steps was accepted");
            let steps: Vec<u64> = e.curve.iter().map(|c| c.steps).collect();
            prop_assert!(
                steps.windows(2).all(|w| w[0] < w[1]) && steps.last().is_none_or(|&s| s <= e.steps),
                "curve steps {steps:?} of a method of {} steps were accepted",
                e.steps
            );
            prop_assert!(
                e.curve.iter().all(|c| !c.runs.is_empty()),
                "a curve checkpoint without runs was accepted"
            );
            let plain = |s: &str| {
                !s.is_empty()
                    && !s.contains(['|', '\n', '\r', '`'])
                    && s.chars().all(|c| !c.is_control())
            };
            prop_assert!(
                plain(&e.method) && plain(&e.label),
                "method {:?}, label {:?} were accepted",
                e.method,
                e.label
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(48), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_external_files_are_refused_naming_the_file_or_valid(m in mutation()) {
        external_mutated(&m)?;
    }
}

#[test]
fn the_unmutated_files_are_read_back() {
    let (_, m) = dqn();
    assert_eq!(m.method, "dqn");
    // Every committed external file passes the checks against the comparison it was made for.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results/deep-rl");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|x| x == "json") {
            let e = ExternalMethod::read(&path).unwrap();
            let t = e.tuning.as_ref().unwrap();
            e.check(
                (&e.test.reference_seeds, Some(&e.test.pid_mse)),
                (&t.reference_seeds, Some(&t.pid_mse)),
                &["cl"],
            )
            .unwrap();
        }
    }
}

/// Found by `mutated_external_files_are_refused_naming_the_file_or_valid`: curve checkpoints out of order were
/// accepted; and the other fields of the row are checked the same way.
#[test]
fn an_external_row_that_would_show_wrong_is_refused_naming_the_field() {
    let (text, ours) = dqn();
    let tuning = ours.tuning.as_ref().unwrap();
    let (_dir_guard, dir) = scratch("external-row");
    let path = dir.join("method.json");
    let cases: [(&str, JsonEdit); 6] = [
        ("curve[8].steps", |v| v["curve"][8]["steps"] = 1.into()),
        ("curve[9].steps", |v| v["curve"][9]["steps"] = 50_001.into()),
        ("curve[0].runs", |v| {
            v["curve"][0]["runs"] = serde_json::json!([])
        }),
        ("cpu_seconds_per_run", |v| {
            v["cpu_seconds_per_run"] = (-1.0).into()
        }),
        ("steps", |v| v["steps"] = 0.into()),
        ("label", |v| v["label"] = "a | b".into()),
    ];
    for (field, edit) in cases {
        let mut v: serde_json::Value = serde_json::from_str(text).unwrap();
        edit(&mut v);
        std::fs::write(&path, v.to_string()).unwrap();
        let e = ExternalMethod::read(&path)
            .unwrap()
            .check(
                (&ours.test.reference_seeds, Some(&ours.test.pid_mse)),
                (&tuning.reference_seeds, Some(&tuning.pid_mse)),
                &["cl"],
            )
            .unwrap_err();
        let e = chain(&e);
        assert!(
            e.contains(&format!("`{field}`")) && e.contains("method.json"),
            "{field}: {e}"
        );
    }
}
