//! cl-bench: the reproduction harness of Agostini & Celaya, "Feasible control of complex systems using automatic learning" (ICINCO 2005).
//!
//! It puts the other crates together on the paper's task (section 3): the arm of `plant-dcmotor` follows random sigma-shaped
//! reference trajectories, controlled either by the CL learner of `cl-core` or by a Ziegler–Nichols PID of `ctrl-pid`,
//! and it runs the paper's protocol (section 4): independent training runs, evaluations on one fixed reference, a report with the paper's numbers beside ours.
//!
//! - [`control`]: any [`control_traits::Plant`] as a learning task ([`control::ControlTask`]: detectors, actions, reward),
//!   the one training loop ([`control::Episode`]), the one evaluation loop ([`control::run_controller`]), the CL learner as an agent.
//! - [`reference`](mod@reference): the sigma-shaped sub-trajectories, the endless training stream and the fixed evaluation reference.
//! - [`observe`]: the errors the controllers see (wrapped position error, velocity error, integral of the position error) and the reward of equation (7).
//! - [`task`]: the tracking task (the learner's [`cl_core::Problem`] of Table 1 on the arm, [`task::Task::evaluate`]).
//! - [`training`]: one training run on the tracking task; [`pid_baseline`]: the ultimate-gain experiment on the arm, Ziegler–Nichols, and the PID's evaluation.
//! - [`tuned_pid`]: the PID with gains searched on the tuning set (with or without anti-windup) and the relay-tuned PID, on the baseline's footing.
//! - [`rhc_baseline`]: the model-based bound, a receding-horizon controller that knows the arm exactly, with the reference held or previewed.
//! - [`protocol`]: training runs in parallel, checkpoints, divergence handling ([`protocol::run_protocol`]), observed through
//!   progress [`protocol::Events`] and a [`protocol::RunStore`] ([`run_files`]; the binary's progress display observes both).
//! - [`held_out`]: the figures on the tuning and test reference sets, per-reference ratios to the PID with bootstrap intervals (`eval-stats`).
//! - [`reproduce`]: the whole reproduction ([`reproduce::reproduce`]), its files ([`reproduce::write_outputs`]: `report.json`, `REPORT.md`, figures, CSV)
//!   and the golden copy ([`reproduce::bless`], [`reproduce::check`]: `--bless` and `--check`).
//! - [`read_text`], [`write_atomic`] and [`write_json`]: reading a file, writing bytes or JSON atomically, with errors naming the path.
//! - [`checkpoint`]: the saved state of a training run, to resume it bit for bit, sealed with a [`checksum`].
//! - [`config`]: the TOML configuration of `cl-bench train`, validated field by field; [`report`]: the report's types; [`error`]: [`error::BenchError`].
//! - [`sweep`]: grids of learner configurations × master seeds, their shards and their merged report; [`sweep_run`]: running a shard into a directory, merging directories.
//! - [`outdir`]: the output directory, locked and cleaned of this tool's own files only.
//! - [`limits`]: the upper limit of every count, duration and size that bounds a loop or an allocation.
//!
//! The `cl-bench` binary wraps these as `reproduce`, `train`, `eval`, `tune-pid`, `config` and `bench`;
//! `cargo xtask reproduce` runs `cl-bench reproduce`. The decisions behind the task are in `docs/reproduction.md`.
//! `examples/pendulum.rs` builds a task on another plant from this public API.
//!
//! # Example
//!
//! Tune the PID on the arm and evaluate it on the reference:
//!
//! ```
//! use cl_bench::config::TaskConfig;
//! use cl_bench::pid_baseline::{self, PidTuningConfig};
//! use cl_bench::task::Task;
//!
//! let task = Task::new(TaskConfig::paper())?;
//! let pid = pid_baseline::tune(&task, &PidTuningConfig::default())?;
//! let evaluation = pid_baseline::evaluate(&task, pid.gains)?;
//! assert!(pid.ultimate.ku > 0.0 && evaluation.mse > 0.0);
//! assert_eq!(task.situations_total(), 362_032);
//! # Ok::<(), cl_bench::error::BenchError>(())
//! ```

pub mod agent_run;
pub mod baseline_agents;
pub mod checkpoint;
pub mod checkpoint_bands;
pub mod checksum;
pub mod compare;
pub mod config;
pub mod control;
pub mod error;
mod figures;
mod golden;
pub mod held_out;
mod io;
pub mod limits;
mod markdown;
pub mod observe;
pub mod outdir;
mod output;
pub mod pareto;
mod pareto_figure;
pub mod pid_baseline;
pub mod protocol;
pub mod reference;
pub mod report;
pub mod reproduce;
pub mod rhc_baseline;
pub mod rng;
pub mod run_files;
mod set_tables;
pub mod stats;
pub mod sweep;
mod sweep_markdown;
pub mod sweep_run;
pub mod task;
pub mod training;
pub mod tuned_pid;

pub use io::{read_text, write_atomic, write_json};
