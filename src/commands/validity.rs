//! `hopsim validity`: validity maps of the approximate stance models. Sweeps a (stiffness,
//! angle of attack) grid at a scenario's system energy with
//! [`hopsim::apex::validity::ValidityMeasure`] (each approximate model against the numerical
//! map); writes one CSV and one figure of heat maps per model, and prints a summary.

use super::return_map::dynamics_color;
use super::stability::{bad, resolve_axes, AxisFlags, Bar, GridAxesSummary, ResolvedAxes};
use crate::cli::{CliError, DynamicsChoice, ValidityArgs};
use crate::commands::{prepare, write};
use hopsim::apex::validity::{
    paper_33_boundary, paper_34_crossings, ValidityMeasure, ValidityOutput, ValiditySummary,
    DEFAULT_MAP_POINTS,
};
use hopsim::apex::{self, SweepOptions, SweepResult};
use hopsim::choice::list_or;
use hopsim::export::{csv_table, json_bytes};
use hopsim::model::{alpha_from_horizontal_deg, Apex};
use hopsim::plot::{self, mask_outline, Figure, HeatMap, Heatmaps, Series};
use hopsim::scenario::{Criterion, Scenario, StabilityGrid, DEFAULT_STABILITY_STEPS};
use hopsim::setting::{self, Axes};
use hopsim::stance::{Dynamics, Stance};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The approximate dynamics: every approximation of the reference (the registry's role).
fn approximate_dynamics() -> Vec<Dynamics> {
    Dynamics::ALL
        .iter()
        .copied()
        .filter(|d| d.is_approximation())
        .collect()
}

/// The dynamics asked for (default: all approximate ones); the numerical one is the reference.
fn resolve_dynamics(choice: Option<DynamicsChoice>) -> Result<Vec<Dynamics>, CliError> {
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
fn resolve_grid(a: &ValidityArgs, s: &Scenario) -> Result<StabilityGrid, CliError> {
    let flags = AxisFlags {
        k_kn: a.axes.k_kn.as_deref(),
        big_k: a.axes.big_k.as_deref(),
        alpha0_deg: a.axes.alpha0_deg.as_deref(),
        alpha: a.axes.alpha.as_deref(),
    };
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

pub fn execute(a: &ValidityArgs) -> Result<(), CliError> {
    let style = a.figure.style()?;
    let dynamics = resolve_dynamics(a.dynamics)?;
    let s = Scenario::from_file(&a.scenario).map_err(CliError::input)?;
    let grid = resolve_grid(a, &s)?;
    let dir = a.out.join(&s.name);
    prepare(&dir)?;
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
    write(
        &dir,
        FIGURE_SETTINGS,
        &json_bytes(&settings).map_err(CliError::runtime)?,
    )?;
    let plots = s.plots && !a.no_plots;
    for (d, measure, r) in &results {
        write(
            &dir,
            &format!("validity_{d}.csv"),
            &csv_table(&axes.sweep_table(r, measure, &s.body)).map_err(CliError::runtime)?,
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
                &crate::commands::staged(&dir).join(format!("validity_{d}")),
                &style,
            )
            .map_err(CliError::runtime)?;
        }
    }

    let summary = summarize(&s, &grid, &dir, &results);
    if a.json {
        let bytes = json_bytes(&summary).map_err(CliError::runtime)?;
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

/// The setting of the figures, for their subtitle.
fn setting_line(s: &Scenario) -> String {
    format!(
        "{}; against the numerical stance",
        super::stability::setting(s)
    )
}

/// Colour of the paper's validity lines.
const PAPER_LINE: (u8, u8, u8) = (255, 0, 255);

/// Angle-axis values (in the axis's unit) to angles from the vertical, rad.
fn alpha_of(axes: &Axes, a: f64) -> f64 {
    if axes.physical.1 {
        alpha_from_horizontal_deg(a)
    } else {
        a
    }
}

/// The paper's conditions as lines on the map: (33)'s boundary stiffness along the angle
/// axis, and (34)'s boundaries (horizontal lines) where they cross the angle range.
fn paper_lines(s: &Scenario, axes: &Axes, start: Apex) -> Vec<Series> {
    let (a_lo, a_hi) = (axes.a_axis[0], axes.a_axis[axes.a_axis.len() - 1]);
    let n = 400;
    let a_values: Vec<f64> = (0..n)
        .map(|i| a_lo + (a_hi - a_lo) * i as f64 / (n - 1) as f64)
        .collect();
    let alphas: Vec<f64> = a_values.iter().map(|&a| alpha_of(axes, a)).collect();
    let to_x = |k: f64| {
        if axes.physical.0 {
            s.body.physical_stiffness(k) / 1000.0
        } else {
            k
        }
    };
    let points = paper_33_boundary(start, &alphas)
        .into_iter()
        .zip(&a_values)
        .map(|(k, &a)| k.map_or((f64::NAN, f64::NAN), |k| (to_x(k), a)))
        .collect();
    let mut lines = vec![Series::dashed(
        "paper (33): V_Y = V_X^2 / sqrt(K) (holds to the right)",
        points,
    )
    .with_color(PAPER_LINE)];
    let (al0, al1) = (alphas[0].min(alphas[n - 1]), alphas[0].max(alphas[n - 1]));
    let (x0, x1) = (axes.k_axis[0], axes.k_axis[axes.k_axis.len() - 1]);
    let mut crossing = Vec::new();
    for alpha in paper_34_crossings(start, (al0, al1), 400) {
        let a = if axes.physical.1 {
            hopsim::model::alpha0_deg_from_vertical(alpha)
        } else {
            alpha
        };
        if !crossing.is_empty() {
            crossing.push((f64::NAN, f64::NAN));
        }
        crossing.extend([(2.0 * x0 - x1, a), (2.0 * x1 - x0, a)]);
    }
    if !crossing.is_empty() {
        lines.push(Series::dashed("paper (34) boundary", crossing).with_color((255, 255, 0)));
    }
    lines
}

/// What the figures need besides the CSVs, written beside them as [`FIGURE_SETTINGS`] so that
/// `hopsim plot validity_D.csv` redraws them.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub(crate) struct FigureSettings {
    /// The scenario (with its `--set` overrides; without its file's path).
    pub scenario: Scenario,
    /// The grid.
    pub grid: StabilityGrid,
}

/// The file name of the [`FigureSettings`] beside the validity CSVs.
pub(crate) const FIGURE_SETTINGS: &str = "validity_figure.json";

/// What the figures of one dynamics draw, per cell in the order of the CSV's rows.
pub(crate) struct Cells {
    /// The numerical map has a stable fixed point.
    pub numerical: Vec<bool>,
    /// The model's map has one.
    pub model: Vec<bool>,
    /// `max_rel_err_map`.
    pub max_rel_err_map: Vec<Option<f64>>,
    /// `fixed_point_err_m`.
    pub fixed_point_err_m: Vec<Option<f64>>,
    /// `slope_err`.
    pub slope_err: Vec<Option<f64>>,
}

/// The errors of one dynamics' map as heat maps (log10), with the numerical and the model's
/// stable regions outlined and the paper's conditions drawn.
pub(crate) fn heat_maps(s: &Scenario, axes: &Axes, d: Dynamics, r: &Cells) -> Heatmaps {
    let (numerical, model) = (&r.numerical, &r.model);
    let mut overlay = Series::outline_with_halo(
        "numerical stable region",
        &mask_outline(&axes.k_axis, &axes.a_axis, numerical),
    )
    .to_vec();
    overlay.extend([{
        let mut o = Series::segments(
            format!("{d} stable region"),
            &mask_outline(&axes.k_axis, &axes.a_axis, model),
        )
        .with_color(dynamics_color(d));
        o.width = 2;
        o
    }]);
    overlay.extend(paper_lines(s, axes, s.start_apex()));
    let base = HeatMap {
        x_label: axes.x_label().into(),
        y_label: axes.y_label().into(),
        x_values: axes.k_axis.clone(),
        y_values: axes.a_axis.clone(),
        overlay,
        ..Default::default()
    };
    let log = |v: &[Option<f64>]| -> Vec<Option<f64>> {
        v.iter().map(|v| v.map(|v| v.abs().log10())).collect()
    };
    let both = r.fixed_point_err_m.iter().any(|e| e.is_some());
    let fp_title = |what: &str| {
        if both {
            format!("stable fixed point: {what} error")
        } else {
            format!("stable fixed point: {what} error (no cell where both have one)")
        }
    };
    let maps = vec![
        HeatMap {
            title: "largest relative error of P_e over the admissible range".into(),
            values: log(&r.max_rel_err_map),
            colorbar_label: "log10 max |P~(y) - P(y)| / P(y)".into(),
            missing_label: "P_e not comparable (undefined for one)".into(),
            ..base.clone()
        },
        HeatMap {
            title: fp_title("height"),
            values: log(&r.fixed_point_err_m),
            colorbar_label: "log10 |y~* - y*| (m)".into(),
            missing_label: "no stable fixed point for one or both".into(),
            ..base.clone()
        },
        HeatMap {
            title: fp_title("slope"),
            values: log(&r.slope_err),
            colorbar_label: "log10 |P~'(y~*) - P'(y*)|".into(),
            missing_label: "no stable fixed point for one or both".into(),
            ..base
        },
    ];
    Heatmaps {
        title: format!("Validity of the {d} stance's apex map"),
        subtitle: setting_line(s),
        maps,
    }
}
