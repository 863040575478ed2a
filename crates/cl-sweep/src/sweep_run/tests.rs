//! A sweep's shards into their directories: refused statistics, tampered cells, a stopped cell resumed.

use super::*;
use cl_experiment::protocol::Silent;

const SPEC: &str = r#"
protocol = "quick"
runs = 2
iterations = 300
seeds = { first = 5, count = 2 }

[[learners]]
name = "cl"
preset = "recommended"
"#;

/// A fresh scratch path, not yet created, inside a directory removed with the guard returned with it.
fn scratch(name: &str) -> (tempfile::TempDir, PathBuf) {
    let (guard, dir) = test_support::scratch("sweep-run", name);
    (guard, dir.join(name))
}

/// A copy of the sweep directory `from` whose cell `file` is edited by `edit` (as JSON).
fn copy_with(from: &Path, to: &Path, file: &str, edit: impl Fn(&mut serde_json::Value)) {
    let _ = std::fs::remove_dir_all(to);
    std::fs::create_dir_all(to.join(CELLS_DIR)).unwrap();
    std::fs::copy(from.join(SPEC_FILE), to.join(SPEC_FILE)).unwrap();
    let text = std::fs::read_to_string(from.join(CELLS_DIR).join(file)).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    edit(&mut v);
    std::fs::write(to.join(CELLS_DIR).join(file), v.to_string()).unwrap();
}

type Edit = fn(&mut serde_json::Value);

#[test]
fn statistics_that_refuse_a_learners_cells_name_the_learner_the_set_and_the_cells() {
    let spec = SweepSpec::from_toml(SPEC).unwrap();
    let (_dir_guard, dir) = scratch("statistics");
    run_shard(&spec, Shard::ALL, &dir, false, &Silent).unwrap();
    let mut results: Vec<CellResult> = ["cl-seed5.json", "cl-seed6.json"]
        .iter()
        .map(|f| read_cell(&dir.join(CELLS_DIR).join(f)).unwrap())
        .collect();
    // `merge` pools what it is given: a non-finite MSE reaches the statistics, which refuse it.
    results[1].runs[0].test_mse[0] = f64::NAN;
    let e = crate::sweep::merge(&spec, results).unwrap_err();
    let text = bench_base::error::chain(&e);
    assert!(matches!(e, BenchError::StatisticsOf { .. }), "{text}");
    for named in [
        "learner `cl`",
        "test set",
        "cells/cl-seed5.json",
        "cells/cl-seed6.json",
    ] {
        assert!(text.contains(named), "{named} not in: {text}");
    }
}

#[test]
fn tampered_cells_and_disagreeing_copies_are_refused_naming_the_files() {
    let spec = SweepSpec::from_toml(SPEC).unwrap();
    let (_whole_guard, whole) = scratch("whole");
    run_shard(&spec, Shard::ALL, &whole, false, &Silent).unwrap();
    // A killed shard's temporary cell file is removed when the shard runs again.
    let stale = whole.join(CELLS_DIR).join(".cl-seed5.json.tmp-4242");
    std::fs::write(&stale, "{").unwrap();
    run_shard(&spec, Shard::ALL, &whole, false, &Silent).unwrap();
    assert!(!stale.exists(), "a stale temporary survived the re-run");
    let file = "cl-seed5.json";
    let (_copy_guard, copy) = scratch("copy");
    let cases: [(&str, &str, Edit); 7] = [
        ("negative", "runs[0].mse", |v| {
            v["runs"][0]["mse"] = (-1.0).into()
        }),
        ("test", "runs[1].test_mse[2]", |v| {
            v["runs"][1]["test_mse"][2] = (-3.0).into()
        }),
        ("size", "runs[0].tuning_mse", |v| {
            v["runs"][0]["tuning_mse"].as_array_mut().unwrap().pop();
        }),
        ("pid", "pid.mse", |v| v["pid"]["mse"] = (-0.5).into()),
        ("range", "run 7", |v| v["runs"][0]["run"] = 7.into()),
        ("twice", "run 0 appears twice", |v| {
            v["runs"][1]["run"] = 0.into()
        }),
        ("learner", "another specification", |v| {
            v["learner"]["target"]["gamma"] = 0.5.into();
        }),
    ];
    for (case, named, edit) in cases {
        copy_with(&whole, &copy, file, edit);
        let e = merge_dirs(std::slice::from_ref(&copy))
            .unwrap_err()
            .to_string();
        assert!(e.contains(named) && e.contains(file), "{case}: {e}");
    }
    // Two different copies of one cell, in either order: refused naming both shards' files.
    copy_with(&whole, &copy, file, |v| {
        let m = v["runs"][0]["mse"].as_f64().unwrap();
        v["runs"][0]["mse"] = (m * 1.5).into();
    });
    for dirs in [[whole.clone(), copy.clone()], [copy.clone(), whole.clone()]] {
        let e = merge_dirs(&dirs).unwrap_err().to_string();
        for d in &dirs {
            assert!(
                e.contains(&d.join(CELLS_DIR).join(file).display().to_string()),
                "{e}"
            );
        }
    }
    // A copy that differs only in its time is the same cell.
    copy_with(&whole, &copy, file, |v| v["wall_seconds"] = 1234.5.into());
    let a = merge_dirs(&[whole.clone(), copy.clone()]).unwrap();
    assert_eq!(a, merge_dirs(std::slice::from_ref(&whole)).unwrap());
}

#[test]
fn a_cell_stopped_at_a_checkpoint_resumes_into_the_uninterrupted_cell() {
    let spec = SweepSpec::from_toml(
        &SPEC
            .replace("iterations = 300", "iterations = 10000")
            .replace("count = 2", "count = 1"),
    )
    .unwrap();
    let (_whole_guard, whole) = scratch("uninterrupted");
    let files = run_shard(&spec, Shard::ALL, &whole, false, &Silent).unwrap();
    let (_stopped_guard, stopped) = scratch("stopped");
    assert_eq!(
        run_cell(&spec, 0, &stopped, Some(1), &Silent).unwrap(),
        None
    );
    let runs = stopped.join(CELLS_DIR).join("cl-seed5.runs");
    assert!(runs.is_dir(), "the stopped cell's runs are saved");
    let resumed = run_cell(&spec, 0, &stopped, None, &Silent)
        .unwrap()
        .unwrap();
    assert!(!runs.exists(), "the finished cell's runs are removed");
    let timeless = |p: &Path| CellResult {
        wall_seconds: 0.0,
        ..read_cell(p).unwrap()
    };
    assert_eq!(timeless(&resumed), timeless(&files[0]));
}
