//! The integration tests of `ctrl-computed-torque`, in one test binary; each module is one subject.

mod regulation;
mod tracking;
