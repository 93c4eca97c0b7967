//! `hopsim basin`: what runs from a grid of start apexes (height x speed, so across energies)
//! do within N steps (converge to a periodic gait, survive without converging, or fail and
//! how), with the exact basin of attraction on the scenario's own energy level; CSV, a
//! categorical heat map and a summary.

mod bipedal;

use super::common::error::CommandError;
use super::common::figures::basin::{category, figure, figure_settings_name, Axis, FigureSettings};
use super::common::output::Outputs;
use super::common::progress::{Bar, ProgressOptions};
use super::common::scenario::load_scenario;
use super::common::style::FigureOptions;
use super::common::work::check_work;
use anyhow::anyhow;
use hopsim::apex::basin::{chart, ChartCell, ChartOptions, StartOutcome};
use hopsim::apex::measure::{BasinMeasure, FixedPointsMeasure};
use hopsim::apex::{BasinOptions, FixedPointOptions, Measure};
use hopsim::export::{csv_table, json_bytes};
use hopsim::plot::{self, Figure};
use hopsim::scenario::{parse_range, MAX_GRID_CELLS};
use hopsim::setting::{self, MapSetting};
use hopsim::stance::Dynamics;
use hopsim::table::Table;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// The options of `hopsim basin`.
#[derive(Debug, Clone)]
pub struct Options {
    /// Scenario file (TOML): body, leg, dynamics and the start apex (whose energy level gets
    /// the exact basin).
    pub scenario: PathBuf,
    /// Override a scenario key: KEY=VALUE with a dotted key (`leg.k_kn_per_m=25`), VALUE
    /// read as TOML (else as a string); repeatable, applied in order after the file.
    pub set: Vec<String>,
    /// Start apex heights A:B:N in m (default: from the touchdown height l0 cos(alpha) to
    /// 0.6 l0 above it, 81 values).
    pub heights: Option<String>,
    /// Start apex forward speeds A:B:N in m/s (default: 0.5 to 1.5 times the start speed,
    /// 81 values).
    pub speeds: Option<String>,
    /// Apex-to-apex maps of each run, 1..=10000.
    pub steps: usize,
    /// Largest number of evaluations of the apex map the chart may take (start apexes x steps).
    pub max_work: f64,
    /// How the chart reports its progress.
    pub report: ProgressOptions,
    /// Stance dynamics, overriding the scenario's `simulation.dynamics`.
    pub dynamics: Option<Dynamics>,
    /// Output folder; results go to DIR/NAME/, NAME being the scenario's name.
    pub out: PathBuf,
    /// Print the summary as JSON on stdout.
    pub json: bool,
    /// Write no plots (CSV only).
    pub no_plots: bool,
    /// How the figures are sized and written.
    pub figure: FigureOptions,
}

/// Default number of maps of each run.
pub const DEFAULT_STEPS: usize = 100;
/// Largest number of maps of each run.
const MAX_STEPS: usize = 10_000;
/// Values of each default axis.
const DEFAULT_POINTS: usize = 81;

/// A positive range from a flag, or the default.
fn axis(flag: &str, text: &Option<String>, default: Axis) -> Result<Axis, CommandError> {
    let Some(t) = text else { return Ok(default) };
    let r = parse_range(flag, t).map_err(|e| CommandError::input(anyhow!("{e}")))?;
    if r.from <= 0.0 {
        return Err(CommandError::input(anyhow!(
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

/// Runs the map from every start apex of the grid, computes the exact basin on the start
/// apex's energy level, writes the files and prints the summary.
pub fn execute(o: Options) -> Result<(), CommandError> {
    let mut outputs = Outputs::new();
    let result = execute_with(&o, &mut outputs);
    outputs.finish(result)
}

fn execute_with(a: &Options, outputs: &mut Outputs) -> Result<(), CommandError> {
    let style = a.figure.style()?;
    let s = load_scenario(&a.scenario, &a.set)?;
    if let Some(setup) = super::common::bipedal::setup(&s) {
        return bipedal::execute(a, &s, setup?, outputs);
    }
    let d = a.dynamics.unwrap_or(s.dynamics);
    let m = MapSetting::of(&s, d).map_err(CommandError::input)?;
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
        return Err(CommandError::input(anyhow!(
            "--steps: expected a number of steps in 1..={MAX_STEPS}, got {}",
            a.steps
        )));
    }
    let cells = heights.count.saturating_mul(speeds.count);
    if cells > MAX_GRID_CELLS {
        return Err(CommandError::input(anyhow!(
            "--heights x --speeds: expected a grid of at most {MAX_GRID_CELLS} cells, got {} x {} = {cells}",
            heights.count,
            speeds.count
        )));
    }
    check_work(
        "this chart",
        &format!("{cells} start apexes x {} steps", a.steps),
        cells as f64 * a.steps as f64,
        a.max_work,
    )?;
    let dir = a.out.join(&s.name);
    outputs.prepare(&dir)?;

    let opts = ChartOptions {
        steps: a.steps,
        ..ChartOptions::default()
    };
    let (hs, vs) = (heights.values(), speeds.values());
    let ys: Vec<f64> = hs.iter().map(|h| h / l0).collect();
    let vxs: Vec<f64> = vs.iter().map(|v| v / v_unit).collect();
    let bar = Bar::new(a.report, ys.len() * vxs.len(), d);
    let cells_out = chart(setting::stance(&s, d), m.leg(), &ys, &vxs, &opts, &bar);

    // The exact basin on the start apex's energy level.
    let measure = BasinMeasure {
        fixed_points: FixedPointsMeasure {
            options: FixedPointOptions::default(),
        },
        options: BasinOptions::default(),
    };
    // (A leg that changes the energy has no energy level of its own: the chart alone.)
    let lossy = s.law.is_lossy();
    let basin = if lossy {
        hopsim::apex::measure::BasinOutput {
            range: None,
            fixed_point: None,
            low: None,
            high: None,
            start_in_basin: false,
            evaluations: 0,
        }
    } else {
        measure.compute(&m.apex_map(&s), start)
    };

    let csv_name = format!("basin_{d}.csv");
    outputs.write(
        &dir,
        &csv_name,
        &csv_table(&table(&cells_out, l0, v_unit)).map_err(CommandError::runtime)?,
    )?;
    let settings = FigureSettings {
        scenario: s.name.clone(),
        leg_law: s.law.describe_for(&s.body),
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
    outputs.write(
        &dir,
        &figure_settings_name(d),
        &json_bytes(&settings).map_err(CommandError::runtime)?,
    )?;
    if s.plots && !a.no_plots {
        let cats: Vec<usize> = cells_out
            .iter()
            .map(|c| category(c.outcome, c.failure))
            .collect();
        let fig = figure(&settings, &cats);
        plot::save_styled(
            &Figure::Heat(fig),
            &outputs.staged(&dir).join(format!("basin_{d}")),
            &style,
        )
        .map_err(CommandError::runtime)?;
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
        let bytes = json_bytes(&summary).map_err(CommandError::runtime)?;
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
            _ if lossy => println!(
                "  the leg loses and gains energy: the runs are those of the full-state map, and no energy level has a basin of its own"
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
