//! The files of a protocol's runs in `<out>/runs/`: each finished run's result, its rules, its checkpoint and its failure.
//!
//! Each finished run's result is written at once to `<config>-<k>.json` (its rule set, when kept, to `<config>-<k>.rules.json`
//! just before it, so a result file means a complete run), so a later failure loses nothing already computed. A run's checkpoint is `<config>-<k>.checkpoint.json`,
//! removed once the run's result is written; a failure is `<config>-<k>.failed.json`. On `--resume`, [`RunFiles`] hands
//! back what an earlier invocation kept.
//!
//! A result file is the run's [`RunResult`] with `format` = [`RUN_FILE_FORMAT`] and `version` = [`REPORT_VERSION`]
//! (its `summary` is a run of `report.json`, so the two change together); a file of another version, or of none (written
//! before run files had one), is refused naming the file and both versions.
//!
//! A result file is sealed with a CRC-32 ([`bench_base::checksum`]) and unsealed where it is read: a changed byte, a
//! truncation or a missing checksum is refused naming the file. A kept rule set is checked where the run is kept
//! (its own checksum, its problem and its learner configuration: see `protocol`).

use std::path::PathBuf;

use crate::checkpoint::checkpoint_path;
use crate::protocol::{Events, RunResult, RunStore, Saved, Scored};
use crate::report::{FailedRun, REPORT_VERSION};
use bench_base::checksum::{seal, unseal};
use bench_base::error::BenchError;
use bench_base::{read_text, write_atomic, write_json};

/// Identifies a finished run's file of a protocol (`<config>-<k>.json`).
pub const RUN_FILE_FORMAT: &str = "cl-bench/report-run";

/// A finished run's file: its format and version, then the run's result.
#[derive(serde::Serialize)]
struct Versioned<'a, R> {
    format: &'static str,
    version: u32,
    #[serde(flatten)]
    result: &'a R,
}

/// The run result in a result file's `text` (unsealed), once its format and version are this build's.
fn read_versioned<R: serde::de::DeserializeOwned>(
    path: &std::path::Path,
    text: &str,
) -> Result<R, BenchError> {
    let corrupt = |e| BenchError::format(path, "not a run result (corrupt or truncated)", e);
    let value: serde_json::Value = serde_json::from_str(text).map_err(corrupt)?;
    let found = value.get("version").and_then(serde_json::Value::as_u64);
    let format = value.get("format").and_then(serde_json::Value::as_str);
    if found != Some(u64::from(REPORT_VERSION)) || format != Some(RUN_FILE_FORMAT) {
        let found = found.map_or_else(
            || "no version (a run file written before version 4)".to_string(),
            |v| format!("version {v}"),
        );
        return Err(BenchError::invalid(
            path,
            format!(
                "a run file of {found}, but this build reads version {REPORT_VERSION} of {RUN_FILE_FORMAT:?} \
                 (remove it to run the run again)"
            ),
        ));
    }
    serde_json::from_value(value).map_err(corrupt)
}

/// A [`RunStore`] in a directory (`None`: stores nothing and finds nothing).
#[derive(Clone, Debug, Default)]
pub struct RunFiles {
    dir: Option<PathBuf>,
}

impl RunFiles {
    /// The run files in `dir`, if given.
    pub fn new(dir: Option<PathBuf>) -> Self {
        Self { dir }
    }

    /// The directory.
    pub fn dir(&self) -> Option<&PathBuf> {
        self.dir.as_ref()
    }
}

/// Run files show nothing: alone, they observe a protocol silently.
impl<R> Events<R> for RunFiles {}

