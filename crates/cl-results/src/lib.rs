//! cl-results: the records of runs and the report's types, shared by the experiments of `cl-experiment` (the
//! protocol and the reproduction), the comparison of methods (`cl-compare`) and the sweeps (`cl-sweep`), and
//! written by `cl-report`.
//!
//! - [`report`]: the report of a reproduction ([`report::Report`]) and the one run record every run keeps
//!   ([`report::RunScores`]: the test cases' scores at its checkpoints, the tuning cases' at the end, what the agent
//!   keeps), the schema of `report.json`.
//! - [`memory`]: what an agent or a method keeps to act ([`memory::Memory`]).
//! - [`held_out`]: the figures on the tuning and test reference sets, per-reference ratios to the PID with bootstrap
//!   intervals (`eval-stats`); [`checkpoint_bands`]: the ratio to the PID at each checkpoint over every master seed's
//!   runs; [`stats`]: the spread of a sample.
//!
//! It holds types and their summaries only: no run is trained here and no file is written.

pub mod checkpoint_bands;
pub mod held_out;
pub mod memory;
pub mod report;
pub mod stats;
