//! The PID as a [`Controller`] of the error it is fed.

use control_traits::Controller;

use crate::error::PidError;
use crate::pid::Pid;

/// What a [`Pid`] observes at one sample: the error and, optionally, its rate for the derivative term.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ErrorSignal {
    /// The error e = set-point − measurement.
    pub error: f64,
    /// The error's rate ė, used by the derivative term instead of differencing successive errors (`None`: differenced).
    pub rate: Option<f64>,
}

impl Controller<ErrorSignal> for Pid {
    type Action = f64;
    type Error = PidError;

    /// [`Pid::update`] on the signal's error and rate.
    ///
    /// # Examples
    ///
    /// ```
    /// use control_traits::Controller;
    /// use ctrl_pid::{ErrorSignal, Pid, PidConfig, PidGains};
    ///
    /// let mut pid = Pid::new(PidGains::p(2.0)?, PidConfig::new(0.05))?;
    /// let u = pid.act(&ErrorSignal { error: 0.5, rate: None })?;
    /// assert_eq!(u, 1.0);
    /// # Ok::<(), ctrl_pid::PidError>(())
    /// ```
    fn act(&mut self, signal: &ErrorSignal) -> Result<f64, PidError> {
        self.update(signal.error, signal.rate)
    }
}
