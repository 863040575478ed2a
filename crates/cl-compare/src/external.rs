//! Methods trained outside the harness (deep RL from Python), read from their result files
//! (format `cl-control/external-method/1`, docs/baselines.md) and checked against the comparison's references.

use std::path::Path;

use serde::Deserialize;

use bench_base::error::{BenchError, FormatSource};
use bench_base::read_text;

use super::method::Memory;

/// The format of an external method's file.
pub const EXTERNAL_FORMAT: &str = "cl-control/external-method/1";

/// Relative tolerance of the check that an external file's PID MSEs are the comparison's.
const PID_TOLERANCE: f64 = 1e-9;

/// One run of an external method: its seed and its MSE on each reference, in the order of the set's seeds.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct ExternalRun {
    /// The run's seed.
    pub seed: u64,
    /// Its MSE on each reference, rad².
    pub mse: Vec<f64>,
}

/// An external method's runs on one reference set.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct ExternalSet {
    /// The references' seeds.
    pub reference_seeds: Vec<u64>,
    /// The ZN PID's MSE on each, as the external trainer computed it, rad².
    pub pid_mse: Vec<f64>,
    /// The runs.
    pub runs: Vec<ExternalRun>,
}

/// One checkpoint of an external method's curve.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct ExternalCheckpoint {
    /// Training steps at the checkpoint.
    pub steps: u64,
    /// Each run's MSE on each test reference there.
    pub runs: Vec<ExternalRun>,
}

/// A method trained outside the harness, as its file gives it (extra fields are allowed).
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct ExternalMethod {
    /// The file it was read from (set by [`ExternalMethod::read`]).
    #[serde(skip)]
    pub file: String,
    /// [`EXTERNAL_FORMAT`].
    pub format: String,
    /// Short name.
    pub method: String,
    /// Legend.
    pub label: String,
    /// Training steps per run.
    pub steps: u64,
    /// What it keeps to act.
    pub memory: Memory,
    /// CPU seconds per run, s.
    pub cpu_seconds_per_run: f64,
    /// Its runs on the test references.
    pub test: ExternalSet,
    /// Its runs on the tuning references.
    #[serde(default)]
    pub tuning: Option<ExternalSet>,
    /// Its test-set curve.
    #[serde(default)]
    pub curve: Vec<ExternalCheckpoint>,
}

impl ExternalMethod {
    /// Reads and parses `path`.
    ///
    /// # Errors
    /// [`BenchError::Io`] if it cannot be read; [`BenchError::Format`] naming the file if it is not JSON of this
    /// format.
    pub fn read(path: &Path) -> Result<Self, BenchError> {
        let text = read_text(path)?;
        let format = |message: String, source: Option<serde_json::Error>| BenchError::Format {
            path: path.to_path_buf(),
            message,
            source: source.map(FormatSource::Json),
        };
        let mut method: Self = serde_json::from_str(&text).map_err(|e| {
            format(
                format!("not an external method's file ({EXTERNAL_FORMAT})"),
                Some(e),
            )
        })?;
        if method.format != EXTERNAL_FORMAT {
            return Err(format(
                format!(
                    "`format` = {:?}: expected {EXTERNAL_FORMAT:?}",
                    method.format
                ),
                None,
            ));
        }
        method.file = path.display().to_string();
        Ok(method)
    }

    /// Checks it against the comparison before anything is trained: its test references and, when it has them, its
    /// tuning references are the comparison's (`test` and `tuning`: the seeds and, once known, the ZN PID's MSE on
    /// each; `None` checks everything else, before the PID is tuned), every
    /// run and checkpoint has one finite, positive MSE per reference, and its name is none of `taken` (the
    /// methods of the harness and the external methods before it).
    ///
    /// # Errors
    /// [`BenchError::Format`] naming the file and the first field that is refused.
    pub fn check(
        &self,
        test: (&[u64], Option<&[f64]>),
        tuning: (&[u64], Option<&[f64]>),
        taken: &[&str],
    ) -> Result<(), BenchError> {
        if taken.contains(&self.method.as_str()) {
            return Err(self.fail(format!(
                "`method` = {:?} is already a method of this comparison (taken: {}); rename it",
                self.method,
                taken.join(", ")
            )));
        }
        self.check_row()?;
        self.check_set("test", &self.test, test)?;
        if let Some(t) = &self.tuning {
            self.check_set("tuning", t, tuning)?;
        }
        let curve = self.curve.iter().enumerate().flat_map(|(c, ck)| {
            ck.runs
                .iter()
                .enumerate()
                .map(move |(k, r)| (format!("curve[{c}].runs[{k}]"), r))
        });
        for (field, run) in curve {
            self.check_run(&field, run, test.0.len())?;
        }
        Ok(())
    }

