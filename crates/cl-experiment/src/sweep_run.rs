//! Running a sweep's shard into an output directory, and merging output directories into one sweep report.
//!
//! The output directory is claimed as `reproduce` claims its own (locked, [`OutputDir`]); it holds the specification
//! ([`SPEC_FILE`]) and one file per finished cell (`cells/`), each written atomically as soon as the cell is done,
//! so an interrupted shard loses only its running cell, and running it again keeps the cells already written.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::outdir::{Invocation, OpenMode, OutputDir};
use crate::protocol::{Observer, RunOptions, run_protocol};
use crate::sweep::{
    CELL_FORMAT, CELLS_DIR, Cell, CellPid, CellResult, CellRun, SPEC_FILE, SWEEP_VERSION, Shard,
    SweepReport, SweepSpec, cell_path, merge,
};
use arm_task::config::{ProtocolConfig, TaskConfig};
use arm_task::pid_baseline::{self, PidTuningConfig};
use arm_task::reference::SetName;
use arm_task::task::Task;
use bench_base::error::BenchError;
use bench_base::{read_text, write_json};

/// Runs the cells of `shard` of `spec` into `out`, keeping the cells an earlier invocation finished there.
///
/// Returns the cell files, of this shard, in cell order.
///
/// # Errors
/// [`BenchError::Config`] for an invalid specification (nothing is written); [`BenchError::Output`] if `out` holds
/// another sweep or is locked; [`BenchError::Controller`] or [`BenchError::Simulation`] if the PID fails; I/O errors.
pub fn run_shard(
    spec: &SweepSpec,
    shard: Shard,
    out: &Path,
    force: bool,
    observer: &dyn Observer,
) -> Result<Vec<PathBuf>, BenchError> {
    let cells = spec.cells()?;
    let protocol = spec.protocol()?;
    let spec_json = serde_json::to_value(spec).map_err(|e| json_error(out, e))?;
    let invocation = Invocation::new(
        "sweep",
        Vec::new(),
        0,
        serde_json::json!({ "sweep": spec_json }),
    );
    let _dir = OutputDir::open(
        out,
        OpenMode {
            resume: false,
            force,
        },
        &invocation,
    )?;
    crate::outdir::remove_stale_temporaries(&out.join(CELLS_DIR))?;
    claim_spec(out, spec)?;
    let task = Task::new(spec.task()?)?;
    let pid = pid_figures(&task)?;
    let mut files = Vec::new();
    for cell in cells.iter().filter(|c| shard.runs(c.index)) {
        let path = cell_path(out, cell);
        if kept(&path, cell, &protocol.runs)? {
            files.push(path);
            continue;
        }
        let result = run_cell(&task, &pid, cell, &protocol, observer);
        write_json(&path, &result)?;
        files.push(path);
    }
    Ok(files)
}

/// Writes the specification into `out`, or checks that the one there is the same.
fn claim_spec(out: &Path, spec: &SweepSpec) -> Result<(), BenchError> {
    let path = out.join(SPEC_FILE);
    if path.exists() {
        let theirs = read_spec(&path)?;
        if &theirs != spec {
            return Err(BenchError::output(
                out,
                format!(
                    "it holds the cells of another sweep ({SPEC_FILE} differs); use another directory"
                ),
            ));
        }
        return Ok(());
    }
    write_json(&path, spec)
}

fn read_spec(path: &Path) -> Result<SweepSpec, BenchError> {
    serde_json::from_str(&read_text(path)?).map_err(|e| json_error(path, e))
}

fn format_error(path: &Path, message: impl Into<String>) -> BenchError {
    BenchError::invalid(path, message)
}

fn json_error(path: &Path, e: serde_json::Error) -> BenchError {
    BenchError::format(path, "not valid JSON of this sweep", e)
}

/// Whether a finished cell file of this cell is already there (a file of another cell, or corrupt, is an error).
fn kept(path: &Path, cell: &Cell, runs: &usize) -> Result<bool, BenchError> {
    if !path.exists() {
        return Ok(false);
    }
    let r = read_cell(path)?;
    if r.name != cell.name || r.master_seed != cell.master_seed || r.learner != cell.learner {
        return Err(format_error(
            path,
            "this cell file belongs to another cell; remove it",
        ));
    }
    Ok(r.runs.len() + r.failed.len() == *runs)
}

