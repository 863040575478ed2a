//! cl-sweep: sweeps of agents × master seeds, on the one grid machinery, for the reproduction of Agostini & Celaya,
//! "Feasible control of complex systems using automatic learning" (ICINCO 2005), and for any task.
//!
//! - [`grid`]: the one sweep machinery (cells, shards, locked directories, resumable cells, merge) and its sweeps of
//!   any agents on any task ([`grid::Grid`]; the benchmark suite's learners run on it).
//! - [`sweep`]: grids of learner configurations × master seeds on the arm and their merged report; [`sweep_run`]:
//!   running their shards on the grid's machinery, each cell the protocol of `cl-experiment`, and merging
//!   directories.
//! - [`pareto`]: the rule-economy summary of sweeps.
//!
//! Its cells keep `cl-results`' run record; the sweep's Markdown is written by `cl-report`, the command line is
//! `cl-bench sweep` and `cl-bench merge`.

pub mod grid;
pub mod pareto;
pub mod sweep;
pub mod sweep_run;
