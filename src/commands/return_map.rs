//! `hopsim return-map`: the apex return map `P_e(y)` at a scenario's energy, stiffness and
//! angle of attack, with its fixed points and a cobweb of the scenario's run, as CSV and a chart.

use super::fixed_points::{FixedPointReport, FixedPointsReport};
use crate::cli::{CliError, DynamicsChoice, ReturnMapArgs};
use crate::commands::{prepare, write};
use anyhow::anyhow;
use hopsim::apex::{cobweb, FixedPointOptions};
use hopsim::export::{csv_records, json_bytes};
use hopsim::plot::{self, Figure, LineChart, Marker, Series};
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
pub(crate) struct Summary {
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

/// `return_map.json`: the summary with the physical stiffness and energy, which the figure
/// states (so that `hopsim plot return_map.csv` can redraw it).
#[derive(Serialize)]
struct SummaryFile<'a> {
    #[serde(flatten)]
    summary: &'a Summary,
    k_kn_per_m: f64,
    alpha0_deg: f64,
    system_energy_j: f64,
}

pub fn execute(a: &ReturnMapArgs) -> Result<(), CliError> {
    let style = a.figure.style()?;
    let zoom: Zoom = a.zoom.parse().map_err(CliError::input)?;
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
    let summary = summarize(&s, &m, a.points, steps, &dir, &curves);
    let file = SummaryFile {
        summary: &summary,
        k_kn_per_m: s.body.physical_stiffness(m.k) / 1000.0,
        alpha0_deg: hopsim::model::alpha0_deg_from_vertical(m.alpha),
        system_energy_j: m.energy * s.body.mass_kg * s.body.gravity_m_s2 * s.body.leg_length_m,
    };
    write(
        &dir,
        "return_map.json",
        &json_bytes(&file).map_err(CliError::runtime)?,
    )?;
    if s.plots && !a.no_plots {
        let meta = MapMeta {
            scenario: s.name.clone(),
            k_kn_per_m: file.k_kn_per_m,
            alpha0_deg: file.alpha0_deg,
            energy: m.energy,
            energy_j: file.system_energy_j,
        };
        let data = map_data(&map_rows, &web_rows, &summary);
        let fig = chart(&meta, &data, zoom);
        plot::save_styled(
            &Figure::Lines(fig),
            &crate::commands::staged(&dir).join("return_map"),
            &style,
        )
        .map_err(CliError::runtime)?;
    }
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

/// What the return-map figure states beside the data.
pub(crate) struct MapMeta {
    pub scenario: String,
    pub k_kn_per_m: f64,
    pub alpha0_deg: f64,
    /// Dimensionless apex energy e = E / (m g l0).
    pub energy: f64,
    pub energy_j: f64,
}

/// One dynamics' curve as the figure draws it (heights in m).
pub(crate) struct MapCurve {
    pub dynamics: Dynamics,
    /// `(y, P_e(y))`, `None` where undefined.
    pub points: Vec<(f64, Option<f64>)>,
    /// Apex heights of the cobweb, start included.
    pub cobweb: Vec<f64>,
    /// `(height, stable)` of the fixed points.
    pub fixed: Vec<(f64, bool)>,
}

/// The curves of `return_map.csv` and `cobweb.csv` rows, with the fixed points of the summary.
fn map_data(map: &[MapRow], web: &[CobwebRow], summary: &Summary) -> Vec<MapCurve> {
    summary
        .results
        .iter()
        .filter_map(|r| {
            let dynamics: Dynamics = r.dynamics.parse().ok()?;
            Some(MapCurve {
                dynamics,
                points: map
                    .iter()
                    .filter(|m| m.dynamics == r.dynamics)
                    .map(|m| (m.apex_height_m, m.next_apex_height_m))
                    .collect(),
                cobweb: web
                    .iter()
                    .filter(|w| w.dynamics == r.dynamics)
                    .filter_map(|w| w.apex_height_m)
                    .collect(),
                fixed: r
                    .fixed_points
                    .iter()
                    .map(|p| (p.apex_height_m, p.stable))
                    .collect(),
            })
        })
        .collect()
}

/// The apex heights a return-map figure shows (`--zoom`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Zoom {
    /// The fixed points and the cobweb, with a margin.
    Auto,
    /// All of P_e.
    Full,
    /// From A to B (m).
    Range(f64, f64),
}

impl std::str::FromStr for Zoom {
    type Err = anyhow::Error;
    fn from_str(s: &str) -> anyhow::Result<Zoom> {
        let bad = || {
            anyhow!(
                "--zoom: expected auto, full or A:B (apex heights in m, A < B), got '{}'",
                hopsim::export::cut_text(s)
            )
        };
        match s.trim() {
            "auto" => Ok(Zoom::Auto),
            "full" => Ok(Zoom::Full),
            r => {
                let (a, b) = r.split_once(':').ok_or_else(bad)?;
                let a: f64 = a.trim().parse().map_err(|_| bad())?;
                let b: f64 = b.trim().parse().map_err(|_| bad())?;
                if !(a.is_finite() && b.is_finite() && a < b) {
                    return Err(bad());
                }
                Ok(Zoom::Range(a, b))
            }
        }
    }
}

