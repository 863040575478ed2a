//! Checkpoints of training runs: everything a run needs to continue bit for bit where it stopped.
//!
//! A checkpoint is a versioned JSON file, `<out>/runs/<config>-<k>.checkpoint.json`, written atomically every
//! `--checkpoint-every` iterations.
//! It holds the learner (`cl-core`'s rule file), the state of every generator (the learner's and the training
//! reference stream's, as the four words of `Xoshiro256PlusPlus`), the arm's state, the integral of the position error,
//! the detector values of the current situation, the iteration count, the reward curve so far and the evaluations so far.
//! The task and the protocol it was written for are stored too, so a checkpoint is never continued under another configuration.
//! The file is sealed ([`bench_base::checksum`]): a CRC-32 of its content is its first member, so a changed bit is refused.
//! On load every value that bounds what follows is checked (the iteration count, the reward curve, the evaluations,
//! the reference stream's current segment), so a hand-edited file gives an error rather than a hang.
//!
//! ```text
//! {
//!   "checksum": "crc32:…", "format": "cl-bench/checkpoint", "version": 2,
//!   "config": "cl", "run": 0, "seeds": {...}, "protocol": {...}, "task": {...},
//!   "done": 5000, "arm": {"theta": ..., "omega": ...}, "integral": ..., "values": [...],
//!   "stream": {...}, "learner_rng": {"s": [...]}, "window_sum": ..., "window_n": ...,
//!   "reward_curve": [...], "checkpoints": [...], "wall_seconds": ..., "learner": { ...rule file... }
//! }
//! ```

use std::path::{Path, PathBuf};

use cl_core::{Learner, LearnerConfig};
use plant_dcmotor::ArmState;
use serde::{Deserialize, Serialize};

use crate::report::Checkpoint;
use arm_task::config::{ProtocolConfig, TaskConfig};
use arm_task::reference::ReferenceStream;
use arm_task::task::Task;
use bench_base::checksum::{SealError, seal, unseal};
use bench_base::error::BenchError;
use bench_base::rng::{BenchRng, RunSeeds, run_seeds};

/// The `format` field of a checkpoint file.
pub const CHECKPOINT_FORMAT: &str = "cl-bench/checkpoint";
/// The checkpoint version written by this build.
pub const CHECKPOINT_VERSION: u64 = 2;

/// The saved state of one training run after `done` iterations.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunState {
    /// Always [`CHECKPOINT_FORMAT`].
    pub format: String,
    /// Always [`CHECKPOINT_VERSION`] when written by this build.
    pub version: u64,
    /// The learner configuration's name (`cl`, `cl_paper`, or the `train` name).
    pub config: String,
    /// The run's index (0-based).
    pub run: usize,
    /// The run's seeds.
    pub seeds: RunSeeds,
    /// The protocol the run belongs to.
    pub protocol: ProtocolConfig,
    /// The task the run trains on.
    pub task: TaskConfig,
    /// Iterations done.
    pub done: u64,
    /// The arm's state after `done` iterations.
    pub arm: ArmState,
    /// The integral of the position error, rad·s.
    pub integral: f64,
    /// The detector values of the current situation.
    pub values: Vec<f64>,
    /// The training reference stream with its generator.
    pub stream: ReferenceStream,
    /// The learner's generator.
    pub learner_rng: BenchRng,
    /// Sum of the rewards of the current, unfinished reward window.
    pub window_sum: f64,
    /// Iterations in the current reward window.
    pub window_n: u64,
    /// The finished reward windows.
    pub reward_curve: Vec<f64>,
    /// The evaluations so far.
    pub checkpoints: Vec<Checkpoint>,
    /// Wall-clock time spent so far, s (a timing field).
    pub wall_seconds: f64,
    /// The learner, stored as `cl-core`'s rule file (checksummed and checked on the way in).
    #[serde(deserialize_with = "learner_field")]
    pub learner: Learner,
}

/// The learner of a checkpoint, with the member named in the error of a rule file that does not load.
fn learner_field<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<Learner, D::Error> {
    Learner::deserialize(deserializer)
        .map_err(|e| serde::de::Error::custom(format!("the checkpoint's learner: {e}")))
}

/// The file of run `run` of configuration `config` in `runs_dir`.
pub fn checkpoint_path(runs_dir: &Path, config: &str, run: usize) -> PathBuf {
    runs_dir.join(format!("{config}-{run}.checkpoint.json"))
}

/// One run and its configuration: what [`crate::protocol::train_run`] runs, and what a checkpoint must match to be continued.
#[derive(Clone, Copy, Debug)]
pub struct Expected<'a> {
    /// The task.
    pub task: &'a Task,
    /// The learner configuration's name.
    pub config: &'a str,
    /// The learner configuration.
    pub learner: &'a LearnerConfig,
    /// The protocol.
    pub protocol: &'a ProtocolConfig,
    /// The run's index.
    pub run: usize,
}

#[derive(Deserialize)]
struct Header {
    format: Option<String>,
    version: Option<u64>,
}

impl RunState {
    /// The checkpoint as compact, sealed JSON with a final newline (pretty printing tripled the cost of a checkpoint).
    ///
    /// # Errors
    /// [`BenchError::Format`] (naming `path`) if serialization fails.
    pub fn to_json(&self, path: &Path) -> Result<String, BenchError> {
        let text = serde_json::to_string(self)
            .map_err(|e| BenchError::format(path, "cannot serialize the checkpoint", e))?;
        Ok(seal(&text))
    }

