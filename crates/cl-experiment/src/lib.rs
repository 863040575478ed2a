//! cl-experiment: the experiments of the reproduction of Agostini & Celaya, "Feasible control of complex systems using
//! automatic learning" (ICINCO 2005), on the arm task of `arm-task`, and the same experiments on any task.
//!
//! It runs the paper's protocol (section 4): independent training runs, evaluations at checkpoints, a report with the
//! paper's numbers beside ours; and the studies beyond it: held-out reference sets, the comparison of methods, sweeps.
//! It computes and stores runs; writing Markdown, figures and CSV is `cl-report`'s, the command line `cl-bench`'s.
//!
//! - [`protocol`]: training runs of any agent configuration on any task in parallel, checkpoints, divergence
//!   handling ([`protocol::run_protocol`]), observed through progress [`protocol::Events`] and a
//!   [`protocol::RunStore`] ([`run_files`]; the binary's progress display observes both); what is CL's (the rule
//!   census, the rule file) is the agent's ([`protocol::ProtocolAgent`], [`protocol::AgentSpec`]).
//! - [`checkpoint`]: the saved state of a protocol's run, to resume it bit for bit: its record around the run in
//!   [`run_file`]'s format, sealed with `bench_base::checksum`.
//! - [`held_out`]: the figures on the tuning and test reference sets, per-reference ratios to the PID with bootstrap intervals (`eval-stats`);
//!   [`checkpoint_bands`]: the ratio to the PID at each checkpoint over every master seed's runs.
//! - [`reproduce`]: the whole reproduction ([`reproduce::reproduce`]); [`report`]: the report's types; [`stats`]: the spread of a sample.
//! - [`compare`]: the comparison of methods (the ZN PID, CL, Q-learning, SARSA(λ), the fixed controllers, external methods),
//!   with the learning baselines as agents ([`baseline_agents`]); [`binned_q`]: tabular Q-learning over bins of chosen
//!   detectors, for any task; [`agents`]: every agent as the one training loop
//!   (`learning_task::Run`) drives it; [`agent_state`] and [`run_file`]: a run of any agent on any task saved and
//!   resumed exactly.
//! - [`grid`]: the one sweep machinery (cells, shards, locked directories, resumable cells, merge) and its sweeps of
//!   any agents on any task; [`sweep`]: grids of learner configurations × master seeds on the arm and their merged
//!   report; [`sweep_run`]: running their shards on the grid's machinery, merging directories; [`pareto`]: the
//!   rule-economy summary of sweeps.
//! - [`outdir`]: the output directory, locked and cleaned of this tool's own files only.

pub mod agent_state;
pub mod agents;
pub mod baseline_agents;
pub mod binned_q;
pub mod checkpoint;
pub mod checkpoint_bands;
pub mod compare;
pub mod grid;
pub mod held_out;
pub mod outdir;
pub mod pareto;
pub mod protocol;
pub mod report;
pub mod reproduce;
pub mod run_file;
pub mod run_files;
pub mod stats;
pub mod sweep;
pub mod sweep_run;
