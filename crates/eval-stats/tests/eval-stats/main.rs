//! The integration tests of `eval-stats`, in one test binary (one link instead of one per file); each module is one
//! subject.

mod bad_input;
mod determinism;
mod properties;
mod rliable;
mod serde;
