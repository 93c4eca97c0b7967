//! The commands behind the command line: each reads its inputs, calls the library, prints and
//! writes its results (files through [`hopsim::export`], figures through [`hopsim::plot`]).

pub mod basin;
pub mod continuation;
pub mod fixed_points;
pub mod merge;
pub mod paper;
pub mod plot;
pub mod return_map;
pub mod run;
pub mod solve;
pub mod stability;
pub mod sweep;
pub mod validity;
pub mod viability;

use crate::cli::CliError;
use hopsim::export;
use hopsim::scenario::{Override, Scenario};
use std::path::Path;

/// Writes `bytes` to `dir/name` atomically, as a runtime error on failure.
pub(crate) fn write(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), CliError> {
    export::write_atomic(&dir.join(name), bytes).map_err(CliError::runtime)
}

/// Creates the output folder or fails with a clear input error.
pub(crate) fn prepare(dir: &Path) -> Result<(), CliError> {
    export::prepare_dir(dir).map_err(CliError::input)
}

/// The `--set KEY=VALUE` overrides, parsed.
pub(crate) fn overrides(sets: &[String]) -> Result<Vec<Override>, CliError> {
    sets.iter()
        .map(|t| Override::parse_set(t).map_err(CliError::input))
        .collect()
}

/// Reads a scenario file with its `--set` overrides, as an input error on failure.
pub(crate) fn load_scenario(path: &Path, sets: &[String]) -> Result<Scenario, CliError> {
    Scenario::from_file_with(path, &overrides(sets)?).map_err(CliError::input)
}
