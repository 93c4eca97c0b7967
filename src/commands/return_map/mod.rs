//! `hopsim return-map`: the apex return map `P_e(y)` at a scenario's energy, stiffness and
//! angle of attack, with its fixed points and a cobweb of the scenario's run, as CSV and a chart.

use super::common::dynamics::DynamicsChoice;
use super::common::error::CommandError;
use super::common::figures::return_map::{chart, plural, MapCurve, MapMeta, Zoom};
use super::common::output::Outputs;
use super::common::reports::{FixedPointReport, FixedPointsReport};
use super::common::scenario::load_scenario;
use super::common::style::FigureOptions;
use anyhow::anyhow;
use hopsim::apex::FixedPointOptions;
use hopsim::export::{csv_records, json_bytes};
use hopsim::plot::{self, Figure};
use hopsim::scenario::Scenario;
use hopsim::setting::MapSetting;
use hopsim::stance::Dynamics;
use serde::Serialize;
use std::path::PathBuf;

mod full_state;

/// The options of `hopsim return-map`.
#[derive(Debug, Clone)]
pub struct Options {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Override a scenario key: KEY=VALUE with a dotted key (`leg.k_kn_per_m=25`), VALUE
    /// read as TOML (else as a string); repeatable, applied in order after the file.
    pub set: Vec<String>,
    /// Stance dynamics or `all` for one curve each; default:
    /// the scenario's `simulation.dynamics`.
    pub dynamics: Option<DynamicsChoice>,
    /// Output folder; results go to DIR/NAME/, NAME being the scenario's name.
    pub out: PathBuf,
    /// Apex heights at which P_e is evaluated (evenly spaced in the touchdown's vertical speed).
    pub points: usize,
    /// Steps of the cobweb (the scenario's run from its start apex); default: `simulation.steps`.
    pub cobweb_steps: Option<usize>,
    /// Print a summary as JSON on stdout.
    pub json: bool,
    /// Write no plots (CSV only).
    pub no_plots: bool,
    /// Apex heights shown: `auto` (the fixed points and the cobweb, with a margin), `full`
    /// (all of P_e) or A:B in m.
    pub zoom: String,
    /// How the figures are sized and written.
    pub figure: FigureOptions,
}

/// Largest `--points`.
pub const MAX_POINTS: usize = 100_000;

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
fn check_args(a: &Options, s: &Scenario) -> Result<usize, CommandError> {
    if !(2..=MAX_POINTS).contains(&a.points) {
        return Err(CommandError::input(anyhow!(
            "--points: expected a number of points in 2..={MAX_POINTS}, got {}",
            a.points
        )));
    }
    let steps = a.cobweb_steps.unwrap_or(s.steps);
    if steps > hopsim::scenario::MAX_STEPS {
        return Err(CommandError::input(anyhow!(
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
fn curve(s: &Scenario, d: Dynamics, ys: &[f64], steps: usize) -> Result<Curve, CommandError> {
    let md = MapSetting::of(s, d).map_err(CommandError::input)?;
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

/// Evaluates the map of each dynamics, writes the CSVs, the summary and the chart, prints the
/// summary.
pub fn execute(o: Options) -> Result<(), CommandError> {
    let mut outputs = Outputs::new();
    let result = execute_with(&o, &mut outputs);
    outputs.finish(result)
}

fn execute_with(a: &Options, outputs: &mut Outputs) -> Result<(), CommandError> {
    let style = a.figure.style()?;
    let zoom: Zoom = a.zoom.parse().map_err(CommandError::input)?;
    let s = load_scenario(&a.scenario, &a.set)?;
    super::common::bipedal::one_leg_only(&s, "return-map")?;
    let steps = check_args(a, &s)?;
    if s.law.is_lossy() {
        return full_state::execute_full_state(a, &s, steps, outputs);
    }
    let dynamics = DynamicsChoice::resolve_for(a.dynamics, &s)?;
    let m = MapSetting::of(&s, dynamics[0]).map_err(CommandError::input)?;
    let Some((lo, hi)) = m.apex_map(&s).range() else {
        return Err(CommandError::input(anyhow!(
            "{}: the start apex's energy is below the touchdown height l0 cos(alpha): P_e is defined nowhere",
            s.source.display()
        )));
    };
    let dir = a.out.join(&s.name);
    outputs.prepare(&dir)?;
    let ys = map_points(lo, hi, a.points);
    let curves = dynamics
        .into_iter()
        .map(|d| curve(&s, d, &ys, steps))
        .collect::<Result<Vec<_>, _>>()?;
    let (map_rows, web_rows) = rows(&s, &curves);
    let csv = |rows: Result<Vec<u8>, _>| rows.map_err(CommandError::runtime);
    outputs.write(&dir, "return_map.csv", &csv(csv_records(&map_rows))?)?;
    outputs.write(&dir, "cobweb.csv", &csv(csv_records(&web_rows))?)?;
    let summary = summarize(&s, &m, a.points, steps, &dir, &curves);
    let file = SummaryFile {
        summary: &summary,
        k_kn_per_m: s.body.physical_stiffness(m.k) / 1000.0,
        alpha0_deg: hopsim::model::alpha0_deg_from_vertical(m.alpha),
        system_energy_j: m.energy * s.body.mass_kg * s.body.gravity_m_s2 * s.body.leg_length_m,
    };
    outputs.write(
        &dir,
        "return_map.json",
        &json_bytes(&file).map_err(CommandError::runtime)?,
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
            &outputs.staged(&dir).join("return_map"),
            &style,
        )
        .map_err(CommandError::runtime)?;
    }
    if a.json {
        let bytes = json_bytes(&summary).map_err(CommandError::runtime)?;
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
