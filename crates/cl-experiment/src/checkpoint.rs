//! Checkpoints of the protocol's training runs: everything a run needs to continue bit for bit where it stopped.
//!
//! A checkpoint is a versioned JSON file, `<out>/runs/<config>-<k>.checkpoint.json`, written atomically every
//! `--checkpoint-every` iterations. It holds the protocol's record of the run (its name, index, seeds and protocol,
//! the reward windows so far, the evaluations so far, the time spent) around the training run itself in
//! [`crate::run_file`]'s format (`training`: the task's identity, the iterations done, the task's episode and the
//! agent): the one saved-run format of the harness, for the protocol, a grid's running cells and a user's run alike.
//! For CL on the arm the episode is the arm's state, the integral of the position error, the training reference stream
//! with its generator, the current detector values and the last sample's reference velocity, and the agent is
//! `cl-core`'s rule file with the learner's generator.
//! The file is sealed ([`bench_base::checksum`]): a CRC-32 of its content is its first member, so a changed bit is refused.
//! On load every value that bounds what follows is checked (the iteration count, the reward curve, the evaluations;
//! the task checks its episode, the reference stream's current segment for the arm), so a hand-edited file gives an
//! error rather than a hang, and a checkpoint is never continued under another configuration.
//!
//! ```text
//! {
//!   "checksum": "crc32:…", "format": "cl-bench/checkpoint", "version": 3,
//!   "config": "cl", "run": 0, "seeds": {...}, "protocol": {...},
//!   "window_sum": ..., "window_n": ..., "reward_curve": [...], "checkpoints": [...], "wall_seconds": ...,
//!   "training": {"format": "cl-bench/agent-checkpoint", "version": 2, "task": {...}, "done": 5000,
//!                "episode": {...}, "agent": {...}}
//! }
//! ```

use std::path::{Path, PathBuf};

use learning_task::Run;
use serde::{Deserialize, Serialize};

use crate::agent_state::Resumable;
use crate::protocol::{AgentSpec, ProtocolTask};
use crate::report::Checkpoint;
use crate::run_file::{self, ResumableTask, SavedRun};
use bench_base::ProtocolConfig;
use bench_base::checksum::{SealError, seal, unseal};
use bench_base::error::{BenchError, chain};
use bench_base::rng::{RunSeeds, run_seeds};

/// The `format` field of a checkpoint file.
pub const CHECKPOINT_FORMAT: &str = "cl-bench/checkpoint";
/// The checkpoint version written by this build.
pub const CHECKPOINT_VERSION: u64 = 3;

/// The saved state of one training run of the protocol after `training.done` iterations; `S` is the training run's
/// saved form ([`SavedRun`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunState<S> {
    /// Always [`CHECKPOINT_FORMAT`].
    pub format: String,
    /// Always [`CHECKPOINT_VERSION`] when written by this build.
    pub version: u64,
    /// The agent configuration's name (`cl`, `cl_paper`, or the `train` name).
    pub config: String,
    /// The run's index (0-based).
    pub run: usize,
    /// The run's seeds.
    pub seeds: RunSeeds,
    /// The protocol the run belongs to.
    pub protocol: ProtocolConfig,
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
    /// The training run ([`crate::run_file`]'s format).
    pub training: S,
}

/// The checkpoint of a run of `S`'s agent on `T`.
pub type RunStateOf<T, S> = RunState<SavedRun<T, <S as AgentSpec<T>>::Agent>>;

/// The file of run `run` of configuration `config` in `runs_dir`.
pub fn checkpoint_path(runs_dir: &Path, config: &str, run: usize) -> PathBuf {
    runs_dir.join(format!("{config}-{run}.checkpoint.json"))
}

/// One run and its configuration: what the protocol runs, and what a checkpoint must match to be continued.
#[derive(Debug)]
pub struct Expected<'a, T, S> {
    /// The task.
    pub task: &'a T,
    /// The agent configuration's name.
    pub config: &'a str,
    /// The agent configuration (CL: a `LearnerConfig`).
    pub agent: &'a S,
    /// The protocol.
    pub protocol: &'a ProtocolConfig,
    /// The run's index.
    pub run: usize,
}

impl<T, S> Clone for Expected<'_, T, S> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<T, S> Copy for Expected<'_, T, S> {}

#[derive(Deserialize)]
struct Header {
    format: Option<String>,
    version: Option<u64>,
}

impl<S: Serialize> RunState<S> {
    /// The checkpoint as compact, sealed JSON with a final newline (pretty printing tripled the cost of a checkpoint).
    ///
    /// # Errors
    /// [`BenchError::Format`] (naming `path`) if serialization fails.
    pub fn to_json(&self, path: &Path) -> Result<String, BenchError> {
        let text = serde_json::to_string(self)
            .map_err(|e| BenchError::format(path, "cannot serialize the checkpoint", e))?;
        Ok(seal(&text))
    }
}