    /// Refuses what its row would show wrong: a `method` or `label` that is empty or would break the Markdown table
    /// (a `|`, a backtick, a control character), no training steps, a CPU time that is not finite and ≥ 0, curve
    /// checkpoints out of order, past `steps` or without runs.
    fn check_row(&self) -> Result<(), BenchError> {
        for (field, text) in [("method", &self.method), ("label", &self.label)] {
            if text.is_empty()
                || text.len() > 200
                || text.chars().any(|c| c == '|' || c == '`' || c.is_control())
            {
                return Err(self.fail(format!(
                    "`{field}` = {text:?}: 1 to 200 bytes without `|`, a backtick or a control character"
                )));
            }
        }
        if self.steps == 0 {
            return Err(self.fail("`steps` = 0: a method trained for at least one step".into()));
        }
        let cpu = self.cpu_seconds_per_run;
        if !(cpu.is_finite() && cpu >= 0.0) {
            return Err(self.fail(format!(
                "`cpu_seconds_per_run` = {cpu}: a finite time ≥ 0 s"
            )));
        }
        let mut before = 0;
        for (c, ck) in self.curve.iter().enumerate() {
            if ck.steps <= before || ck.steps > self.steps {
                return Err(self.fail(format!(
                    "`curve[{c}].steps` = {}: checkpoints in increasing order, after {before} and at most `steps` ({})",
                    ck.steps, self.steps
                )));
            }
            if ck.runs.is_empty() {
                return Err(self.fail(format!("`curve[{c}].runs` is empty")));
            }
            before = ck.steps;
        }
        Ok(())
    }

    fn fail(&self, message: String) -> BenchError {
        BenchError::Format {
            path: self.file.clone().into(),
            message,
            source: None,
        }
    }

    /// Checks its runs on one set (`name`) against the comparison's seeds and ZN PID MSEs.
    fn check_set(
        &self,
        name: &str,
        set: &ExternalSet,
        (seeds, pid_mse): (&[u64], Option<&[f64]>),
    ) -> Result<(), BenchError> {
        if set.reference_seeds != seeds {
            return Err(self.fail(format!(
                "`{name}.reference_seeds` = {:?}, but this comparison's {name} references are {seeds:?} (a file of another comparison?)",
                set.reference_seeds
            )));
        }
        if set.runs.is_empty() {
            return Err(self.fail(format!("`{name}.runs` is empty")));
        }
        for (k, run) in set.runs.iter().enumerate() {
            self.check_run(&format!("{name}.runs[{k}]"), run, seeds.len())?;
        }
        let Some(pid_mse) = pid_mse else {
            return Ok(());
        };
        if set.pid_mse.len() != pid_mse.len() {
            return Err(self.fail(format!(
                "`{name}.pid_mse` has {} values, expected {}",
                set.pid_mse.len(),
                pid_mse.len()
            )));
        }
        for (j, (&theirs, &ours)) in set.pid_mse.iter().zip(pid_mse).enumerate() {
            // A NaN is refused too: the comparison is not `>`.
            let close = (theirs - ours).abs() <= PID_TOLERANCE * ours.abs();
            if !close {
                return Err(self.fail(format!(
                    "`{name}.pid_mse[{j}]` = {theirs}, but the ZN PID's MSE on reference {} is {ours} here (relative tolerance {PID_TOLERANCE})",
                    seeds[j]
                )));
            }
        }
        Ok(())
    }

    /// Refuses a run without one finite, positive MSE per reference (a ratio to the PID needs it).
    fn check_run(
        &self,
        field: &str,
        run: &ExternalRun,
        references: usize,
    ) -> Result<(), BenchError> {
        if run.mse.len() != references || run.mse.iter().any(|m| !(m.is_finite() && *m > 0.0)) {
            return Err(self.fail(format!(
                "`{field}.mse` must hold {references} finite, positive MSEs, got {:?}",
                run.mse
            )));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(seeds: &str, pid: &str) -> String {
        format!(
            r#"{{"format": "{EXTERNAL_FORMAT}", "method": "dqn", "label": "DQN", "steps": 100, "extra": 1,
               "memory": {{"kind": "weights", "count": 10, "bytes": 80}}, "cpu_seconds_per_run": 2.0,
               "test": {{"reference_seeds": {seeds}, "pid_mse": {pid}, "runs": [{{"seed": 1, "mse": [1.0, 2.0]}}]}},
               "curve": [{{"steps": 50, "test_mean_ratio": 3.0, "runs": [{{"seed": 1, "mse": [2.0, 2.0]}}]}}]}}"#
        )
    }

