//! Reading a command's scenario: the file with its `--set KEY=VALUE` overrides, and the
//! shard of `--shard`.

use super::error::CommandError;
use hopsim::scenario::{Override, Scenario};
use std::path::Path;

/// The `--set KEY=VALUE` overrides, parsed.
pub fn overrides(sets: &[String]) -> Result<Vec<Override>, CommandError> {
    sets.iter()
        .map(|t| Override::parse_set(t).map_err(CommandError::input))
        .collect()
}

/// Reads a scenario file with its `--set` overrides, as an input error on failure.
pub fn load_scenario(path: &Path, sets: &[String]) -> Result<Scenario, CommandError> {
    Scenario::from_file_with(path, &overrides(sets)?).map_err(CommandError::input)
}

/// The shard of `--shard I/N|slurm`, if given.
pub fn shard_arg(arg: Option<&str>) -> Result<Option<hopsim::shard::Shard>, CommandError> {
    arg.map(hopsim::shard::Shard::parse_arg)
        .transpose()
        .map_err(CommandError::input)
}