impl<I: PartialEq, E, A> RunState<run_file::RunFile<I, E, A>> {
    /// Parses a checkpoint read from `path` and checks it against the run it is to continue.
    ///
    /// Returns the state, ready for [`RunState::restore`].
    ///
    /// # Errors
    /// [`BenchError::Format`] naming `path` for a file that is not JSON, truncated, of another format or version,
    /// without its checksum or with a checksum that does not match, inconsistent,
    /// or written for another run, configuration, protocol or task.
    pub fn parse<T, S>(
        text: &str,
        path: &Path,
        expected: &Expected<'_, T, S>,
    ) -> Result<Self, BenchError>
    where
        T: ResumableTask<Identity = I>,
        Self: serde::de::DeserializeOwned,
    {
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
        Ok(state)
    }

    fn check<T, S>(&self, e: &Expected<'_, T, S>) -> Result<(), String>
    where
        T: ResumableTask<Identity = I>,
    {
        if self.config != e.config || self.run != e.run {
            return Err(format!(
                "written for {} run {}, not {} run {}",
                self.config, self.run, e.config, e.run
            ));
        }
        if self.training.task != e.task.identity() {
            return Err("written for another task configuration (the task differs)".into());
        }
        if &self.protocol != e.protocol {
            return Err(
                "written for another protocol (runs, iterations, periods or seed differ)".into(),
            );
        }
        if self.seeds != run_seeds(e.protocol.seed, e.run) {
            return Err("its seeds are not the run's seeds".into());
        }
        self.check_progress()
    }

    /// Checks that the saved progress is consistent, so that continuing it neither fails nor hangs.
    fn check_progress(&self) -> Result<(), String> {
        let p = &self.protocol;
        let done = self.training.done;
        if done == 0 || done >= p.iterations {
            return Err(format!(
                "done = {done} is not in 1..{} (protocol.iterations)",
                p.iterations
            ));
        }
        let finite = [self.window_sum, self.wall_seconds]
            .into_iter()
            .chain(self.reward_curve.iter().copied())
            .all(f64::is_finite);
        if !finite {
            return Err("a non-finite number in the saved state".into());
        }
        let windows = done / p.reward_window;
        if self.window_n != done % p.reward_window || self.reward_curve.len() as u64 != windows {
            return Err(format!(
                "the reward curve ({} windows, {} in the open one) does not match done = {done}",
                self.reward_curve.len(),
                self.window_n,
            ));
        }
        let evals = done / p.checkpoint_every;
        let consistent = self.checkpoints.len() as u64 == evals
            && self
                .checkpoints
                .iter()
                .enumerate()
                .all(|(i, c)| c.iteration == (i as u64 + 1) * p.checkpoint_every);
        if !consistent {
            return Err(format!(
                "the evaluations ({}) do not match done = {done} and protocol.checkpoint_every = {}",
                self.checkpoints.len(),
                p.checkpoint_every
            ));
        }
        Ok(())
    }
}

/// A checkpoint's record of the protocol, and the training run it holds, restored.
pub struct Restored<'t, T: ProtocolTask, S: AgentSpec<T>> {
    /// The checkpoint without its training run (`training` is `()`).
    pub record: RunState<()>,
    /// The training run, continued from where it stopped.
    pub run: Run<'t, T, S::Agent>,
}

impl<I, E, G> RunState<run_file::RunFile<I, E, G>> {
    /// The training run of this (checked) checkpoint, read from `path`, restored on `expected`'s task: the task's
    /// episode ([`ResumableTask::restore_episode`]), the agent ([`crate::agent_state::Resumable::restore`]) held to
    /// `expected`'s configuration.
    ///
    /// # Errors
    /// [`BenchError::Format`] naming `path` for an episode or an agent that does not fit the run.
    pub fn restore<'t, T, S>(
        self,
        path: &Path,
        expected: &Expected<'t, T, S>,
    ) -> Result<Restored<'t, T, S>, BenchError>
    where
        T: ProtocolTask<Identity = I, Saved = E>,
        S: AgentSpec<T>,
        S::Agent: Resumable<T, State = G>,
    {
        let (record, training) = self.split();
        let run = run_file::resume(expected.task, training).map_err(|e| {
            BenchError::invalid(
                path,
                format!("the checkpoint's run does not fit this run: {}", chain(&e)),
            )
        })?;
        expected
            .agent
            .check_restored(run.agent())
            .map_err(|m| BenchError::invalid(path, format!("{m} than `{}`", expected.config)))?;
        Ok(Restored { record, run })
    }
}

impl<S> RunState<S> {
    /// The record without the training run, and the training run.
    pub fn split(self) -> (RunState<()>, S) {
        let RunState {
            format,
            version,
            config,
            run,
            seeds,
            protocol,
            window_sum,
            window_n,
            reward_curve,
            checkpoints,
            wall_seconds,
            training,
        } = self;
        let record = RunState {
            format,
            version,
            config,
            run,
            seeds,
            protocol,
            window_sum,
            window_n,
            reward_curve,
            checkpoints,
            wall_seconds,
            training: (),
        };
        (record, training)
    }
}
