//! The architecture invariants, checked on every `cargo test`.

use xtask::tidy::{MAX_FILE_LINES, check, check_manifest, long_files};

#[test]
fn workspace_follows_the_architecture_invariants() {
    let root = xtask::project_root();
    let violations = check(&root).expect("manifests readable");
    assert!(
        violations.is_empty(),
        "architecture violations:\n{}",
        violations
            .iter()
            .map(|v| format!("  {v}\n"))
            .collect::<String>()
    );
}

const GOOD: &str = r#"
[package]
name = "cl-core"
version = "0.1.0"
description = "d"
readme = "README.md"
keywords = []
categories = []
license.workspace = true
repository.workspace = true
documentation = "https://docs.rs/cl-core"
rust-version.workspace = true

[lints]
workspace = true

[dependencies]
cl-stats.workspace = true
rand.workspace = true
"#;

#[test]
fn a_good_manifest_passes() {
    assert_eq!(check_manifest("m", "cl-core", GOOD, true), vec![]);
}

/// Each case breaks one invariant of `GOOD` and names a phrase the violation must contain.
#[test]
fn each_broken_invariant_is_reported() {
    let cases: &[(&str, &str, &str)] = &[
        (
            "cl-stats.workspace = true",
            "plant-dcmotor.workspace = true",
            "may depend only on",
        ),
        (
            "[dependencies]",
            "[dev-dependencies]\nctrl-pid = { path = \"../ctrl-pid\", version = \"0.1\" }\n[dependencies]",
            "depends on `ctrl-pid` in [dev-dependencies]",
        ),
        (
            "cl-stats.workspace = true",
            "cl-stats = { path = \"../cl-stats\" }",
            "both `path` and `version`",
        ),
        (
            "version = \"0.1.0\"",
            "version.workspace = true",
            "versioned separately",
        ),
        ("[lints]\nworkspace = true", "", "[lints] workspace = true"),
        ("description = \"d\"\n", "", "`description` is missing"),
        (
            "rand.workspace = true",
            "plotters.workspace = true",
            "depends on `plotters` in [dependencies]: only cl-report may",
        ),
        (
            "documentation = \"https://docs.rs/cl-core\"\n",
            "",
            "`documentation` is missing",
        ),
        (
            "rust-version.workspace = true\n",
            "",
            "`rust-version` is missing",
        ),
    ];
    for (from, to, expect) in cases {
        let text = GOOD.replacen(from, to, 1);
        assert_ne!(text, GOOD, "case {from:?} did not change the manifest");
        let found = check_manifest("m", "cl-core", &text, true);
        assert!(
            found.iter().any(|v| v.message.contains(expect)),
            "replacing {from:?} by {to:?}: expected a violation containing {expect:?}, got {found:?}"
        );
    }
}

#[test]
fn leaves_may_depend_on_no_project_crate() {
    let text = GOOD.replace("name = \"cl-core\"", "name = \"cl-stats\"");
    let found = check_manifest("m", "cl-stats", &text, true);
    assert_eq!(found.len(), 1, "{found:?}");
}

#[test]
fn eval_stats_is_a_leaf() {
    let text = GOOD.replace("name = \"cl-core\"", "name = \"eval-stats\"");
    let found = check_manifest("m", "eval-stats", &text, true);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        found[0].message.contains("depends on `cl-stats`"),
        "{found:?}"
    );
}

#[test]
fn plant_and_controller_crates_may_depend_only_on_the_traits() {
    for name in ["plant-dcmotor", "ctrl-pid"] {
        let text = GOOD
            .replace("name = \"cl-core\"", &format!("name = \"{name}\""))
            .replace(
                "cl-stats.workspace = true",
                "control-traits.workspace = true",
            );
        assert!(
            check_manifest("m", name, &text, true).is_empty(),
            "{name} may use the traits"
        );
        let text = GOOD.replace("name = \"cl-core\"", &format!("name = \"{name}\""));
        let found = check_manifest("m", name, &text, true);
        assert!(
            found
                .iter()
                .any(|v| v.message.contains("depends on `cl-stats`")),
            "{name} must not depend on cl-stats: {found:?}"
        );
    }
}

#[test]
fn a_long_harness_file_is_reported() {
    let file = |p: &str, n: usize| (p.to_owned(), n);
    let v = long_files(&[
        file("crates/cl-bench/src/main.rs", MAX_FILE_LINES),
        file("crates/cl-bench/src/big.rs", MAX_FILE_LINES + 1),
    ]);
    assert_eq!(v.len(), 1, "{v:?}");
    assert!(v[0].manifest.ends_with("big.rs") && v[0].message.contains("split it"));
}

#[test]
fn a_users_task_uses_the_experiments_in_its_tests_only() {
    let task = GOOD
        .replace("name = \"cl-core\"", "name = \"task-pendulum\"")
        .replace("cl-stats.workspace = true", "bench-base.workspace = true");
    assert_eq!(check_manifest("m", "task-pendulum", &task, true), vec![]);
    let in_tests = format!("{task}\n[dev-dependencies]\ncl-experiment.workspace = true\n");
    assert_eq!(
        check_manifest("m", "task-pendulum", &in_tests, true),
        vec![]
    );
    let in_lib = task.replace(
        "bench-base.workspace = true",
        "bench-base.workspace = true\ncl-experiment.workspace = true",
    );
    let found = check_manifest("m", "task-pendulum", &in_lib, true);
    assert!(
        found.len() == 1 && found[0].message.contains("[dev-dependencies] only"),
        "{found:?}"
    );
    let arm = task.replace("bench-base.workspace", "arm-task.workspace");
    let found = check_manifest("m", "task-pendulum", &arm, true);
    assert!(
        found
            .iter()
            .any(|v| v.message.contains("depends on `arm-task`")),
        "a user's task takes nothing of the arm: {found:?}"
    );
}
