//! The integration tests of `cl-stats`, in one test binary (one link instead of one per file); each module is one
//! subject.

mod common;
mod edge_cases;
mod estimate;
mod ks;
mod similarity;
mod value_stability;
