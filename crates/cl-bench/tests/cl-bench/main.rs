//! The integration tests of `cl-bench`, in one test binary (one link instead of one per file); each module is one
//! subject.

mod cli;
mod cli_output;
mod common;
mod external_checks;
mod output_owner;
mod resume_hint;
mod sealed_runs;
mod sweep_limits;
