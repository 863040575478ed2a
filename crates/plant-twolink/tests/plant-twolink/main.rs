//! The integration tests of `plant-twolink`, in one test binary; each module is one subject.

mod conservation;
mod convergence;
mod errors;
mod lagrangian;
mod mass_matrix;
mod modes;
