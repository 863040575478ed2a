//! The rows of methods trained outside the suite: Stable-Baselines3's DQN and PPO, trained from the Python package
//! on each task's Gymnasium environment with the task's budget and the suite's master seeds, their greedy policies
//! scored by the task's own evaluation loop (`python/benchmarks/suite_deep_rl.py`). Their results are committed, one
//! file per task and method in [`EXTERNAL_DIR`] (format [`EXTERNAL_FORMAT`], `docs/results/suite/deep-rl/README.md`):
//! the suite does not train them, since they need PyTorch.
//!
//! A file is read only for the full plan: the quick suite's budgets are not the ones the runs were trained for, so
//! the quick report has no deep-RL row (and CI needs no PyTorch). Each file is validated against the task before
//! its row is added: its task, budget, checkpoints and case counts, its seeds (the plan's first master seeds, in
//! order, so that run `i` is master seed `i` as in every learner's row) and every score finite; a task without a
//! file lists the method as absent, with the command that makes it.

use std::path::{Path, PathBuf};

use bench_base::BenchError;
use cl_compare::{Memory, MemoryKind};
use serde::Deserialize;

use crate::entry::{Absent, LearnerRow, mean};

/// The directory of the committed files, relative to the repository's root (where the suite runs).
pub const EXTERNAL_DIR: &str = "docs/results/suite/deep-rl";
/// Identifies a file of one method's runs on one task.
pub const EXTERNAL_FORMAT: &str = "cl-control/suite-method/1";
/// The external methods: the file name's key and the row's name.
pub const EXTERNAL_METHODS: [(&str, &str); 2] = [("dqn", "sb3-dqn"), ("ppo", "sb3-ppo")];

/// What a task must match in a file of its runs.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Expected<'a> {
    /// The task's name.
    pub task: &'a str,
    /// Training periods of a run.
    pub iterations: u64,
    /// The checkpoints' periods.
    pub at: &'a [u64],
    /// The number of tuning cases.
    pub tuning: usize,
    /// The number of test cases.
    pub test: usize,
    /// The master seeds: the file's runs are those of the first ones, in order.
    pub seeds: &'a [u64],
}

#[derive(Deserialize)]
struct Cases {
    tuning: usize,
    test: usize,
}

#[derive(Deserialize)]
struct FileMemory {
    count: u64,
    bytes: u64,
}

#[derive(Deserialize)]
struct FileRun {
    seed: u64,
    test: Vec<f64>,
    tuning: Vec<f64>,
    curve: Vec<Vec<f64>>,
}

/// The fields of a file the suite reads (the others document the runs).
#[derive(Deserialize)]
struct MethodFile {
    format: String,
    task: String,
    method: String,
    iterations: u64,
    checkpoints: Vec<u64>,
    cases: Cases,
    memory: FileMemory,
    runs: Vec<FileRun>,
}

/// Where a task's deep-RL rows come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeepRl {
    /// `python/benchmarks/suite_deep_rl.py` trains them into the committed files that [`rows_in`] reads.
    Committed,
    /// The suite has none for the task, for this reason (each row is absent, saying it).
    Elsewhere(&'static str),
}

/// Every method of [`EXTERNAL_METHODS`] absent, for `reason`.
pub fn absent_all(reason: &str) -> Vec<Absent> {
    EXTERNAL_METHODS
        .iter()
        .map(|(_, name)| Absent {
            name: (*name).into(),
            reason: reason.into(),
        })
        .collect()
}

/// The file of `method`'s (a key of [`EXTERNAL_METHODS`]) runs on `task` in `dir`.
pub fn file_of(dir: &Path, task: &str, method: &str) -> PathBuf {
    dir.join(format!("{task}-{method}.json"))
}

/// One row per method whose file is in `dir`, in [`EXTERNAL_METHODS`]' order; the methods without a file absent.
///
/// # Errors
/// [`BenchError::Io`] if a file cannot be read; [`BenchError::Format`] naming the file if it is not JSON of the
/// format or does not match `expected`.
pub fn rows_in(
    dir: &Path,
    expected: &Expected<'_>,
) -> Result<(Vec<LearnerRow>, Vec<Absent>), BenchError> {
    let mut rows = Vec::new();
    let mut absent = Vec::new();
    for (key, name) in EXTERNAL_METHODS {
        let path = file_of(dir, expected.task, key);
        if !path.exists() {
            absent.push(Absent {
                name: name.into(),
                reason: format!(
                    "no committed runs: {} is missing (`python python/benchmarks/suite_deep_rl.py --task {} --method {key}` makes it)",
                    path.display(),
                    expected.task
                ),
            });
            continue;
        }
        let text = bench_base::read_text(&path)?;
        let file: MethodFile = serde_json::from_str(&text)
            .map_err(|e| BenchError::format(&path, "not a suite-method file", e))?;
        validate(&file, name, expected).map_err(|m| BenchError::invalid(&path, m))?;
        rows.push(row(&file));
    }
    Ok((rows, absent))
}

