//! arm-task: the tracking task of Agostini & Celaya, "Feasible control of complex systems using automatic learning" (ICINCO 2005).
//!
//! The arm of `plant-dcmotor` follows random sigma-shaped reference trajectories (section 3), controlled by the CL
//! learner of `cl-core`, a PID of `ctrl-pid` or any [`control_traits::Controller`] of its errors. This crate is the task
//! and its fixed baselines, with no command line, progress display or figure: the experiments over it are in
//! `cl-experiment`, their written reports in `cl-report`, the `cl-bench` command on top.
//!
//! - [`control`]: any [`control_traits::Plant`] as a learning task ([`control::ControlTask`]: detectors, actions, reward),
//!   the one evaluation loop ([`control::run_controller`]), the CL learner as an agent ([`control::ClAgent`], which the
//!   one training loop [`learning_task::Run`] drives).
//! - [`reference`](mod@reference): the sigma-shaped sub-trajectories, the endless training stream and the fixed evaluation reference.
//! - [`observe`]: the errors the controllers see (wrapped position error, velocity error, integral of the position error) and the reward of equation (7).
//! - [`task`]: the tracking task (the learner's [`cl_core::Problem`] of Table 1 on the arm, [`task::Task::evaluate`]).
//! - [`learning`]: the tracking task as a [`learning_task::LearningTask`] (its episode, evaluation cases and baseline), so the
//!   one training loop ([`learning_task::Run`]) and the experiments of `cl-experiment` run on it.
//! - [`training`]: one training run on the tracking task; [`pid_baseline`]: the ultimate-gain experiment on the arm, Ziegler–Nichols, and the PID's evaluation.
//! - [`tuned_pid`]: the PID with gains searched on the tuning set (with or without anti-windup) and the relay-tuned PID, on the baseline's footing.
//! - [`rhc_baseline`]: the model-based bound, a receding-horizon controller that knows the arm exactly, with the reference held or previewed.
//! - [`config`]: the TOML configuration of `cl-bench train` (task, learner, protocol), validated field by field; [`error`]: the arm's errors as
//!   [`error::BenchError`]s ([`error::ArmError`]).
//! - [`limits`]: the upper limit of every count, duration and size that bounds a loop or an allocation.
//! - [`feedforward`]: a PID with a feedforward of the reference's velocity and acceleration.
//! - [`residual`]: a learner that corrects a PID (its actions are offsets added to the PID's voltage), its task and its training run.
//! - [`preset`]: the named configurations, each a learner with the task it was chosen on (the one list of them).
//!
//! The decisions behind the task are in `docs/reproduction.md`.
//! `crates/task-pendulum` builds a task on another plant from `learning-task` and `bench-base` alone.
//! The harness's error type, the seal of saved files, atomic output and the generator are `bench-base`'s
//! ([`error::BenchError`], [`checksum`], [`write_atomic`], [`rng`]), re-exported here under their old paths.
//!
//! # Example
//!
//! Tune the PID on the arm and evaluate it on the reference:
//!
//! ```
//! use arm_task::config::TaskConfig;
//! use arm_task::pid_baseline::{self, PidTuningConfig};
//! use arm_task::task::Task;
//!
//! let task = Task::new(TaskConfig::paper())?;
//! let pid = pid_baseline::tune(&task, &PidTuningConfig::default())?;
//! let evaluation = pid_baseline::evaluate(&task, pid.gains)?;
//! assert!(pid.ultimate.ku > 0.0 && evaluation.mse > 0.0);
//! assert_eq!(task.situations_total(), 362_032);
//! # Ok::<(), arm_task::error::BenchError>(())
//! ```

pub mod config;
pub mod control;
pub mod error;
pub mod feedforward;
pub mod learning;
pub mod limits;
pub mod observe;
pub mod pid_baseline;
pub mod preset;
pub mod reference;
pub mod residual;
pub mod rhc_baseline;
pub mod task;
pub mod training;
pub mod tuned_pid;

// The harness's error type, seal, atomic output and generator live in `bench-base`, which a task of one's own
// takes without the arm; their paths here stay.
pub use bench_base::{checksum, read_text, rng, write_atomic, write_json};
