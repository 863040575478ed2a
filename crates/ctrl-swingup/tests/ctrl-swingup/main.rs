//! The integration tests of `ctrl-swingup`, in one test binary; each module is one subject.

mod cartpole;
mod pendulum;
