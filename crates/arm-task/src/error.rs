//! The harness's error type, [`BenchError`] (from `bench-base`), and the arm's errors as its variants.
//!
//! The arm's plant, its PID and its receding-horizon controller report their own error types; these functions put
//! each in the variant of its kind, with the context a reader needs. `?` on one of them in a function returning a
//! [`BenchError`] goes through [`ArmError`], whose conversion does the same.

pub use bench_base::error::{BenchError, FormatSource, chain};

/// An error of the arm's plant, its PID or its receding-horizon controller, so that `?` converts it to a
/// [`BenchError`] of its kind (`.map_err(ArmError::from)?`, or `?` in a function returning `ArmError`).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ArmError {
    /// The arm's timing was rejected.
    #[error("the arm's timing")]
    Timing(#[from] plant_dcmotor::SimError),
    /// The arm's parameters were rejected.
    #[error("the arm's parameters")]
    Params(#[from] plant_dcmotor::ParamError),
    /// The PID rejected its gains, configuration or an input.
    #[error("the PID")]
    Pid(#[from] ctrl_pid::PidError),
    /// The tuning of a PID failed (the Ziegler–Nichols or relay experiment, or the gain search).
    #[error("tuning the PID")]
    Tuning(#[from] ctrl_pid::TuneError),
    /// The receding-horizon controller was misconfigured or found no plan.
    #[error("the receding-horizon controller")]
    Rhc(#[from] ctrl_rhc::RhcError),
}

/// [`ArmError::Timing`] is a [`BenchError::Plant`]; [`ArmError::Params`] and [`ArmError::Pid`] are
/// [`BenchError::Parameters`]; [`ArmError::Tuning`] and [`ArmError::Rhc`] are [`BenchError::Controller`]; each with
/// its message as the context and the crate's error as the source.
impl From<ArmError> for BenchError {
    fn from(e: ArmError) -> Self {
        let context = e.to_string();
        match e {
            ArmError::Timing(s) => BenchError::plant(context, s),
            ArmError::Params(s) => BenchError::parameters(context, s),
            ArmError::Pid(s) => BenchError::parameters(context, s),
            ArmError::Tuning(s) => BenchError::controller(context, s),
            ArmError::Rhc(s) => BenchError::controller(context, s),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_arm_errors_keep_their_messages_and_typed_sources() {
        let e = BenchError::from(ArmError::from(ctrl_pid::PidError::NonFinite {
            field: "kp",
            value: f64::NAN,
        }));
        assert!(matches!(e, BenchError::Parameters { .. }), "{e:?}");
        assert!(chain(&e).starts_with("the PID: "), "{}", chain(&e));
        assert!(e.source_as::<ctrl_pid::PidError>().is_some());
    }
}