    /// A file `name` holding `text` in a scratch directory removed with the guard returned with it.
    fn write(name: &str, text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
        let guard = tempfile::Builder::new()
            .prefix("cl-bench-external-")
            .tempdir()
            .unwrap();
        let path = guard.path().join(name);
        std::fs::write(&path, text).unwrap();
        (guard, path)
    }

    #[test]
    fn a_matching_file_is_read_and_a_mismatch_names_the_field() {
        let ok = ExternalMethod::read(&write("ok.json", &file("[5, 6]", "[0.5, 1.0]")).1).unwrap();
        ok.check((&[5, 6], Some(&[0.5, 1.0])), (&[], None), &[])
            .unwrap();
        assert_eq!(ok.memory.count, 10);
        let e = ok
            .check((&[5, 7], Some(&[0.5, 1.0])), (&[], None), &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("test.reference_seeds"), "{e}");
        let e = ok
            .check((&[5, 6], Some(&[0.5, 1.1])), (&[], None), &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("test.pid_mse[1]"), "{e}");
    }

    #[test]
    fn a_wrong_format_or_a_short_run_is_refused() {
        let bad = file("[5, 6]", "[0.5, 1.0]").replace(EXTERNAL_FORMAT, "other/1");
        let e = ExternalMethod::read(&write("bad.json", &bad).1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("`format`"), "{e}");
        let short = file("[5, 6]", "[0.5, 1.0]").replace("[2.0, 2.0]", "[2.0]");
        let m = ExternalMethod::read(&write("short.json", &short).1).unwrap();
        let e = m
            .check((&[5, 6], Some(&[0.5, 1.0])), (&[], None), &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("curve[0].runs[0].mse"), "{e}");
        assert!(matches!(
            ExternalMethod::read(&write("junk.json", "{").1),
            Err(BenchError::Format { .. })
        ));
    }

    #[test]
    fn the_tuning_set_bad_mses_and_a_taken_name_are_refused_naming_the_field() {
        let tuning = r#", "tuning": {"reference_seeds": [8], "pid_mse": [0.25], "runs": [{"seed": 1, "mse": [0.5]}]}}"#;
        let with_tuning = |edit: &str| {
            let text = file("[5, 6]", "[0.5, 1.0]");
            let text = format!(
                "{}{}",
                &text[..text.len() - 1],
                tuning.replace("[0.5]}", edit)
            );
            ExternalMethod::read(&write("tuning.json", &text).1).unwrap()
        };
        let ours = (
            (&[5u64, 6][..], Some(&[0.5, 1.0][..])),
            (&[8u64][..], Some(&[0.25][..])),
        );
        with_tuning("[0.5]}")
            .check(ours.0, ours.1, &["cl"])
            .unwrap();
        for (edit, field) in [
            ("[0.0]}", "tuning.runs[0].mse"),
            ("[-1370.7]}", "tuning.runs[0].mse"),
        ] {
            let e = with_tuning(edit)
                .check(ours.0, ours.1, &[])
                .unwrap_err()
                .to_string();
            assert!(e.contains(field), "{edit}: {e}");
        }
        let m = with_tuning("[0.5]}");
        let e = m
            .check(ours.0, (&[9], Some(&[0.25])), &[])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("tuning.reference_seeds") && e.contains("another comparison"),
            "{e}"
        );
        let e = m
            .check(ours.0, (&[8], Some(&[0.3])), &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("tuning.pid_mse[0]"), "{e}");
        let e = m
            .check(ours.0, ours.1, &["cl", "dqn"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("`method`") && e.contains("dqn"), "{e}");
        let zero = file("[5, 6]", "[0.5, 1.0]").replace("[1.0, 2.0]", "[0.0, 2.0]");
        let e = ExternalMethod::read(&write("zero.json", &zero).1)
            .unwrap()
            .check(ours.0, ours.1, &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("test.runs[0].mse"), "{e}");
    }
}
