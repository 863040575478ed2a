//! The integration tests of `cl-experiment`, in one test binary (one link instead of one per file); each module is one
//! subject.

mod baseline_resume;
mod checkpoint_files;
mod config_fuzz;
mod determinism;
mod file_fuzz;
mod master_seeds;
mod resume;
