//! The integration tests of `ctrl-lqr`, in one test binary; each module is one subject.

mod closed_form;
mod errors;
mod scipy;