/// Reads one cell file.
///
/// # Errors
/// [`BenchError::Io`] or [`BenchError::Format`] naming the file.
pub fn read_cell(path: &Path) -> Result<CellResult, BenchError> {
    let r: CellResult = serde_json::from_str(&read_text(path)?).map_err(|e| json_error(path, e))?;
    if r.format != CELL_FORMAT {
        return Err(format_error(
            path,
            format!("format {:?}, not {CELL_FORMAT:?}", r.format),
        ));
    }
    Ok(r)
}

/// The PID's figures on the task: tuned once, evaluated on the Figure 2 reference and on both sets.
fn pid_figures(task: &Task) -> Result<CellPid, BenchError> {
    let pid = pid_baseline::tune(task, &PidTuningConfig::default())?;
    Ok(CellPid {
        mse: pid_baseline::evaluate(task, pid.gains)?.mse,
        tuning_mse: pid_baseline::evaluate_set(task, pid.gains, SetName::Tuning)?,
        test_mse: pid_baseline::evaluate_set(task, pid.gains, SetName::Test)?,
    })
}

/// Runs one cell's protocol.
fn run_cell(
    task: &Task,
    pid: &CellPid,
    cell: &Cell,
    protocol: &arm_task::config::ProtocolConfig,
    observer: &dyn Observer,
) -> CellResult {
    let started = Instant::now();
    let protocol = arm_task::config::ProtocolConfig {
        seed: cell.master_seed,
        ..protocol.clone()
    };
    let name = format!("{}.seed{}", cell.name, cell.master_seed);
    let outcome = run_protocol(
        task,
        &name,
        &cell.learner,
        &protocol,
        RunOptions::default(),
        observer,
    );
    CellResult {
        format: CELL_FORMAT.into(),
        version: SWEEP_VERSION,
        name: cell.name.clone(),
        learner: cell.learner.clone(),
        master_seed: cell.master_seed,
        protocol,
        pid: pid.clone(),
        runs: outcome
            .runs
            .iter()
            .map(|r| CellRun {
                run: r.summary.run,
                mse: r.summary.mse,
                tuning_mse: r.summary.scores.tuning.clone(),
                test_mse: r.summary.scores.test().to_vec(),
                rules_total: r.summary.scores.memory.rules_total,
            })
            .collect(),
        failed: outcome.failed,
        wall_seconds: started.elapsed().as_secs_f64(),
    }
}

/// Merges the cells of the sweep output directories `dirs` (all of one specification) into the sweep report.
///
/// # Errors
/// [`BenchError::Format`] if the directories hold different specifications, a cell is missing or corrupt, a cell holds
/// figures no run gives (a negative or non-finite MSE, a set of another size, a run out of range), or two shards hold
/// different copies of a cell (naming both files); as [`merge`].
pub fn merge_dirs(dirs: &[PathBuf]) -> Result<SweepReport, BenchError> {
    let Some(first) = dirs.first() else {
        return Err(BenchError::config(
            "DIR",
            "(none)",
            "at least one sweep output directory",
        ));
    };
    let spec = read_spec(&first.join(SPEC_FILE))?;
    let (protocol, task) = (spec.protocol()?, spec.task()?);
    let mut results = Vec::new();
    let mut seen: BTreeMap<(String, u64), (PathBuf, CellResult)> = BTreeMap::new();
    for dir in dirs {
        let path = dir.join(SPEC_FILE);
        if read_spec(&path)? != spec {
            return Err(format_error(
                &path,
                format!(
                    "another sweep than the one of {}",
                    first.join(SPEC_FILE).display()
                ),
            ));
        }
        let cells = dir.join(CELLS_DIR);
        let mut names: Vec<PathBuf> = match std::fs::read_dir(&cells) {
            Ok(entries) => entries
                .filter_map(Result::ok)
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "json"))
                .collect(),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
            Err(e) => return Err(BenchError::io(&cells, e)),
        };
        names.sort();
        for p in names {
            let cell = read_cell(&p)?;
            check_cell(&p, &cell, &protocol, &task)?;
            match seen.get(&(cell.name.clone(), cell.master_seed)) {
                Some((other, first)) if !same_cell(first, &cell) => {
                    return Err(format_error(
                        &p,
                        format!(
                            "a different copy of the cell of {} ({} under master seed {}): the shards disagree, so the merge would depend on their order; remove the wrong one",
                            other.display(),
                            cell.name,
                            cell.master_seed
                        ),
                    ));
                }
                Some(_) => {}
                None => {
                    seen.insert((cell.name.clone(), cell.master_seed), (p, cell.clone()));
                    results.push(cell);
                }
            }
        }
    }
    merge(&spec, results)
}

