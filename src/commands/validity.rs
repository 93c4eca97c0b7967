//! `hopsim validity`: validity maps of the approximate stance models. Sweeps a (stiffness,
//! angle of attack) grid at a scenario's system energy with
//! [`hopsim::apex::validity::ValidityMeasure`] (each approximate model against the numerical
//! map); writes one CSV and one figure of heat maps per model, and prints a summary.

use super::common::axes::{resolve_axes, GridAxes, GridAxesSummary, ResolvedAxes};
use super::common::dynamics::DynamicsChoice;
use super::common::error::{bad, CommandError};
use super::common::figures::validity::{heat_maps, Cells, FigureSettings, FIGURE_SETTINGS};
use super::common::output::Outputs;
use super::common::progress::{Bar, ProgressOptions};
use super::common::scenario::load_scenario;
use super::common::style::FigureOptions;
use anyhow::anyhow;
use hopsim::apex::validity::{
    ValidityMeasure, ValidityOutput, ValiditySummary, DEFAULT_MAP_POINTS,
};
use hopsim::apex::{self, SweepOptions, SweepResult};
use hopsim::choice::list_or;
use hopsim::export::{csv_table, json_bytes};
use hopsim::plot::{self, Figure};
use hopsim::scenario::{Criterion, Scenario, StabilityGrid, DEFAULT_STABILITY_STEPS};
use hopsim::setting::{self, Axes};
use hopsim::stance::{Dynamics, Stance};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The options of `hopsim validity`.
#[derive(Debug, Clone)]
pub struct Options {
    /// Scenario file (TOML); its `[stability]` table gives the default grid.
    pub scenario: PathBuf,
    /// Override a scenario key: KEY=VALUE with a dotted key (`leg.k_kn_per_m=25`), VALUE
    /// read as TOML (else as a string); repeatable, applied in order after the file.
    pub set: Vec<String>,
    /// Approximate stance dynamics or `all` (every one but numerical, the reference); default: all.
    pub dynamics: Option<DynamicsChoice>,
    /// The grid's axes.
    pub axes: GridAxes,
    /// Output folder; results go to DIR/NAME/, NAME being the scenario's name.
    pub out: PathBuf,
    /// Print the summary as JSON on stdout.
    pub json: bool,
    /// Write no plots (CSV only).
    pub no_plots: bool,
    /// How the sweep reports its progress.
    pub report: ProgressOptions,
    /// How the figures are sized and written.
    pub figure: FigureOptions,
}

/// The approximate dynamics: every approximation of the reference (the registry's role).
fn approximate_dynamics() -> Vec<Dynamics> {
    Dynamics::ALL
        .iter()
        .copied()
        .filter(|d| d.is_approximation())
        .collect()
}

/// The dynamics asked for (default: all approximate ones); the numerical one is the reference.
fn resolve_dynamics(choice: Option<DynamicsChoice>) -> Result<Vec<Dynamics>, CommandError> {
    match choice {
        None | Some(DynamicsChoice::All) => Ok(approximate_dynamics()),
        Some(DynamicsChoice::One(d)) if !d.is_approximation() => {
            let mut names: Vec<&str> = approximate_dynamics().iter().map(|d| d.name()).collect();
            names.push("all");
            let what = if d == Dynamics::reference() {
                "the reference of the validity maps"
            } else {
                "not an approximation of the reference"
            };
            Err(bad(
                "--dynamics",
                format!("{d} is {what}; expected {}", list_or(&names)),
            ))
        }
        Some(DynamicsChoice::One(d)) => Ok(vec![d]),
    }
}

/// The grid from the command line and the scenario's `[stability]` table.
fn resolve_grid(a: &Options, s: &Scenario) -> Result<StabilityGrid, CommandError> {
    let flags = a.axes.flags();
    let ResolvedAxes {
        stiffness,
        k_name,
        angle,
        a_name,
    } = resolve_axes(flags, s)?;
    StabilityGrid::new(
        stiffness,
        angle,
        DEFAULT_STABILITY_STEPS,
        Criterion::FixedPoints,
    )
    .map_err(|e| bad(&format!("{k_name} x {a_name}"), e))
}

