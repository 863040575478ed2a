//! The comparison's runs saved in its output directory, so that an interrupted comparison continues where it stopped.
//!
//! With a [`Saving`] (its directory is `<out>/runs/`), run `k` of the learner `<name>` keeps two files there, both
//! pretty JSON sealed with `bench_base::checksum` and written atomically:
//!
//! - `<name>-<k>.json`, the finished run ([`RunResultFile`], format [`COMPARE_RUN_FORMAT`], version
//!   [`COMPARE_RUN_VERSION`]): its [`LearnerRun`] (its [`super::RunScores`]: the test scores at each checkpoint,
//!   the tuning scores and the memory, as a grid's cell keeps them; the figure's evaluation; the CPU seconds) or
//!   its failure record ([`FailedRun`], the reproduction's). A comparison that finds it reads it instead of
//!   training the run again.
//! - `<name>-<k>.checkpoint.json`, the running run at its last checkpoint (format [`COMPARE_PARTIAL_FORMAT`],
//!   version [`COMPARE_PARTIAL_VERSION`]): the curve so far, the CPU seconds so far and the run's [`run_file`]
//!   state, from which it continues exactly; written after each checkpoint but the last, removed once the run is
//!   finished. Every learner's run is saved so, the PID correctors' too (their task's saved episode holds the
//!   PID's state: `arm_task::residual::ResidualEpisodeState`).
//!
//! Both files name their run ([`RunId`]: the learner, the run, the master seed, the checkpoints); a file of another
//! run, or a corrupt one, is an error naming it, never trained over. A resumed comparison therefore gives the same
//! results as an uninterrupted one, the CPU seconds aside.

use std::path::{Path, PathBuf};

use learning_task::{Run, SetName, TaskAgent};
use serde::{Deserialize, Serialize};

use arm_task::task::Task;
use bench_base::error::{BenchError, chain};
use bench_base::rng::{RunSeeds, run_seeds};
use cl_experiment::agent_state::Resumable;
use cl_experiment::agents::AgentMemory;
use cl_experiment::run_file::{self, ResumableTask, SavedRun};
use cl_experiment::run_file::{read_sealed, write_sealed};
use cl_results::report::FailedRun;

use super::CompareSpec;
use super::train::{CpuClock, LearnerRun, checkpoints, drive_from, train_saved};

/// Identifies a finished run's file of the comparison.
pub const COMPARE_RUN_FORMAT: &str = "cl-bench/compare-run";
/// Identifies a running run's file of the comparison.
pub const COMPARE_PARTIAL_FORMAT: &str = "cl-bench/compare-partial";
/// Version of the comparison's finished run files (3: a failed run is a [`FailedRun`], the reproduction's failure
/// record; 2: the run's scores are one [`super::RunScores`] record, the one the grid's cells keep).
pub const COMPARE_RUN_VERSION: u64 = 3;
/// Version of the comparison's running run files.
pub const COMPARE_PARTIAL_VERSION: u64 = 1;

/// Where a comparison keeps its runs, and when they stop.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Saving {
    /// The directory of the run files (`<out>/runs/` of a claimed output directory).
    pub dir: PathBuf,
    /// Stop each run at its first checkpoint at or after this many iterations, once it is saved.
    pub stop_after: Option<u64>,
}

/// What names one run of the comparison in its files.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunId {
    /// The learner's name.
    pub method: String,
    /// The run's index.
    pub run: usize,
    /// The comparison's master seed.
    pub master_seed: u64,
    /// The iterations at which the run is scored (the last is its training length).
    pub at: Vec<u64>,
}

/// What a finished run gave: its results, or its failure record.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunOutcome {
    /// The run finished.
    Finished(LearnerRun),
    /// The run failed (a divergence, a learner's error): its index, its seed and the error with its causes.
    Failed(FailedRun),
}

/// A finished run's file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunResultFile {
    /// Always [`COMPARE_RUN_FORMAT`].
    pub format: String,
    /// [`COMPARE_RUN_VERSION`].
    pub version: u64,
    /// The run.
    pub id: RunId,
    /// What it gave.
    pub outcome: RunOutcome,
}

/// A running run's file: the curve so far, the CPU seconds so far and the run at its last checkpoint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PartialFile<R> {
    format: String,
    version: u64,
    id: RunId,
    curve: Vec<Vec<f64>>,
    seconds: f64,
    run: R,
}

