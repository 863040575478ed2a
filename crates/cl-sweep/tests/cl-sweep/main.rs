//! The integration tests of `cl-sweep`, in one test binary (one link instead of one per file); each module is one
//! subject.

mod cell_fuzz;
mod sweep_fuzz;
