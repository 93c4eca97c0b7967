//! `hopsim stability`: sweeps a (stiffness, angle of attack) grid at a scenario's system energy
//! with [`crate::apex::sweep()`], for one or all stance dynamics; writes one CSV per dynamics,
//! heat maps, a comparison of the stable regions, and prints a summary.

use super::return_map::dynamics_color;
use super::run::numerical_settings;
use super::{prepare, write};
use crate::apex::{self, mask_iou, SweepOptions, SweepResult};
use crate::cli::{CliError, DynamicsChoice, StabilityArgs};
use crate::export::{csv_bytes, fmt_f64, fmt_opt, json_bytes};
use crate::model::{alpha0_deg_from_vertical, Body};
use crate::plot::{self, mask_outline, Figure, HeatMap, Heatmaps, LineChart, Scale, Series};
use crate::scenario::{
    parse_range, AngleAxis, Criterion, GridError, NamedRangeError, Scenario, StabilityGrid,
    StiffnessAxis, DEFAULT_STABILITY_STEPS,
};
use crate::stance::{Dynamics, Stance};
use anyhow::anyhow;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// Columns of `stability_<dynamics>.csv`.
pub const STABILITY_COLUMNS: [&str; 13] = [
    "k_kn_per_m",
    "K",
    "alpha0_deg",
    "alpha_rad",
    "steps",
    "survived",
    "failure",
    "fixed_points",
    "stable_apex_height_m",
    "stable_apex_height",
    "slope",
    "stable",
    "in_stable_region",
];

/// The stable-region rule: survived for `steps`, a stable fixed point otherwise.
pub fn stable_mask(r: &SweepResult, c: Criterion) -> Vec<bool> {
    match c {
        Criterion::Steps => r.steps_mask(),
        Criterion::FixedPoints | Criterion::Both => r.fixed_point_mask(),
    }
}

/// The grid from the command line and the scenario's `[stability]` table; every error names
/// the flag or key concerned.
pub fn resolve_grid(a: &StabilityArgs, s: &Scenario) -> Result<StabilityGrid, CliError> {
    let file = s.source.display();
    let table = s.stability.as_ref();
    let (stiffness, k_name) = match (&a.k_kn, &a.big_k, table) {
        (Some(t), _, _) => (
            StiffnessAxis::KknPerM(parse_range("--k-kn", t).map_err(bad_msg)?),
            "--k-kn".to_string(),
        ),
        (None, Some(t), _) => (
            StiffnessAxis::K(parse_range("--K", t).map_err(bad_msg)?),
            "--K".to_string(),
        ),
        (None, None, Some(g)) => (
            g.stiffness,
            format!(
                "stability.{}",
                match g.stiffness {
                    StiffnessAxis::KknPerM(_) => "k_kn_per_m",
                    StiffnessAxis::K(_) => "K",
                }
            ),
        ),
        (None, None, None) => {
            return Err(CliError::input(anyhow!(
                "no stiffness axis: give --k-kn A:B:N (kN/m) or --K A:B:N, or set stability.k_kn_per_m or stability.K in {file}"
            )))
        }
    };
    stiffness.validate().map_err(|e| bad(&k_name, e))?;
    let (angle, a_name) = match (&a.alpha0_deg, &a.alpha, table) {
        (Some(t), _, _) => (
            AngleAxis::Alpha0Deg(parse_range("--alpha0-deg", t).map_err(bad_msg)?),
            "--alpha0-deg".to_string(),
        ),
        (None, Some(t), _) => (
            AngleAxis::AlphaRad(parse_range("--alpha", t).map_err(bad_msg)?),
            "--alpha".to_string(),
        ),
        (None, None, Some(g)) => (
            g.angle,
            format!(
                "stability.{}",
                match g.angle {
                    AngleAxis::Alpha0Deg(_) => "alpha0_deg",
                    AngleAxis::AlphaRad(_) => "alpha_rad",
                }
            ),
        ),
        (None, None, None) => {
            return Err(CliError::input(anyhow!(
                "no angle axis: give --alpha0-deg A:B:N (deg from horizontal) or --alpha A:B:N (rad from vertical), or set stability.alpha0_deg or stability.alpha_rad in {file}"
            )))
        }
    };
    angle.validate().map_err(|e| bad(&a_name, e))?;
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

fn bad(flag: &str, e: impl std::fmt::Display) -> CliError {
    CliError::input(anyhow!("{flag}: {e}"))
}

fn bad_msg(e: NamedRangeError) -> CliError {
    CliError::input(anyhow!("{e}"))
}

/// The axes of a grid, in the units the grid was given in.
struct Axes {
    /// Stiffness values in their own unit (kN/m or K) and the dimensionless `K`.
    k_axis: Vec<f64>,
    k_values: Vec<f64>,
    k_kn: Vec<f64>,
    /// Angle values in their own unit (alpha0 deg or alpha rad) and `alpha` from vertical.
    a_axis: Vec<f64>,
    alpha_values: Vec<f64>,
    alpha0_deg: Vec<f64>,
    physical: (bool, bool),
}

impl Axes {
    fn new(g: &StabilityGrid, body: &Body) -> Axes {
        let k_axis = g.stiffness.range().values();
        let k_values = g.stiffness.dimensionless_values(body);
        let k_kn = match g.stiffness {
            StiffnessAxis::KknPerM(_) => k_axis.clone(),
            StiffnessAxis::K(_) => k_values
                .iter()
                .map(|&k| body.physical_stiffness(k) / 1000.0)
                .collect(),
        };
        let a_axis = g.angle.range().values();
        let alpha_values = g.angle.alpha_values();
        let alpha0_deg = match g.angle {
            AngleAxis::Alpha0Deg(_) => a_axis.clone(),
            AngleAxis::AlphaRad(_) => alpha_values
                .iter()
                .map(|&a| alpha0_deg_from_vertical(a))
                .collect(),
        };
        Axes {
            k_axis,
            k_values,
            k_kn,
            a_axis,
            alpha_values,
            alpha0_deg,
            physical: (
                matches!(g.stiffness, StiffnessAxis::KknPerM(_)),
                matches!(g.angle, AngleAxis::Alpha0Deg(_)),
            ),
        }
    }

    fn x_label(&self) -> &'static str {
        if self.physical.0 {
            "leg stiffness k (kN/m)"
        } else {
            "dimensionless stiffness K = k l0 / (m g)"
        }
    }

    fn y_label(&self) -> &'static str {
        if self.physical.1 {
            "angle of attack alpha0 (deg, from horizontal)"
        } else {
            "angle of attack alpha (rad, from vertical)"
        }
    }
}

