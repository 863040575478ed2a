//! Progress display of running runs, together with their files.
//!
//! On a terminal, [`Progress`] shows one progress bar per run (indicatif), with the last checkpoint's MSE;
//! otherwise it prints plain, sparse lines: one when a run ends (or fails), nothing else.
//! It shows the [`Events`] of a protocol and keeps its runs in [`RunFiles`] (`<out>/runs/`), so one value observes a
//! whole invocation.

use std::collections::HashMap;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Mutex;

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};

use bench_base::error::BenchError;
use cl_experiment::protocol::{Events, RunResult, RunStore, Saved};
use cl_experiment::report::{Checkpoint, FailedRun};
use cl_experiment::run_files::RunFiles;

/// The bars of the runs, keyed by configuration name and run index.
type Bars = Mutex<HashMap<(String, usize), ProgressBar>>;

/// The progress display of a protocol, with the files of its runs.
pub struct Progress {
    bars: Option<(MultiProgress, Bars)>,
    files: RunFiles,
    pid_mse: Option<f64>,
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
            files: RunFiles::new(runs_dir),
            pid_mse,
        }
    }

    /// Sets the PID's MSE, so checkpoints are also shown as a ratio.
    pub fn set_pid_mse(&mut self, mse: f64) {
        self.pid_mse = Some(mse);
    }

    fn line(&self, text: String) {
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

impl Progress {
    /// Ends a run's bar, or prints a line, with `text`.
    fn run_line(&self, config: &str, run: usize, text: String) {
        if self.bars.is_some() {
            self.with_bar(config, run, |b| b.finish_with_message(text));
        } else {
            self.line(format!("{config} run {run}: {text}"));
        }
    }
}

impl Events for Progress {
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

    fn finished(&self, config: &str, result: &RunResult) {
        let s = &result.summary;
        let text = format!(
            "done in {:.1} s: MSE {:.3e}{}, {} rules",
            s.wall_seconds,
            s.mse,
            self.ratio(s.mse),
            s.scores.memory.rules_total
        );
        self.run_line(config, s.run, text);
    }

    fn kept(&self, config: &str, result: &RunResult) {
        let s = &result.summary;
        let text = format!(
            "kept from an earlier invocation: MSE {:.3e}{}, {} rules",
            s.mse,
            self.ratio(s.mse),
            s.scores.memory.rules_total
        );
        self.run_line(config, s.run, text);
    }

    fn failed(&self, config: &str, f: &FailedRun) {
        self.with_bar(config, f.run, |b| b.abandon_with_message("failed"));
        self.line(format!("{config} run {} FAILED: {}", f.run, f.error));
    }
}

/// The run files of [`Progress::new`]'s directory.
impl RunStore for Progress {
    fn save_result(&self, config: &str, result: &RunResult) -> Result<(), BenchError> {
        RunStore::<RunResult>::save_result(&self.files, config, result)
    }

    fn save_state(&self, config: &str, run: usize, text: &str) -> Result<(), BenchError> {
        RunStore::<RunResult>::save_state(&self.files, config, run, text)
    }

    fn save_failure(&self, config: &str, failure: &FailedRun) {
        RunStore::<RunResult>::save_failure(&self.files, config, failure);
    }

    fn saved(&self, config: &str, run: usize) -> Result<Option<Saved>, BenchError> {
        RunStore::<RunResult>::saved(&self.files, config, run)
    }
}
