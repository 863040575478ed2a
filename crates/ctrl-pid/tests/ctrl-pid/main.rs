//! The integration tests of `ctrl-pid`, in one test binary (one link instead of one per file); each module is one
//! subject.

mod common;
mod pid;
mod props;
mod relay;
mod ultimate;