#[derive(Serialize)]
struct GridSummary {
    stiffness_axis: &'static str,
    stiffness: String,
    angle_axis: &'static str,
    angle: String,
    k_values: usize,
    angle_values: usize,
    cells: usize,
    steps: usize,
    criterion: &'static str,
    stable_rule: &'static str,
}

#[derive(Serialize)]
struct DynamicsSummary {
    cells: usize,
    stable_cells: usize,
    /// `null` when steps were not computed.
    survived_cells: Option<usize>,
    /// `null` when fixed points were not computed.
    fixed_point_cells: Option<usize>,
    /// Only for non-numerical dynamics; `null` when the numerical one was not swept.
    #[serde(skip_serializing_if = "Option::is_none")]
    iou_with_numerical: Option<Option<f64>>,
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

fn rule(c: Criterion) -> &'static str {
    match c {
        Criterion::Steps => "survived: the run from the start apex completes all steps",
        Criterion::FixedPoints | Criterion::Both => {
            "stable fixed point: P_e has a fixed point with |slope| < 1"
        }
    }
}

pub fn execute(a: &StabilityArgs) -> Result<(), CliError> {
    let s = Scenario::from_file(&a.scenario).map_err(CliError::input)?;
    let grid = resolve_grid(a, &s)?;
    let dynamics = DynamicsChoice::resolve(a.dynamics, s.dynamics);
    let dir = a.out.join(&s.name);
    prepare(&dir)?;
    let axes = Axes::new(&grid, &s.body);
    let mut opts = SweepOptions::new(s.start_apex());
    opts.max_steps = grid.steps;
    opts.criterion = grid.criterion;
    let show = !a.quiet && std::io::stderr().is_terminal();

    let mut results: Vec<(Dynamics, SweepResult)> = Vec::new();
    for &d in &dynamics {
        let model = Stance::new(d, numerical_settings(&s).for_maps());
        let bar = show.then(|| {
            let b = indicatif::ProgressBar::new(grid.cells() as u64);
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{prefix:>12} [{bar:40}] {pos}/{len} cells, {elapsed} (eta {eta})",
            ) {
                b.set_style(style.progress_chars("=> "));
            }
            b.set_prefix(d.name());
            b
        });
        let tick = |_: usize| {
            if let Some(b) = &bar {
                b.inc(1);
            }
        };
        let r = apex::sweep(
            &model,
            &axes.k_values,
            &axes.alpha_values,
            &opts,
            Some(&tick),
        );
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        results.push((d, r));
    }

    let plots = s.plots && !a.no_plots;
    for (d, r) in &results {
        write(
            &dir,
            &format!("stability_{d}.csv"),
            &csv_bytes(&STABILITY_COLUMNS, &rows(&axes, r, &s.body, grid.criterion))
                .map_err(CliError::runtime)?,
        )?;
        if plots {
            let fig = heat_maps(&s, &axes, *d, r, grid.criterion);
            plot::save(&Figure::Heats(fig), &dir.join(format!("stability_{d}")))
                .map_err(CliError::runtime)?;
        }
    }
    if plots && results.len() > 1 {
        let fig = compare(&s, &axes, &results, grid.criterion);
        plot::save(&Figure::Lines(fig), &dir.join("stability_compare"))
            .map_err(CliError::runtime)?;
    }

    let summary = summarize(&s, &grid, &dir, &results);
    if a.json {
        let bytes = json_bytes(&summary).map_err(CliError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        println!(
            "{}: {} x {} = {} cells ({} {}, {} {}), {} steps, criterion {}; stable: {}",
            s.name,
            summary.grid.k_values,
            summary.grid.angle_values,
            summary.grid.cells,
            summary.grid.stiffness_axis,
            summary.grid.stiffness,
            summary.grid.angle_axis,
            summary.grid.angle,
            grid.steps,
            grid.criterion,
            summary.grid.stable_rule
        );
        for (d, _) in &results {
            let x = &summary.dynamics[d.name()];
            let mut line = format!("  {d}: {} stable cells", x.stable_cells);
            if let Some(n) = x.survived_cells {
                line.push_str(&format!(", {n} survived {} steps", grid.steps));
            }
            if let Some(n) = x.fixed_point_cells {
                line.push_str(&format!(", {n} with a stable fixed point"));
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

fn summarize(
    s: &Scenario,
    g: &StabilityGrid,
    dir: &Path,
    results: &[(Dynamics, SweepResult)],
) -> Summary {
    let numerical = results
        .iter()
        .find(|(d, _)| *d == Dynamics::Numerical)
        .map(|(_, r)| stable_mask(r, g.criterion));
    let start = s.start_apex();
    let v = s.body.speed_scale();
    Summary {
        scenario: s.name.clone(),
        energy: start.energy(),
        start_apex_height_m: start.height * s.body.leg_length_m,
        start_apex_speed_m_s: start.speed * v,
        grid: GridSummary {
            stiffness_axis: match g.stiffness {
                StiffnessAxis::KknPerM(_) => "k_kn_per_m",
                StiffnessAxis::K(_) => "K",
            },
            stiffness: g.stiffness.range().to_string(),
            angle_axis: match g.angle {
                AngleAxis::Alpha0Deg(_) => "alpha0_deg",
                AngleAxis::AlphaRad(_) => "alpha_rad",
            },
            angle: g.angle.range().to_string(),
            k_values: g.stiffness.range().count,
            angle_values: g.angle.range().count,
            cells: g.cells(),
            steps: g.steps,
            criterion: g.criterion.name(),
            stable_rule: rule(g.criterion),
        },
        out_dir: dir.to_path_buf(),
        dynamics: results
            .iter()
            .map(|(d, r)| {
                let mask = stable_mask(r, g.criterion);
                let count = |m: &[bool]| m.iter().filter(|&&x| x).count();
                let x = DynamicsSummary {
                    cells: r.cells.len(),
                    stable_cells: count(&mask),
                    survived_cells: r.criterion.compute_steps().then(|| count(&r.steps_mask())),
                    fixed_point_cells: r
                        .criterion
                        .compute_fixed_points()
                        .then(|| count(&r.fixed_point_mask())),
                    iou_with_numerical: (*d != Dynamics::Numerical)
                        .then(|| numerical.as_ref().map(|n| mask_iou(n, &mask))),
                    csv: dir.join(format!("stability_{d}.csv")),
                };
                (d.name(), x)
            })
            .collect(),
    }
}

fn rows(axes: &Axes, r: &SweepResult, body: &Body, c: Criterion) -> Vec<Vec<String>> {
    let nk = axes.k_values.len();
    let mask = stable_mask(r, c);
    let l0 = body.leg_length_m;
    let (steps, fps) = (
        r.criterion.compute_steps(),
        r.criterion.compute_fixed_points(),
    );
    let opt = |on: bool, v: String| if on { v } else { String::new() };
    r.cells
        .iter()
        .enumerate()
        .map(|(i, cell)| {
            let (ia, ik) = (i / nk, i % nk);
            vec![
                fmt_f64(axes.k_kn[ik]),
                fmt_f64(axes.k_values[ik]),
                fmt_f64(axes.alpha0_deg[ia]),
                fmt_f64(axes.alpha_values[ia]),
                cell.steps.map(|n| n.to_string()).unwrap_or_default(),
                opt(steps, (cell.steps == Some(r.max_steps)).to_string()),
                cell.failure
                    .map(|f| f.name().to_string())
                    .unwrap_or_default(),
                opt(fps, cell.fixed_points.len().to_string()),
                fmt_opt(cell.stable_apex_height.map(|y| y * l0)),
                fmt_opt(cell.stable_apex_height),
                fmt_opt(cell.slope),
                opt(fps, cell.stable_apex_height.is_some().to_string()),
                mask[i].to_string(),
            ]
        })
        .collect()
}

/// Steps survived and |slope| of the stable fixed point (the maps that were computed), with
/// the stable region's outline on each.
fn heat_maps(s: &Scenario, axes: &Axes, d: Dynamics, r: &SweepResult, c: Criterion) -> Heatmaps {
    let mask = stable_mask(r, c);
    let outline = mask_outline(&axes.k_axis, &axes.a_axis, &mask);
    let region = match c {
        Criterion::Steps => format!("stable region (survived {} steps)", r.max_steps),
        _ => "stable region (stable fixed point)".to_string(),
    };
    let overlay = vec![Series::segments(region, &outline).with_color((255, 255, 255))];
    let base = HeatMap {
        x_label: axes.x_label().into(),
        y_label: axes.y_label().into(),
        x_values: axes.k_axis.clone(),
        y_values: axes.a_axis.clone(),
        overlay,
        ..Default::default()
    };
    let mut maps = Vec::new();
    if r.criterion.compute_steps() {
        maps.push(HeatMap {
            title: format!("steps survived from the start apex (of {})", r.max_steps),
            values: r.cells.iter().map(|c| c.steps.map(|n| n as f64)).collect(),
            colorbar_label: "steps survived".into(),
            value_range: Some((0.0, r.max_steps as f64)),
            ..base.clone()
        });
    }
    if r.criterion.compute_fixed_points() {
        maps.push(HeatMap {
            title: "stable fixed point of the apex map".into(),
            values: r.cells.iter().map(|c| c.slope.map(f64::abs)).collect(),
            colorbar_label: "|slope| of P_e at the stable fixed point".into(),
            value_range: Some((0.0, 1.0)),
            ..base
        });
    }
    Heatmaps {
        title: format!(
            "{}: stability, {d} dynamics (apex {:.2} m at {:.2} m/s)",
            s.name,
            s.start_apex().height * s.body.leg_length_m,
            s.start_apex().speed * s.body.speed_scale()
        ),
        maps,
    }
}

/// The stable regions' outlines of every dynamics on one chart.
fn compare(
    s: &Scenario,
    axes: &Axes,
    results: &[(Dynamics, SweepResult)],
    c: Criterion,
) -> LineChart {
    let edges = |v: &[f64]| -> (f64, f64) {
        let (a, b) = (v[0], v[v.len() - 1]);
        if v.len() > 1 {
            (
                a - 0.5 * (v[1] - v[0]),
                b + 0.5 * (v[v.len() - 1] - v[v.len() - 2]),
            )
        } else {
            let w = if a != 0.0 { 0.1 * a.abs() } else { 0.5 };
            (a - w, a + w)
        }
    };
    let series = results
        .iter()
        .enumerate()
        .map(|(i, (d, r))| {
            let mask = stable_mask(r, c);
            let outline = mask_outline(&axes.k_axis, &axes.a_axis, &mask);
            let n = mask.iter().filter(|&&x| x).count();
            let mut line = Series::segments(format!("{d} ({n} stable cells)"), &outline)
                .with_color(dynamics_color(*d));
            // Later outlines thinner, so that coinciding edges show every colour.
            line.width = (6 - 2 * i as u32).max(2);
            line
        })
        .collect();
    LineChart {
        title: format!("{}: stable regions by dynamics", s.name),
        x_label: axes.x_label().into(),
        y_label: axes.y_label().into(),
        x_scale: Scale::Linear,
        y_scale: Scale::Linear,
        series,
        vlines: Vec::new(),
        x_range: Some(edges(&axes.k_axis)),
        y_range: Some(edges(&axes.a_axis)),
        equal_aspect: false,
    }
}
