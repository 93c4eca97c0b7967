//! `hopsim sweep`: any one to four numeric scenario keys as axes
//! ([`hopsim::param_sweep`]); writes `sweep_<dynamics>.csv` (or `.parquet`) with one column
//! per axis, the criterion's columns, `in_stable_region` and `reason` (why a cell is not a
//! valid scenario), or with `--shard` one part of it and a manifest for `hopsim merge` (the
//! bipedal model's sweep in `bipedal`).

mod bipedal;

use super::common::dynamics::DynamicsChoice;
use super::common::error::CommandError;
use super::common::output::Outputs;
use super::common::progress::{Bar, ProgressOptions};
use super::common::scenario::{overrides, shard_arg};
use super::common::shards::{write_part, RunInfo};
use super::common::work::check_work;
use anyhow::anyhow;
use hopsim::apex::measure::{CriterionMeasure, MinSpeedMeasure};
use hopsim::apex::Progress;
use hopsim::choice::Choice;
use hopsim::export::json_bytes;
use hopsim::param_sweep::{
    sweep_checked_cells, sweep_table, AxisChecks, CellOutcome, ParamAxis, ParamGrid, SweepSpec,
};
use hopsim::scenario::{Criterion, Overlay, DEFAULT_STABILITY_STEPS, MAX_STABILITY_STEPS};
use hopsim::shard::Manifest;
use hopsim::stance::Dynamics;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// The format of a sweep's table.
pub use hopsim::export::TableFormat as Format;

/// The options of `hopsim sweep`.
#[derive(Debug, Clone)]
pub struct Options {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// An axis KEY=A:B:N: a dotted numeric scenario key (leg.k_kn_per_m, leg.K,
    /// leg.alpha0_deg, start.apex_speed_m_s, body.mass_kg, ...) and N values from A to B;
    /// one to four, the first varying slowest.
    pub axis: Vec<String>,
    /// What each cell computes.
    pub criterion: Criterion,
    /// Stance dynamics or `all`; default: the scenario's `simulation.dynamics`.
    pub dynamics: Option<DynamicsChoice>,
    /// Steps a run must survive (default: `stability.steps`, or 24).
    pub steps: Option<usize>,
    /// Start apex speeds A:B in m/s of `--criterion min-speed` (default 1:15).
    pub speed_range: Option<String>,
    /// Override a scenario key: KEY=VALUE (repeatable), applied before the axes.
    pub set: Vec<String>,
    /// Table format.
    pub format: Format,
    /// Output folder; results go to DIR/NAME/, NAME being the scenario's name.
    pub out: PathBuf,
    /// Compute only shard I of N (1-based) of the cells, or `slurm` for the shard of this
    /// Slurm array task; writes part files and a manifest for `hopsim merge`.
    pub shard: Option<String>,
    /// How the sweep reports its progress.
    pub report: ProgressOptions,
    /// Largest number of evaluations of the apex map the sweep may take (estimated: cells x
    /// dynamics x steps, plus about 100 per cell for fixed points, 1000 for min-speed).
    pub max_work: f64,
    /// Print the summary as JSON on stdout.
    pub json: bool,
}

#[derive(Serialize)]
struct DynamicsSummary {
    cells: usize,
    stable_cells: usize,
    invalid_cells: usize,
    file: PathBuf,
}

#[derive(Serialize)]
struct Summary {
    scenario: String,
    axes: Vec<String>,
    cells: usize,
    criterion: &'static str,
    steps: usize,
    /// With `--shard`: the shard and its cells.
    #[serde(skip_serializing_if = "Option::is_none")]
    shard: Option<ShardSummary>,
    out_dir: PathBuf,
    dynamics: BTreeMap<&'static str, DynamicsSummary>,
}

#[derive(Serialize)]
struct ShardSummary {
    shard: String,
    cell_range: [usize; 2],
    manifest: PathBuf,
}