/// Why `file` does not hold `name`'s runs on the expected task, if it does not.
fn validate(file: &MethodFile, name: &str, e: &Expected<'_>) -> Result<(), String> {
    let check = |ok: bool, what: String| if ok { Ok(()) } else { Err(what) };
    check(
        file.format == EXTERNAL_FORMAT,
        format!("format {:?}, expected {EXTERNAL_FORMAT:?}", file.format),
    )?;
    check(
        file.task == e.task,
        format!("task {:?}, expected {:?}", file.task, e.task),
    )?;
    check(
        file.method == name,
        format!("method {:?}, expected {name:?}", file.method),
    )?;
    check(
        file.iterations == e.iterations,
        format!(
            "trained for {} periods, the task's budget is {}",
            file.iterations, e.iterations
        ),
    )?;
    check(
        file.checkpoints == e.at,
        format!(
            "checkpoints {:?}, the suite's are {:?}",
            file.checkpoints, e.at
        ),
    )?;
    check(
        file.cases.tuning == e.tuning && file.cases.test == e.test,
        format!(
            "{} tuning and {} test cases, the task has {} and {}",
            file.cases.tuning, file.cases.test, e.tuning, e.test
        ),
    )?;
    check(!file.runs.is_empty(), "no run".into())?;
    for (i, run) in file.runs.iter().enumerate() {
        let want = e.seeds.get(i).copied();
        check(
            want == Some(run.seed),
            match want {
                Some(w) => format!(
                    "run {i}'s seed {} is not the master seed {w}: the runs are those of the suite's first master \
                     seeds ({:?}), in order",
                    run.seed, e.seeds
                ),
                None => format!(
                    "run {i} is beyond the suite's {} master seeds",
                    e.seeds.len()
                ),
            },
        )?;
        let shapes = run.test.len() == e.test
            && run.tuning.len() == e.tuning
            && run.curve.len() == e.at.len()
            && run.curve.iter().all(|c| c.len() == e.test);
        check(
            shapes,
            format!(
                "seed {}'s scores are not one per case (and one test list per checkpoint)",
                run.seed
            ),
        )?;
        let finite = run
            .test
            .iter()
            .chain(&run.tuning)
            .chain(run.curve.iter().flatten())
            .all(|x| x.is_finite());
        check(
            finite,
            format!("seed {} has a score that is not finite", run.seed),
        )?;
        check(
            run.curve.last() == Some(&run.test),
            format!(
                "seed {}'s last checkpoint is not its final test scores",
                run.seed
            ),
        )?;
    }
    Ok(())
}

