//! Standard output that survives a closed pipe.
//!
//! `println!` panics when standard output cannot be written, as when the reader of a pipe has gone
//! (`cl-bench tune-pid | head -1`). [`say!`] writes through [`write`] instead: the first failure drops the rest of
//! the output (with a warning on standard error unless the pipe was merely closed), and the command goes on
//! writing its files and returns its own status.

use std::fmt;
use std::io::{self, Write};
use std::sync::atomic::{AtomicBool, Ordering};

/// Set once standard output has failed: nothing more is written to it.
static FAILED: AtomicBool = AtomicBool::new(false);

/// Writes `args` to standard output, and flushes it.
pub(crate) fn write(args: fmt::Arguments<'_>) {
    if FAILED.load(Ordering::Relaxed) {
        return;
    }
    let mut out = io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|()| out.flush()) {
        FAILED.store(true, Ordering::Relaxed);
        if e.kind() != io::ErrorKind::BrokenPipe {
            eprintln!("warning: cannot write to standard output ({e}); the rest of it is dropped");
        }
    }
}

/// `println!` through [`write`].
macro_rules! say {
    () => {
        $crate::stdout::write(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::stdout::write(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` through [`write`].
macro_rules! say_raw {
    ($($arg:tt)*) => {
        $crate::stdout::write(format_args!($($arg)*))
    };
}

pub(crate) use {say, say_raw};