impl<E, C, L> RunStore<RunResult<E, C, L>> for RunFiles
where
    E: Scored + Sync,
    C: serde::Serialize + serde::de::DeserializeOwned + Sync,
    L: serde::Serialize + serde::de::DeserializeOwned + Sync,
{
    fn save_result(&self, config: &str, result: &RunResult<E, C, L>) -> Result<(), BenchError> {
        let Some(dir) = &self.dir else {
            return Ok(());
        };
        let run = result.summary.run;
        // The rule set first: the result file marks the run finished, so it is written only when all else is.
        if let Some(rules) = &result.rules_json {
            write_atomic(
                &dir.join(format!("{config}-{run}.rules.json")),
                rules.as_bytes(),
            )?;
        }
        let path = dir.join(format!("{config}-{run}.json"));
        let file = Versioned {
            format: RUN_FILE_FORMAT,
            version: REPORT_VERSION,
            result,
        };
        let text = serde_json::to_string_pretty(&file)
            .map_err(|e| BenchError::format(&path, "cannot serialize as JSON", e))?;
        write_atomic(&path, seal(&text).as_bytes())?;
        // The result is on disk: the run's checkpoint and an earlier failure are no longer needed.
        for stale in [
            checkpoint_path(dir, config, run),
            dir.join(format!("{config}-{run}.failed.json")),
        ] {
            if stale.exists() {
                std::fs::remove_file(&stale).map_err(|e| BenchError::io(&stale, e))?;
            }
        }
        Ok(())
    }

    fn save_state(&self, config: &str, run: usize, text: &str) -> Result<(), BenchError> {
        if let Some(dir) = &self.dir {
            write_atomic(&checkpoint_path(dir, config, run), text.as_bytes())?;
        }
        Ok(())
    }

    fn save_failure(&self, config: &str, f: &FailedRun) {
        if let Some(dir) = &self.dir {
            let _ = write_json(&dir.join(format!("{config}-{}.failed.json", f.run)), f);
        }
    }

    fn saved(
        &self,
        config: &str,
        run: usize,
    ) -> Result<Option<Saved<RunResult<E, C, L>>>, BenchError> {
        let Some(dir) = &self.dir else {
            return Ok(None);
        };
        let finished = dir.join(format!("{config}-{run}.json"));
        if finished.is_file() {
            let text = read_text(&finished)?;
            let text = unseal(&text).map_err(|e| {
                BenchError::format(
                    &finished,
                    "not a run result as written (remove it to run it again)",
                    e,
                )
            })?;
            let mut result: RunResult<E, C, L> = read_versioned(&finished, &text)?;
            check_figures(&finished, &result)?;
            let rules = dir.join(format!("{config}-{run}.rules.json"));
            if rules.is_file() {
                result.rules_json = Some(read_text(&rules)?);
            }
            return Ok(Some(Saved::Finished(Box::new(result))));
        }
        let path = checkpoint_path(dir, config, run);
        if path.is_file() {
            let text = read_text(&path)?;
            return Ok(Some(Saved::Checkpoint { path, text }));
        }
        Ok(None)
    }
}

/// Refuses a kept result with a score no run gives (an MSE: negative; JSON holds no non-finite number), naming the
/// file and the field: the seal guards against corruption, and this against an edited file sealed again.
fn check_figures<E: Scored, C, L>(
    path: &std::path::Path,
    r: &RunResult<E, C, L>,
) -> Result<(), BenchError> {
    let s = &r.summary;
    let named = [
        ("summary.mse", s.mse),
        ("evaluation.mse", r.evaluation.score()),
    ]
    .into_iter()
    .map(|(f, v)| (f.to_string(), v));
    let tuning = s
        .scores
        .tuning
        .iter()
        .enumerate()
        .map(|(j, &v)| (format!("summary.scores.tuning[{j}]"), v));
    let curve = s.scores.curve.iter().enumerate().flat_map(|(c, row)| {
        row.iter()
            .enumerate()
            .map(move |(j, &v)| (format!("summary.scores.curve[{c}][{j}]"), v))
    });
    let checkpoints = s
        .checkpoints
        .iter()
        .enumerate()
        .map(|(c, ck)| (format!("summary.checkpoints[{c}].mse"), ck.mse));
    match named
        .chain(tuning)
        .chain(curve)
        .chain(checkpoints)
        .find(|(_, v)| !(v.is_finite() && *v >= 0.0))
    {
        Some((field, v)) => Err(BenchError::invalid(
            path,
            format!(
                "`{field}` = {v}: not an MSE a run gives (remove the file to run the run again)"
            ),
        )),
        None => Ok(()),
    }
}
