//! bench-base: what a task of one's own takes from the harness, with no plant and no controller in it.
//!
//! A task crate (the arm's `arm-task`, the pendulum's `task-pendulum`, the swing-up tasks of `task-swingup`)
//! implements `learning_task::LearningTask` and, to have its runs saved and resumed, [`ResumableTask`]; it reports
//! its failures as a [`BenchError`], draws its random starts from [`rng::BenchRng`], and the experiments of
//! `cl-experiment` seal and write their files with [`checksum`] and [`write_atomic`].
//!
//! - [`error`]: [`BenchError`], the one error type of the harness, and [`error::chain`], an error with its causes.
//! - [`checksum`]: the seal of a saved file (a CRC-32 member at its head).
//! - [`read_text`], [`write_atomic`] and [`write_json`]: reading a file, writing bytes or JSON atomically, with
//!   errors naming the path.
//! - [`rng`]: the named, portable generator and the seeds of every run, derived from one master seed.
//! - [`ResumableTask`]: a task that names itself and saves and restores its episodes.
//! - [`protocol`]: the training and evaluation protocol's configuration, [`ProtocolConfig`]; [`limits`]: the range
//!   checks of configurations and the protocol's limits.
//!
//! # Example
//!
//! A sealed file refuses a flipped bit:
//!
//! ```
//! use bench_base::checksum::{seal, unseal};
//!
//! let sealed = seal(r#"{"done":150}"#);
//! assert_eq!(unseal(&sealed).unwrap(), r#"{"done":150}"#);
//! assert!(unseal(&sealed.replace("150", "151")).is_err());
//! ```

pub mod checksum;
pub mod error;
mod io;
pub mod limits;
pub mod protocol;
mod resumable;
pub mod rng;

pub use error::BenchError;
pub use io::{read_text, write_atomic, write_json};
pub use protocol::ProtocolConfig;
pub use resumable::{ProtocolTask, ResumableTask, Scored};
