//! Fuzz targets over a sweep's cell files, read where `merge` reads them.
//!
//! Each case mutates a valid cell file (`test_support::json_fuzz`) and merges it, alone or beside the original shard.
//! It must end in a clear error naming the file, or in a report that passes the checks the sweep's report relies
//! on: never a panic, and never a figure no run can give. The normal test run tries a few dozen cases;
//! `PROPTEST_CASES=N` is the long run (`docs/reliability.md`).

use std::path::PathBuf;
use std::sync::OnceLock;

use bench_base::error::chain;
use cl_experiment::protocol::Silent;
use cl_sweep::sweep::{CELLS_DIR, SPEC_FILE, Shard, SweepReport, SweepSpec};
use cl_sweep::sweep_run::{merge_dirs, run_shard};
use proptest::prelude::*;
use test_support::json_fuzz::{Mutation, cases, mutate, mutation};

/// A fresh, empty scratch directory for `name`, removed with the guard returned with it.
fn scratch(name: &str) -> (tempfile::TempDir, PathBuf) {
    test_support::scratch("cl-cell-fuzz", name)
}

/// Whether `v` is an MSE a run can give.
fn mse(v: f64) -> bool {
    v.is_finite() && v >= 0.0
}

const SPEC: &str = r#"
protocol = "quick"
runs = 2
iterations = 200
seeds = { first = 3, count = 2 }

[[learners]]
name = "cl"
preset = "recommended"
"#;

/// A finished sweep of [`SPEC`]: its directory, its report. The directory is shared by the tests of the process, so
/// it is not a scratch directory of one test: it lives in the tests' own directory under `target/` at a fixed path,
/// replaced by every run.
fn sweep() -> &'static (PathBuf, SweepReport) {
    static F: OnceLock<(PathBuf, SweepReport)> = OnceLock::new();
    F.get_or_init(|| {
        let spec = SweepSpec::from_toml(SPEC).unwrap();
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("file-fuzz-sweep-fixture");
        let _ = std::fs::remove_dir_all(&dir);
        run_shard(&spec, Shard::ALL, &dir, false, &Silent).unwrap();
        let report = merge_dirs(std::slice::from_ref(&dir)).unwrap();
        (dir, report)
    })
}

/// Merges the sweep with one cell mutated, alone or beside the original shard.
fn merge_mutated(m: &Mutation, which: bool, beside: bool) -> Result<(), TestCaseError> {
    let (whole, report) = sweep();
    let file = if which {
        "cl-seed3.json"
    } else {
        "cl-seed4.json"
    };
    let (_dir_guard, dir) = scratch("cells");
    std::fs::create_dir_all(dir.join(CELLS_DIR)).unwrap();
    std::fs::copy(whole.join(SPEC_FILE), dir.join(SPEC_FILE)).unwrap();
    for f in ["cl-seed3.json", "cl-seed4.json"] {
        let text = std::fs::read_to_string(whole.join(CELLS_DIR).join(f)).unwrap();
        let text = if f == file {
            mutate(&text, m, false)
        } else {
            text
        };
        std::fs::write(dir.join(CELLS_DIR).join(f), text).unwrap();
    }
    let dirs = if beside {
        vec![whole.clone(), dir.clone()]
    } else {
        vec![dir.clone()]
    };
    let outcome = merge_dirs(&dirs);
    match outcome {
        Err(e) => {
            let message = chain(&e);
            prop_assert!(
                message.contains(file) || message.contains(SPEC_FILE),
                "no file named: {message}"
            );
        }
        Ok(merged) => {
            if beside {
                prop_assert_eq!(
                    &merged,
                    report,
                    "two different copies of a cell were merged"
                );
            }
            let figures = merged.learners.iter().flat_map(|l| &l.figure2_mse);
            prop_assert!(figures.copied().all(mse), "{merged:?}");
            prop_assert!(serde_json::to_string(&merged).is_ok());
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(48), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_cells_are_refused_naming_the_file_or_merged_valid(
        m in mutation(),
        which in any::<bool>(),
        beside in any::<bool>(),
    ) {
        merge_mutated(&m, which, beside)?;
    }
}

#[test]
fn the_unmutated_cells_are_merged() {
    let (_, report) = sweep();
    assert_eq!(report.learners.len(), 1);
}

/// Found by `mutated_cells_are_refused_naming_the_file_or_merged_valid`: the PID figures of the first cell changed
/// were blamed on the second, which was whole.
#[test]
fn a_changed_pid_in_the_first_cell_names_that_cell() {
    let (whole, _) = sweep();
    let (_dir_guard, dir) = scratch("first-pid");
    std::fs::create_dir_all(dir.join(CELLS_DIR)).unwrap();
    std::fs::copy(whole.join(SPEC_FILE), dir.join(SPEC_FILE)).unwrap();
    for f in ["cl-seed3.json", "cl-seed4.json"] {
        let text = std::fs::read_to_string(whole.join(CELLS_DIR).join(f)).unwrap();
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        if f == "cl-seed3.json" {
            v["pid"]["mse"] = 0.25.into();
        }
        std::fs::write(dir.join(CELLS_DIR).join(f), v.to_string()).unwrap();
    }
    let e = chain(&merge_dirs(std::slice::from_ref(&dir)).unwrap_err());
    assert!(
        e.contains("cl-seed3.json") && e.contains("cl-seed4.json"),
        "{e}"
    );
}

/// Found by `mutated_cells_are_refused_naming_the_file_or_merged_valid`: a cell file whose master seed was edited
/// was named by the seed it claimed (`cells/cl-seed9007199254740992.json`), a file that does not exist.
#[test]
fn a_cell_file_of_another_cell_is_refused_naming_the_file() {
    let (whole, _) = sweep();
    let (_dir_guard, dir) = scratch("renamed");
    std::fs::create_dir_all(dir.join(CELLS_DIR)).unwrap();
    std::fs::copy(whole.join(SPEC_FILE), dir.join(SPEC_FILE)).unwrap();
    for f in ["cl-seed3.json", "cl-seed4.json"] {
        let text = std::fs::read_to_string(whole.join(CELLS_DIR).join(f)).unwrap();
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        if f == "cl-seed4.json" {
            v["master_seed"] = 9_007_199_254_740_992u64.into();
        }
        std::fs::write(dir.join(CELLS_DIR).join(f), v.to_string()).unwrap();
    }
    let file = dir
        .join(CELLS_DIR)
        .join("cl-seed4.json")
        .display()
        .to_string();
    for dirs in [vec![dir.clone()], vec![whole.clone(), dir.clone()]] {
        let e = chain(&merge_dirs(&dirs).unwrap_err());
        assert!(e.contains(&file) && e.contains("master_seed"), "{e}");
    }
}
