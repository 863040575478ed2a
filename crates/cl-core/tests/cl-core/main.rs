//! The integration tests of `cl-core`, in one test binary (one link instead of one per file); each module is one
//! subject. Each file declares its own `mod common;`, as it did as a binary of its own: the `path` attribute
//! makes that declaration find `common/mod.rs` beside it, so every module has its own copy of the helpers
//! (hence the allowed `duplicate_mod`).

#![allow(clippy::duplicate_mod)]

#[path = "capacity_schedule.rs"]
mod capacity_schedule;
#[path = "determinism.rs"]
mod determinism;
#[path = "economy.rs"]
mod economy;
#[path = "errors.rs"]
mod errors;
#[path = "invariants.rs"]
mod invariants;
#[path = "known_answers.rs"]
mod known_answers;
#[path = "memory.rs"]
mod memory;
#[path = "persistence.rs"]
mod persistence;
#[path = "resume.rs"]
mod resume;