    /// Parses a checkpoint read from `path` and checks it against the run it is to continue.
    ///
    /// Returns the state with its learner, ready for [`resume_run`](crate::protocol::resume_run).
    ///
    /// # Errors
    /// [`BenchError::Format`] naming `path` for a file that is not JSON, truncated, of another format or version,
    /// without its checksum or with a checksum that does not match, inconsistent,
    /// or written for another run, configuration, protocol or task.
    pub fn parse(text: &str, path: &Path, expected: &Expected<'_>) -> Result<Self, BenchError> {
        let err = |message: String| BenchError::invalid(path, message);
        let unsealed = unseal(text);
        if let Err(e @ SealError::Mismatch { .. }) = &unsealed {
            return Err(BenchError::format(
                path,
                "not a checkpoint as written",
                e.clone(),
            ));
        }
        let text = unsealed.as_deref().unwrap_or(text);
        let header: Header = serde_json::from_str(text).map_err(|e| {
            BenchError::format(path, "not a checkpoint (corrupt or truncated JSON)", e)
        })?;
        if header.format.as_deref() != Some(CHECKPOINT_FORMAT) {
            return Err(err(format!(
                "not a checkpoint: format {:?}, expected {CHECKPOINT_FORMAT:?}",
                header.format.as_deref().unwrap_or("<missing>")
            )));
        }
        if header.version != Some(CHECKPOINT_VERSION) {
            return Err(err(format!(
                "checkpoint version {}, this build reads version {CHECKPOINT_VERSION}",
                header.version.map_or("<missing>".into(), |v| v.to_string())
            )));
        }
        if let Err(e) = &unsealed {
            return Err(BenchError::format(
                path,
                "not a checkpoint of this build",
                e.clone(),
            ));
        }
        let state: Self = serde_json::from_str(text)
            .map_err(|e| BenchError::format(path, "invalid checkpoint", e))?;
        state.check(expected).map_err(err)?;
        let learner = &state.learner;
        if learner.problem() != expected.task.problem() {
            return Err(err(
                "the checkpoint's learner was built for another problem (detectors or actions differ)".into(),
            ));
        }
        if learner.config() != expected.learner {
            return Err(err(format!(
                "the checkpoint's learner has another configuration than `{}`",
                expected.config
            )));
        }
        Ok(state)
    }

    fn check(&self, e: &Expected<'_>) -> Result<(), String> {
        if self.config != e.config || self.run != e.run {
            return Err(format!(
                "written for {} run {}, not {} run {}",
                self.config, self.run, e.config, e.run
            ));
        }
        if &self.task != e.task.config() {
            return Err("written for another task configuration (the task differs)".into());
        }
        if &self.protocol != e.protocol {
            return Err(
                "written for another protocol (runs, iterations, periods or seed differ)".into(),
            );
        }
        let c = e.task.config();
        if self.stream.config() != c.training_reference.as_ref().unwrap_or(&c.reference) {
            return Err(
                "its reference stream draws from another distribution than the task's".into(),
            );
        }
        if self.seeds != run_seeds(e.protocol.seed, e.run) {
            return Err("its seeds are not the run's seeds".into());
        }
        self.check_progress(e)
    }

    /// Checks that the saved progress is consistent, so that continuing it neither fails nor hangs.
    fn check_progress(&self, e: &Expected<'_>) -> Result<(), String> {
        let p = &self.protocol;
        if self.done == 0 || self.done >= p.iterations {
            return Err(format!(
                "done = {} is not in 1..{} (protocol.iterations)",
                self.done, p.iterations
            ));
        }
        if self.values.len() != e.task.config().detectors.len() {
            return Err(format!(
                "{} detector values, the task has {} detectors",
                self.values.len(),
                e.task.config().detectors.len()
            ));
        }
        let finite = [
            self.arm.theta,
            self.arm.omega,
            self.integral,
            self.window_sum,
            self.wall_seconds,
        ]
        .into_iter()
        .chain(self.values.iter().copied())
        .chain(self.reward_curve.iter().copied())
        .all(f64::is_finite);
        if !finite {
            return Err("a non-finite number in the saved state".into());
        }
        let windows = self.done / p.reward_window;
        if self.window_n != self.done % p.reward_window || self.reward_curve.len() as u64 != windows
        {
            return Err(format!(
                "the reward curve ({} windows, {} in the open one) does not match done = {}",
                self.reward_curve.len(),
                self.window_n,
                self.done
            ));
        }
        let evals = self.done / p.checkpoint_every;
        let consistent = self.checkpoints.len() as u64 == evals
            && self
                .checkpoints
                .iter()
                .enumerate()
                .all(|(i, c)| c.iteration == (i as u64 + 1) * p.checkpoint_every);
        if !consistent {
            return Err(format!(
                "the evaluations ({}) do not match done = {} and protocol.checkpoint_every = {}",
                self.checkpoints.len(),
                self.done,
                p.checkpoint_every
            ));
        }
        // The training loop last asked the stream for the time of iteration `done`, computed the same way.
        self.stream
            .check_resumable(self.done as f64 * e.task.config().control_period)
            .map_err(|m| format!("its reference stream: {m}"))?;
        Ok(())
    }
}
