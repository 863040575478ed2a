//! The integration tests of `arm-task`, in one test binary (one link instead of one per file); each module is one
//! subject.

mod greedy_memo;
mod resume;
