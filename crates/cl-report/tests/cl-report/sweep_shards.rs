//! A sweep run in 4 shards and merged gives the same report, byte for byte, as the same sweep run at once;
//! the cell files are the same but for their timing field.

use std::path::{Path, PathBuf};

use cl_experiment::protocol::Silent;
use cl_report::write_sweep_report;
use cl_sweep::sweep::{Shard, SweepSpec};
use cl_sweep::sweep_run::{merge_dirs, run_shard};

const SPEC: &str = r#"
protocol = "quick"
runs = 2
iterations = 600
seeds = { first = 11, count = 3 }

[[learners]]
name = "cl"
preset = "recommended"

[[learners]]
name = "cl_paper"
preset = "paper"
"#;

/// A fresh scratch path, not yet created, inside a directory removed with the guard returned with it.
fn scratch(name: &str) -> (tempfile::TempDir, PathBuf) {
    let guard = tempfile::Builder::new()
        .prefix(&format!("cl-bench-sweep-{name}-"))
        .tempdir()
        .unwrap();
    let dir = guard.path().join(name);
    (guard, dir)
}

/// A cell file without its timing field.
fn without_timing(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v.as_object_mut().unwrap().remove("wall_seconds");
    v
}

#[test]
fn four_shards_merged_equal_the_sweep_run_at_once() {
    let spec = SweepSpec::from_toml(SPEC).unwrap();
    let (_whole_guard, whole) = scratch("whole");
    let cells = run_shard(&spec, Shard::ALL, &whole, false, &Silent).unwrap();
    assert_eq!(cells.len(), 6);
    let at_once = merge_dirs(std::slice::from_ref(&whole)).unwrap();
    write_sweep_report(&whole, &at_once).unwrap();

    let (_shard_guards, shards): (Vec<_>, Vec<PathBuf>) =
        (0..4).map(|i| scratch(&format!("shard{i}"))).unzip();
    let mut sharded_cells = Vec::new();
    for (i, dir) in shards.iter().enumerate() {
        let shard = Shard::new(i, 4).unwrap();
        sharded_cells.extend(run_shard(&spec, shard, dir, false, &Silent).unwrap());
    }
    assert_eq!(sharded_cells.len(), 6, "every cell in exactly one shard");
    // Merged in another order than the shards ran.
    let reversed: Vec<PathBuf> = shards.iter().rev().cloned().collect();
    let merged = merge_dirs(&reversed).unwrap();
    let (_out_guard, out) = scratch("merged");
    write_sweep_report(&out, &merged).unwrap();
    for file in ["report.json", "REPORT.md"] {
        let a = std::fs::read(whole.join(file)).unwrap();
        let b = std::fs::read(out.join(file)).unwrap();
        assert!(
            a == b,
            "{file} differs between the sharded and the whole sweep"
        );
    }
    for c in &sharded_cells {
        let name = c.file_name().unwrap();
        assert_eq!(
            without_timing(c),
            without_timing(&whole.join("cells").join(name)),
            "{}",
            name.to_string_lossy()
        );
    }

    // A shard missing from the merge is named, not skipped.
    let missing = merge_dirs(&shards[..3]).unwrap_err().to_string();
    assert!(missing.contains("missing"), "{missing}");
}

#[test]
fn a_directory_of_another_sweep_is_refused_before_anything_runs() {
    let spec = SweepSpec::from_toml(SPEC).unwrap();
    let (_dir_guard, dir) = scratch("other");
    let one = Shard::new(0, 6).unwrap();
    run_shard(&spec, one, &dir, false, &Silent).unwrap();
    let other = SweepSpec::from_toml(&SPEC.replace("first = 11", "first = 12")).unwrap();
    let err = run_shard(&other, one, &dir, false, &Silent)
        .unwrap_err()
        .to_string();
    assert!(err.contains("another sweep"), "{err}");
}
