//! `hopsim stability`: sweeps a (stiffness, angle of attack) grid at a scenario's system energy
//! with [`hopsim::apex::sweep()`], for one or all stance dynamics; writes one CSV per dynamics,
//! heat maps, a comparison of the stable regions, and prints a summary (the bipedal model's
//! chart of gaits in `bipedal`).

mod bipedal;

use super::common::axes::{
    axis_keys, bad_range, resolve_axes, AxisFlags, GridAxes, GridAxesSummary, ResolvedAxes,
};
use super::common::dynamics::DynamicsChoice;
use super::common::error::{bad, CommandError};
use super::common::figures::stability::FigureSettings;
use super::common::output::Outputs;
use super::common::progress::{Bar, ProgressOptions};
use super::common::scenario::{load_scenario, overrides, shard_arg};
use super::common::shards::{write_part, RunInfo};
use super::common::stability_files::{write_outputs_styled, ShardSettings};
use super::common::style::FigureOptions;
use super::common::work::check_work;
use anyhow::anyhow;
use hopsim::apex::measure::{CriterionMeasure, CriterionTally, MinSpeedMeasure, SpeedTally};
use hopsim::apex::Part;
use hopsim::apex::{self, mask_iou, Measure, SweepOptions, SweepResult};
use hopsim::export::{csv_table, json_bytes};
use hopsim::leg::PolicyKind;
use hopsim::scenario::{
    parse_range, Criterion, GridError, Overlay, Range, Scenario, StabilityGrid,
    DEFAULT_STABILITY_STEPS,
};
use hopsim::setting::{self, Axes};
use hopsim::shard::{Manifest, Shard};
use hopsim::stance::Dynamics;
use hopsim::table::{Table, Value};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The options of `hopsim stability`.
#[derive(Debug, Clone)]
pub struct Options {
    /// Scenario file (TOML); its `[stability]` table gives the default grid.
    pub scenario: PathBuf,
    /// Override a scenario key: KEY=VALUE with a dotted key (`leg.k_kn_per_m=25`), VALUE
    /// read as TOML (else as a string); repeatable, applied in order after the file.
    pub set: Vec<String>,
    /// Stance dynamics or `all`; default: the scenario's
    /// `simulation.dynamics`.
    pub dynamics: Option<DynamicsChoice>,
    /// The grid's axes.
    pub axes: GridAxes,
    /// Swing-leg retraction axis A:B:N in deg/s, in place of the stiffness axis (at the
    /// scenario's stiffness; the angle axis is the angle at the apex).
    pub retraction_deg_s: Option<String>,
    /// The bipedal model: a system-energy axis A:B:N in J in place of the stiffness axis.
    pub energy_j: Option<String>,
    /// Steps a run must survive (default: `stability.steps`, or 24).
    pub steps: Option<usize>,
    /// What to compute (default: `stability.criterion`, or both).
    pub criterion: Option<Criterion>,
    /// Start apex speeds A:B in m/s of `--criterion min-speed` (default 1:15).
    pub speed_range: Option<String>,
    /// Write no plots (CSV only).
    pub no_plots: bool,
    /// Output folder; results go to DIR/NAME/, NAME being the scenario's name.
    pub out: PathBuf,
    /// How the sweep reports its progress.
    pub report: ProgressOptions,
    /// Largest number of evaluations of the apex map the sweep may take (estimated: cells x
    /// steps, plus about 100 per cell for fixed points, 1000 for min-speed).
    pub max_work: f64,
    /// Print the summary as JSON on stdout.
    pub json: bool,
    /// Compute only shard I of N (1-based) of the cells, or `slurm` for the shard of this
    /// Slurm array task; writes part files and a manifest for `hopsim merge`.
    pub shard: Option<String>,
    /// How the figures are sized and written.
    pub figure: FigureOptions,
}

