//! `hopsim basin`: what runs from a grid of start apexes (height x speed, so across energies)
//! do within N steps (converge to a periodic gait, survive without converging, or fail and
//! how), with the exact basin of attraction on the scenario's own energy level; CSV, a
//! categorical heat map and a summary.

use crate::cli::{ChoiceParser, CliError};
use crate::commands::{prepare, write};
use anyhow::anyhow;
use clap::Args;
use hopsim::apex::basin::{chart, ChartCell, ChartOptions, StartOutcome};
use hopsim::apex::measure::{BasinMeasure, FixedPointsMeasure};
use hopsim::apex::{BasinOptions, FixedPointOptions, Measure};
use hopsim::export::{csv_table, json_bytes};
use hopsim::model::Failure;
use hopsim::plot::{self, heat_color, Figure, HeatMap, Marker, Series};
use hopsim::scenario::{parse_range, Range, Scenario, MAX_GRID_CELLS};
use hopsim::setting::{self, MapSetting};
use hopsim::stance::Dynamics;
use hopsim::table::Table;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Arguments of `hopsim basin`.
#[derive(Debug, Args)]
pub struct BasinArgs {
    /// Scenario file (TOML): body, leg, dynamics and the start apex (whose energy level gets
    /// the exact basin).
    pub scenario: PathBuf,
    /// Start apex heights A:B:N in m (default: from the touchdown height l0 cos(alpha) to
    /// 0.6 l0 above it, 81 values).
    #[arg(long, value_name = "A:B:N", allow_hyphen_values = true)]
    pub heights: Option<String>,
    /// Start apex forward speeds A:B:N in m/s (default: 0.5 to 1.5 times the start speed,
    /// 81 values).
    #[arg(long, value_name = "A:B:N", allow_hyphen_values = true)]
    pub speeds: Option<String>,
    /// Apex-to-apex maps of each run, 1..=10000.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_STEPS)]
    pub steps: usize,
    /// Largest number of evaluations of the apex map the chart may take (start apexes x steps).
    #[arg(long, value_name = "N", default_value_t = super::DEFAULT_MAX_WORK)]
    pub max_work: f64,
    #[command(flatten)]
    pub report: crate::cli::ProgressArgs,
    /// Stance dynamics, overriding the scenario's `simulation.dynamics`.
    #[arg(long, value_name = "D", value_parser = ChoiceParser::<Dynamics>::new())]
    pub dynamics: Option<Dynamics>,
    /// Output folder; results go to DIR/NAME/, NAME being the scenario's name.
    #[arg(long, value_name = "DIR", default_value = "output")]
    pub out: PathBuf,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write no plots (CSV only).
    #[arg(long)]
    pub no_plots: bool,
    #[command(flatten)]
    pub figure: crate::cli::FigureArgs,
}

/// Default number of maps of each run.
const DEFAULT_STEPS: usize = 100;
/// Largest number of maps of each run.
const MAX_STEPS: usize = 10_000;
/// Values of each default axis.
const DEFAULT_POINTS: usize = 81;

/// One grid axis as given or by default.
#[derive(Debug, Clone, Copy, Serialize, serde::Deserialize)]
pub(crate) struct Axis {
    from: f64,
    to: f64,
    /// The number of values.
    pub count: usize,
}

impl From<Range> for Axis {
    fn from(r: Range) -> Axis {
        Axis {
            from: r.from,
            to: r.to,
            count: r.count,
        }
    }
}

impl Axis {
    pub(crate) fn values(&self) -> Vec<f64> {
        Range {
            from: self.from,
            to: self.to,
            count: self.count,
        }
        .values()
    }
}

/// A positive range from a flag, or the default.
fn axis(flag: &str, text: &Option<String>, default: Axis) -> Result<Axis, CliError> {
    let Some(t) = text else { return Ok(default) };
    let r = parse_range(flag, t).map_err(|e| CliError::input(anyhow!("{e}")))?;
    if r.from <= 0.0 {
        return Err(CliError::input(anyhow!(
            "{flag}: expected positive values, got a range starting at {}",
            r.from
        )));
    }
    Ok(r.into())
}

