//! `hopsim basin` of the bipedal model: where the states of the VLO section (height and
//! vertical speed at the scenario's energy) go in `--steps` steps: to the stable gait, survive
//! without reaching it, or fail; `basin_bipedal.csv` and its chart.

use super::Options;
use crate::commands::common::bipedal::{subtitle, Setup};
use crate::commands::common::error::{bad, CommandError};
use crate::commands::common::output::Outputs;
use crate::commands::common::progress::Bar;
use crate::commands::common::work::check_work;
use hopsim::bipedal::analysis::{basin, fixed_points, BasinOutcome, SearchOptions};
use hopsim::choice::Choice;
use hopsim::export::{csv_records, json_bytes};
use hopsim::plot::{self, Figure, LineChart, Marker, Series};
use hopsim::scenario::{parse_range, Scenario};
use hopsim::stance::Dynamics;
use serde::Serialize;
use std::collections::BTreeMap;

/// How close (max norm, dimensionless) a state must come to the gait to count as converged.
const TOLERANCE: f64 = 1e-6;

#[derive(Debug, Clone, Default, Serialize)]
struct Row {
    vlo_height_m: f64,
    vlo_vertical_speed_m_s: f64,
    outcome: &'static str,
    steps: Option<usize>,
    failure: Option<&'static str>,
}

#[derive(Serialize)]
struct Summary<'a> {
    scenario: &'a str,
    model: &'static str,
    section: &'static str,
    energy_j: f64,
    gait_vlo_height_m: Option<f64>,
    gait_vlo_vertical_speed_m_s: Option<f64>,
    starts: usize,
    outcomes: BTreeMap<&'static str, usize>,
    file: String,
}

/// The basin of the bipedal scenario `s` on its VLO section.
pub fn execute(
    a: &Options,
    s: &Scenario,
    setup: Setup,
    outputs: &mut Outputs,
) -> Result<(), CommandError> {
    if a.dynamics.is_some_and(|d| d != Dynamics::Numerical) {
        return Err(bad(
            "--dynamics",
            "the bipedal model is integrated: its only dynamics is numerical",
        ));
    }
    let style = a.figure.style()?;
    let (l0, v) = (s.body.leg_length_m, s.body.speed_scale());
    let b = setup.biped;
    let gaits = fixed_points(&b, setup.energy, &SearchOptions::default());
    let target = gaits
        .iter()
        .find(|p| p.stable && p.section.name() == "vlo")
        .map(|p| p.vlo);
    let centre = target.map_or(setup.start.s[1], |t| t[0]);
    let range = |flag: &str, text: &Option<String>, default: (f64, f64, usize)| match text {
        Some(t) => {
            let r = parse_range(flag, t).map_err(CommandError::input)?;
            Ok::<_, CommandError>((r.from, r.to, r.count))
        }
        None => Ok(default),
    };
    let (h0, h1, nh) = range(
        "--heights",
        &a.heights,
        ((centre - 0.03) * l0, ((centre + 0.03).min(1.0)) * l0, 61),
    )?;
    let (w0, w1, nw) = range("--speeds", &a.speeds, (-0.3, 0.3, 61))?;
    let values = |a: f64, b: f64, n: usize| -> Vec<f64> {
        match n {
            0 => Vec::new(),
            1 => vec![a],
            n => (0..n)
                .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
                .collect(),
        }
    };
    let (hs, ws) = (values(h0, h1, nh), values(w0, w1, nw));
    if let Some(h) = hs.iter().find(|&&h| !(h > 0.0 && h <= l0)) {
        return Err(bad(
            "--heights",
            format!(
                "expected heights at the vertical leg orientation above 0 and at most the leg length {} m (the leg is vertical under the body), got {h} m",
                hopsim::export::fmt_num(l0)
            ),
        ));
    }
    let starts: Vec<[f64; 2]> = ws
        .iter()
        .flat_map(|&w| hs.iter().map(move |&h| [h / l0, w / v]))
        .collect();
    check_work(
        "this basin",
        &format!("{} starts x {} steps", starts.len(), a.steps),
        (starts.len() * a.steps) as f64,
        a.max_work,
    )?;
    let dir = a.out.join(&s.name);
    outputs.prepare(&dir)?;
    let bar = Bar::new(a.report, starts.len(), Dynamics::Numerical);
    let out = basin(&b, setup.energy, &starts, target, a.steps, TOLERANCE, &bar);
    let rows: Vec<Row> = starts
        .iter()
        .zip(&out)
        .map(|(x, o)| {
            let (outcome, steps, failure) = match o {
                BasinOutcome::Converged { steps } => ("converged", Some(*steps), None),
                BasinOutcome::Survived => ("survived", None, None),
                BasinOutcome::Failed { step, failure } => {
                    ("failed", Some(*step), Some(failure.name()))
                }
            };
            Row {
                vlo_height_m: x[0] * l0,
                vlo_vertical_speed_m_s: x[1] * v,
                outcome,
                steps,
                failure,
            }
        })
        .collect();
    let name = "basin_bipedal.csv";
    outputs.write(
        &dir,
        name,
        &csv_records(&rows).map_err(CommandError::runtime)?,
    )?;
    if s.plots && !a.no_plots {
        let classes = [
            ("failed", (199, 199, 199), "fails"),
            ("survived", (255, 187, 120), "survives, not converged"),
            ("converged", (44, 160, 44), "converges to the gait"),
        ];
        let mut series: Vec<Series> = classes
            .iter()
            .map(|(o, c, label)| {
                let pts = rows
                    .iter()
                    .filter(|r| r.outcome == *o)
                    .map(|r| (r.vlo_height_m, r.vlo_vertical_speed_m_s))
                    .collect();
                Series::markers(*label, pts, Marker::FilledCircle).with_color(*c)
            })
            .filter(|s| !s.points.is_empty())
            .collect();
        if let Some(t) = target {
            series.push(
                Series::markers("stable gait", vec![(t[0] * l0, t[1] * v)], Marker::Cross)
                    .with_color((0, 0, 0)),
            );
        }
        let fig = Figure::Lines(LineChart {
            title: "Basin of the gait on the VLO section".into(),
            subtitle: format!(
                "{}; {} steps, energy {:.1} J",
                subtitle(s, &b),
                a.steps,
                setup.energy * s.body.energy_scale()
            ),
            x_label: "height at the vertical leg orientation (m)".into(),
            y_label: "vertical speed there (m/s)".into(),
            series,
            ..Default::default()
        });
        plot::save_styled(&fig, &outputs.staged(&dir).join("basin_bipedal"), &style)
            .map_err(CommandError::runtime)?;
    }
    let mut outcomes = BTreeMap::new();
    for r in &rows {
        *outcomes.entry(r.outcome).or_insert(0) += 1;
    }
    let summary = Summary {
        scenario: &s.name,
        model: "bipedal",
        section: "vlo",
        energy_j: setup.energy * s.body.energy_scale(),
        gait_vlo_height_m: target.map(|t| t[0] * l0),
        gait_vlo_vertical_speed_m_s: target.map(|t| t[1] * v),
        starts: rows.len(),
        outcomes,
        file: dir.join(name).display().to_string(),
    };
    if a.json {
        let bytes = json_bytes(&summary).map_err(CommandError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        println!(
            "{}: bipedal model, {} starts on the VLO section: {}",
            s.name,
            summary.starts,
            summary
                .outcomes
                .iter()
                .map(|(o, n)| format!("{n} {o}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        println!("results in {}", dir.display());
    }
    Ok(())
}
