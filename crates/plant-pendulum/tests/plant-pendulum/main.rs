//! The integration tests of `plant-pendulum`, in one test binary; each module is one subject.

mod conservation;
mod convergence;
mod errors;
mod gymnasium;
mod linearization;
mod period;
