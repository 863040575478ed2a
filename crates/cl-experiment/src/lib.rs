//! cl-experiment: the experiments of the reproduction of Agostini & Celaya, "Feasible control of complex systems using
//! automatic learning" (ICINCO 2005), on the arm task of `arm-task`, and the same protocol on any task.
//!
//! It runs the paper's protocol (section 4): independent training runs, evaluations at checkpoints, a report with the
//! paper's numbers beside ours, and the agents it trains, saved and resumed exactly.
//! It computes and stores runs; the comparison of methods is `cl-compare`'s, the sweeps `cl-sweep`'s, the report's
//! types `cl-results`' (re-exported here under their old paths), writing Markdown, figures and CSV `cl-report`'s,
//! the command line `cl-bench`'s.
//!
//! - [`protocol`]: training runs of any agent configuration on any task in parallel, checkpoints, divergence
//!   handling ([`protocol::run_protocol`]), observed through progress [`protocol::Events`] and a
//!   [`protocol::RunStore`] ([`run_files`]; the binary's progress display observes both); what is CL's (the rule
//!   census, the rule file) is the agent's ([`protocol::ProtocolAgent`], [`protocol::AgentSpec`]).
//! - [`checkpoint`]: the saved state of a protocol's run, to resume it bit for bit: its record around the run in
//!   [`run_file`]'s format, sealed with `bench_base::checksum`.
//! - [`reproduce`]: the whole reproduction ([`reproduce::reproduce`]).
//! - [`agents`]: every agent as the one training loop (`learning_task::Run`) drives it, with the learning baselines
//!   as agents ([`baseline_agents`]) and tabular Q-learning over bins of chosen detectors for any task
//!   ([`binned_q`]); [`agent_state`] and [`run_file`]: a run of any agent on any task saved and resumed exactly.
//! - [`outdir`]: the output directory, locked and cleaned of this tool's own files only.
//! - From `cl-results`: [`report`], the report's types and the run record; [`memory`], what an agent keeps;
//!   [`held_out`] and [`checkpoint_bands`], the figures on the reference sets and at the checkpoints; [`stats`], the
//!   spread of a sample.

pub mod agent_state;
pub mod agents;
pub mod baseline_agents;
pub mod binned_q;
pub mod checkpoint;
pub mod outdir;
pub mod protocol;
pub mod reproduce;
pub mod run_file;
pub mod run_files;

pub use cl_results::{checkpoint_bands, held_out, memory, report, stats};