/// `--speed-range A:B` (m/s, `0 < A < B`).
fn speed_range(text: Option<&str>, criterion: Criterion) -> Result<(f64, f64), CommandError> {
    let Some(text) = text else {
        return Ok(MinSpeedMeasure::DEFAULT_SPEED_RANGE_M_S);
    };
    if criterion != Criterion::MinSpeed {
        return Err(CommandError::input(anyhow!(
            "--speed-range: applies only to --criterion min-speed (the criterion is {criterion})"
        )));
    }
    let nums: Option<Vec<f64>> = text.split(':').map(|p| p.trim().parse().ok()).collect();
    match nums.as_deref() {
        Some(&[lo, hi]) if lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi => Ok((lo, hi)),
        _ => Err(CommandError::input(anyhow!(
            "--speed-range: expected A:B, start apex speeds in m/s with 0 < A < B, got {:?}",
            hopsim::export::cut_text(text)
        ))),
    }
}

/// The scenario's name: the `name` key, else the file stem (as a scenario has it).
fn scenario_name(o: &Overlay) -> String {
    match o.table().get("name").and_then(|v| v.as_str()) {
        Some(n) => n.to_string(),
        None => o
            .file()
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scenario".into()),
    }
}

/// Cells computed together before their rows are stored: enough to keep both threads busy,
/// few enough that their outcomes take a few megabytes.
const CHUNK_CELLS: usize = 1 << 14;

/// Sweeps the grid of the axes for each dynamics (or one shard of its cells), writes the
/// tables (or the shard's parts and manifest) and prints the summary.
pub fn execute(o: Options) -> Result<(), CommandError> {
    let mut outputs = Outputs::new();
    let result = execute_with(&o, &mut outputs);
    outputs.finish(result)
}