/// The grid from the command line and the scenario's `[stability]` table; every error names
/// the flag or key concerned.
fn resolve_grid(a: &Options, s: &Scenario) -> Result<StabilityGrid, CommandError> {
    // A retraction axis stands in for the stiffness axis: a placeholder stiffness axis of as
    // many values (the cells' stiffness is the scenario's, see `retraction_axis`).
    let placeholder = retraction_axis(a, s)?.map(|r| match r.count {
        1 => "1:1:1".to_string(),
        n => format!("1:2:{n}"),
    });
    let flags = AxisFlags {
        k_kn: a.axes.k_kn.as_deref(),
        big_k: a.axes.big_k.as_deref().or(placeholder.as_deref()),
        alpha0_deg: a.axes.alpha0_deg.as_deref(),
        alpha: a.axes.alpha.as_deref(),
    };
    let ResolvedAxes {
        stiffness,
        mut k_name,
        angle,
        a_name,
    } = resolve_axes(flags, s)?;
    if placeholder.is_some() {
        k_name = "--retraction-deg-s".to_string();
    }
    let file = s.source.display();
    let table = s.stability.as_ref();
    let steps = a
        .steps
        .or(table.map(|g| g.steps))
        .unwrap_or(DEFAULT_STABILITY_STEPS);
    let criterion = a
        .criterion
        .or(table.map(|g| g.criterion))
        .unwrap_or_default();
    StabilityGrid::new(stiffness, angle, steps, criterion).map_err(|e| {
        let what = if matches!(e, GridError::Steps { .. }) {
            if a.steps.is_some() {
                "--steps".to_string()
            } else {
                format!("{file}: stability.steps")
            }
        } else {
            format!("{k_name} x {a_name}")
        };
        bad(&what, e)
    })
}

/// `--retraction-deg-s A:B:N` (deg/s, finite), not with the deadbeat policy.
fn retraction_axis(a: &Options, s: &Scenario) -> Result<Option<Range>, CommandError> {
    let Some(text) = &a.retraction_deg_s else {
        return Ok(None);
    };
    let r = parse_range("--retraction-deg-s", text).map_err(bad_range)?;
    if !(r.from.is_finite() && r.to.is_finite()) {
        return Err(bad(
            "--retraction-deg-s",
            format!(
                "expected finite rates in deg/s, got {:?}",
                hopsim::export::cut_text(text)
            ),
        ));
    }
    if s.leg_control.policy(&s.body).kind() == PolicyKind::Deadbeat {
        return Err(bad(
            "--retraction-deg-s",
            format!(
                "applies to leg.policy = \"fixed\" or \"retraction\"; {} has \"deadbeat\"",
                s.source.display()
            ),
        ));
    }
    if a.shard.is_some() {
        return Err(bad(
            "--retraction-deg-s",
            "cannot be sharded (--shard): run the chart whole",
        ));
    }
    Ok(Some(r))
}

/// `--speed-range A:B` (m/s, `0 < A < B`), only with the `min-speed` criterion.
fn speed_range(a: &Options, criterion: Criterion) -> Result<(f64, f64), CommandError> {
    let Some(text) = &a.speed_range else {
        return Ok(MinSpeedMeasure::DEFAULT_SPEED_RANGE_M_S);
    };
    if criterion != Criterion::MinSpeed {
        return Err(CommandError::input(anyhow!(
            "--speed-range: applies only to --criterion min-speed (the criterion is {criterion})"
        )));
    }
    let parts: Vec<&str> = text.split(':').collect();
    let nums: Option<Vec<f64>> = parts.iter().map(|p| p.trim().parse::<f64>().ok()).collect();
    match nums.as_deref() {
        Some(&[lo, hi]) if lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi => Ok((lo, hi)),
        _ => Err(CommandError::input(anyhow!(
            "--speed-range: expected A:B, start apex speeds in m/s with 0 < A < B, got {:?}",
            hopsim::export::cut_text(text)
        ))),
    }
}

#[derive(Serialize)]
struct GridSummary {
    #[serde(flatten)]
    axes: GridAxesSummary,
    steps: usize,
    criterion: &'static str,
    stable_rule: &'static str,
    /// Criterion `min-speed`: the start apex speeds, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    speed_range_m_s: Option<(f64, f64)>,
}

