//! The commands behind the command line: each reads its inputs, calls the library, prints and
//! writes its results (files through [`hopsim::export`], figures through [`hopsim::plot`]).

/// `print!` through the checked standard output ([`emit`]).
macro_rules! print {
    ($($arg:tt)*) => { $crate::commands::emit(format_args!($($arg)*)) };
}

/// `println!` through the checked standard output ([`emit`]).
macro_rules! println {
    () => { $crate::commands::emit(format_args!("\n")) };
    ($($arg:tt)*) => { $crate::commands::emit(format_args!("{}\n", format_args!($($arg)*))) };
}

pub mod basin;
pub mod continuation;
pub mod fixed_points;
pub mod paper;
pub mod return_map;
pub mod run;
pub mod solve;
pub mod stability;
pub mod validity;
pub mod viability;

use crate::cli::CliError;
use hopsim::export;
use std::io::{self, Write};
use std::path::Path;
use std::sync::Mutex;

/// The first error writing to standard output; once set, nothing more is written.
static STDOUT_ERROR: Mutex<Option<io::Error>> = Mutex::new(None);

/// Writes to standard output without panicking: the first failure (a closed pipe, a full
/// disk) is kept for [`finish_stdout`] and later output is dropped. The commands' `print!` and
/// `println!` are this.
pub(crate) fn emit(args: std::fmt::Arguments<'_>) {
    let mut error = STDOUT_ERROR.lock().unwrap_or_else(|p| p.into_inner());
    if error.is_some() {
        return;
    }
    if let Err(e) = io::stdout().lock().write_fmt(args) {
        *error = Some(e);
    }
}

/// Flushes standard output and returns the first error met writing to it, if any.
pub(crate) fn finish_stdout() -> io::Result<()> {
    let mut error = STDOUT_ERROR.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(e) = error.take() {
        return Err(e);
    }
    io::stdout().lock().flush()
}

/// Writes `bytes` to `dir/name` atomically, as a runtime error on failure.
pub(crate) fn write(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), CliError> {
    export::write_atomic(&dir.join(name), bytes).map_err(CliError::runtime)
}

/// Creates the output folder or fails with a clear input error.
pub(crate) fn prepare(dir: &Path) -> Result<(), CliError> {
    export::prepare_dir(dir).map_err(CliError::input)
}
