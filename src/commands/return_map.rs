//! `hopsim return-map`: the apex return map `P_e(y)` at a scenario's energy, stiffness and
//! angle of attack, with its fixed points and a cobweb of the scenario's run, as CSV and a chart.

use super::fixed_points::{FixedPointReport, FixedPointsReport};
use crate::cli::{CliError, DynamicsChoice, ReturnMapArgs};
use crate::commands::{prepare, write};
use anyhow::anyhow;
use hopsim::apex::{cobweb, FixedPointOptions};
use hopsim::export::{csv_records, json_bytes};
use hopsim::plot::{self, Figure, LineChart, Marker, Scale, Series};
use hopsim::scenario::Scenario;
use hopsim::setting::MapSetting;
use hopsim::stance::Dynamics;
use serde::Serialize;
use std::path::PathBuf;

/// Largest `--points`.
pub const MAX_POINTS: usize = 100_000;

/// The colour of each dynamics in charts that compare them.
/// (The colours of a qualitative palette, in the order the dynamics are declared.)
pub fn dynamics_color(d: Dynamics) -> (u8, u8, u8) {
    const PALETTE: [(u8, u8, u8); 8] = [
        (31, 119, 180),
        (255, 127, 14),
        (44, 160, 44),
        (214, 39, 40),
        (148, 103, 189),
        (140, 86, 75),
        (227, 119, 194),
        (127, 127, 127),
    ];
    let i = Dynamics::ALL.iter().position(|&x| x == d).unwrap_or(0);
    PALETTE[i % PALETTE.len()]
}

/// `P_e` and the cobweb for one dynamics (dimensionless heights).
struct Curve {
    dynamics: Dynamics,
    /// `(y, P_e(y) or the failure)`.
    points: Vec<(f64, Result<f64, hopsim::stance::Failure>)>,
    fixed: FixedPointsReport,
    orbit: hopsim::apex::Orbit,
}

#[derive(Serialize)]
struct DynamicsSummary {
    dynamics: &'static str,
    /// Points where `P_e` is defined.
    defined_points: usize,
    fixed_points: Vec<FixedPointReport>,
    /// Apex heights of the cobweb, start included, in m.
    cobweb_apex_heights_m: Vec<f64>,
    cobweb_failure: Option<&'static str>,
}

#[derive(Serialize)]
struct Summary {
    scenario: String,
    #[serde(rename = "K")]
    k: f64,
    alpha_rad: f64,
    energy: f64,
    points: usize,
    cobweb_steps: usize,
    out_dir: PathBuf,
    results: Vec<DynamicsSummary>,
}

/// A row of `return_map.csv`.
#[derive(Serialize, Default)]
struct MapRow {
    dynamics: &'static str,
    apex_height_m: f64,
    apex_height: f64,
    next_apex_height_m: Option<f64>,
    next_apex_height: Option<f64>,
    failure: Option<&'static str>,
}

/// A row of `cobweb.csv`: an apex of the run, or the failure that ended it.
#[derive(Serialize, Default)]
struct CobwebRow {
    dynamics: &'static str,
    step: usize,
    apex_height_m: Option<f64>,
    apex_height: Option<f64>,
    apex_speed_m_s: Option<f64>,
    failure: Option<&'static str>,
}

/// Checks the arguments: the number of points and the cobweb's steps.
fn check_args(a: &ReturnMapArgs, s: &Scenario) -> Result<usize, CliError> {
    if !(2..=MAX_POINTS).contains(&a.points) {
        return Err(CliError::input(anyhow!(
            "--points: expected a number of points in 2..={MAX_POINTS}, got {}",
            a.points
        )));
    }
    let steps = a.cobweb_steps.unwrap_or(s.steps);
    if steps > hopsim::scenario::MAX_STEPS {
        return Err(CliError::input(anyhow!(
            "--cobweb-steps: expected at most {} steps, got {steps}",
            hopsim::scenario::MAX_STEPS
        )));
    }
    Ok(steps)
}

/// `n` apex heights on `(lo, hi)`, evenly spaced in the touchdown's vertical speed.
fn map_points(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let u = (i as f64 + 0.5) / n as f64;
            lo + (hi - lo) * u * u
        })
        .collect()
}

