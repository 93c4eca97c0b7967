//! The shards of a sweep or stability run (`--shard I/N`): the description of the run every
//! shard's manifest repeats, and the writing of a shard's part files and manifest.

use super::error::CommandError;
use super::output::Outputs;
use hopsim::export::json_bytes;
use hopsim::shard::{Manifest, Shard, MANIFEST_FORMAT};
use std::path::Path;

/// The description of a run that every shard's manifest repeats.
pub struct RunInfo {
    pub command: &'static str,
    pub scenario: String,
    pub scenario_hash: String,
    pub criterion: String,
    pub dynamics: Vec<String>,
    pub grid: serde_json::Value,
    pub cells: usize,
    pub output_format: &'static str,
    pub settings: serde_json::Value,
}

/// Writes a shard's parts (`files`: the unsharded file names with this shard's bytes)
/// and then its manifest `PREFIX.part-I-of-N.json` into `dir`; returns the manifest.
pub fn write_part(
    outputs: &Outputs,
    dir: &Path,
    prefix: &str,
    run: &RunInfo,
    shard: Shard,
    files: &[(String, Vec<u8>)],
) -> Result<Manifest, CommandError> {
    let range = shard.cells(run.cells);
    let mut parts = Vec::new();
    for (name, bytes) in files {
        let part = Manifest::part_name(name, &shard);
        outputs.write(dir, &part, bytes)?;
        parts.push(part);
    }
    let m = Manifest {
        format: MANIFEST_FORMAT.to_string(),
        hopsim_version: env!("CARGO_PKG_VERSION").to_string(),
        command: run.command.to_string(),
        scenario: run.scenario.clone(),
        scenario_hash: run.scenario_hash.clone(),
        criterion: run.criterion.clone(),
        dynamics: run.dynamics.clone(),
        grid: run.grid.clone(),
        cells: run.cells,
        output_format: run.output_format.to_string(),
        settings: run.settings.clone(),
        outputs: files.iter().map(|(n, _)| n.clone()).collect(),
        shard,
        cell_range: [range.start, range.end],
        parts,
    };
    // The manifest last: a shard whose manifest is there has written its parts.
    outputs.write(
        dir,
        &Manifest::file_name(prefix, &shard),
        &json_bytes(&m).map_err(CommandError::runtime)?,
    )?;
    Ok(m)
}
