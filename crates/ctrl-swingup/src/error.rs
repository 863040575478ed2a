//! Why a controller could not be designed.

/// A design that was refused: a bad setting, or an LQR that could not be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DesignError {
    /// A setting that must be finite and positive is not.
    #[error("{field} must be finite and positive, got {value}")]
    Setting {
        /// Which setting.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// The LQR design failed.
    #[error("LQR design: {0}")]
    Lqr(#[from] ctrl_lqr::LqrError),
}