#[derive(Serialize)]
struct DynamicsSummary {
    cells: usize,
    numerical_stable_cells: usize,
    stable_cells: usize,
    stability_disagree_cells: usize,
    iou_with_numerical: f64,
    max_rel_err_map: Option<f64>,
    max_rel_err_map_in_numerical_stable_region: Option<f64>,
    max_abs_fixed_point_err_m: Option<f64>,
    max_abs_slope_err: Option<f64>,
    paper_33_cells: usize,
    max_rel_err_map_where_paper_33_holds: Option<f64>,
    paper_34_cells: usize,
    csv: PathBuf,
}

#[derive(Serialize)]
struct Summary {
    scenario: String,
    /// System energy of the start apex (units of `m g l0`).
    energy: f64,
    start_apex_height_m: f64,
    start_apex_speed_m_s: f64,
    reference: &'static str,
    map_points: usize,
    fixed_point_scan_points: usize,
    grid: GridAxesSummary,
    out_dir: PathBuf,
    dynamics: BTreeMap<&'static str, DynamicsSummary>,
}

/// What one dynamics' sweep gave.
type Swept = SweepResult<ValidityOutput>;

/// Sweeps the grid for each approximate dynamics against the numerical one, writes the files
/// and prints the summary.
pub fn execute(o: Options) -> Result<(), CommandError> {
    let mut outputs = Outputs::new();
    let result = execute_with(&o, &mut outputs);
    outputs.finish(result)
}