#[derive(Serialize)]
struct Summary {
    scenario: String,
    dynamics: &'static str,
    #[serde(rename = "K")]
    k: f64,
    alpha_rad: f64,
    steps: usize,
    /// Convergence tolerance (units of `l0` and `sqrt(g l0)`).
    tolerance: f64,
    heights_m: Axis,
    speeds_m_s: Axis,
    cells: usize,
    converged: usize,
    survived: usize,
    failed: usize,
    /// Failed runs by failure.
    failures: BTreeMap<&'static str, usize>,
    /// System energy of the scenario's start apex (units of `m g l0`).
    energy: f64,
    start_apex_height_m: f64,
    start_apex_speed_m_s: f64,
    /// The basin on the start apex's energy level, of the stable fixed point nearest it.
    stable_apex_height_m: Option<f64>,
    basin_low_m: Option<f64>,
    basin_high_m: Option<f64>,
    basin_low_bound: Option<&'static str>,
    basin_high_bound: Option<&'static str>,
    start_in_basin: bool,
    csv: PathBuf,
    out_dir: PathBuf,
}

pub fn execute(a: &BasinArgs) -> Result<(), CliError> {
    let style = a.figure.style()?;
    let s = Scenario::from_file(&a.scenario).map_err(CliError::input)?;
    let d = a.dynamics.unwrap_or(s.dynamics);
    let m = MapSetting::of(&s, d).map_err(CliError::input)?;
    let (l0, v_unit) = (s.body.leg_length_m, s.body.speed_scale());
    let start = s.start_apex();
    let td_height = l0 * m.alpha.cos();
    let heights = axis(
        "--heights",
        &a.heights,
        Axis {
            from: td_height,
            to: td_height + 0.6 * l0,
            count: DEFAULT_POINTS,
        },
    )?;
    let v0 = start.speed * v_unit;
    let speeds = axis(
        "--speeds",
        &a.speeds,
        Axis {
            from: 0.5 * v0,
            to: 1.5 * v0,
            count: DEFAULT_POINTS,
        },
    )?;
    if !(1..=MAX_STEPS).contains(&a.steps) {
        return Err(CliError::input(anyhow!(
            "--steps: expected a number of steps in 1..={MAX_STEPS}, got {}",
            a.steps
        )));
    }
    let cells = heights.count.saturating_mul(speeds.count);
    if cells > MAX_GRID_CELLS {
        return Err(CliError::input(anyhow!(
            "--heights x --speeds: expected a grid of at most {MAX_GRID_CELLS} cells, got {} x {} = {cells}",
            heights.count,
            speeds.count
        )));
    }
    super::check_work(
        "this chart",
        &format!("{cells} start apexes x {} steps", a.steps),
        cells as f64 * a.steps as f64,
        a.max_work,
    )?;
    let dir = a.out.join(&s.name);
    prepare(&dir)?;

    let opts = ChartOptions {
        steps: a.steps,
        ..ChartOptions::default()
    };
    let (hs, vs) = (heights.values(), speeds.values());
    let ys: Vec<f64> = hs.iter().map(|h| h / l0).collect();
    let vxs: Vec<f64> = vs.iter().map(|v| v / v_unit).collect();
    let bar = super::stability::Bar::new(a.report, ys.len() * vxs.len(), d);
    let cells_out = chart(setting::stance(&s, d), m.leg(), &ys, &vxs, &opts, &bar);

    // The exact basin on the start apex's energy level.
    let measure = BasinMeasure {
        fixed_points: FixedPointsMeasure {
            options: FixedPointOptions::default(),
        },
        options: BasinOptions::default(),
    };
    let basin = measure.compute(&m.apex_map(&s), start);

    let csv_name = format!("basin_{d}.csv");
    write(
        &dir,
        &csv_name,
        &csv_table(&table(&cells_out, l0, v_unit)).map_err(CliError::runtime)?,
    )?;
    let settings = FigureSettings {
        scenario: s.name.clone(),
        dynamics: d,
        leg_length_m: l0,
        gravity_m_s2: s.body.gravity_m_s2,
        energy: m.energy,
        k: m.k,
        alpha_rad: m.alpha,
        heights_m: heights,
        speeds_m_s: speeds,
        steps: a.steps,
        basin_low: basin.low.map(|b| b.height),
        basin_high: basin.high.map(|b| b.height),
        start_apex_height: start.height,
        start_apex_speed_m_s: start.speed * s.body.speed_scale(),
    };
    write(
        &dir,
        &figure_settings_name(d),
        &json_bytes(&settings).map_err(CliError::runtime)?,
    )?;
    if s.plots && !a.no_plots {
        let cats: Vec<usize> = cells_out
            .iter()
            .map(|c| category(c.outcome, c.failure))
            .collect();
        let fig = figure(&settings, &cats);
        plot::save_styled(
            &Figure::Heat(fig),
            &crate::commands::staged(&dir).join(format!("basin_{d}")),
            &style,
        )
        .map_err(CliError::runtime)?;
    }

    let count = |o: StartOutcome| cells_out.iter().filter(|c| c.outcome == o).count();
    let mut failures = BTreeMap::new();
    for c in &cells_out {
        if let Some(f) = c.failure {
            *failures.entry(f.name()).or_insert(0) += 1;
        }
    }
    let summary = Summary {
        scenario: s.name.clone(),
        dynamics: d.name(),
        k: m.k,
        alpha_rad: m.alpha,
        steps: a.steps,
        tolerance: opts.tolerance,
        heights_m: heights,
        speeds_m_s: speeds,
        cells: cells_out.len(),
        converged: count(StartOutcome::Converged),
        survived: count(StartOutcome::Survived),
        failed: count(StartOutcome::Failed),
        failures,
        energy: m.energy,
        start_apex_height_m: start.height * l0,
        start_apex_speed_m_s: v0,
        stable_apex_height_m: basin.fixed_point.map(|y| y * l0),
        basin_low_m: basin.low.map(|b| b.height * l0),
        basin_high_m: basin.high.map(|b| b.height * l0),
        basin_low_bound: basin.low.map(|b| b.kind.name()),
        basin_high_bound: basin.high.map(|b| b.kind.name()),
        start_in_basin: basin.start_in_basin,
        csv: dir.join(&csv_name),
        out_dir: dir.clone(),
    };
    if a.json {
        let bytes = json_bytes(&summary).map_err(CliError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        println!(
            "{}: {} dynamics, {} x {} start apexes (heights {}..{} m, speeds {}..{} m/s), {} steps: {} converged, {} survived, {} failed",
            s.name,
            d,
            heights.count,
            speeds.count,
            heights.from,
            heights.to,
            speeds.from,
            speeds.to,
            a.steps,
            summary.converged,
            summary.survived,
            summary.failed
        );
        match (summary.basin_low_m, summary.basin_high_m) {
            (Some(lo), Some(hi)) => println!(
                "  on the start apex's energy level: basin of the stable fixed point at {:.6} m from {lo:.6} m ({}) to {hi:.6} m ({}); the start apex is {}",
                summary.stable_apex_height_m.unwrap_or(f64::NAN),
                summary.basin_low_bound.unwrap_or(""),
                summary.basin_high_bound.unwrap_or(""),
                if basin.start_in_basin { "inside" } else { "outside" }
            ),
            _ => println!("  on the start apex's energy level: no stable fixed point"),
        }
        println!("results in {}", dir.display());
    }
    Ok(())
}

/// The CSV: one row per start apex, speed-major (the rows of the first speed, heights
/// increasing, then the next speed).
fn table(cells: &[ChartCell], l0: f64, v_unit: f64) -> Table {
    let mut t = Table::new([
        "apex_height_m",
        "apex_speed_m_s",
        "outcome",
        "steps",
        "failure",
    ]);
    for c in cells {
        t.rows.push(vec![
            (c.start.height * l0).into(),
            (c.start.speed * v_unit).into(),
            c.outcome.name().into(),
            c.steps.into(),
            c.failure.map(|f| f.name()).into(),
        ]);
    }
    t
}

/// What the chart's figure needs besides the CSV, written beside it as `basin_D_figure.json`
/// ([`figure_settings_name`]) so that `hopsim plot basin_D.csv` redraws it.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub(crate) struct FigureSettings {
    /// The scenario's name.
    pub scenario: String,
    /// The stance dynamics.
    pub dynamics: Dynamics,
    /// Leg length in m.
    pub leg_length_m: f64,
    /// Gravity in m/s^2.
    pub gravity_m_s2: f64,
    /// System energy of the start apex (units of `m g l0`).
    pub energy: f64,
    /// Dimensionless stiffness.
    #[serde(rename = "K")]
    pub k: f64,
    /// Angle of attack from the vertical, rad.
    pub alpha_rad: f64,
    /// The start heights.
    pub heights_m: Axis,
    /// The start speeds.
    pub speeds_m_s: Axis,
    /// Maps of each run.
    pub steps: usize,
    /// Ends of the exact basin on the start apex's energy level (dimensionless heights).
    pub basin_low: Option<f64>,
    /// See `basin_low`.
    pub basin_high: Option<f64>,
    /// The scenario's start apex height (dimensionless).
    pub start_apex_height: f64,
    /// The scenario's start apex speed in m/s.
    pub start_apex_speed_m_s: f64,
}

