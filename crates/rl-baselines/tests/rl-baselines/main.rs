//! The integration tests of `rl-baselines`, in one test binary (one link instead of one per file); each module is one
//! subject.

mod chain;
mod common;
mod config;
mod mountain_car;
mod properties;
mod tile_coder;
