//! `hopsim stability` of the bipedal model: its periodic gaits over a (stiffness, angle of
//! attack) or (energy, angle of attack) grid, each cell's stable gait (walking, grounded
//! running, running) or none, as `stability_bipedal.csv` and one chart of the regions.

use super::{resolve_grid, Options};
use crate::commands::common::bipedal::{check_dynamics, Setup};
use crate::commands::common::error::{bad, CommandError};
use crate::commands::common::output::Outputs;
use crate::commands::common::progress::Bar;
use crate::commands::common::work::check_work;
use hopsim::bipedal::analysis::{chart, SearchOptions};
use hopsim::bipedal::ChartCell;
use hopsim::choice::Choice;
use hopsim::export::{csv_records, json_bytes};
use hopsim::plot::{self, Figure, LineChart, Marker, Series, Style};
use hopsim::scenario::{parse_range, Scenario};
use hopsim::stance::Dynamics;
use serde::Serialize;
use std::collections::BTreeMap;

/// Map evaluations a cell takes, about (the scan of the section and Newton's method).
pub const WORK_PER_CELL: f64 = 150.0;

/// One cell of `stability_bipedal.csv`.
#[derive(Debug, Clone, Default, Serialize)]
pub struct Row {
    /// Stiffness of each leg.
    pub k_kn_per_m: f64,
    /// Dimensionless.
    #[serde(rename = "K")]
    pub k: f64,
    /// Angle of attack from the horizontal.
    pub alpha0_deg: f64,
    /// The system energy.
    pub energy_j: f64,
    /// Periodic gaits found.
    pub fixed_points: usize,
    /// One of them is stable.
    pub stable: bool,
    /// The gait of the stable one (else of the least unstable one); empty for none.
    pub gait: &'static str,
    /// Its spectral radius.
    pub spectral_radius: Option<f64>,
    /// Its mean speed.
    pub mean_speed_m_s: Option<f64>,
    /// Its step length.
    pub step_length_m: Option<f64>,
}

#[derive(Serialize)]
struct Summary<'a> {
    scenario: &'a str,
    model: &'static str,
    x_axis: &'static str,
    cells: usize,
    stable_cells: BTreeMap<&'static str, usize>,
    file: String,
}

/// The rows of a chart's cells, and the cells with their models' (K, alpha, energy).
pub fn rows(s: &Scenario, cells: &[(hopsim::bipedal::Biped, f64)], out: &[ChartCell]) -> Vec<Row> {
    let b = &s.body;
    cells
        .iter()
        .zip(out)
        .map(|((m, e), c)| Row {
            k_kn_per_m: b.physical_stiffness(m.k) / 1000.0,
            k: m.k,
            alpha0_deg: 90.0 - m.alpha.to_degrees(),
            energy_j: e * b.energy_scale(),
            fixed_points: c.fixed_points,
            stable: c.stable,
            gait: c.gait.map_or("", |g| g.name()),
            spectral_radius: c.spectral_radius,
            mean_speed_m_s: c.mean_speed.map(|v| v * b.speed_scale()),
            step_length_m: c.step_length.map(|l| l * b.leg_length_m),
        })
        .collect()
}

/// The chart of the regions: each cell a disc coloured by its stable gait.
pub fn figure(rows: &[Row], energy_axis: bool, sub: &str) -> Figure {
    let x = |r: &Row| {
        if energy_axis {
            r.energy_j
        } else {
            r.k_kn_per_m
        }
    };
    // (label, gait, stable, colour); an unstable class of any gait.
    type Class<'a> = (&'a str, Option<&'a str>, bool, (u8, u8, u8));
    let classes: [Class; 4] = [
        ("periodic, unstable", None, false, (199, 199, 199)),
        ("stable walking", Some("walking"), true, (214, 39, 40)),
        (
            "stable grounded running",
            Some("grounded_running"),
            true,
            (255, 127, 14),
        ),
        ("stable running", Some("running"), true, (31, 119, 180)),
    ];
    let series = classes
        .iter()
        .map(|(label, gait, stable, colour)| {
            let pts = rows
                .iter()
                .filter(|r| {
                    r.fixed_points > 0 && r.stable == *stable && gait.is_none_or(|g| r.gait == g)
                })
                .map(|r| (x(r), r.alpha0_deg))
                .collect();
            Series::markers(*label, pts, Marker::FilledCircle).with_color(*colour)
        })
        .filter(|s| !s.points.is_empty())
        .collect();
    Figure::Lines(LineChart {
        title: "Stable gaits of the bipedal model".into(),
        subtitle: sub.to_string(),
        x_label: if energy_axis {
            "system energy E (J)".into()
        } else {
            "leg stiffness k (kN/m)".into()
        },
        y_label: "angle of attack alpha0 (deg, from the horizontal)".into(),
        series,
        ..Default::default()
    })
}