/// The file name of the [`FigureSettings`] of dynamics `d`.
pub(crate) fn figure_settings_name(d: Dynamics) -> String {
    format!("basin_{d}_figure.json")
}

/// The category of a cell, ordered failures (in the order of [`Failure::ALL`]), survived,
/// converged: `Failure::ALL.len() + 1` for converged.
pub(crate) fn category(outcome: StartOutcome, failure: Option<Failure>) -> usize {
    match (outcome, failure) {
        (StartOutcome::Converged, _) => Failure::ALL.len() + 1,
        (StartOutcome::Survived, _) => Failure::ALL.len(),
        (StartOutcome::Failed, f) => f.map_or(0, |f| {
            Failure::ALL.iter().position(|g| *g == f).unwrap_or(0)
        }),
    }
}

/// The name of a category.
fn category_name(k: usize) -> String {
    let n = Failure::ALL.len();
    match k {
        k if k == n + 1 => "converged".to_string(),
        k if k == n => "survived (not converged)".to_string(),
        k => format!("failed: {}", Failure::ALL[k].name()),
    }
}

/// The categorical heat map: outcome over start height and speed, with a legend of the
/// outcomes that occur, the start apex's energy level and its exact basin.
pub(crate) fn figure(s: &FigureSettings, cats: &[usize]) -> HeatMap {
    let (l0, g) = (s.leg_length_m, s.gravity_m_s2);
    let (hs, vs) = (s.heights_m.values(), s.speeds_m_s.values());
    let (d, steps) = (s.dynamics, s.steps);
    // The categories that occur, numbered 0, 1, ... in their order (so that their colours
    // lie far apart on the scale), listed converged first.
    let present: Vec<usize> = (0..Failure::ALL.len() + 2)
        .filter(|k| cats.contains(k))
        .collect();
    let code = |k: usize| present.iter().position(|&p| p == k).unwrap_or(0);
    let range = (0.0, (present.len().max(2) - 1) as f64);
    let mut overlay: Vec<Series> = present
        .iter()
        .rev()
        .map(|&k| {
            let c = code(k);
            Series::markers(
                format!("{c}: {}", category_name(k)),
                Vec::new(),
                Marker::FilledCircle,
            )
            .with_color(heat_color(c as f64, range))
        })
        .collect();
    // The start apex's energy level v = sqrt(2 g (e l0 - h)), and its basin on it.
    let level = |h: f64| (2.0 * g * (s.energy * l0 - h)).max(0.0).sqrt();
    let (h0, h1) = (hs[0], hs[hs.len() - 1]);
    let line: Vec<(f64, f64)> = (0..=200)
        .map(|i| h0 + (h1 - h0) * i as f64 / 200.0)
        .filter(|&h| h < s.energy * l0)
        .map(|h| (h, level(h)))
        .collect();
    overlay
        .push(Series::dashed("energy level of the start apex", line).with_color((255, 255, 255)));
    if let (Some(lo), Some(hi)) = (s.basin_low, s.basin_high) {
        let (a, b) = (lo * l0, hi * l0);
        let pts = (0..=100)
            .map(|i| a + (b - a) * i as f64 / 100.0)
            .map(|h| (h, level(h)))
            .collect();
        let mut seg = Series::line("its basin (exact ends)", pts).with_color((255, 255, 255));
        seg.width = 5;
        overlay.push(seg);
    }
    overlay.push(
        Series::markers(
            "start apex",
            vec![(s.start_apex_height * l0, s.start_apex_speed_m_s)],
            Marker::Cross,
        )
        .with_color((255, 0, 0)),
    );
    HeatMap {
        missing_label: String::new(),
        title: format!("Runs from start apexes, {d} dynamics ({steps} steps)"),
        subtitle: format!(
            "{}, K = {:.2}, alpha = {:.1} deg from vertical",
            s.scenario,
            s.k,
            s.alpha_rad.to_degrees()
        ),
        x_label: "start apex height (m)".into(),
        y_label: "start apex speed (m/s)".into(),
        x_values: hs,
        y_values: vs,
        values: cats.iter().map(|&k| Some(code(k) as f64)).collect(),
        colorbar_label: "outcome code (see the legend)".into(),
        value_range: Some(range),
        overlay,
    }
}
