//! The commands behind the command line: each reads its inputs, calls the library, prints and
//! writes its results (files through [`hopsim::export`], figures through [`hopsim::plot`]).

pub mod basin;
pub mod continuation;
pub mod fixed_points;
pub mod paper;
pub mod plot;
pub mod return_map;
pub mod run;
pub mod solve;
pub mod stability;
pub mod validity;
pub mod viability;

use crate::cli::CliError;
use hopsim::export;
use std::path::Path;

/// Writes `bytes` to `dir/name` atomically, as a runtime error on failure.
pub(crate) fn write(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), CliError> {
    export::write_atomic(&dir.join(name), bytes).map_err(CliError::runtime)
}

/// Creates the output folder or fails with a clear input error.
pub(crate) fn prepare(dir: &Path) -> Result<(), CliError> {
    export::prepare_dir(dir).map_err(CliError::input)
}