/// Whether two copies of a cell hold the same results (the time they took aside).
fn same_cell(a: &CellResult, b: &CellResult) -> bool {
    a == &CellResult {
        wall_seconds: a.wall_seconds,
        ..b.clone()
    }
}

/// Refuses a cell file that is not its cell's (by its file name) or whose figures no run can give: a non-finite or
/// negative MSE, a set of another size than the specification's, run indices out of range or repeated, or more runs
/// than the protocol's.
fn check_cell(
    path: &Path,
    cell: &CellResult,
    protocol: &ProtocolConfig,
    task: &TaskConfig,
) -> Result<(), BenchError> {
    let sizes = [
        ("tuning_mse", task.reference_sets.tuning.count),
        ("test_mse", task.reference_sets.test.count),
    ];
    let bad = |field: String, why: String| Err(format_error(path, format!("{field}: {why}")));
    let own = format!("{}-seed{}.json", cell.name, cell.master_seed);
    if path.file_name().is_none_or(|n| n != own.as_str()) {
        return bad(
            "name, master_seed".into(),
            format!(
                "the cell of {} under master seed {}, whose file is {own}: a renamed or edited file",
                cell.name, cell.master_seed
            ),
        );
    }
    check_mses(
        path,
        "pid",
        cell.pid.mse,
        &cell.pid.tuning_mse,
        &cell.pid.test_mse,
        sizes,
    )?;
    let mut indices: Vec<usize> = cell.runs.iter().map(|r| r.run).collect();
    indices.extend(cell.failed.iter().map(|f| f.run));
    if indices.len() > protocol.runs {
        return bad(
            "runs".into(),
            format!("{} runs, the protocol has {}", indices.len(), protocol.runs),
        );
    }
    for (i, r) in cell.runs.iter().enumerate() {
        let field = format!("runs[{i}]");
        check_mses(path, &field, r.mse, &r.tuning_mse, &r.test_mse, sizes)?;
    }
    indices.sort_unstable();
    if let Some(k) = indices.iter().find(|&&k| k >= protocol.runs) {
        return bad(
            "run".into(),
            format!("run {k} of a protocol of {} runs", protocol.runs),
        );
    }
    if let Some(w) = indices.windows(2).find(|w| w[0] == w[1]) {
        return bad("run".into(), format!("run {} appears twice", w[0]));
    }
    Ok(())
}

/// Refuses a non-finite or negative MSE, or a set of another size than `sizes`, naming `<field>.<set>[j]`.
fn check_mses(
    path: &Path,
    field: &str,
    figure2: f64,
    tuning: &[f64],
    test: &[f64],
    sizes: [(&str, usize); 2],
) -> Result<(), BenchError> {
    let named = |what: String, why: String| format_error(path, format!("{field}.{what}: {why}"));
    let check = |what: String, v: f64| {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(named(what, format!("{v}, not a finite MSE ≥ 0")))
        }
    };
    check("mse".into(), figure2)?;
    for ((set, size), values) in sizes.into_iter().zip([tuning, test]) {
        if values.len() != size {
            return Err(named(
                set.into(),
                format!(
                    "{} values, the specification's set has {size}",
                    values.len()
                ),
            ));
        }
        for (j, &v) in values.iter().enumerate() {
            check(format!("{set}[{j}]"), v)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::Silent;

    const SPEC: &str = r#"
protocol = "quick"
runs = 2
iterations = 300
seeds = { first = 5, count = 2 }

[[learners]]
name = "cl"
preset = "recommended"
"#;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("sweep-run-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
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
        let dir = scratch("statistics");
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
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn tampered_cells_and_disagreeing_copies_are_refused_naming_the_files() {
        let spec = SweepSpec::from_toml(SPEC).unwrap();
        let whole = scratch("whole");
        run_shard(&spec, Shard::ALL, &whole, false, &Silent).unwrap();
        // A killed shard's temporary cell file is removed when the shard runs again.
        let stale = whole.join(CELLS_DIR).join(".cl-seed5.json.tmp-4242");
        std::fs::write(&stale, "{").unwrap();
        run_shard(&spec, Shard::ALL, &whole, false, &Silent).unwrap();
        assert!(!stale.exists(), "a stale temporary survived the re-run");
        let file = "cl-seed5.json";
        let copy = scratch("copy");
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
        std::fs::remove_dir_all(&whole).unwrap();
        std::fs::remove_dir_all(&copy).unwrap();
    }
}