#[derive(Serialize)]
struct DynamicsSummary {
    cells: usize,
    stable_cells: usize,
    /// `null` when steps were not computed.
    survived_cells: Option<usize>,
    /// `null` when fixed points were not computed.
    fixed_point_cells: Option<usize>,
    /// Criterion `min-speed`: cells with a stable speed in the range, and the lowest and
    /// highest such speed over the grid (m/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    min_speed: Option<SpeedTally>,
    /// Criterion `full-state`: cells with a stable full-state fixed point.
    #[serde(skip_serializing_if = "Option::is_none")]
    full_state_cells: Option<usize>,
    /// Only for non-numerical dynamics; `null` when the numerical one was not swept.
    #[serde(skip_serializing_if = "Option::is_none")]
    iou_with_numerical: Option<Option<f64>>,
    /// Why the approximate stance has no stable region (only for it).
    #[serde(skip_serializing_if = "Option::is_none")]
    note: Option<&'static str>,
    csv: PathBuf,
}

#[derive(Serialize)]
struct Summary {
    scenario: String,
    /// System energy of the start apex (units of `m g l0`).
    energy: f64,
    start_apex_height_m: f64,
    start_apex_speed_m_s: f64,
    grid: GridSummary,
    out_dir: PathBuf,
    dynamics: BTreeMap<&'static str, DynamicsSummary>,
}

/// What one dynamics' sweep gave.
type Swept = SweepResult<<CriterionMeasure as Measure>::Output>;

/// Evaluations of the apex map a sweep of `grid` with `criterion` takes, about.
fn sweep_work(grid: &StabilityGrid, dynamics: usize) -> (f64, String) {
    let (per_cell, parts) = grid.criterion.cell_work(grid.steps);
    let cells = grid.cells() as f64 * dynamics as f64;
    (
        cells * per_cell,
        format!("{} cells x {dynamics} dynamics x ({parts})", grid.cells()),
    )
}

/// Sweeps the grid for each dynamics (or one shard of its cells), writes the files and prints
/// the summary.
pub fn execute(o: Options) -> Result<(), CommandError> {
    let mut outputs = Outputs::new();
    let result = execute_with(&o, &mut outputs);
    outputs.finish(result)
}