/// Whether a run goes on after a checkpoint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Continue {
    /// It goes on.
    Yes,
    /// It stops there.
    No,
}

/// Where one run keeps its checkpoint, and when it stops.
pub(super) struct RunSaving {
    partial: PathBuf,
    id: RunId,
    stop_after: Option<u64>,
}

/// What [`drive_resumable`] needs besides the task and the agent: the run's label, checkpoints, scored set, saving
/// and clock.
pub(super) type Go<'a> = (
    (&'a str, usize),
    &'a [u64],
    SetName,
    Option<&'a RunSaving>,
    &'a CpuClock,
);

/// Trains the agent `make` builds on `task` as [`super::drive`] does, resuming from `saving`'s checkpoint file when
/// there is one and writing it after each checkpoint but the last; its seconds count those before the checkpoint.
///
/// # Errors
/// As [`super::drive`]; [`BenchError::Stopped`] at `saving`'s stop; [`BenchError::Format`] naming a checkpoint
/// file that is corrupt, of another run, or whose curve and iterations disagree; I/O errors.
pub(super) fn drive_resumable<T, A>(
    task: &T,
    make: impl FnOnce() -> Result<A, BenchError>,
    seeds: RunSeeds,
    (label, at, set, saving, clock): Go<'_>,
) -> Result<LearnerRun<T::Evaluation>, BenchError>
where
    T: ResumableTask,
    T::Evaluation: Default,
    A: TaskAgent + AgentMemory + Resumable<T>,
    BenchError: From<A::Error> + From<T::EvalError>,
    T::EvalError: From<A::PolicyError>,
{
    let saved = match saving {
        Some(s) if s.partial.exists() => Some(s.read::<T, A>(at)?),
        _ => None,
    };
    let (run, curve, before) = match (saving, saved) {
        (Some(s), Some(p)) => {
            let run = run_file::resume(task, p.run).map_err(|e| {
                let why = format!("a running run that cannot be resumed here: {}", chain(&e));
                BenchError::invalid(&s.partial, why)
            })?;
            (run, p.curve, p.seconds)
        }
        _ => (
            Run::new(task, make()?, seeds.reference_seed)?,
            Vec::new(),
            0.0,
        ),
    };
    let mut result = drive_from(run, curve, label, at, set, |run, curve| {
        let Some(s) = saving else {
            return Ok(Continue::Yes);
        };
        s.write(run, curve, before + clock.seconds())?;
        let stop = s.stop_after.is_some_and(|n| run.done() >= n);
        Ok(if stop { Continue::No } else { Continue::Yes })
    })?;
    result.seconds = before + clock.seconds();
    Ok(result)
}

impl RunSaving {
    /// The running run's file, checked against this run and its checkpoints `at`.
    fn read<T, A>(&self, at: &[u64]) -> Result<PartialFile<SavedRun<T, A>>, BenchError>
    where
        T: ResumableTask,
        A: TaskAgent + Resumable<T>,
    {
        let path = &self.partial;
        let p: PartialFile<SavedRun<T, A>> =
            read_sealed(path, COMPARE_PARTIAL_FORMAT, COMPARE_PARTIAL_VERSION)?;
        if p.id != self.id {
            return Err(BenchError::invalid(
                path,
                "the running run of another learner, run or comparison; remove it, or run without --resume",
            ));
        }
        let reached = p.curve.len().checked_sub(1).and_then(|c| at.get(c));
        if reached != Some(&p.run.done) || p.curve.len() >= at.len() {
            return Err(BenchError::invalid(
                path,
                "a running run whose curve and iterations disagree; remove it",
            ));
        }
        Ok(p)
    }

    /// Writes `run` at a checkpoint, with the `curve` so far and the `seconds` so far.
    fn write<T, A>(
        &self,
        run: &Run<'_, T, A>,
        curve: &[Vec<f64>],
        seconds: f64,
    ) -> Result<(), BenchError>
    where
        T: ResumableTask,
        A: TaskAgent + Resumable<T>,
    {
        let file = PartialFile {
            format: COMPARE_PARTIAL_FORMAT.into(),
            version: COMPARE_PARTIAL_VERSION,
            id: self.id.clone(),
            curve: curve.to_vec(),
            seconds,
            run: run_file::save(run),
        };
        write_sealed(&self.partial, &file)
    }
}

