//! The saved state of a training run of any agent on any task ([`RunFile`]): the task it trains on, the iterations
//! done, the task's episode and the agent, so that [`resume`] continues the run exactly; [`write_checkpoint`] and
//! [`read_checkpoint`] keep it in a sealed file; [`write_sealed`] and [`read_sealed`] keep any record so, checked
//! against its format and version when read.
//!
//! A task is resumable ([`ResumableTask`]) when it names itself (its configuration) and saves and restores its
//! episode; an agent when it is [`Resumable`] on that task.

use std::path::Path;

pub use bench_base::ResumableTask;
use learning_task::{Run, TaskAgent};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::agent_state::Resumable;
use bench_base::error::BenchError;

/// Identifies a run's checkpoint file.
pub const RUN_FILE_FORMAT: &str = "cl-bench/agent-checkpoint";
/// Version of the run's checkpoint format.
pub const RUN_FILE_VERSION: u64 = 2;

/// The saved state of a [`Run`]: the task's identity, the iterations done, the episode and the agent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunFile<I, E, S> {
    /// Always [`RUN_FILE_FORMAT`].
    pub format: String,
    /// Always [`RUN_FILE_VERSION`] when written by this build.
    pub version: u64,
    /// The task the run trains on.
    pub task: I,
    /// Iterations done.
    pub done: u64,
    /// The task's episode.
    pub episode: E,
    /// The agent.
    pub agent: S,
}

/// The saved state of a run of `A` on `T`.
pub type SavedRun<T, A> = RunFile<
    <T as ResumableTask>::Identity,
    <T as ResumableTask>::Saved,
    <A as Resumable<T>>::State,
>;

/// The state of `run` now, for [`resume`].
pub fn save<T, A>(run: &Run<'_, T, A>) -> SavedRun<T, A>
where
    T: ResumableTask,
    A: TaskAgent + Resumable<T>,
{
    let task = run.task();
    RunFile {
        format: RUN_FILE_FORMAT.into(),
        version: RUN_FILE_VERSION,
        task: task.identity(),
        done: run.done(),
        episode: task.save_episode(run.episode()),
        agent: run.agent().save(),
    }
}

/// The run `saved` was taken from, on `task`: it then trains and evaluates exactly as that run would have.
///
/// # Errors
/// [`BenchError::Config`] naming what does not fit `task` (the format, the task, the episode); the agent's errors
/// ([`Resumable::restore`]); [`BenchError::Problem`] if the agent cannot perceive the saved detector values.
pub fn resume<'t, T, A>(task: &'t T, saved: SavedRun<T, A>) -> Result<Run<'t, T, A>, BenchError>
where
    T: ResumableTask,
    A: TaskAgent + Resumable<T>,
{
    if saved.format != RUN_FILE_FORMAT || saved.version != RUN_FILE_VERSION {
        return Err(BenchError::config(
            "format",
            &saved.format,
            "a run's checkpoint of this version",
        ));
    }
    if saved.task != task.identity() {
        return Err(BenchError::config(
            "task",
            "(table)",
            "the task the run is resumed on",
        ));
    }
    let episode = task.restore_episode(saved.episode)?;
    let agent = A::restore(task, saved.agent)?;
    Ok(Run::resume(task, episode, agent, saved.done)?)
}

/// Writes `run`'s checkpoint to `path`: its [`RunFile`] as JSON, sealed with a checksum, atomically.
///
/// # Errors
/// [`BenchError::Format`] if it cannot be serialized, [`BenchError::Io`] if it cannot be written.
pub fn write_checkpoint<T, A>(run: &Run<'_, T, A>, path: &Path) -> Result<(), BenchError>
where
    T: ResumableTask,
    A: TaskAgent + Resumable<T>,
{
    let json = serde_json::to_string(&save(run))
        .map_err(|e| BenchError::format(path, "cannot serialize the checkpoint", e))?;
    bench_base::write_atomic(path, bench_base::checksum::seal(&json).as_bytes())
}

/// The run whose checkpoint `path` holds, on `task`.
///
/// # Errors
/// [`BenchError::Io`] if it cannot be read, [`BenchError::Format`] if its seal or content is wrong; as [`resume`].
pub fn read_checkpoint<'t, T, A>(task: &'t T, path: &Path) -> Result<Run<'t, T, A>, BenchError>
where
    T: ResumableTask,
    A: TaskAgent + Resumable<T>,
{
    let text = bench_base::read_text(path)?;
    let json = bench_base::checksum::unseal(&text)
        .map_err(|e| BenchError::format(path, "not a sealed checkpoint", e))?;
    let saved = serde_json::from_str(&json)
        .map_err(|e| BenchError::format(path, "not a run's checkpoint", e))?;
    resume(task, saved)
}

/// Writes `value` to `path` as pretty JSON, sealed with a checksum, atomically: the format of the comparison's
/// saved runs and of a grid's cells.
///
/// # Errors
/// [`BenchError::Format`] if it cannot be serialized, [`BenchError::Io`] if it cannot be written.
pub fn write_sealed<V: Serialize>(path: &Path, value: &V) -> Result<(), BenchError> {
    let json = serde_json::to_string_pretty(value)
        .map_err(|e| BenchError::format(path, "cannot serialize", e))?;
    bench_base::write_atomic(path, bench_base::checksum::seal(&json).as_bytes())
}

/// The sealed JSON file `path`, whose `format` field is `format` and whose `version` field is `version`; a file of
/// another version is an error naming both versions, read before the rest of the file.
///
/// # Errors
/// [`BenchError::Io`] if it cannot be read; [`BenchError::Format`] naming the file if its seal, its JSON, its
/// format, its version or its content is wrong.
pub fn read_sealed<V: DeserializeOwned>(
    path: &Path,
    format: &str,
    version: u64,
) -> Result<V, BenchError> {
    let text = bench_base::read_text(path)?;
    let json = bench_base::checksum::unseal(&text)
        .map_err(|e| BenchError::format(path, "not a sealed file", e))?;
    let value: serde_json::Value =
        serde_json::from_str(&json).map_err(|e| BenchError::format(path, "not JSON", e))?;
    if value.get("format").and_then(|f| f.as_str()) != Some(format) {
        return Err(BenchError::invalid(
            path,
            format!("not a file of format {format:?}"),
        ));
    }
    let found = value.get("version").and_then(serde_json::Value::as_u64);
    if found != Some(version) {
        let found = found.map_or_else(|| "no version".to_string(), |v| format!("version {v}"));
        return Err(BenchError::invalid(
            path,
            format!("{found} of {format:?}, but this build reads version {version}; remove it"),
        ));
    }
    serde_json::from_value(value).map_err(|e| BenchError::format(path, "not of this version", e))
}