fn execute_with(a: &Options, outputs: &mut Outputs) -> Result<(), CommandError> {
    let overlay =
        Overlay::from_file(&a.scenario, &overrides(&a.set)?).map_err(CommandError::input)?;
    let axes: Vec<ParamAxis> = a
        .axis
        .iter()
        .map(|t| t.parse().map_err(CommandError::input))
        .collect::<Result<_, _>>()?;
    let grid = ParamGrid::new(axes).map_err(CommandError::input)?;
    let shard = shard_arg(a.shard.as_deref())?;
    // The scenario without the axes, where it is valid on its own, gives the defaults.
    let base = overlay.scenario().ok();
    let name = base
        .as_ref()
        .map_or_else(|| scenario_name(&overlay), |s| s.name.clone());
    if name.is_empty() || name == "." || name == ".." || name.contains(['/', '\\']) {
        // A bad name is reported by the scenario's own check.
        overlay.scenario().map_err(CommandError::input)?;
    }
    if base
        .as_ref()
        .is_some_and(|s| s.model == hopsim::bipedal::ModelKind::Bipedal)
    {
        return bipedal::execute(a, &overlay, &grid, &name, outputs);
    }
    let steps = a
        .steps
        .or(base.as_ref().and_then(|s| s.stability.map(|g| g.steps)))
        .unwrap_or(DEFAULT_STABILITY_STEPS);
    if !(1..=MAX_STABILITY_STEPS).contains(&steps) {
        return Err(CommandError::input(anyhow!(
            "--steps: expected an integer number of steps in 1..={MAX_STABILITY_STEPS}, got {steps}"
        )));
    }
    let speeds = speed_range(a.speed_range.as_deref(), a.criterion)?;
    let default_dynamics = base.as_ref().map_or(Dynamics::default(), |s| s.dynamics);
    let dynamics = DynamicsChoice::resolve(a.dynamics, default_dynamics);
    let dir = a.out.join(&name);
    let cells = grid.cells();
    let range = shard.map_or(0..cells, |s| s.cells(cells));
    let (per_cell, parts) = a.criterion.cell_work(steps);
    let of = if shard.is_some() {
        " of this shard"
    } else {
        ""
    };
    check_work(
        "this sweep",
        &format!(
            "{} cells{of} x {} dynamics x ({parts})",
            range.len(),
            dynamics.len()
        ),
        range.len() as f64 * dynamics.len() as f64 * per_cell,
        a.max_work,
    )?;
    outputs.prepare(&dir)?;
    let ext = a.format.name();

    let checks = AxisChecks::of(&overlay, &grid);
    let mut files = Vec::new();
    let mut per_dynamics = BTreeMap::new();
    for &d in &dynamics {
        let spec = SweepSpec {
            measure: CriterionMeasure::new(a.criterion, steps),
            speed_range_m_s: speeds,
            dynamics: d,
        };
        let columns = sweep_table(&grid, &spec, 0, &[]).columns;
        let bar = Bar::new(a.report, range.len(), d);
        // The cells in consecutive slices: each slice's outcomes become rows of the output
        // (held compactly) and are dropped, so that memory grows with the file, not with
        // the cells' outcomes.
        let mut out = a.format.encoder(&columns).map_err(CommandError::runtime)?;
        let (mut stable_cells, mut invalid_cells) = (0, 0);
        let mut start = range.start;
        while start < range.end {
            let end = (start + CHUNK_CELLS).min(range.end);
            let outcomes = sweep_checked_cells(&overlay, &grid, &checks, &spec, start..end, &bar);
            stable_cells += outcomes
                .iter()
                .filter(|o| matches!(o, CellOutcome::Done { stable: true, .. }))
                .count();
            invalid_cells += outcomes
                .iter()
                .filter(|o| matches!(o, CellOutcome::Invalid(_)))
                .count();
            let table = sweep_table(&grid, &spec, start, &outcomes);
            out.push(&table).map_err(CommandError::runtime)?;
            start = end;
        }
        bar.finish();
        let bytes = out.finish().map_err(CommandError::runtime)?;
        let file = format!("sweep_{d}.{ext}");
        per_dynamics.insert(
            d.name(),
            DynamicsSummary {
                cells: range.len(),
                stable_cells,
                invalid_cells,
                file: dir.join(match shard {
                    Some(s) => Manifest::part_name(&file, &s),
                    None => file.clone(),
                }),
            },
        );
        files.push((file, bytes));
    }

    let shard_summary = match shard {
        None => {
            for (file, bytes) in &files {
                outputs.write(&dir, file, bytes)?;
            }
            None
        }
        Some(shard) => {
            let run = RunInfo {
                command: "sweep",
                scenario: name.clone(),
                scenario_hash: overlay.content_hash(),
                criterion: a.criterion.name().to_string(),
                dynamics: dynamics.iter().map(|d| d.name().to_string()).collect(),
                grid: serde_json::json!({ "axes": grid.texts(), "steps": steps }),
                cells,
                output_format: ext,
                settings: serde_json::json!({ "speed_range_m_s": speeds }),
            };
            write_part(outputs, &dir, "sweep", &run, shard, &files)?;
            Some(ShardSummary {
                shard: shard.to_string(),
                cell_range: [range.start, range.end],
                manifest: dir.join(Manifest::file_name("sweep", &shard)),
            })
        }
    };

    let summary = Summary {
        scenario: name,
        axes: grid.texts(),
        cells,
        criterion: a.criterion.name(),
        steps,
        shard: shard_summary,
        out_dir: dir.clone(),
        dynamics: per_dynamics,
    };
    if a.json {
        let bytes = json_bytes(&summary).map_err(CommandError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        let what = match &summary.shard {
            Some(s) => format!(
                "shard {} (cells {}..{}) of {} cells",
                s.shard, s.cell_range[0], s.cell_range[1], cells
            ),
            None => format!("{cells} cells"),
        };
        println!(
            "{}: {what} over {}, criterion {}",
            summary.scenario,
            summary.axes.join(" x "),
            summary.criterion
        );
        for (d, x) in &summary.dynamics {
            println!(
                "  {d}: {} stable, {} invalid of {} cells",
                x.stable_cells, x.invalid_cells, x.cells
            );
        }
        println!("results in {}", dir.display());
    }
    Ok(())
}