/// The files of run `k` of `method` in `dir`: the finished run's and the running run's.
pub fn run_paths(dir: &Path, method: &str, k: usize) -> (PathBuf, PathBuf) {
    (
        dir.join(format!("{method}-{k}.json")),
        dir.join(format!("{method}-{k}.checkpoint.json")),
    )
}

/// Run `k` of learner `m` of `spec` on `task`: read from its finished file in `saving`'s directory if there is one,
/// else trained (from its checkpoint file, if any) and written there. `Ok(Err(failure))` is a failed run.
///
/// # Errors
/// [`BenchError::Stopped`] at `saving`'s stop; [`BenchError::Format`] naming a run file that is corrupt or of
/// another run; I/O errors.
pub(super) fn learner_run(
    spec: &CompareSpec,
    task: &Task,
    (m, k): (usize, usize),
    saving: Option<&Saving>,
) -> Result<Result<LearnerRun, FailedRun>, BenchError> {
    let method = &spec.learners[m];
    let at = checkpoints(spec.iterations * method.budget_factor, spec.checkpoints);
    let train = |s| {
        train_saved(
            task,
            method,
            &spec.shared,
            (spec.seed, k),
            &at,
            SetName::Test,
            s,
        )
    };
    let failure = |e: &BenchError| FailedRun {
        run: k,
        seed: run_seeds(spec.seed, k).seed,
        error: chain(e),
    };
    let Some(saving) = saving else {
        return Ok(train(None).map_err(|e| failure(&e)));
    };
    let id = RunId {
        method: method.name.clone(),
        run: k,
        master_seed: spec.seed,
        at: at.clone(),
    };
    let (done, partial) = run_paths(&saving.dir, &method.name, k);
    if done.exists() {
        let file: RunResultFile = read_sealed(&done, COMPARE_RUN_FORMAT, COMPARE_RUN_VERSION)?;
        if file.id != id {
            return Err(BenchError::invalid(
                &done,
                "the run of another learner, run or comparison; remove it, or run without --resume",
            ));
        }
        return Ok(into_result(file.outcome));
    }
    let run_saving = RunSaving {
        partial: partial.clone(),
        id: id.clone(),
        stop_after: saving.stop_after,
    };
    let outcome = match train(Some(&run_saving)) {
        Ok(run) => RunOutcome::Finished(run),
        Err(e) if matches!(e, BenchError::Stopped { .. }) || names(&e, &partial) => return Err(e),
        Err(e) => RunOutcome::Failed(failure(&e)),
    };
    let file = RunResultFile {
        format: COMPARE_RUN_FORMAT.into(),
        version: COMPARE_RUN_VERSION,
        id,
        outcome,
    };
    write_sealed(&done, &file)?;
    if partial.exists() {
        std::fs::remove_file(&partial).map_err(|e| BenchError::io(&partial, e))?;
    }
    Ok(into_result(file.outcome))
}

/// Whether `e` is an error of the file `path` (reading or writing it), not of the run.
fn names(e: &BenchError, path: &Path) -> bool {
    match e {
        BenchError::Format { path: p, .. } | BenchError::Io { path: p, .. } => p == path,
        _ => false,
    }
}

fn into_result(outcome: RunOutcome) -> Result<LearnerRun, FailedRun> {
    match outcome {
        RunOutcome::Finished(run) => Ok(run),
        RunOutcome::Failed(failure) => Err(failure),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A failed run's file holds the failure record and reads back equal.
    #[test]
    fn a_failed_run_file_round_trips_with_its_failure_record() {
        let file = RunResultFile {
            format: COMPARE_RUN_FORMAT.into(),
            version: COMPARE_RUN_VERSION,
            id: RunId {
                method: "cl".into(),
                run: 2,
                master_seed: 7,
                at: vec![10, 20],
            },
            outcome: RunOutcome::Failed(FailedRun {
                run: 2,
                seed: run_seeds(7, 2).seed,
                error: "diverged".into(),
            }),
        };
        let v = serde_json::to_value(&file).unwrap();
        assert_eq!(v["outcome"]["failed"]["run"], 2);
        assert_eq!(v["outcome"]["failed"]["error"], "diverged");
        assert_eq!(serde_json::from_value::<RunResultFile>(v).unwrap(), file);
    }
}