fn execute_with(a: &Options, outputs: &mut Outputs) -> Result<(), CommandError> {
    let style = a.figure.style()?;
    let s = load_scenario(&a.scenario, &a.set)?;
    if let Some(setup) = super::common::bipedal::setup(&s) {
        return bipedal::execute(a, &s, setup?, outputs, &style);
    }
    if a.energy_j.is_some() {
        return Err(bad(
            "--energy-j",
            "an energy axis is the bipedal model's (simulation.model = \"bipedal\"); the one-leg model's energy is set by its start apex",
        ));
    }
    let grid = resolve_grid(a, &s)?;
    let shard = shard_arg(a.shard.as_deref())?;
    let dynamics = DynamicsChoice::resolve_for(a.dynamics, &s)?;
    let (work, how) = sweep_work(&grid, dynamics.len());
    check_work("this sweep", &how, work, a.max_work)?;
    let dir = a.out.join(&s.name);
    outputs.prepare(&dir)?;
    let rates = retraction_axis(a, &s)?;
    let mut axes = Axes::new(&grid, &s.body);
    let opts = SweepOptions::new(s.start_apex()).with_policy(s.leg_policy());
    let speeds = speed_range(a, grid.criterion)?;
    let mut measure = CriterionMeasure::new(grid.criterion, grid.steps);
    measure.min_speed = MinSpeedMeasure::new(&s.body, speeds);
    let plots = s.plots && !a.no_plots;

    if let Some(shard) = shard {
        return write_shard(outputs, a, &s, &grid, &dynamics, shard, &dir, speeds, plots);
    }

    let mut results: Vec<(Dynamics, Swept, CriterionTally)> = Vec::new();
    let mut tables = Vec::new();
    for &d in &dynamics {
        let bar = Bar::new(a.report, grid.cells(), d);
        if let Some(r) = &rates {
            // The scenario's stiffness, resolved for this dynamics (symmetric: its own K*).
            let k = setting::MapSetting::of(&s, d)
                .map_err(CommandError::input)?
                .k;
            axes = Axes::new(&grid, &s.body).with_retraction(r.values(), k, &s.body);
        }
        let policies = axes.column_policies(opts.policy, &s.body);
        let model = setting::stance(&s, d);
        let r = apex::sweep_policies(model, &axes.grid(), &policies, &opts, &measure, &bar);
        let t = cells_table(&axes, 0, &r.cells, &measure, &s.body);
        tables.push((d, csv_table(&t).map_err(CommandError::runtime)?));
        // The summary's counts, from the same table, by column name.
        results.push((d, r, measure.tally(&t)));
    }
    // (With a retraction axis the dynamics differ in their stiffness only, not in the axes
    // the figures draw.)
    let settings = FigureSettings::new(&s, &grid, speeds, rates);
    write_outputs_styled(
        outputs,
        &dir,
        &settings,
        &axes,
        &measure,
        &tables,
        plots.then_some(&style),
    )?;

    let mut summary = summarize(&s, &grid, &measure, &dir, &results);
    if let Some(r) = &settings.retraction_deg_s {
        summary.grid.axes.stiffness_axis = "retraction_deg_s";
        summary.grid.axes.stiffness = r.to_string();
    }
    if a.json {
        let bytes = json_bytes(&summary).map_err(CommandError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        println!(
            "{}: {} x {} = {} cells ({} {}, {} {}), {} steps, criterion {}; stable: {}",
            s.name,
            summary.grid.axes.k_values,
            summary.grid.axes.angle_values,
            summary.grid.axes.cells,
            summary.grid.axes.stiffness_axis,
            summary.grid.axes.stiffness,
            summary.grid.axes.angle_axis,
            summary.grid.axes.angle,
            grid.steps,
            grid.criterion,
            summary.grid.stable_rule
        );
        for (d, _, _) in &results {
            let x = &summary.dynamics[d.name()];
            let mut line = format!("  {d}: {} stable cells", x.stable_cells);
            if let Some(n) = x.survived_cells {
                line.push_str(&format!(", {n} survived {} steps", grid.steps));
            }
            if let Some(n) = x.fixed_point_cells {
                line.push_str(&format!(", {n} with a stable fixed point"));
            }
            if let Some(m) = &x.min_speed {
                if let (Some(lo), Some(hi)) = (m.min_stable_speed_m_s, m.max_stable_speed_m_s) {
                    line.push_str(&format!(", stable from {lo:.3} to {hi:.3} m/s"));
                }
            }
            if let Some(n) = x.full_state_cells {
                line.push_str(&format!(", {n} with a stable full-state fixed point"));
            }
            if let Some(Some(iou)) = x.iou_with_numerical {
                line.push_str(&format!("; IoU with numerical {iou:.3}"));
            }
            println!("{line}");
        }
        println!("results in {}", dir.display());
    }
    Ok(())
}

/// `--shard I/N`: sweeps the shard's cells and writes its parts and manifest.
#[allow(clippy::too_many_arguments)]
fn write_shard(
    outputs: &Outputs,
    a: &Options,
    s: &Scenario,
    grid: &StabilityGrid,
    dynamics: &[Dynamics],
    shard: Shard,
    dir: &Path,
    speeds: (f64, f64),
    plots: bool,
) -> Result<(), CommandError> {
    let overlay =
        Overlay::from_file(&a.scenario, &overrides(&a.set)?).map_err(CommandError::input)?;
    let mut scenario = s.clone();
    scenario.source = PathBuf::new();
    let settings = ShardSettings {
        scenario,
        grid: *grid,
        speed_range_m_s: speeds,
        plots,
    };
    let (axes, measure) = settings.axes_and_measure();
    let range = shard.cells(grid.cells());
    let opts = SweepOptions::new(s.start_apex()).with_policy(s.leg_policy());
    let mut files = Vec::new();
    for &d in dynamics {
        let bar = Bar::new(a.report, range.len(), d);
        let cells = apex::sweep::sweep_range(
            setting::stance(s, d),
            &axes.grid(),
            &opts,
            &measure,
            range.clone(),
            &bar,
        );
        let t = cells_table(&axes, range.start, &cells, &measure, &s.body);
        files.push((
            format!("stability_{d}.csv"),
            csv_table(&t).map_err(CommandError::runtime)?,
        ));
    }
    let (k_key, a_key) = axis_keys(&grid.stiffness, &grid.angle);
    let run = RunInfo {
        command: "stability",
        scenario: s.name.clone(),
        scenario_hash: overlay.content_hash(),
        criterion: grid.criterion.name().to_string(),
        dynamics: dynamics.iter().map(|d| d.name().to_string()).collect(),
        grid: serde_json::json!({
            format!("stability.{k_key}"): grid.stiffness.range().to_string(),
            format!("stability.{a_key}"): grid.angle.range().to_string(),
            "steps": grid.steps,
        }),
        cells: grid.cells(),
        output_format: "csv",
        settings: serde_json::to_value(&settings).map_err(CommandError::runtime)?,
    };
    let manifest = write_part(outputs, dir, "stability", &run, shard, &files)?;
    if a.json {
        let bytes = json_bytes(&manifest).map_err(CommandError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        println!(
            "{}: shard {shard} of the {} cells: cells {}..{}, in {}",
            s.name,
            grid.cells(),
            range.start,
            range.end,
            dir.join(Manifest::file_name("stability", &shard)).display()
        );
    }
    Ok(())
}

/// The table of the cells `first..` of a stability grid: `k_kn_per_m`, `K`, `alpha0_deg`,
/// `alpha_rad`, the measure's columns and `in_stable_region` (the measure's rule); with a
/// retraction axis also `retraction_deg_s`, last.
fn cells_table(
    axes: &Axes,
    first: usize,
    cells: &[apex::sweep::Cell<<CriterionMeasure as Measure>::Output>],
    measure: &CriterionMeasure,
    body: &hopsim::model::Body,
) -> Table {
    let nk = axes.k_values.len();
    let mut t = Table::new(
        ["k_kn_per_m", "K", "alpha0_deg", "alpha_rad"]
            .into_iter()
            .chain(measure.columns())
            .chain(["in_stable_region"])
            .chain(axes.retraction_deg_s.as_ref().map(|_| "retraction_deg_s")),
    );
    for (n, cell) in cells.iter().enumerate() {
        let i = first + n;
        let (ia, ik) = (i / nk, i % nk);
        let mut row: Vec<Value> = vec![
            axes.k_kn[ik].into(),
            axes.k_values[ik].into(),
            axes.alpha0_deg[ia].into(),
            axes.alpha_values[ia].into(),
        ];
        measure.values(&cell.output, body, &mut row);
        row.push(measure.stable(&cell.output).unwrap_or(false).into());
        if let Some(rates) = &axes.retraction_deg_s {
            row.push(rates[ik].into());
        }
        t.rows.push(row);
    }
    t
}

fn summarize(
    s: &Scenario,
    g: &StabilityGrid,
    measure: &CriterionMeasure,
    dir: &Path,
    results: &[(Dynamics, Swept, CriterionTally)],
) -> Summary {
    let numerical = results
        .iter()
        .find(|(d, _, _)| *d == Dynamics::reference())
        .map(|(_, r, _)| r.stable_mask(measure));
    let start = s.start_apex();
    let v = s.body.speed_scale();
    Summary {
        scenario: s.name.clone(),
        energy: start.energy(),
        start_apex_height_m: start.height * s.body.leg_length_m,
        start_apex_speed_m_s: start.speed * v,
        grid: GridSummary {
            axes: GridAxesSummary::of(g),
            steps: g.steps,
            criterion: g.criterion.name(),
            stable_rule: measure.rule(),
            speed_range_m_s: (g.criterion.part() == Part::MinSpeed)
                .then_some(measure.min_speed.speed_range_m_s),
        },
        out_dir: dir.to_path_buf(),
        dynamics: results
            .iter()
            .map(|(d, r, tally)| {
                let mask = r.stable_mask(measure);
                let count = |m: &[bool]| m.iter().filter(|&&x| x).count();
                let x = DynamicsSummary {
                    cells: r.cells.len(),
                    stable_cells: count(&mask),
                    survived_cells: tally.survived_cells,
                    fixed_point_cells: tally.fixed_point_cells,
                    min_speed: tally.min_speed,
                    full_state_cells: tally.full_state_cells,
                    iou_with_numerical: d
                        .is_approximation()
                        .then(|| numerical.as_ref().map(|n| mask_iou(n, &mask))),
                    note: d.stability_note(),
                    csv: dir.join(format!("stability_{d}.csv")),
                };
                (d.name(), x)
            })
            .collect(),
    }
}