/// `P_e` at `ys`, the fixed points and the cobweb of one dynamics.
fn curve(s: &Scenario, d: Dynamics, ys: &[f64], steps: usize) -> Result<Curve, CliError> {
    let md = MapSetting::of(s, d).map_err(CliError::input)?;
    let map = md.apex_map(s);
    let search = map.fixed_points(&FixedPointOptions::default());
    Ok(Curve {
        dynamics: d,
        points: ys.iter().map(|&y| (y, map.next_height(y))).collect(),
        fixed: FixedPointsReport::new(s, d, &md, &search),
        orbit: map.orbit(s.start_apex(), steps),
    })
}

/// The rows of `return_map.csv` and `cobweb.csv`.
fn rows(s: &Scenario, curves: &[Curve]) -> (Vec<MapRow>, Vec<CobwebRow>) {
    let l0 = s.body.leg_length_m;
    let v = s.body.speed_scale();
    let mut map = Vec::new();
    let mut web = Vec::new();
    for c in curves {
        let dynamics = c.dynamics.name();
        for (y, p) in &c.points {
            map.push(MapRow {
                dynamics,
                apex_height_m: y * l0,
                apex_height: *y,
                next_apex_height_m: p.as_ref().ok().map(|n| n * l0),
                next_apex_height: p.as_ref().ok().copied(),
                failure: p.as_ref().err().map(|f| f.name()),
            });
        }
        for (step, ap) in c.orbit.apexes.iter().enumerate() {
            web.push(CobwebRow {
                dynamics,
                step,
                apex_height_m: Some(ap.height * l0),
                apex_height: Some(ap.height),
                apex_speed_m_s: Some(ap.speed * v),
                failure: None,
            });
        }
        if let Some(f) = c.orbit.failure {
            web.push(CobwebRow {
                dynamics,
                step: c.orbit.apexes.len(),
                failure: Some(f.name()),
                ..Default::default()
            });
        }
    }
    (map, web)
}

