//! The integration tests of `cl-report`, in one test binary (one link instead of one per file); each module is one
//! subject.

mod compare;
mod pareto;
mod sweep_shards;
