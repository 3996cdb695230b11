//! What the command prints: results on stdout, messages on stderr, neither of which panics on
//! a closed pipe as `println!` does (`blade_sim params | head`). A closed stdout ends the
//! command quietly with status 0, as ripgrep does ([`CliError::Closed`]); a message to a closed
//! stderr is dropped.

use crate::CliError;
use std::io::Write;

/// Writes `text` to stdout and flushes it.
pub fn out(text: &str) -> Result<(), CliError> {
    let mut stdout = std::io::stdout().lock();
    stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
        .map_err(stdout_error)
}

/// A failed write to stdout: [`CliError::Closed`] for a closed pipe, else a failure.
pub fn stdout_error(e: std::io::Error) -> CliError {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        CliError::Closed
    } else {
        CliError::Failure(format!("cannot write to stdout: {e}"))
    }
}

/// Writes `text` to stderr, dropping it if stderr is closed.
pub fn err(text: &str) {
    let _ = std::io::stderr().lock().write_all(text.as_bytes());
}

/// `println!` to stdout that returns [`CliError::Closed`] (with `?`) on a closed pipe.
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::console::out(&format!("{}\n", format_args!($($arg)*)))?
    };
}

/// `print!` to stdout that returns [`CliError::Closed`] (with `?`) on a closed pipe.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::console::out(&format!($($arg)*))?
    };
}

/// `eprintln!` that drops the message on a closed stderr.
macro_rules! errln {
    ($($arg:tt)*) => {
        $crate::console::err(&format!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprint!` that drops the message on a closed stderr.
macro_rules! err {
    ($($arg:tt)*) => {
        $crate::console::err(&format!($($arg)*))
    };
}