pub fn execute(a: &ReturnMapArgs) -> Result<(), CliError> {
    let s = crate::commands::load_scenario(&a.scenario, &a.set)?;
    let steps = check_args(a, &s)?;
    let dynamics = DynamicsChoice::resolve(a.dynamics, s.dynamics);
    let m = MapSetting::of(&s, dynamics[0]).map_err(CliError::input)?;
    let Some((lo, hi)) = m.apex_map(&s).range() else {
        return Err(CliError::input(anyhow!(
            "{}: the start apex's energy is below the touchdown height l0 cos(alpha): P_e is defined nowhere",
            s.source.display()
        )));
    };
    let dir = a.out.join(&s.name);
    prepare(&dir)?;
    let ys = map_points(lo, hi, a.points);
    let curves = dynamics
        .into_iter()
        .map(|d| curve(&s, d, &ys, steps))
        .collect::<Result<Vec<_>, _>>()?;
    let (map_rows, web_rows) = rows(&s, &curves);
    let csv = |rows: Result<Vec<u8>, _>| rows.map_err(CliError::runtime);
    write(&dir, "return_map.csv", &csv(csv_records(&map_rows))?)?;
    write(&dir, "cobweb.csv", &csv(csv_records(&web_rows))?)?;
    if s.plots && !a.no_plots {
        let fig = chart(&s, &m, &curves);
        plot::save(
            &Figure::Lines(fig),
            &crate::commands::staged(&dir).join("return_map"),
        )
        .map_err(CliError::runtime)?;
    }
    let summary = summarize(&s, &m, a.points, steps, &dir, &curves);
    if a.json {
        let bytes = json_bytes(&summary).map_err(CliError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        print!("{}", table(&summary, (lo, hi), s.body.leg_length_m));
    }
    Ok(())
}

fn summarize(
    s: &Scenario,
    m: &MapSetting,
    points: usize,
    cobweb_steps: usize,
    dir: &std::path::Path,
    curves: &[Curve],
) -> Summary {
    let l0 = s.body.leg_length_m;
    Summary {
        scenario: s.name.clone(),
        k: m.k,
        alpha_rad: m.alpha,
        energy: m.energy,
        points,
        cobweb_steps,
        out_dir: dir.to_path_buf(),
        results: curves
            .iter()
            .map(|c| DynamicsSummary {
                dynamics: c.dynamics.name(),
                defined_points: c.points.iter().filter(|p| p.1.is_ok()).count(),
                fixed_points: c.fixed.fixed_points.clone(),
                cobweb_apex_heights_m: c.orbit.apexes.iter().map(|a| a.height * l0).collect(),
                cobweb_failure: c.orbit.failure.map(|f| f.name()),
            })
            .collect(),
    }
}

/// The text printed without `--json`.
fn table(summary: &Summary, (lo, hi): (f64, f64), l0: f64) -> String {
    let mut t = format!(
        "{}: P_e at K = {:.4}, alpha = {:.4} rad from vertical, energy e = {:.6}; {} points on ({:.5}, {:.5}) m\n",
        summary.scenario,
        summary.k,
        summary.alpha_rad,
        summary.energy,
        summary.points,
        lo * l0,
        hi * l0
    );
    for r in &summary.results {
        let fps: Vec<String> = r
            .fixed_points
            .iter()
            .map(|p| {
                format!(
                    "{:.5} m (slope {:.4}, {})",
                    p.apex_height_m,
                    p.slope,
                    p.label()
                )
            })
            .collect();
        t.push_str(&format!(
            "  {}: P_e defined at {} of {} points; fixed points: {}; cobweb: {}{}\n",
            r.dynamics,
            r.defined_points,
            summary.points,
            if fps.is_empty() {
                "none".to_string()
            } else {
                fps.join(", ")
            },
            plural(r.cobweb_apex_heights_m.len() - 1, "step"),
            r.cobweb_failure
                .map(|f| format!(", then {f}"))
                .unwrap_or_default()
        ));
    }
    t.push_str(&format!("results in {}\n", summary.out_dir.display()));
    t
}

/// `P_e(y)` against `y` (m) with the diagonal, the fixed points and the cobweb.
fn chart(s: &Scenario, m: &MapSetting, curves: &[Curve]) -> LineChart {
    let l0 = s.body.leg_length_m;
    let mut series = Vec::new();
    let (mut xmin, mut xmax) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut extend = |x: f64| {
        xmin = xmin.min(x);
        xmax = xmax.max(x);
    };
    let mut markers = Vec::new();
    for c in curves {
        let color = dynamics_color(c.dynamics);
        // Pen up across the points where P_e is undefined.
        let mut pts = Vec::new();
        for (y, p) in &c.points {
            match p {
                Ok(n) => {
                    extend(y * l0);
                    pts.push((y * l0, n * l0));
                }
                Err(_) => {
                    if pts.last().is_some_and(|p: &(f64, f64)| p.0.is_finite()) {
                        pts.push((f64::NAN, f64::NAN));
                    }
                }
            }
        }
        let label = format!("P_e, {}", c.dynamics);
        series.push(Series::line(label, pts).with_color(color));
        let web: Vec<(f64, f64)> = cobweb(&c.orbit.heights())
            .into_iter()
            .map(|(a, b)| (a * l0, b * l0))
            .collect();
        for p in &web {
            extend(p.0);
        }
        let mut w = Series::line(
            format!(
                "cobweb, {} ({} from the start apex)",
                c.dynamics,
                plural(c.orbit.apexes.len() - 1, "step")
            ),
            web,
        )
        .with_color(color);
        w.width = 1;
        series.push(w);
        for (stable, marker) in [(true, Marker::FilledCircle), (false, Marker::HollowCircle)] {
            let pts: Vec<(f64, f64)> = c
                .fixed
                .fixed_points
                .iter()
                .filter(|p| p.stable == stable)
                .map(|p| (p.apex_height_m, p.apex_height_m))
                .collect();
            if !pts.is_empty() {
                let label = if stable {
                    "stable fixed point"
                } else {
                    "unstable fixed point"
                };
                markers.push(Series::markers(label, pts, marker).with_color(color));
            }
        }
    }
    if xmin < xmax {
        series.insert(
            0,
            Series::dashed("diagonal (next = y)", vec![(xmin, xmin), (xmax, xmax)])
                .with_color((127, 127, 127)),
        );
    }
    series.extend(markers);
    LineChart {
        title: "Apex return map".into(),
        subtitle: format!(
            "{}, k = {:.1} kN/m, alpha0 = {:.1} deg",
            s.name,
            s.body.physical_stiffness(m.k) / 1000.0,
            hopsim::model::alpha0_deg_from_vertical(m.alpha)
        ),
        x_label: "apex height y (m)".into(),
        y_label: "next apex height (m)".into(),
        x_scale: Scale::Linear,
        y_scale: Scale::Linear,
        series,
        vlines: Vec::new(),
        x_range: None,
        y_range: None,
        equal_aspect: false,
    }
}

/// `1 step`, `2 steps`.
fn plural(n: usize, what: &str) -> String {
    if n == 1 {
        format!("{n} {what}")
    } else {
        format!("{n} {what}s")
    }
}
