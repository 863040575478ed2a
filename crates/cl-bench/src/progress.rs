//! Progress reporting and per-run result files.
//!
//! On a terminal, [`Progress`] shows one progress bar per run (indicatif), with the last checkpoint's MSE;
//! otherwise it prints plain, sparse lines: one when a run ends (or fails), nothing else.
//! Either way, each finished run's result is written at once to `<out>/runs/<config>-<k>.json`,
//! so a later failure loses nothing already computed.
//! It also keeps each run's checkpoint in `<out>/runs/<config>-<k>.checkpoint.json` (removed once the run's result is written;
//! the rule set, if kept, is written before the result, so a result file means a complete run),
//! and on `--resume` hands back what an earlier invocation kept.

use std::collections::HashMap;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Mutex;

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::checkpoint::{RunState, checkpoint_path};
use crate::error::BenchError;
use crate::io::{read_text, write_json};
use crate::protocol::{Observer, RunResult, Saved};
use crate::report::{Checkpoint, FailedRun};

/// The bars of the runs, keyed by configuration name and run index.
type Bars = Mutex<HashMap<(String, usize), ProgressBar>>;

/// Progress display plus per-run files.
pub struct Progress {
    bars: Option<(MultiProgress, Bars)>,
    runs_dir: Option<PathBuf>,
    pid_mse: Option<f64>,
    quiet: bool,
}

impl Progress {
    /// Bars if stderr is a terminal, plain lines otherwise; run files into `runs_dir` if given.
    pub fn new(runs_dir: Option<PathBuf>, pid_mse: Option<f64>) -> Self {
        let bars = std::io::stderr().is_terminal().then(|| {
            (
                MultiProgress::with_draw_target(ProgressDrawTarget::stderr_with_hz(4)),
                Mutex::new(HashMap::new()),
            )
        });
        Self {
            bars,
            runs_dir,
            pid_mse,
            quiet: false,
        }
    }

    /// No output at all (files are still written).
    pub fn quiet(mut self) -> Self {
        self.bars = None;
        self.quiet = true;
        self
    }

    /// Sets the PID's MSE, so checkpoints are also shown as a ratio.
    pub fn set_pid_mse(&mut self, mse: f64) {
        self.pid_mse = Some(mse);
    }

    fn line(&self, text: String) {
        if self.quiet {
            return;
        }
        match &self.bars {
            Some((m, _)) => {
                let _ = m.println(text);
            }
            None => eprintln!("{text}"),
        }
    }

    fn with_bar(&self, config: &str, run: usize, f: impl FnOnce(&ProgressBar)) {
        if let Some((_, bars)) = &self.bars
            && let Ok(map) = bars.lock()
            && let Some(b) = map.get(&(config.to_string(), run))
        {
            f(b);
        }
    }

    fn ratio(&self, mse: f64) -> String {
        self.pid_mse
            .map_or(String::new(), |p| format!(" ({:.2} × PID)", mse / p))
    }
}

impl Observer for Progress {
    fn started(&self, config: &str, run: usize, iterations: u64) {
        if let Some((m, bars)) = &self.bars {
            let bar = m.add(ProgressBar::new(iterations));
            let style =
                ProgressStyle::with_template("{prefix:>14} [{bar:30}] {pos:>6}/{len} {msg}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar())
                    .progress_chars("=> ");
            bar.set_style(style);
            bar.set_prefix(format!("{config} run {run}"));
            if let Ok(mut map) = bars.lock() {
                map.insert((config.to_string(), run), bar);
            }
        }
    }

    fn progress(&self, config: &str, run: usize, done: u64) {
        self.with_bar(config, run, |b| b.set_position(done));
    }

    fn checkpoint(&self, config: &str, run: usize, c: &Checkpoint) {
        let text = format!(
            "MSE {:.3e}{} at {}, {} rules",
            c.mse,
            self.ratio(c.mse),
            c.iteration,
            c.rules_total
        );
        self.with_bar(config, run, |b| b.set_message(text));
    }

    fn finished(&self, config: &str, result: &RunResult) -> Result<(), BenchError> {
        let s = &result.summary;
        let text = format!(
            "done in {:.1} s: MSE {:.3e}{}, {} rules",
            s.wall_seconds,
            s.mse,
            self.ratio(s.mse),
            s.rules_total
        );
        if self.bars.is_some() {
            self.with_bar(config, s.run, |b| b.finish_with_message(text));
        } else {
            self.line(format!("{config} run {}: {text}", s.run));
        }
        if let Some(dir) = &self.runs_dir {
            // The rule set first: the result file marks the run finished, so it is written only when all else is.
            if let Some(rules) = &result.rules_json {
                crate::io::write_atomic(
                    &dir.join(format!("{config}-{}.rules.json", s.run)),
                    rules.as_bytes(),
                )?;
            }
            write_json(&dir.join(format!("{config}-{}.json", s.run)), result)?;
            // The result is on disk: the run's checkpoint and an earlier failure are no longer needed.
            for stale in [
                checkpoint_path(dir, config, s.run),
                dir.join(format!("{config}-{}.failed.json", s.run)),
            ] {
                if stale.exists() {
                    std::fs::remove_file(&stale).map_err(|e| BenchError::io(&stale, e))?;
                }
            }
        }
        Ok(())
    }

    fn save_state(&self, state: &RunState) -> Result<(), BenchError> {
        if let Some(dir) = &self.runs_dir {
            let path = checkpoint_path(dir, &state.config, state.run);
            crate::io::write_atomic(&path, state.to_json(&path)?.as_bytes())?;
        }
        Ok(())
    }

    fn saved(&self, config: &str, run: usize) -> Result<Option<Saved>, BenchError> {
        let Some(dir) = &self.runs_dir else {
            return Ok(None);
        };
        let finished = dir.join(format!("{config}-{run}.json"));
        if finished.is_file() {
            let text = read_text(&finished)?;
            let mut result: RunResult =
                serde_json::from_str(&text).map_err(|e| BenchError::Format {
                    path: finished.clone(),
                    message: format!("not a run result (corrupt or truncated): {e}"),
                })?;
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

    fn kept(&self, config: &str, result: &RunResult) {
        let s = &result.summary;
        let text = format!(
            "kept from an earlier invocation: MSE {:.3e}{}, {} rules",
            s.mse,
            self.ratio(s.mse),
            s.rules_total
        );
        if self.bars.is_some() {
            self.with_bar(config, s.run, |b| b.finish_with_message(text));
        } else {
            self.line(format!("{config} run {}: {text}", s.run));
        }
    }

    fn failed(&self, config: &str, f: &FailedRun) {
        self.with_bar(config, f.run, |b| b.abandon_with_message("failed"));
        self.line(format!("{config} run {} FAILED: {}", f.run, f.error));
        if let Some(dir) = &self.runs_dir {
            let _ = write_json(&dir.join(format!("{config}-{}.failed.json", f.run)), f);
        }
    }
}