/// The row of a validated file: its runs in the file's order (the plan's seed order, as the script writes them).
fn row(file: &MethodFile) -> LearnerRow {
    let checkpoints = file.checkpoints.len();
    let curve = (0..checkpoints)
        .map(|k| {
            let means: Vec<f64> = file.runs.iter().map(|r| mean(&r.curve[k])).collect();
            mean(&means)
        })
        .collect();
    LearnerRow {
        name: file.method.clone(),
        mean_test: file.runs.iter().map(|r| mean(&r.test)).collect(),
        mean_tuning: file.runs.iter().map(|r| mean(&r.tuning)).collect(),
        curve,
        memory: Memory {
            kind: MemoryKind::Weights,
            count: file.memory.count,
            bytes: file.memory.bytes,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::{Value, json};

    const AT: [u64; 2] = [50, 100];
    const SEEDS: [u64; 3] = [2028, 2029, 2030];

    fn expected() -> Expected<'static> {
        Expected {
            task: "toy",
            iterations: 100,
            at: &AT,
            tuning: 2,
            test: 3,
            seeds: &SEEDS,
        }
    }

    fn file(method: &str) -> Value {
        let run = |seed: u64, base: f64| {
            json!({"seed": seed, "test": [base, base + 1.0, base + 2.0], "tuning": [base, base],
                   "curve": [[9.0, 9.0, 9.0], [base, base + 1.0, base + 2.0]]})
        };
        json!({"format": EXTERNAL_FORMAT, "task": "toy", "method": method, "iterations": 100,
               "checkpoints": [50, 100], "cases": {"tuning": 2, "test": 3},
               "memory": {"count": 10, "bytes": 80, "kind": "weights"}, "label": "documentation only",
               "runs": [run(2028, 1.0), run(2029, 3.0)]})
    }

    /// A scratch directory holding `files`, removed with the guard returned with it.
    fn dir_with(name: &str, files: &[(&str, Value)]) -> (tempfile::TempDir, PathBuf) {
        let guard = tempfile::Builder::new()
            .prefix(&format!("cl-suite-external-{name}-"))
            .tempdir()
            .unwrap();
        let dir = guard.path().to_path_buf();
        for (key, value) in files {
            std::fs::write(file_of(&dir, "toy", key), value.to_string()).unwrap();
        }
        (guard, dir)
    }

    #[test]
    fn a_valid_file_is_a_row_and_a_missing_one_is_absent_with_the_command() {
        let (_dir_guard, dir) = dir_with("valid", &[("ppo", file("sb3-ppo"))]);
        let (rows, absent) = rows_in(&dir, &expected()).unwrap();
        assert_eq!(rows.len(), 1);
        let r = &rows[0];
        assert_eq!(r.name, "sb3-ppo");
        assert_eq!(r.mean_test, vec![2.0, 4.0]);
        assert_eq!(r.mean_tuning, vec![1.0, 3.0]);
        assert_eq!(r.curve, vec![9.0, 3.0]);
        assert_eq!(
            (r.memory.kind, r.memory.count, r.memory.bytes),
            (MemoryKind::Weights, 10, 80)
        );
        assert_eq!(absent.len(), 1);
        assert_eq!(absent[0].name, "sb3-dqn");
        assert!(
            absent[0].reason.contains("toy-dqn.json is missing"),
            "{}",
            absent[0].reason
        );
        assert!(
            absent[0].reason.contains("--task toy --method dqn"),
            "{}",
            absent[0].reason
        );
    }

    #[test]
    fn a_score_that_is_not_finite_is_named() {
        let mut f: MethodFile = serde_json::from_value(file("sb3-ppo")).unwrap();
        assert_eq!(validate(&f, "sb3-ppo", &expected()), Ok(()));
        f.runs[1].tuning[1] = f64::NAN;
        let e = validate(&f, "sb3-ppo", &expected()).unwrap_err();
        assert!(
            e.contains("seed 2029 has a score that is not finite"),
            "{e}"
        );
    }

    /// A broken file: its name, how it is broken, what the error says.
    type Broken = (&'static str, fn(&mut Value), &'static str);

    /// Each broken field is refused with an error that names the file and says what is wrong.
    #[test]
    fn a_file_that_does_not_match_the_task_is_an_error_naming_it() {
        let cases: [Broken; 12] = [
            ("format", |v| v["format"] = json!("other/1"), "format"),
            ("task", |v| v["task"] = json!("other"), "task \"other\""),
            ("method", |v| v["method"] = json!("sb3-dqn"), "method"),
            ("budget", |v| v["iterations"] = json!(99), "budget is 100"),
            (
                "checkpoints",
                |v| v["checkpoints"] = json!([100]),
                "checkpoints",
            ),
            (
                "cases",
                |v| v["cases"]["test"] = json!(4),
                "task has 2 and 3",
            ),
            (
                "seed",
                |v| v["runs"][0]["seed"] = json!(7),
                "seed 7 is not the master seed 2028",
            ),
            (
                "twice",
                |v| v["runs"][1]["seed"] = json!(2028),
                "seed 2028 is not the master seed 2029",
            ),
            (
                "gap",
                |v| v["runs"][1]["seed"] = json!(2030),
                "first master seeds",
            ),
            (
                "beyond",
                |v| {
                    let mut more = v["runs"][1].clone();
                    for seed in [2030, 2031] {
                        more["seed"] = json!(seed);
                        v["runs"].as_array_mut().unwrap().push(more.clone());
                    }
                },
                "run 3 is beyond the suite's 3 master seeds",
            ),
            (
                "shape",
                |v| v["runs"][1]["tuning"] = json!([1.0]),
                "one per case",
            ),
            (
                "final",
                |v| v["runs"][0]["curve"][1][0] = json!(5.0),
                "last checkpoint",
            ),
        ];
        for (name, break_it, says) in cases {
            let mut v = file("sb3-ppo");
            break_it(&mut v);
            let (_dir_guard, dir) = dir_with(name, &[("ppo", v)]);
            let e = rows_in(&dir, &expected()).unwrap_err().to_string();
            assert!(e.contains("toy-ppo.json"), "{name}: {e}");
            assert!(e.contains(says), "{name}: {e}");
        }
    }

    #[test]
    fn a_score_that_is_not_finite_or_a_file_that_is_not_json_is_refused() {
        let mut v = file("sb3-ppo");
        v["runs"][0]["tuning"][0] = json!(null);
        let (_dir_guard, dir) = dir_with("null", &[("ppo", v)]);
        assert!(
            rows_in(&dir, &expected())
                .unwrap_err()
                .to_string()
                .contains("toy-ppo.json")
        );
        let (_dir_guard, dir) = dir_with("nan", &[]);
        std::fs::write(file_of(&dir, "toy", "dqn"), "{\"format\": ").unwrap();
        let e = rows_in(&dir, &expected()).unwrap_err().to_string();
        assert!(
            e.contains("toy-dqn.json") && e.contains("not a suite-method file"),
            "{e}"
        );
        let text = file("sb3-dqn")
            .to_string()
            .replacen("[1.0,2.0,3.0]", "[1e400,2.0,3.0]", 1);
        assert!(text.contains("1e400"), "{text}");
        let (_dir_guard, dir) = dir_with("inf", &[]);
        std::fs::write(file_of(&dir, "toy", "dqn"), text).unwrap();
        let e = rows_in(&dir, &expected()).unwrap_err().to_string();
        assert!(e.contains("toy-dqn.json"), "{e}");
    }
}
