//! `hopsim merge DIR`: puts the shards of a `sweep` or `stability` run (`--shard I/N`) back
//! together: checks that their manifests agree and cover every cell exactly once
//! ([`hopsim::shard::plan_merge`]), then writes exactly the files the unsharded run writes,
//! byte for byte (for `stability` the figures too, drawn from the merged tables by the code
//! that draws them in an unsharded run).

use super::common::error::CommandError;
use super::common::figures::stability::FigureSettings;
use super::common::output::Outputs;
use super::common::stability_files::{write_outputs, ShardSettings};
use anyhow::anyhow;
use hopsim::export::{self, json_bytes};
use hopsim::shard::{self, MergePlan};
use hopsim::stance::Dynamics;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The options of `hopsim merge`.
#[derive(Debug, Clone)]
pub struct Options {
    /// Folder holding the part files and manifests (`*.part-I-of-N.*`) of one or more runs;
    /// the merged files are written there.
    pub dir: PathBuf,
    /// Print a summary as JSON on stdout.
    pub json: bool,
}

#[derive(Serialize)]
struct MergedRun {
    command: String,
    scenario: String,
    cells: usize,
    parts: usize,
    files: Vec<PathBuf>,
}

/// Merges the runs whose parts are in the folder and prints what it wrote.
pub fn execute(o: Options) -> Result<(), CommandError> {
    let mut outputs = Outputs::new();
    let result = execute_with(&o, &mut outputs);
    outputs.finish(result)
}

fn execute_with(a: &Options, outputs: &mut Outputs) -> Result<(), CommandError> {
    let groups = shard::read_manifests(&a.dir).map_err(CommandError::input)?;
    let mut merged = Vec::new();
    for (_prefix, parts) in groups {
        let plan = shard::plan_merge(&a.dir, parts).map_err(CommandError::input)?;
        let files = merge_run(outputs, &a.dir, &plan)?;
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
        let bytes = json_bytes(&merged).map_err(CommandError::runtime)?;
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
fn read_parts(dir: &Path, plan: &MergePlan, k: usize) -> Result<Vec<Part>, CommandError> {
    plan.parts
        .iter()
        .map(|(file, m)| {
            let path = dir.join(&m.parts[k]);
            let bytes = std::fs::read(&path).map_err(|e| {
                CommandError::input(anyhow!(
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
struct Part {
    pub path: PathBuf,
    pub bytes: Vec<u8>,
    pub cells: usize,
}

/// The CSV of the whole run from its parts: the header once, then every part's rows, after
/// checking that the headers agree and each part has one row per cell.
fn concat_csv(parts: &[Part]) -> Result<Vec<u8>, CommandError> {
    let header_of = |p: &Part| -> Result<(usize, Vec<u8>), CommandError> {
        let end = p
            .bytes
            .iter()
            .position(|&b| b == b'\n')
            .map(|i| i + 1)
            .ok_or_else(|| {
                CommandError::input(anyhow!("{}: not a part file (no header)", p.path.display()))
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
                return Err(CommandError::input(anyhow!(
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
            return Err(CommandError::input(anyhow!(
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
fn merge_run(outputs: &Outputs, dir: &Path, plan: &MergePlan) -> Result<Vec<String>, CommandError> {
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
            .map_err(CommandError::input)?,
            other => {
                return Err(CommandError::input(anyhow!(
                    "{}: unknown output format {other:?}",
                    plan.parts[0].0.display()
                )))
            }
        };
        merged.push((name.clone(), bytes));
    }
    match run.command.as_str() {
        "stability" => {
            let settings: ShardSettings =
                serde_json::from_value(run.settings.clone()).map_err(|e| {
                    CommandError::input(anyhow!("{}: settings: {e}", plan.parts[0].0.display()))
                })?;
            let (axes, measure) = settings.axes_and_measure();
            let mut tables = Vec::new();
            for (d, (_, bytes)) in run.dynamics.iter().zip(merged) {
                let d: Dynamics = d.parse().map_err(|e| CommandError::input(anyhow!("{e}")))?;
                tables.push((d, bytes));
            }
            let figure = FigureSettings::new(
                &settings.scenario,
                &settings.grid,
                settings.speed_range_m_s,
                None,
            );
            write_outputs(
                outputs,
                dir,
                &figure,
                &axes,
                &measure,
                &tables,
                settings.plots,
            )?;
        }
        _ => {
            for (name, bytes) in &merged {
                outputs.write(dir, name, bytes)?;
            }
        }
    }
    Ok(run.outputs.clone())
}
