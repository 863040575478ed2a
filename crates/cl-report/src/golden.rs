//! The golden copy: `--bless` writes it, `--check` compares a produced `report.json` with the committed one, timing fields aside.
//!
//! The comparison walks both JSON documents and lists the paths of the leaves that differ (numbers compared exactly:
//! the protocol is deterministic, so any difference is a change of behaviour).
//! Fields named `wall_seconds`, anywhere, are timing fields and are ignored.

use std::path::{Path, PathBuf};

use serde_json::Value;

use bench_base::error::BenchError;
use bench_base::{read_text, write_atomic};
use cl_experiment::report::{Report, TIMING_FIELDS};

/// `--bless`: copies the produced `files` into the golden directory `golden_dir`.
///
/// # Errors
/// [`BenchError::Io`] naming the file that cannot be read or written.
pub fn bless(files: &[PathBuf], golden_dir: &Path) -> Result<(), BenchError> {
    for f in files {
        let name = f.file_name().map(PathBuf::from).unwrap_or_default();
        let bytes = std::fs::read(f).map_err(|e| BenchError::io(f, e))?;
        write_atomic(&golden_dir.join(&name), &bytes)?;
    }
    Ok(())
}

/// `--check`: compares `report` with the golden `report.json` in `golden_dir`, timing fields aside;
/// returns the golden file's path when they match.
///
/// # Errors
/// [`BenchError::GoldenMismatch`] naming both versions if the golden copy is of another report version, else listing
/// the first differences (and how to bless an intended change);
/// [`BenchError::Io`] or [`BenchError::Format`] if the golden copy cannot be read.
pub fn check(report: &Report, golden_dir: &Path, quick: bool) -> Result<PathBuf, BenchError> {
    let path = golden_dir.join("report.json");
    let quick = if quick { " --quick" } else { "" };
    let text = read_text(&path)?;
    let format = |e: serde_json::Error| BenchError::format(&path, "not a report", e);
    let golden: Value = serde_json::from_str(&text).map_err(format)?;
    let version = golden.get("version").and_then(Value::as_u64);
    if version != Some(u64::from(report.version)) {
        let found = version.map_or_else(|| "no version".to_string(), |v| format!("version {v}"));
        return Err(BenchError::GoldenMismatch(format!(
            "the golden copy {} is a report of {found}, but this build writes version {}: bless the new version with `cargo xtask reproduce{quick} --bless` once its numbers are shown unchanged",
            path.display(),
            report.version,
        )));
    }
    let produced = serde_json::to_value(report).map_err(format)?;
    let diffs = differences(&produced, &golden, 10);
    if diffs.is_empty() {
        return Ok(path);
    }
    Err(BenchError::GoldenMismatch(format!(
        "report.json differs from the golden copy {}:\n  {}\nIf the change is intended, update the golden copy with `cargo xtask reproduce{quick} --bless` and commit docs/results/.",
        path.display(),
        diffs.join("\n  "),
    )))
}

/// The paths (`cl.runs[3].mse`, …) where `produced` and `golden` differ, in document order, at most `limit` of them.
pub(crate) fn differences(produced: &Value, golden: &Value, limit: usize) -> Vec<String> {
    let mut out = Vec::new();
    walk("", produced, golden, &mut out, limit);
    out
}

fn show(v: &Value) -> String {
    let s = v.to_string();
    if s.chars().count() > 60 {
        format!("{}…", s.chars().take(60).collect::<String>())
    } else {
        s
    }
}

fn walk(path: &str, a: &Value, b: &Value, out: &mut Vec<String>, limit: usize) {
    if out.len() >= limit {
        return;
    }
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                if TIMING_FIELDS.contains(&k.as_str()) {
                    continue;
                }
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                match (x.get(k), y.get(k)) {
                    (Some(va), Some(vb)) => walk(&p, va, vb, out, limit),
                    (Some(va), None) => out.push(format!(
                        "{p}: produced {}, absent from the golden copy",
                        show(va)
                    )),
                    (None, Some(vb)) => out.push(format!(
                        "{p}: absent from the produced report, golden {}",
                        show(vb)
                    )),
                    (None, None) => {}
                }
                if out.len() >= limit {
                    return;
                }
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            if x.len() != y.len() {
                out.push(format!(
                    "{path}: produced {} elements, golden {}",
                    x.len(),
                    y.len()
                ));
            }
            for (i, (va, vb)) in x.iter().zip(y).enumerate() {
                walk(&format!("{path}[{i}]"), va, vb, out, limit);
                if out.len() >= limit {
                    return;
                }
            }
        }
        _ => {
            if a != b {
                out.push(format!("{path}: produced {}, golden {}", show(a), show(b)));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cl_experiment::report::without_timing;
    use serde_json::json;

    #[test]
    fn differences_table() {
        let base =
            json!({"a": 1.0, "wall_seconds": 3.0, "b": {"c": [1, 2, 3], "wall_seconds": 1.0}});
        let cases: [(Value, Vec<&str>); 5] = [
            (base.clone(), vec![]),
            (
                json!({"a": 1.0, "wall_seconds": 9.0, "b": {"c": [1, 2, 3], "wall_seconds": 7.0}}),
                vec![],
            ),
            (
                json!({"a": 2.0, "wall_seconds": 3.0, "b": {"c": [1, 2, 3], "wall_seconds": 1.0}}),
                vec!["a"],
            ),
            (
                json!({"a": 1.0, "wall_seconds": 3.0, "b": {"c": [1, 5, 3], "wall_seconds": 1.0}}),
                vec!["b.c[1]"],
            ),
            (
                json!({"a": 1.0, "b": {"c": [1, 2], "d": 0}}),
                vec!["b.c", "b.d"],
            ),
        ];
        for (produced, want) in cases {
            let got = differences(&produced, &base, 10);
            let paths: Vec<&str> = got.iter().map(|s| s.split(':').next().unwrap()).collect();
            assert_eq!(paths, want, "{got:?}");
        }
        assert_eq!(
            without_timing(&base),
            json!({"a": 1.0, "b": {"c": [1, 2, 3]}})
        );
    }

    /// A golden copy of another report version is refused naming the file and both versions, before any leaf is
    /// compared; the same copy at this build's version matches.
    #[test]
    fn a_golden_copy_of_another_version_is_refused_naming_both_versions() {
        let quick = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/results/quick");
        let text = std::fs::read_to_string(format!("{quick}/report.json")).unwrap();
        let report: Report = serde_json::from_str(&text).unwrap();
        assert_eq!(report.version, cl_experiment::report::REPORT_VERSION);
        let dir_guard = tempfile::Builder::new()
            .prefix("cl-report-golden-")
            .tempdir()
            .unwrap();
        let dir = dir_guard.path().join("scratch");
        std::fs::create_dir_all(&dir).unwrap();
        let mut old: Value = serde_json::from_str(&text).unwrap();
        for (version, found) in [(json!(3), "version 3"), (Value::Null, "no version")] {
            old["version"] = version;
            std::fs::write(dir.join("report.json"), old.to_string()).unwrap();
            let e = check(&report, &dir, true).unwrap_err().to_string();
            let path = dir.join("report.json").display().to_string();
            let now = format!("writes version {}", report.version);
            assert!(
                e.contains(&path) && e.contains(found) && e.contains(&now),
                "{e}"
            );
        }
        std::fs::write(dir.join("report.json"), &text).unwrap();
        assert_eq!(check(&report, &dir, true).unwrap(), dir.join("report.json"));
    }
}