/// Charts the bipedal scenario `s` and writes its files.
pub fn execute(
    a: &Options,
    s: &Scenario,
    setup: Setup,
    outputs: &mut Outputs,
    style: &Style,
) -> Result<(), CommandError> {
    check_dynamics(a.dynamics)?;
    if a.retraction_deg_s.is_some() {
        return Err(bad(
            "--retraction-deg-s",
            "the bipedal model's swing leg lands at the angle of attack: no retraction",
        ));
    }
    if a.shard.is_some() {
        return Err(bad(
            "--shard",
            "the bipedal model's chart is not sharded; use hopsim sweep --shard over leg.k_kn_per_m and leg.alpha0_deg",
        ));
    }
    let energies = a
        .energy_j
        .as_deref()
        .map(|t| parse_range("--energy-j", t).map_err(CommandError::input))
        .transpose()?;
    // With an energy axis the stiffness axis is a placeholder (the scenario's stiffness).
    let mut flags = a.clone();
    if energies.is_some() {
        flags.axes.big_k = Some("1:1:1".to_string());
    }
    let grid = resolve_grid(&flags, s)?;
    let body = s.body;
    let alphas = grid.angle.alpha_values();
    let xs: Vec<(f64, f64)> = match &energies {
        Some(r) => {
            let values = r.values();
            if let Some(e) = values.iter().find(|e| !(e.is_finite() && **e > 0.0)) {
                return Err(bad(
                    "--energy-j",
                    format!("expected positive finite energies in J, got {e}"),
                ));
            }
            values
                .into_iter()
                .map(|e| (setup.biped.k, e / body.energy_scale()))
                .collect()
        }
        None => grid
            .stiffness
            .dimensionless_values(&body)
            .into_iter()
            .map(|k| (k, setup.energy))
            .collect(),
    };
    let cells: Vec<(hopsim::bipedal::Biped, f64)> = alphas
        .iter()
        .flat_map(|&alpha| {
            xs.iter().map(move |&(k, e)| {
                let mut b = setup.biped;
                b.k = k;
                b.alpha = alpha;
                (b, e)
            })
        })
        .collect();
    let work = cells.len() as f64 * WORK_PER_CELL;
    check_work(
        "this chart",
        &format!(
            "{} cells x about {WORK_PER_CELL} map evaluations",
            cells.len()
        ),
        work,
        a.max_work,
    )?;
    let dir = a.out.join(&s.name);
    outputs.prepare(&dir)?;
    let bar = Bar::new(a.report, cells.len(), Dynamics::Numerical);
    let out = chart(&cells, &SearchOptions::default(), &bar);
    let rows = rows(s, &cells, &out);
    let name = "stability_bipedal.csv";
    outputs.write(
        &dir,
        name,
        &csv_records(&rows).map_err(CommandError::runtime)?,
    )?;
    if s.plots && !a.no_plots {
        let sub = if energies.is_some() {
            format!(
                "{}: bipedal, {} legs, k = {:.1} kN/m",
                s.name,
                setup.biped.law.name(),
                body.physical_stiffness(setup.biped.k) / 1000.0
            )
        } else {
            format!(
                "{}: bipedal, {} legs, energy {:.1} J",
                s.name,
                setup.biped.law.name(),
                setup.energy * body.energy_scale()
            )
        };
        let fig = figure(&rows, energies.is_some(), &sub);
        plot::save_styled(&fig, &outputs.staged(&dir).join("stability_bipedal"), style)
            .map_err(CommandError::runtime)?;
    }
    let mut stable_cells = BTreeMap::new();
    for r in rows.iter().filter(|r| r.stable) {
        *stable_cells.entry(r.gait).or_insert(0) += 1;
    }
    let summary = Summary {
        scenario: &s.name,
        model: "bipedal",
        x_axis: if energies.is_some() {
            "energy_j"
        } else {
            "k_kn_per_m"
        },
        cells: rows.len(),
        stable_cells,
        file: dir.join(name).display().to_string(),
    };
    if a.json {
        let bytes = json_bytes(&summary).map_err(CommandError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        println!(
            "{}: bipedal model, {} cells; stable: {}",
            s.name,
            summary.cells,
            if summary.stable_cells.is_empty() {
                "none".to_string()
            } else {
                summary
                    .stable_cells
                    .iter()
                    .map(|(g, n)| format!("{n} {g}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        );
        println!("results in {}", dir.display());
    }
    Ok(())
}
