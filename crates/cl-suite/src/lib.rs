//! cl-suite: the benchmark suite. On every task of the [`registry()`], the task's simple baseline, its model-based
//! reference and its other classical controllers (fixed controllers, scored on the task's test cases) beside the
//! learners: the CL presets, tabular Q-learning where the complete table fits, and SARSA(λ) with tile coding
//! ([`agents`]), each trained through `cl_sweep::grid` under several master seeds, so that the suite runs by
//! shards (`--shard I/N`, one Slurm array task each) and merges them like any grid. The [`report`] normalises every
//! task's scores between its simple baseline (0) and its reference (1), higher is better, and summarizes the methods
//! across tasks with rliable's statistics (`eval_stats`): the IQM over tasks × runs, the probability of improvement
//! of each method over each other, the score distributions; [`output`] writes it as JSON, Markdown and one figure,
//! and checks it against a golden copy.
//!
//! The crate is not published: its tasks (`task-swingup`, `task-pendulum`) are not. `cargo xtask suite` runs its
//! binary; `docs/suite.md` of the repository says what the suite is and what its figures show.
//!
//! On one task, [`train`] trains one learner through the harness's protocol and scores a saved rule file, and
//! [`comparison`] runs the task's part of the suite into its own directory (`cl-suite train`, `eval`, `compare`).
//!
//! Adding a task is one [`entry::Entry`] in [`registry::registry`]: see that module. The deep-RL rows (DQN and PPO
//! trained from the Python package) are committed results that [`external`] reads into the full suite's tasks.

pub mod agents;
pub mod arm;
#[cfg(feature = "report")]
pub mod comparison;
pub mod entry;
pub mod external;
pub mod learners;
pub mod markdown;
#[cfg(feature = "report")]
pub mod output;
pub mod registry;
pub mod report;
pub mod train;
pub mod tune;

pub use entry::{Plan, SuiteTask, TaskResult};
pub use registry::registry;
pub use report::SuiteReport;