fn execute_with(a: &Options, outputs: &mut Outputs) -> Result<(), CommandError> {
    let style = a.figure.style()?;
    let dynamics = resolve_dynamics(a.dynamics)?;
    let s = load_scenario(&a.scenario, &a.set)?;
    super::common::bipedal::one_leg_only(&s, "validity")?;
    if !s.law.is_linear() {
        return Err(CommandError::input(anyhow!(
            "{}: leg.law = \"{}\": validity compares the closed-form stances with the \
             integrated one, and the closed forms are derived for the linear leg only; for \
             this leg use stability, sweep or fixed-points (numerical dynamics)",
            s.source.display(),
            s.law.name()
        )));
    }
    let grid = resolve_grid(a, &s)?;
    let dir = a.out.join(&s.name);
    outputs.prepare(&dir)?;
    let axes = Axes::new(&grid, &s.body);
    let opts = SweepOptions::new(s.start_apex());
    let reference = setting::numerical_stance(&s);

    let mut results: Vec<(Dynamics, ValidityMeasure<Stance>, Swept)> = Vec::new();
    for &d in &dynamics {
        let measure = ValidityMeasure::new(setting::stance(&s, d));
        let bar = Bar::new(a.report, grid.cells(), d);
        let r = apex::sweep(reference, &axes.grid(), &opts, &measure, &bar);
        results.push((d, measure, r));
    }

    let settings = FigureSettings {
        scenario: Scenario {
            source: PathBuf::new(),
            ..s.clone()
        },
        grid,
    };
    outputs.write(
        &dir,
        FIGURE_SETTINGS,
        &json_bytes(&settings).map_err(CommandError::runtime)?,
    )?;
    let plots = s.plots && !a.no_plots;
    for (d, measure, r) in &results {
        outputs.write(
            &dir,
            &format!("validity_{d}.csv"),
            &csv_table(&axes.sweep_table(r, measure, &s.body)).map_err(CommandError::runtime)?,
        )?;
        if plots {
            let l0 = s.body.leg_length_m;
            let cells = Cells {
                numerical: r
                    .cells
                    .iter()
                    .map(|c| c.output.numerical.is_some())
                    .collect(),
                model: r.cells.iter().map(|c| c.output.model.is_some()).collect(),
                max_rel_err_map: r.cells.iter().map(|c| c.output.map.max_rel_err).collect(),
                fixed_point_err_m: r
                    .cells
                    .iter()
                    .map(|c| c.output.fixed_point_err().map(|e| e * l0))
                    .collect(),
                slope_err: r.cells.iter().map(|c| c.output.slope_err()).collect(),
            };
            let fig = heat_maps(&s, &axes, *d, &cells);
            plot::save_styled(
                &Figure::Heats(fig),
                &outputs.staged(&dir).join(format!("validity_{d}")),
                &style,
            )
            .map_err(CommandError::runtime)?;
        }
    }

    let summary = summarize(&s, &grid, &dir, &results);
    if a.json {
        let bytes = json_bytes(&summary).map_err(CommandError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        print_summary(&s, &summary);
    }
    Ok(())
}

/// A relative error in percent, `-` when absent.
fn pct(v: Option<f64>) -> String {
    v.map_or("-".into(), |e| format!("{:.3} %", 100.0 * e))
}

fn print_summary(s: &Scenario, summary: &Summary) {
    let g = &summary.grid;
    let numerical = summary
        .dynamics
        .values()
        .next()
        .map_or(0, |x| x.numerical_stable_cells);
    println!(
        "{}: {} x {} = {} cells ({} {}, {} {}), P_e compared at {} heights per cell; \
         numerical stable region (stable fixed point): {} cells",
        s.name,
        g.k_values,
        g.angle_values,
        g.cells,
        g.stiffness_axis,
        g.stiffness,
        g.angle_axis,
        g.angle,
        summary.map_points,
        numerical
    );
    for (d, x) in &summary.dynamics {
        println!(
            "  {d}: {} stable cells, IoU with numerical {:.3}, {} cells disagree on stability; \
             largest map error {} ({} in the numerical stable region); stable fixed point \
             within {} m, slope within {}; paper (33) holds in {} cells (largest map error \
             there {}), (34) in {}",
            x.stable_cells,
            x.iou_with_numerical,
            x.stability_disagree_cells,
            pct(x.max_rel_err_map),
            pct(x.max_rel_err_map_in_numerical_stable_region),
            x.max_abs_fixed_point_err_m
                .map_or("-".into(), |e| format!("{e:.4}")),
            x.max_abs_slope_err
                .map_or("-".into(), |e| format!("{e:.3}")),
            x.paper_33_cells,
            pct(x.max_rel_err_map_where_paper_33_holds),
            x.paper_34_cells
        );
    }
    println!("results in {}", summary.out_dir.display());
}

fn summarize(
    s: &Scenario,
    g: &StabilityGrid,
    dir: &Path,
    results: &[(Dynamics, ValidityMeasure<Stance>, Swept)],
) -> Summary {
    let start = s.start_apex();
    let l0 = s.body.leg_length_m;
    Summary {
        scenario: s.name.clone(),
        energy: start.energy(),
        start_apex_height_m: start.height * l0,
        start_apex_speed_m_s: start.speed * s.body.speed_scale(),
        reference: Dynamics::reference().name(),
        map_points: DEFAULT_MAP_POINTS,
        fixed_point_scan_points: results
            .first()
            .map_or(0, |(_, m, _)| m.fixed_points.options.scan_points),
        grid: GridAxesSummary::of(g),
        out_dir: dir.to_path_buf(),
        dynamics: results
            .iter()
            .map(|(d, _, r)| {
                let v = ValiditySummary::of(r);
                let x = DynamicsSummary {
                    cells: v.cells,
                    numerical_stable_cells: v.numerical_stable_cells,
                    stable_cells: v.stable_cells,
                    stability_disagree_cells: v.stability_disagree_cells,
                    iou_with_numerical: v.iou_with_numerical,
                    max_rel_err_map: v.max_rel_err_map,
                    max_rel_err_map_in_numerical_stable_region: v
                        .max_rel_err_map_in_numerical_stable_region,
                    max_abs_fixed_point_err_m: v.max_abs_fixed_point_err.map(|e| e * l0),
                    max_abs_slope_err: v.max_abs_slope_err,
                    paper_33_cells: v.paper_33_cells,
                    max_rel_err_map_where_paper_33_holds: v.max_rel_err_map_where_paper_33_holds,
                    paper_34_cells: v.paper_34_cells,
                    csv: dir.join(format!("validity_{d}.csv")),
                };
                (d.name(), x)
            })
            .collect(),
    }
}
