//! `hopsim continuation` for a leg that loses and gains energy: the branches of fixed points
//! of the full-state apex map (height, speed) followed in the angle of attack or the
//! stiffness, with their eigenvalues and events (`fold`, `flip`, `neimark_sacker`,
//! `boundary`); CSV, JSON and the bifurcation diagram.

use super::Options;
use crate::commands::common::error::CommandError;
use crate::commands::common::output::Outputs;
use anyhow::anyhow;
use hopsim::apex::continuation::{EventKind, Family, Param};
use hopsim::apex::continuation2d::{continue_fixed_point, Branch2, FullStateFamily, Options2};
use hopsim::apex::full_state::{self, FullStateOptions};
use hopsim::export::{csv_table, json_bytes};
use hopsim::plot::{self, Figure, LineChart, Marker, Scale, Series};
use hopsim::scenario::Scenario;
use hopsim::setting::MapSetting;
use hopsim::table::Table;
use serde::Serialize;
use std::path::PathBuf;

/// The columns of `continuation_full_state.csv`.
pub const COLUMNS: [&str; 9] = [
    "branch",
    "param",
    "apex_height_m",
    "apex_speed_m_s",
    "eigenvalue_1_re",
    "eigenvalue_1_im",
    "eigenvalue_2_re",
    "eigenvalue_2_im",
    "stable",
];

#[derive(Serialize)]
struct PointReport {
    param: f64,
    apex_height_m: f64,
    apex_speed_m_s: f64,
    eigenvalues: [[f64; 2]; 2],
    stable: bool,
}

#[derive(Serialize)]
struct EventReport {
    kind: EventKind,
    branch: usize,
    param: f64,
    apex_height_m: f64,
    apex_speed_m_s: f64,
    eigenvalues: [[f64; 2]; 2],
}

#[derive(Serialize)]
struct Report {
    scenario: String,
    dynamics: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    leg_law: Option<String>,
    note: &'static str,
    param: Param,
    param_label: &'static str,
    from: f64,
    to: f64,
    branches: Vec<Vec<PointReport>>,
    events: Vec<EventReport>,
    evaluations: usize,
    csv: PathBuf,
    out_dir: PathBuf,
}

/// What the report says of these branches.
const NOTE: &str = "the leg loses and gains energy: the branches are those of the full-state map (apex height, speed), judged by its eigenvalues";

