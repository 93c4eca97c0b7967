//! `hopsim merge DIR`: puts the shards of a `sweep` or `stability` run (`--shard I/N`) back
//! together: checks that their manifests agree and cover every cell exactly once
//! ([`hopsim::shard::plan_merge`]), then writes exactly the files the unsharded run writes,
//! byte for byte (for `stability` the figures too, drawn from the merged tables by the code
//! that draws them in an unsharded run). Also the shards' writing of their parts.

use crate::cli::CliError;
use crate::commands::{stability, write};
use anyhow::anyhow;
use clap::Args;
use hopsim::export::{self, json_bytes};
use hopsim::shard::{self, Manifest, MergePlan, Shard, MANIFEST_FORMAT};
use hopsim::stance::Dynamics;
use serde::Serialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Folder holding the part files and manifests (`*.part-I-of-N.*`) of one or more runs;
    /// the merged files are written there.
    pub dir: PathBuf,
    /// Print a summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// The description of a run that every shard's manifest repeats.
pub(crate) struct RunInfo {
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

/// Writes a shard's parts (`outputs`: the unsharded file names with this shard's bytes)
/// and then its manifest `PREFIX.part-I-of-N.json` into `dir`; returns the manifest.
pub(crate) fn write_part(
    dir: &Path,
    prefix: &str,
    run: &RunInfo,
    shard: Shard,
    outputs: &[(String, Vec<u8>)],
) -> Result<Manifest, CliError> {
    let range = shard.cells(run.cells);
    let mut parts = Vec::new();
    for (name, bytes) in outputs {
        let part = Manifest::part_name(name, &shard);
        write(dir, &part, bytes)?;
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
        outputs: outputs.iter().map(|(n, _)| n.clone()).collect(),
        shard,
        cell_range: [range.start, range.end],
        parts,
    };
    // The manifest last: a shard whose manifest is there has written its parts.
    write(
        dir,
        &Manifest::file_name(prefix, &shard),
        &json_bytes(&m).map_err(CliError::runtime)?,
    )?;
    Ok(m)
}

#[derive(Serialize)]
struct MergedRun {
    command: String,
    scenario: String,
    cells: usize,
    parts: usize,
    files: Vec<PathBuf>,
}

pub fn execute(a: &MergeArgs) -> Result<(), CliError> {
    let groups = shard::read_manifests(&a.dir).map_err(CliError::input)?;
    let mut merged = Vec::new();
    for (_prefix, parts) in groups {
        let plan = shard::plan_merge(&a.dir, parts).map_err(CliError::input)?;
        let files = merge_run(&a.dir, &plan)?;
        let run = plan.run();
        merged.push(MergedRun {
            command: run.command.clone(),
            scenario: run.scenario.clone(),
            cells: run.cells,
            parts: plan.parts.len(),
            files: files.iter().map(|f| a.dir.join(f)).collect(),
        });
    }
    if a.json {
        let bytes = json_bytes(&merged).map_err(CliError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        for m in &merged {
            println!(
                "{} {}: {} cells from {} parts into {}",
                m.command,
                m.scenario,
                m.cells,
                m.parts,
                m.files
                    .iter()
                    .map(|f| f.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
    }
    Ok(())
}

/// The part files of output `k` of every shard, read, in cell order, with their cell counts.
fn read_parts(dir: &Path, plan: &MergePlan, k: usize) -> Result<Vec<Part>, CliError> {
    plan.parts
        .iter()
        .map(|(file, m)| {
            let path = dir.join(&m.parts[k]);
            let bytes = std::fs::read(&path).map_err(|e| {
                CliError::input(anyhow!(
                    "{}: part {} of {} listed in {} cannot be read: {e}",
                    path.display(),
                    m.shard.index,
                    m.shard.count,
                    file.display()
                ))
            })?;
            Ok(Part {
                path,
                bytes,
                cells: m.cell_range[1] - m.cell_range[0],
            })
        })
        .collect()
}

/// One shard's part of one output.
pub(crate) struct Part {
    pub path: PathBuf,
    pub bytes: Vec<u8>,
    pub cells: usize,
}

/// The CSV of the whole run from its parts: the header once, then every part's rows, after
/// checking that the headers agree and each part has one row per cell.
pub(crate) fn concat_csv(parts: &[Part]) -> Result<Vec<u8>, CliError> {
    let header_of = |p: &Part| -> Result<(usize, Vec<u8>), CliError> {
        let end = p
            .bytes
            .iter()
            .position(|&b| b == b'\n')
            .map(|i| i + 1)
            .ok_or_else(|| {
                CliError::input(anyhow!("{}: not a part file (no header)", p.path.display()))
            })?;
        Ok((end, p.bytes[..end].to_vec()))
    };
    let mut out = Vec::new();
    let mut first_header: Option<(Vec<u8>, &Path)> = None;
    for p in parts {
        let (end, header) = header_of(p)?;
        match &first_header {
            None => {
                out.extend_from_slice(&header);
                first_header = Some((header, &p.path));
            }
            Some((h, f)) if *h != header => {
                return Err(CliError::input(anyhow!(
                    "{}: foreign part: its columns differ from those of {}",
                    p.path.display(),
                    f.display()
                )))
            }
            Some(_) => {}
        }
        let rows = csv::ReaderBuilder::new()
            .from_reader(&p.bytes[..])
            .records()
            .count();
        if rows != p.cells {
            return Err(CliError::input(anyhow!(
                "{}: {rows} rows, expected {} (one per cell of its shard): an incomplete part",
                p.path.display(),
                p.cells
            )));
        }
        out.extend_from_slice(&p.bytes[end..]);
    }
    Ok(out)
}

/// Writes the files of the run of `plan`; returns their names.
fn merge_run(dir: &Path, plan: &MergePlan) -> Result<Vec<String>, CliError> {
    let run = plan.run();
    let mut merged: Vec<(String, Vec<u8>)> = Vec::new();
    for (k, name) in run.outputs.iter().enumerate() {
        let parts = read_parts(dir, plan, k)?;
        let bytes = match run.output_format.as_str() {
            "csv" => concat_csv(&parts)?,
            "parquet" => export::parquet_concat(
                &parts
                    .iter()
                    .map(|p| (p.path.as_path(), &p.bytes[..], p.cells))
                    .collect::<Vec<_>>(),
            )
            .map_err(CliError::input)?,
            other => {
                return Err(CliError::input(anyhow!(
                    "{}: unknown output format {other:?}",
                    plan.parts[0].0.display()
                )))
            }
        };
        merged.push((name.clone(), bytes));
    }
    match run.command.as_str() {
        "stability" => {
            let settings: stability::ShardSettings = serde_json::from_value(run.settings.clone())
                .map_err(|e| {
                CliError::input(anyhow!("{}: settings: {e}", plan.parts[0].0.display()))
            })?;
            let (axes, measure) = settings.axes_and_measure();
            let mut tables = Vec::new();
            for (d, (_, bytes)) in run.dynamics.iter().zip(merged) {
                let d: Dynamics = d.parse().map_err(|e| CliError::input(anyhow!("{e}")))?;
                tables.push((d, bytes));
            }
            let figure = stability::FigureSettings::new(
                &settings.scenario,
                &settings.grid,
                settings.speed_range_m_s,
                None,
            );
            stability::write_outputs(dir, &figure, &axes, &measure, &tables, settings.plots)?;
        }
        _ => {
            for (name, bytes) in &merged {
                write(dir, name, bytes)?;
            }
        }
    }
    Ok(run.outputs.clone())
}
