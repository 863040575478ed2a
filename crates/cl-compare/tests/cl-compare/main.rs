//! The integration tests of `cl-compare`, in one test binary (one link instead of one per file); each module is one
//! subject.

mod compare_resume;
mod external_fuzz;