/// The branches of the full-state map of the lossy leg of `s`.
pub fn execute_full_state(
    a: &Options,
    s: &Scenario,
    outputs: &mut Outputs,
) -> Result<(), CommandError> {
    if matches!(a.param, Param::ApexSpeed | Param::EnergyJ) {
        return Err(CommandError::input(anyhow!(
            "--param {}: sets the energy of the map at one energy; leg.law = \"{}\" \
             changes the energy, so its map is the full-state map: follow it in alpha0-deg, \
             alpha-rad, k-kn or K",
            a.param,
            s.law.name()
        )));
    }
    let style = a.figure.style()?;
    let d = s.dynamics;
    let m = MapSetting::of(s, d).map_err(CommandError::input)?;
    let start = s.start_apex();
    let family = Family::new(m.apex_map(s), a.param, &s.body, start.height);
    // The fixed points where the branches start: at the scenario's own parameter value if it
    // lies in the interval, else at its first end.
    let own = match a.param {
        Param::Alpha0Deg => 90.0 - m.alpha.to_degrees(),
        Param::AlphaRad => m.alpha,
        Param::KKn => s.body.physical_stiffness(m.k) / 1000.0,
        Param::BigK => m.k,
        Param::EnergyJ => start.energy() * s.body.energy_scale(),
        Param::ApexSpeed => unreachable!("refused above"),
    };
    let p0 = if own >= a.from && own <= a.to {
        own
    } else {
        a.from
    };
    let map0 = family
        .map_at(p0)
        .ok_or_else(|| CommandError::input(anyhow!("no apex map at {} = {p0}", a.param)))?;
    let seeds = full_state::search_from(&map0, &[start], &FullStateOptions::default());
    let dir = a.out.join(&s.name);
    outputs.prepare(&dir)?;
    let map2 = FullStateFamily(family);
    let mut branches: Vec<Branch2> = Vec::new();
    let mut evaluations = seeds.evaluations;
    for fp in &seeds.fixed_points {
        let x = [fp.apex.height, fp.apex.speed];
        // A seed on a branch already traced is not traced again.
        let known = branches.iter().any(|b| {
            b.points
                .iter()
                .any(|p| (p.param - p0).abs() < 1e-9 && (p.x[0] - x[0]).hypot(p.x[1] - x[1]) < 1e-6)
        });
        if known {
            continue;
        }
        if let Some(b) = continue_fixed_point(&map2, x, p0, (a.from, a.to), &Options2::default()) {
            evaluations += b.evaluations;
            branches.push(b);
        }
    }
    let (l0, v) = (s.body.leg_length_m, s.body.speed_scale());
    let point = |p: &hopsim::apex::continuation2d::Point2| PointReport {
        param: p.param,
        apex_height_m: p.x[0] * l0,
        apex_speed_m_s: p.x[1] * v,
        eigenvalues: p.eigenvalues,
        stable: p.stable,
    };
    let mut t = Table::new(COLUMNS);
    for (i, b) in branches.iter().enumerate() {
        for p in &b.points {
            t.rows.push(vec![
                i.into(),
                p.param.into(),
                (p.x[0] * l0).into(),
                (p.x[1] * v).into(),
                p.eigenvalues[0][0].into(),
                p.eigenvalues[0][1].into(),
                p.eigenvalues[1][0].into(),
                p.eigenvalues[1][1].into(),
                p.stable.into(),
            ]);
        }
    }
    let name = "continuation_full_state.csv";
    outputs.write(&dir, name, &csv_table(&t).map_err(CommandError::runtime)?)?;
    let report = Report {
        scenario: s.name.clone(),
        dynamics: d.name(),
        leg_law: s.law.describe_for(&s.body),
        note: NOTE,
        param: a.param,
        param_label: a.param.label(),
        from: a.from,
        to: a.to,
        branches: branches
            .iter()
            .map(|b| b.points.iter().map(point).collect())
            .collect(),
        events: branches
            .iter()
            .enumerate()
            .flat_map(|(i, b)| {
                b.events.iter().map(move |e| EventReport {
                    kind: e.kind,
                    branch: i,
                    param: e.point.param,
                    apex_height_m: e.point.x[0] * l0,
                    apex_speed_m_s: e.point.x[1] * v,
                    eigenvalues: e.point.eigenvalues,
                })
            })
            .collect(),
        evaluations,
        csv: dir.join(name),
        out_dir: dir.clone(),
    };
    if s.plots && !a.no_plots {
        plot::save_styled(
            &Figure::Lines(chart(&report)),
            &outputs.staged(&dir).join("continuation"),
            &style,
        )
        .map_err(CommandError::runtime)?;
    }
    if a.json {
        let bytes = json_bytes(&report).map_err(CommandError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        println!(
            "{}: {} dynamics{}, full-state map followed in {} from {} to {}",
            report.scenario,
            report.dynamics,
            report
                .leg_law
                .as_deref()
                .map_or(String::new(), |l| format!(" of the {l} leg")),
            a.param,
            a.from,
            a.to
        );
        println!("note: {NOTE}");
        if report.branches.is_empty() {
            println!(
                "no fixed point of the full-state map found at {} = {p0}",
                a.param
            );
        }
        for (i, b) in report.branches.iter().enumerate() {
            let stable = b.iter().filter(|p| p.stable).count();
            println!(
                "  branch {i}: {} points, {} = {:.5} to {:.5}, {stable} stable",
                b.len(),
                a.param,
                b.first().map_or(f64::NAN, |p| p.param),
                b.last().map_or(f64::NAN, |p| p.param)
            );
        }
        for e in &report.events {
            let [re, im] = e.eigenvalues[0];
            println!(
                "  {} on branch {} at {} = {:.6}: apex {:.5} m at {:.5} m/s, |lambda| = {:.5}",
                e.kind,
                e.branch,
                a.param,
                e.param,
                e.apex_height_m,
                e.apex_speed_m_s,
                re.hypot(im)
            );
        }
        println!("results in {}", dir.display());
    }
    Ok(())
}

/// The bifurcation diagram: apex height against the parameter, stable parts solid, unstable
/// dashed, the events marked.
fn chart(r: &Report) -> LineChart {
    let mut series = Vec::new();
    for b in &r.branches {
        // Runs of equal stability, each its own line.
        let mut run: Vec<(f64, f64)> = Vec::new();
        let mut stable = b.first().is_some_and(|p| p.stable);
        let flush = |run: &mut Vec<(f64, f64)>, stable: bool, series: &mut Vec<Series>| {
            if run.len() > 1 {
                let pts = std::mem::take(run);
                series.push(if stable {
                    Series::line("stable", pts).with_color((0, 90, 160))
                } else {
                    Series::dashed("unstable", pts).with_color((120, 120, 120))
                });
            }
            run.clear();
        };
        for p in b {
            if p.stable != stable {
                let last = run.last().copied();
                flush(&mut run, stable, &mut series);
                if let Some(l) = last {
                    run.push(l);
                }
                stable = p.stable;
            }
            run.push((p.param, p.apex_height_m));
        }
        flush(&mut run, stable, &mut series);
    }
    for (kind, marker, color) in [
        (EventKind::Fold, Marker::FilledCircle, (200, 60, 0)),
        (EventKind::Flip, Marker::FilledCircle, (120, 0, 160)),
        (EventKind::NeimarkSacker, Marker::FilledCircle, (0, 150, 60)),
        (EventKind::Boundary, Marker::Cross, (0, 0, 0)),
    ] {
        let pts: Vec<(f64, f64)> = r
            .events
            .iter()
            .filter(|e| e.kind == kind)
            .map(|e| (e.param, e.apex_height_m))
            .collect();
        if !pts.is_empty() {
            series.push(Series::markers(kind.name(), pts, marker).with_color(color));
        }
    }
    LineChart {
        title: "Fixed points of the full-state map".into(),
        subtitle: format!(
            "{}, {} dynamics{}",
            r.scenario,
            r.dynamics,
            r.leg_law
                .as_deref()
                .map_or(String::new(), |l| format!(", {l}"))
        ),
        x_label: r.param_label.into(),
        y_label: "apex height (m)".into(),
        x_scale: Scale::Linear,
        y_scale: Scale::Linear,
        series,
        vlines: Vec::new(),
        x_range: Some((r.from, r.to)),
        y_range: None,
        equal_aspect: false,
        square: false,
        min_y_half_span: None,
    }
}
