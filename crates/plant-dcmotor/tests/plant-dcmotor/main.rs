//! The integration tests of `plant-dcmotor`, in one test binary (one link instead of one per file); each module is one
//! subject.

mod closed_form;
mod energy;
mod equilibrium;
mod errors;
mod linearization;
mod properties;
mod stiction;
mod stopping;