/// The range of both axes for `zoom`: all defined points of P_e (and their images) for
/// `Full`; the fixed points and the cobweb with a margin of 15 % of their span (at least 3 %
/// of the full range) for `Auto`, or the full range when there are none.
pub(crate) fn zoom_range(curves: &[MapCurve], zoom: Zoom) -> Option<(f64, f64)> {
    let bounds = |vals: &mut dyn Iterator<Item = f64>| {
        vals.filter(|v| v.is_finite())
            .fold(None, |acc: Option<(f64, f64)>, v| {
                Some(acc.map_or((v, v), |(a, b)| (a.min(v), b.max(v))))
            })
    };
    let full = bounds(&mut curves.iter().flat_map(|c| {
        c.points
            .iter()
            .filter_map(|&(y, p)| p.map(|p| [y, p]))
            .flatten()
    }));
    match zoom {
        Zoom::Range(a, b) => Some((a, b)),
        Zoom::Full => full,
        Zoom::Auto => {
            let near = bounds(
                &mut curves
                    .iter()
                    .flat_map(|c| c.cobweb.iter().copied().chain(c.fixed.iter().map(|f| f.0))),
            );
            let Some((lo, hi)) = near else {
                return full;
            };
            let full_span = full.map_or(hi - lo, |(a, b)| b - a);
            let m = (0.15 * (hi - lo)).max(0.03 * full_span).max(1e-6);
            let (mut a, mut b) = (lo - m, hi + m);
            if let Some((fa, fb)) = full {
                (a, b) = (a.max(fa - 0.03 * full_span), b.min(fb + 0.03 * full_span));
            }
            (a < b).then_some((a, b))
        }
    }
}

/// A colour darkened towards black by `f` (0 to 1).
fn darker((r, g, b): (u8, u8, u8), f: f64) -> (u8, u8, u8) {
    let d = |c: u8| (f64::from(c) * (1.0 - f)).round() as u8;
    (d(r), d(g), d(b))
}

/// `P_e(y)` against `y` (m) with the diagonal, the fixed points and the cobweb, on square axes
/// with equal scales over the `zoom` range.
pub(crate) fn chart(meta: &MapMeta, curves: &[MapCurve], zoom: Zoom) -> LineChart {
    let range = zoom_range(curves, zoom);
    let many = curves.len() > 1;
    let mut series = Vec::new();
    if let Some((a, b)) = range.or(Some((0.0, 1.0))) {
        let mut d = Series::dashed("next = y", vec![(a, a), (b, b)]).with_color((120, 120, 120));
        d.width = 1;
        series.push(d);
    }
    let mut markers = Vec::new();
    for (i, c) in curves.iter().enumerate() {
        let color = dynamics_color(c.dynamics);
        let name = |what: &str| {
            if many {
                format!("{what}, {}", c.dynamics)
            } else {
                what.to_string()
            }
        };
        // Pen up across the points where P_e is undefined.
        let mut pts = Vec::new();
        for &(y, p) in &c.points {
            match p {
                Some(n) => pts.push((y, n)),
                None => {
                    if pts.last().is_some_and(|p: &(f64, f64)| p.0.is_finite()) {
                        pts.push((f64::NAN, f64::NAN));
                    }
                }
            }
        }
        series.push(Series::line(name("P_e"), pts).with_color(color));
        // one legend entry for the cobwebs of several dynamics (each in its curve's colour)
        let web_label = if many {
            "cobweb (thin, in the curve's colour)".to_string()
        } else {
            format!(
                "cobweb ({})",
                plural(c.cobweb.len().saturating_sub(1), "step")
            )
        };
        let mut w = Series::line(web_label, cobweb(&c.cobweb)).with_color(darker(color, 0.45));
        w.width = 1;
        series.push(w);
        // Later dynamics get smaller markers, so that coinciding fixed points all show.
        let width = if many { (4 - i as u32).max(1) } else { 3 };
        for (stable, marker) in [(true, Marker::FilledCircle), (false, Marker::HollowCircle)] {
            let pts: Vec<(f64, f64)> = c
                .fixed
                .iter()
                .filter(|p| p.1 == stable)
                .map(|p| (p.0, p.0))
                .collect();
            if !pts.is_empty() {
                let label = if stable {
                    "stable fixed point"
                } else {
                    "unstable fixed point"
                };
                let mut m = Series::markers(label, pts, marker).with_color(darker(color, 0.2));
                m.width = width;
                markers.push(m);
            }
        }
    }
    series.extend(markers);
    let mut subtitle = format!(
        "{}, k = {:.1} kN/m, alpha0 = {:.1} deg, energy {:.0} J (e = E/(m g l0) = {:.4})",
        meta.scenario, meta.k_kn_per_m, meta.alpha0_deg, meta.energy_j, meta.energy
    );
    // (the legend lists only what is in view; say what the zoom leaves out)
    let outside = outside_view(curves, range);
    if outside > 0 {
        subtitle.push_str(&format!(
            "; {} outside the view (--zoom full shows all)",
            plural(outside, "fixed point")
        ));
    }
    LineChart {
        title: "Apex return map".into(),
        subtitle,
        x_label: "apex height y (m)".into(),
        y_label: "next apex height (m)".into(),
        series,
        x_range: range,
        y_range: range,
        equal_aspect: true,
        square: true,
        ..Default::default()
    }
}

/// How many fixed points of `curves` lie outside the view `range` (apex heights, m).
pub(crate) fn outside_view(curves: &[MapCurve], range: Option<(f64, f64)>) -> usize {
    let Some((a, b)) = range else {
        return 0;
    };
    let tol = 1e-3 * (b - a);
    curves
        .iter()
        .flat_map(|c| &c.fixed)
        .filter(|p| !(p.0 >= a - tol && p.0 <= b + tol))
        .count()
}

/// `1 step`, `2 steps`.
fn plural(n: usize, what: &str) -> String {
    if n == 1 {
        format!("{n} {what}")
    } else {
        format!("{n} {what}s")
    }
}
