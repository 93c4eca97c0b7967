//! `hopsim stability`: sweeps a (stiffness, angle of attack) grid at a scenario's system energy
//! with [`hopsim::apex::sweep()`], for one or all stance dynamics; writes one CSV per dynamics,
//! heat maps, a comparison of the stable regions, and prints a summary.

use super::return_map::dynamics_color;
use crate::cli::{CliError, DynamicsChoice, StabilityArgs};
use crate::commands::merge::RunInfo;
use crate::commands::{merge, overrides, prepare, write};
use anyhow::anyhow;
use hopsim::apex::measure::{CriterionMeasure, MinSpeedMeasure, SpeedTally};
use hopsim::apex::Part;
use hopsim::apex::{self, mask_iou, Measure, Progress, SweepOptions, SweepResult};
use hopsim::export::{csv_table, json_bytes};
use hopsim::leg::PolicyKind;
use hopsim::plot::{self, mask_outline, Figure, HeatMap, Heatmaps, LineChart, Scale, Series};
use hopsim::scenario::{
    parse_range, AngleAxis, Criterion, GridError, NamedRangeError, Overlay, Range, Scenario,
    StabilityGrid, StiffnessAxis, DEFAULT_STABILITY_STEPS,
};
use hopsim::setting::{self, Axes};
use hopsim::shard::{Manifest, Shard};
use hopsim::stance::Dynamics;
use hopsim::table::{Table, Value};
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// The axis flags of a grid command (`--k-kn`, `--K`, `--alpha0-deg`, `--alpha`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct AxisFlags<'a> {
    pub k_kn: Option<&'a str>,
    pub big_k: Option<&'a str>,
    pub alpha0_deg: Option<&'a str>,
    pub alpha: Option<&'a str>,
}

/// A grid's two axes, each with the flag or key it came from (for error messages).
#[derive(Debug, Clone)]
pub(crate) struct ResolvedAxes {
    pub stiffness: StiffnessAxis,
    pub k_name: String,
    pub angle: AngleAxis,
    pub a_name: String,
}

/// The scenario keys of a grid's axes: (`k_kn_per_m` or `K`, `alpha0_deg` or `alpha_rad`).
pub(crate) fn axis_keys(
    stiffness: &StiffnessAxis,
    angle: &AngleAxis,
) -> (&'static str, &'static str) {
    (
        match stiffness {
            StiffnessAxis::KknPerM(_) => "k_kn_per_m",
            StiffnessAxis::K(_) => "K",
        },
        match angle {
            AngleAxis::Alpha0Deg(_) => "alpha0_deg",
            AngleAxis::AlphaRad(_) => "alpha_rad",
        },
    )
}

/// The axes from the command line and the scenario's `[stability]` table; every error names
/// the flag or key concerned.
pub(crate) fn resolve_axes(f: AxisFlags, s: &Scenario) -> Result<ResolvedAxes, CliError> {
    let file = s.source.display();
    let table = s.stability.as_ref();
    let (stiffness, k_name) = match (f.k_kn, f.big_k, table) {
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
            format!("stability.{}", axis_keys(&g.stiffness, &g.angle).0),
        ),
        (None, None, None) => {
            return Err(CliError::input(anyhow!(
                "no stiffness axis: give --k-kn A:B:N (kN/m) or --K A:B:N, or set stability.k_kn_per_m or stability.K in {file}"
            )))
        }
    };
    stiffness.validate().map_err(|e| bad(&k_name, e))?;
    let (angle, a_name) = match (f.alpha0_deg, f.alpha, table) {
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
            format!("stability.{}", axis_keys(&g.stiffness, &g.angle).1),
        ),
        (None, None, None) => {
            return Err(CliError::input(anyhow!(
                "no angle axis: give --alpha0-deg A:B:N (deg from horizontal) or --alpha A:B:N (rad from vertical), or set stability.alpha0_deg or stability.alpha_rad in {file}"
            )))
        }
    };
    angle.validate().map_err(|e| bad(&a_name, e))?;
    Ok(ResolvedAxes {
        stiffness,
        k_name,
        angle,
        a_name,
    })
}

/// The grid from the command line and the scenario's `[stability]` table; every error names
/// the flag or key concerned.
pub fn resolve_grid(a: &StabilityArgs, s: &Scenario) -> Result<StabilityGrid, CliError> {
    // A retraction axis stands in for the stiffness axis: a placeholder stiffness axis of as
    // many values (the cells' stiffness is the scenario's, see `retraction_axis`).
    let placeholder = retraction_axis(a, s)?.map(|r| match r.count {
        1 => "1:1:1".to_string(),
        n => format!("1:2:{n}"),
    });
    let flags = AxisFlags {
        k_kn: a.axes.k_kn.as_deref(),
        big_k: a.axes.big_k.as_deref().or(placeholder.as_deref()),
        alpha0_deg: a.axes.alpha0_deg.as_deref(),
        alpha: a.axes.alpha.as_deref(),
    };
    let ResolvedAxes {
        stiffness,
        mut k_name,
        angle,
        a_name,
    } = resolve_axes(flags, s)?;
    if placeholder.is_some() {
        k_name = "--retraction-deg-s".to_string();
    }
    let file = s.source.display();
    let table = s.stability.as_ref();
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

/// `--retraction-deg-s A:B:N` (deg/s, finite), not with the deadbeat policy.
pub fn retraction_axis(a: &StabilityArgs, s: &Scenario) -> Result<Option<Range>, CliError> {
    let Some(text) = &a.retraction_deg_s else {
        return Ok(None);
    };
    let r = parse_range("--retraction-deg-s", text).map_err(bad_msg)?;
    if !(r.from.is_finite() && r.to.is_finite()) {
        return Err(bad(
            "--retraction-deg-s",
            format!(
                "expected finite rates in deg/s, got {:?}",
                hopsim::export::cut_text(text)
            ),
        ));
    }
    if s.leg_control.policy(&s.body).kind() == PolicyKind::Deadbeat {
        return Err(bad(
            "--retraction-deg-s",
            format!(
                "applies to leg.policy = \"fixed\" or \"retraction\"; {} has \"deadbeat\"",
                s.source.display()
            ),
        ));
    }
    if a.shard.is_some() {
        return Err(bad(
            "--retraction-deg-s",
            "cannot be sharded (--shard): run the chart whole",
        ));
    }
    Ok(Some(r))
}

/// `--speed-range A:B` (m/s, `0 < A < B`), only with the `min-speed` criterion.
fn speed_range(a: &StabilityArgs, criterion: Criterion) -> Result<(f64, f64), CliError> {
    let Some(text) = &a.speed_range else {
        return Ok(MinSpeedMeasure::DEFAULT_SPEED_RANGE_M_S);
    };
    if criterion != Criterion::MinSpeed {
        return Err(CliError::input(anyhow!(
            "--speed-range: applies only to --criterion min-speed (the criterion is {criterion})"
        )));
    }
    let parts: Vec<&str> = text.split(':').collect();
    let nums: Option<Vec<f64>> = parts.iter().map(|p| p.trim().parse::<f64>().ok()).collect();
    match nums.as_deref() {
        Some(&[lo, hi]) if lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi => Ok((lo, hi)),
        _ => Err(CliError::input(anyhow!(
            "--speed-range: expected A:B, start apex speeds in m/s with 0 < A < B, got {:?}",
            hopsim::export::cut_text(text)
        ))),
    }
}

pub(crate) fn bad(flag: &str, e: impl std::fmt::Display) -> CliError {
    CliError::input(anyhow!("{flag}: {e}"))
}

fn bad_msg(e: NamedRangeError) -> CliError {
    CliError::input(anyhow!("{e}"))
}

/// The axes of a stability grid as the summaries of `stability` and `validity` report them.
#[derive(Serialize)]
pub(crate) struct GridAxesSummary {
    pub stiffness_axis: &'static str,
    pub stiffness: String,
    pub angle_axis: &'static str,
    pub angle: String,
    pub k_values: usize,
    pub angle_values: usize,
    pub cells: usize,
}

impl GridAxesSummary {
    /// The axes of `g`.
    pub(crate) fn of(g: &StabilityGrid) -> GridAxesSummary {
        let (stiffness_axis, angle_axis) = axis_keys(&g.stiffness, &g.angle);
        GridAxesSummary {
            stiffness_axis,
            stiffness: g.stiffness.range().to_string(),
            angle_axis,
            angle: g.angle.range().to_string(),
            k_values: g.stiffness.range().count,
            angle_values: g.angle.range().count,
            cells: g.cells(),
        }
    }
}

#[derive(Serialize)]
struct GridSummary {
    #[serde(flatten)]
    axes: GridAxesSummary,
    steps: usize,
    criterion: &'static str,
    stable_rule: &'static str,
    /// Criterion `min-speed`: the start apex speeds, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    speed_range_m_s: Option<(f64, f64)>,
}

#[derive(Serialize)]
struct DynamicsSummary {
    cells: usize,
    stable_cells: usize,
    /// `null` when steps were not computed.
    survived_cells: Option<usize>,
    /// `null` when fixed points were not computed.
    fixed_point_cells: Option<usize>,
    /// Criterion `min-speed`: cells with a stable speed in the range, and the lowest and
    /// highest such speed over the grid (m/s).
    #[serde(skip_serializing_if = "Option::is_none")]
    min_speed: Option<SpeedTally>,
    /// Criterion `full-state`: cells with a stable full-state fixed point.
    #[serde(skip_serializing_if = "Option::is_none")]
    full_state_cells: Option<usize>,
    /// Only for non-numerical dynamics; `null` when the numerical one was not swept.
    #[serde(skip_serializing_if = "Option::is_none")]
    iou_with_numerical: Option<Option<f64>>,
    /// Why the approximate stance has no stable region (only for it).
    #[serde(skip_serializing_if = "Option::is_none")]
    note: Option<&'static str>,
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

/// What one dynamics' sweep gave.
type Swept = SweepResult<<CriterionMeasure as Measure>::Output>;

/// Progress of one dynamics' sweep: a bar on a terminal; elsewhere (a log file, a batch job)
/// a line every few seconds once the sweep has run that long, from the start with `--progress`.
pub(crate) struct Bar(Option<Shown>);

enum Shown {
    Terminal(indicatif::ProgressBar),
    Lines(Lines),
}

/// Progress as lines on stderr.
pub(crate) struct Lines {
    name: &'static str,
    total: usize,
    done: std::sync::atomic::AtomicUsize,
    start: std::time::Instant,
    last: std::sync::Mutex<std::time::Instant>,
    forced: bool,
}

/// Seconds between progress lines.
const LINE_INTERVAL_S: u64 = 5;

impl Lines {
    fn line(&self, done: usize) {
        let s = self.start.elapsed().as_secs_f64();
        let pct = 100.0 * done as f64 / self.total.max(1) as f64;
        eprintln!(
            "{}: {done}/{} cells ({pct:.0} %), {s:.0} s",
            self.name, self.total
        );
    }
}

impl Bar {
    /// `--quiet`: nothing; `--progress`: lines from the start when stderr is not a terminal.
    pub(crate) fn new(report: crate::cli::ProgressArgs, cells: usize, d: Dynamics) -> Bar {
        let progress = report.progress;
        if report.quiet {
            return Bar(None);
        }
        if std::io::stderr().is_terminal() {
            let b = indicatif::ProgressBar::new(cells as u64);
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{prefix:>12} [{bar:40}] {pos}/{len} cells, {elapsed} (eta {eta})",
            ) {
                b.set_style(style.progress_chars("=> "));
            }
            b.set_prefix(d.name());
            return Bar(Some(Shown::Terminal(b)));
        }
        let now = std::time::Instant::now();
        let lines = Lines {
            name: d.name(),
            total: cells,
            done: Default::default(),
            start: now,
            last: std::sync::Mutex::new(now),
            forced: progress,
        };
        if progress {
            lines.line(0);
        }
        Bar(Some(Shown::Lines(lines)))
    }
}

impl Progress for Bar {
    fn cell_done(&self) {
        match &self.0 {
            Some(Shown::Terminal(b)) => b.inc(1),
            Some(Shown::Lines(l)) => {
                let done = l.done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                let interval = std::time::Duration::from_secs(LINE_INTERVAL_S);
                if let Ok(mut last) = l.last.try_lock() {
                    if last.elapsed() >= interval {
                        *last = std::time::Instant::now();
                        l.line(done);
                    }
                }
            }
            None => {}
        }
    }

    fn finish(&self) {
        match &self.0 {
            Some(Shown::Terminal(b)) => b.finish_and_clear(),
            Some(Shown::Lines(l)) => {
                let long = l.start.elapsed().as_secs() >= LINE_INTERVAL_S;
                if l.forced || long {
                    l.line(l.done.load(std::sync::atomic::Ordering::Relaxed));
                }
            }
            None => {}
        }
    }
}

/// Evaluations of the apex map a sweep of `grid` with `criterion` takes, about.
fn sweep_work(grid: &StabilityGrid, dynamics: usize) -> (f64, String) {
    let (per_cell, parts) = grid.criterion.cell_work(grid.steps);
    let cells = grid.cells() as f64 * dynamics as f64;
    (
        cells * per_cell,
        format!("{} cells x {dynamics} dynamics x ({parts})", grid.cells()),
    )
}

pub fn execute(a: &StabilityArgs) -> Result<(), CliError> {
    let style = a.figure.style()?;
    let s = crate::commands::load_scenario(&a.scenario, &a.set)?;
    let grid = resolve_grid(a, &s)?;
    let shard = super::shard_arg(a.shard.as_deref())?;
    let dynamics = DynamicsChoice::resolve(a.dynamics, s.dynamics);
    let (work, how) = sweep_work(&grid, dynamics.len());
    super::check_work("this sweep", &how, work, a.max_work)?;
    let dir = a.out.join(&s.name);
    prepare(&dir)?;
    let rates = retraction_axis(a, &s)?;
    let mut axes = Axes::new(&grid, &s.body);
    let opts = SweepOptions::new(s.start_apex()).with_policy(s.leg_policy());
    let speeds = speed_range(a, grid.criterion)?;
    let mut measure = CriterionMeasure::new(grid.criterion, grid.steps);
    measure.min_speed = MinSpeedMeasure::new(&s.body, speeds);
    let plots = s.plots && !a.no_plots;

    if let Some(shard) = shard {
        return write_shard(a, &s, &grid, &dynamics, shard, &dir, speeds, plots);
    }

    let mut results: Vec<(Dynamics, Swept)> = Vec::new();
    let mut tables = Vec::new();
    for &d in &dynamics {
        let bar = Bar::new(a.report, grid.cells(), d);
        if let Some(r) = &rates {
            // The scenario's stiffness, resolved for this dynamics (symmetric: its own K*).
            let k = setting::MapSetting::of(&s, d).map_err(CliError::input)?.k;
            axes = Axes::new(&grid, &s.body).with_retraction(r.values(), k, &s.body);
        }
        let policies = axes.column_policies(opts.policy, &s.body);
        let model = setting::stance(&s, d);
        let r = apex::sweep_policies(model, &axes.grid(), &policies, &opts, &measure, &bar);
        let t = cells_table(&axes, 0, &r.cells, &measure, &s.body);
        tables.push((d, csv_table(&t).map_err(CliError::runtime)?));
        results.push((d, r));
    }
    // (With a retraction axis the dynamics differ in their stiffness only, not in the axes
    // the figures draw.)
    let settings = FigureSettings::new(&s, &grid, speeds, rates);
    write_outputs_styled(
        &dir,
        &settings,
        &axes,
        &measure,
        &tables,
        plots.then_some(&style),
    )?;

    let mut summary = summarize(&s, &grid, &measure, &dir, &results);
    if let Some(r) = &settings.retraction_deg_s {
        summary.grid.axes.stiffness_axis = "retraction_deg_s";
        summary.grid.axes.stiffness = r.to_string();
    }
    if a.json {
        let bytes = json_bytes(&summary).map_err(CliError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        println!(
            "{}: {} x {} = {} cells ({} {}, {} {}), {} steps, criterion {}; stable: {}",
            s.name,
            summary.grid.axes.k_values,
            summary.grid.axes.angle_values,
            summary.grid.axes.cells,
            summary.grid.axes.stiffness_axis,
            summary.grid.axes.stiffness,
            summary.grid.axes.angle_axis,
            summary.grid.axes.angle,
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
            if let Some(m) = &x.min_speed {
                if let (Some(lo), Some(hi)) = (m.min_stable_speed_m_s, m.max_stable_speed_m_s) {
                    line.push_str(&format!(", stable from {lo:.3} to {hi:.3} m/s"));
                }
            }
            if let Some(n) = x.full_state_cells {
                line.push_str(&format!(", {n} with a stable full-state fixed point"));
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

/// The settings a merge of `stability` shards needs to write what an unsharded run writes.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub(crate) struct ShardSettings {
    /// The scenario (with its `--set` overrides; without its file's path).
    pub scenario: Scenario,
    /// The grid.
    pub grid: StabilityGrid,
    /// `--speed-range`, m/s.
    pub speed_range_m_s: (f64, f64),
    /// Whether plots are written.
    pub plots: bool,
}

impl ShardSettings {
    /// The axes and the measure of the run.
    pub(crate) fn axes_and_measure(&self) -> (Axes, CriterionMeasure) {
        let s = &self.scenario;
        let mut measure = CriterionMeasure::new(self.grid.criterion, self.grid.steps);
        measure.min_speed = MinSpeedMeasure::new(&s.body, self.speed_range_m_s);
        (Axes::new(&self.grid, &s.body), measure)
    }
}

/// What `hopsim plot stability_D.csv` needs to redraw the stability figures exactly as the
/// command drew them (the grid, the criterion and its settings, the scenario for the subtitle),
/// written beside the CSVs as [`FIGURE_SETTINGS`].
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub(crate) struct FigureSettings {
    /// The scenario (with its `--set` overrides; without its file's path).
    pub scenario: Scenario,
    /// The grid.
    pub grid: StabilityGrid,
    /// `--speed-range`, m/s.
    pub speed_range_m_s: (f64, f64),
    /// `--retraction-deg-s`, the retraction-rate axis in place of the stiffness axis.
    pub retraction_deg_s: Option<Range>,
}

/// The file name of the [`FigureSettings`] beside the stability CSVs.
pub(crate) const FIGURE_SETTINGS: &str = "stability_figure.json";

impl FigureSettings {
    /// The settings of a run of `scenario` (its source path left out, so that a merge of
    /// shards writes the same file).
    pub(crate) fn new(
        scenario: &Scenario,
        grid: &StabilityGrid,
        speed_range_m_s: (f64, f64),
        retraction_deg_s: Option<Range>,
    ) -> FigureSettings {
        let mut scenario = scenario.clone();
        scenario.source = PathBuf::new();
        FigureSettings {
            scenario,
            grid: *grid,
            speed_range_m_s,
            retraction_deg_s,
        }
    }

    /// The axes and the measure of the figures of dynamics `d`, as the command builds them.
    pub(crate) fn axes_and_measure(
        &self,
        d: Dynamics,
    ) -> Result<(Axes, CriterionMeasure), CliError> {
        let s = &self.scenario;
        let mut measure = CriterionMeasure::new(self.grid.criterion, self.grid.steps);
        measure.min_speed = MinSpeedMeasure::new(&s.body, self.speed_range_m_s);
        let mut axes = Axes::new(&self.grid, &s.body);
        if let Some(r) = &self.retraction_deg_s {
            let k = setting::MapSetting::of(s, d).map_err(CliError::input)?.k;
            axes = axes.with_retraction(r.values(), k, &s.body);
        }
        Ok((axes, measure))
    }

    /// The stability figure of dynamics `d` from its CSV `bytes`, as the command draws it.
    pub(crate) fn figure(&self, d: Dynamics, bytes: &[u8]) -> anyhow::Result<Heatmaps> {
        let (axes, measure) = self.axes_and_measure(d).map_err(|e| anyhow!("{e}"))?;
        let cols = grid_columns(&axes, bytes)?;
        Ok(heat_maps(&self.scenario, &axes, d, &cols, &measure))
    }

    /// The comparison of the stable regions of the dynamics of `tables` (each with its CSV's
    /// bytes, in the command's order), as the command draws it.
    pub(crate) fn compare_figure(
        &self,
        tables: &[(Dynamics, Vec<u8>)],
    ) -> anyhow::Result<LineChart> {
        let Some((first, _)) = tables.first() else {
            return Err(anyhow!("no stability CSV to compare"));
        };
        let (axes, _) = self.axes_and_measure(*first).map_err(|e| anyhow!("{e}"))?;
        let mut columns = Vec::new();
        for (d, bytes) in tables {
            let cols = grid_columns(&axes, bytes).map_err(|e| anyhow!("stability_{d}.csv: {e}"))?;
            columns.push((*d, cols));
        }
        Ok(compare(&self.scenario, &axes, &columns))
    }
}

/// The columns of a stability CSV's `bytes`, whose rows must fill the grid of `axes`.
fn grid_columns(axes: &Axes, bytes: &[u8]) -> anyhow::Result<Columns> {
    let cols = Columns::parse(bytes)?;
    if cols.rows.len() != axes.k_axis.len() * axes.a_axis.len() {
        return Err(anyhow!(
            "{} rows, but the settings in {FIGURE_SETTINGS} give a grid of {} x {} cells",
            cols.rows.len(),
            axes.k_axis.len(),
            axes.a_axis.len()
        ));
    }
    Ok(cols)
}

/// `--shard I/N`: sweeps the shard's cells and writes its parts and manifest.
#[allow(clippy::too_many_arguments)]
fn write_shard(
    a: &StabilityArgs,
    s: &Scenario,
    grid: &StabilityGrid,
    dynamics: &[Dynamics],
    shard: Shard,
    dir: &Path,
    speeds: (f64, f64),
    plots: bool,
) -> Result<(), CliError> {
    let overlay = Overlay::from_file(&a.scenario, &overrides(&a.set)?).map_err(CliError::input)?;
    let mut scenario = s.clone();
    scenario.source = PathBuf::new();
    let settings = ShardSettings {
        scenario,
        grid: *grid,
        speed_range_m_s: speeds,
        plots,
    };
    let (axes, measure) = settings.axes_and_measure();
    let range = shard.cells(grid.cells());
    let opts = SweepOptions::new(s.start_apex()).with_policy(s.leg_policy());
    let mut outputs = Vec::new();
    for &d in dynamics {
        let bar = Bar::new(a.report, range.len(), d);
        let cells = apex::sweep::sweep_range(
            setting::stance(s, d),
            &axes.grid(),
            &opts,
            &measure,
            range.clone(),
            &bar,
        );
        let t = cells_table(&axes, range.start, &cells, &measure, &s.body);
        outputs.push((
            format!("stability_{d}.csv"),
            csv_table(&t).map_err(CliError::runtime)?,
        ));
    }
    let (k_key, a_key) = axis_keys(&grid.stiffness, &grid.angle);
    let run = RunInfo {
        command: "stability",
        scenario: s.name.clone(),
        scenario_hash: overlay.content_hash(),
        criterion: grid.criterion.name().to_string(),
        dynamics: dynamics.iter().map(|d| d.name().to_string()).collect(),
        grid: serde_json::json!({
            format!("stability.{k_key}"): grid.stiffness.range().to_string(),
            format!("stability.{a_key}"): grid.angle.range().to_string(),
            "steps": grid.steps,
        }),
        cells: grid.cells(),
        output_format: "csv",
        settings: serde_json::to_value(&settings).map_err(CliError::runtime)?,
    };
    let manifest = merge::write_part(dir, "stability", &run, shard, &outputs)?;
    if a.json {
        let bytes = json_bytes(&manifest).map_err(CliError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        println!(
            "{}: shard {shard} of the {} cells: cells {}..{}, in {}",
            s.name,
            grid.cells(),
            range.start,
            range.end,
            dir.join(Manifest::file_name("stability", &shard)).display()
        );
    }
    Ok(())
}

/// The table of the cells `first..` of a stability grid: `k_kn_per_m`, `K`, `alpha0_deg`,
/// `alpha_rad`, the measure's columns and `in_stable_region` (the measure's rule); with a
/// retraction axis also `retraction_deg_s`, last.
pub(crate) fn cells_table(
    axes: &Axes,
    first: usize,
    cells: &[apex::sweep::Cell<<CriterionMeasure as Measure>::Output>],
    measure: &CriterionMeasure,
    body: &hopsim::model::Body,
) -> Table {
    let nk = axes.k_values.len();
    let mut t = Table::new(
        ["k_kn_per_m", "K", "alpha0_deg", "alpha_rad"]
            .into_iter()
            .chain(measure.columns())
            .chain(["in_stable_region"])
            .chain(axes.retraction_deg_s.as_ref().map(|_| "retraction_deg_s")),
    );
    for (n, cell) in cells.iter().enumerate() {
        let i = first + n;
        let (ia, ik) = (i / nk, i % nk);
        let mut row: Vec<Value> = vec![
            axes.k_kn[ik].into(),
            axes.k_values[ik].into(),
            axes.alpha0_deg[ia].into(),
            axes.alpha_values[ia].into(),
        ];
        measure.values(&cell.output, body, &mut row);
        row.push(measure.stable(&cell.output).unwrap_or(false).into());
        if let Some(rates) = &axes.retraction_deg_s {
            row.push(rates[ik].into());
        }
        t.rows.push(row);
    }
    t
}

/// Writes the CSV of each dynamics and, with `plots`, the figures drawn from those CSVs (so
/// that a merge of shards, which has only the tables, draws the same figures).
/// The [`FigureSettings`] are written beside them, for `hopsim plot`.
pub(crate) fn write_outputs(
    dir: &Path,
    settings: &FigureSettings,
    axes: &Axes,
    measure: &CriterionMeasure,
    tables: &[(Dynamics, Vec<u8>)],
    plots: bool,
) -> Result<(), CliError> {
    let style = hopsim::plot::Style::default();
    write_outputs_styled(
        dir,
        settings,
        axes,
        measure,
        tables,
        plots.then_some(&style),
    )
}

/// [`write_outputs`] with the figures in `style` (none for `None`).
pub(crate) fn write_outputs_styled(
    dir: &Path,
    settings: &FigureSettings,
    axes: &Axes,
    measure: &CriterionMeasure,
    tables: &[(Dynamics, Vec<u8>)],
    style: Option<&hopsim::plot::Style>,
) -> Result<(), CliError> {
    let s = &settings.scenario;
    write(
        dir,
        FIGURE_SETTINGS,
        &json_bytes(settings).map_err(CliError::runtime)?,
    )?;
    let mut columns = Vec::new();
    for (d, bytes) in tables {
        write(dir, &format!("stability_{d}.csv"), bytes)?;
        if let Some(style) = style {
            let cols = Columns::parse(bytes).map_err(CliError::runtime)?;
            let fig = heat_maps(s, axes, *d, &cols, measure);
            plot::save_styled(
                &Figure::Heats(fig),
                &crate::commands::staged(dir).join(format!("stability_{d}")),
                style,
            )
            .map_err(CliError::runtime)?;
            columns.push((*d, cols));
        }
    }
    if let (Some(style), true) = (style, columns.len() > 1) {
        let fig = compare(s, axes, &columns);
        plot::save_styled(
            &Figure::Lines(fig),
            &crate::commands::staged(dir).join("stability_compare"),
            style,
        )
        .map_err(CliError::runtime)?;
    }
    Ok(())
}

/// A stability CSV read back: its header and its fields, for the figures.
pub(crate) struct Columns {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Columns {
    pub(crate) fn parse(bytes: &[u8]) -> anyhow::Result<Columns> {
        let mut r = csv::ReaderBuilder::new().from_reader(bytes);
        let header = r.headers()?.iter().map(str::to_string).collect();
        let mut rows = Vec::new();
        for rec in r.records() {
            rows.push(rec?.iter().map(str::to_string).collect());
        }
        Ok(Columns { header, rows })
    }

    fn field(&self, name: &str) -> Vec<&str> {
        match self.header.iter().position(|h| h == name) {
            Some(i) => self.rows.iter().map(|r| r[i].as_str()).collect(),
            None => vec![""; self.rows.len()],
        }
    }

    /// The numbers of a column (`None` for an empty field).
    fn numbers(&self, name: &str) -> Vec<Option<f64>> {
        self.field(name)
            .into_iter()
            .map(|f| f.parse::<f64>().ok())
            .collect()
    }

    /// The stable region (`in_stable_region`).
    fn mask(&self) -> Vec<bool> {
        self.field("in_stable_region")
            .into_iter()
            .map(|f| f == "true")
            .collect()
    }
}

fn summarize(
    s: &Scenario,
    g: &StabilityGrid,
    measure: &CriterionMeasure,
    dir: &Path,
    results: &[(Dynamics, Swept)],
) -> Summary {
    let numerical = results
        .iter()
        .find(|(d, _)| *d == Dynamics::reference())
        .map(|(_, r)| r.stable_mask(measure));
    let start = s.start_apex();
    let v = s.body.speed_scale();
    Summary {
        scenario: s.name.clone(),
        energy: start.energy(),
        start_apex_height_m: start.height * s.body.leg_length_m,
        start_apex_speed_m_s: start.speed * v,
        grid: GridSummary {
            axes: GridAxesSummary::of(g),
            steps: g.steps,
            criterion: g.criterion.name(),
            stable_rule: measure.rule(),
            speed_range_m_s: (g.criterion.part() == Part::MinSpeed)
                .then_some(measure.min_speed.speed_range_m_s),
        },
        out_dir: dir.to_path_buf(),
        dynamics: results
            .iter()
            .map(|(d, r)| {
                let mask = r.stable_mask(measure);
                let count = |m: &[bool]| m.iter().filter(|&&x| x).count();
                let tally = measure.tally(&r.table(measure, &s.body));
                let x = DynamicsSummary {
                    cells: r.cells.len(),
                    stable_cells: count(&mask),
                    survived_cells: tally.survived_cells,
                    fixed_point_cells: tally.fixed_point_cells,
                    min_speed: tally.min_speed,
                    full_state_cells: tally.full_state_cells,
                    iou_with_numerical: d
                        .is_approximation()
                        .then(|| numerical.as_ref().map(|n| mask_iou(n, &mask))),
                    note: (*d == Dynamics::Approximate)
                        .then_some(hopsim::report::APPROXIMATE_STABILITY_NOTE),
                    csv: dir.join(format!("stability_{d}.csv")),
                };
                (d.name(), x)
            })
            .collect(),
    }
}

/// The setting of the stability figures, for their subtitle.
pub(crate) fn setting(s: &Scenario) -> String {
    format!(
        "{}, start apex {:.2} m at {:.2} m/s",
        s.name,
        s.start_apex().height * s.body.leg_length_m,
        s.start_apex().speed * s.body.speed_scale()
    )
}

/// What a grey cell of the steps map means: no run could be made there.
pub(crate) const MISSING_RUN: &str = "no run (setting not computable)";
/// What a grey cell of the fixed-point and basin maps means.
pub(crate) const MISSING_FIXED_POINT: &str = "no stable fixed point";
/// What a grey cell of the speed maps means.
pub(crate) const MISSING_SPEED: &str = "no stable speed in the range";
/// What a grey cell of the full-state map means.
pub(crate) const MISSING_FULL_STATE: &str = "no stable full-state fixed point";

/// Steps survived and |slope| of the stable fixed point (the maps that were computed), with
/// the stable region's outline on each.
fn heat_maps(
    s: &Scenario,
    axes: &Axes,
    d: Dynamics,
    r: &Columns,
    measure: &CriterionMeasure,
) -> Heatmaps {
    let mask = r.mask();
    let max_steps = measure.steps.max_steps;
    let outline = mask_outline(&axes.k_axis, &axes.a_axis, &mask);
    let region = measure.criterion.region(max_steps);
    let overlay = Series::outline_with_halo(region, &outline).to_vec();
    let base = HeatMap {
        x_label: axes.x_label().into(),
        y_label: axes.y_label().into(),
        x_values: axes.k_axis.clone(),
        y_values: axes.a_axis.clone(),
        overlay,
        ..Default::default()
    };
    let mut maps = Vec::new();
    if measure.criterion.compute_steps() {
        maps.push(HeatMap {
            title: format!("steps survived from the start apex (of {max_steps})"),
            values: r.numbers("steps"),
            colorbar_label: "steps survived".into(),
            value_range: Some((0.0, max_steps as f64)),
            missing_label: MISSING_RUN.into(),
            ..base.clone()
        });
    }
    if measure.criterion.compute_fixed_points() {
        maps.push(HeatMap {
            title: "stable fixed point of the apex map".into(),
            values: r
                .numbers("slope")
                .into_iter()
                .map(|v| v.map(f64::abs))
                .collect(),
            colorbar_label: "|slope| of P_e at the stable fixed point".into(),
            value_range: Some((0.0, 1.0)),
            missing_label: MISSING_FIXED_POINT.into(),
            ..base.clone()
        });
    }
    if measure.criterion == Criterion::Basin {
        maps.push(HeatMap {
            title: "basin of attraction of the stable fixed point".into(),
            // The basin's ends are there exactly when it has a fixed point.
            values: r
                .numbers("basin_low_m")
                .into_iter()
                .zip(r.numbers("basin_fraction"))
                .map(|(low, fraction)| low.and(fraction))
                .collect(),
            colorbar_label: "basin width / admissible range of apex heights".into(),
            value_range: Some((0.0, 1.0)),
            missing_label: MISSING_FIXED_POINT.into(),
            ..base.clone()
        });
    }
    if measure.criterion == Criterion::MinSpeed {
        let (lo, hi) = measure.min_speed.speed_range_m_s;
        for (title, values, label) in [
            (
                "lowest self-stable start apex speed",
                r.numbers("min_stable_speed_m_s"),
                "lowest stable speed (m/s)",
            ),
            (
                "highest self-stable start apex speed",
                r.numbers("max_stable_speed_m_s"),
                "highest stable speed (m/s)",
            ),
        ] {
            maps.push(HeatMap {
                title: title.into(),
                values,
                colorbar_label: label.into(),
                value_range: Some((lo, hi)),
                missing_label: MISSING_SPEED.into(),
                ..base.clone()
            });
        }
    }
    if measure.criterion == Criterion::StepDown {
        for (title, column, label) in [
            (
                "largest step down survived at the fixed point",
                "max_step_down_m",
                "max step down (m)",
            ),
            (
                "largest step up survived at the fixed point",
                "max_step_up_m",
                "max step up (m)",
            ),
        ] {
            maps.push(HeatMap {
                title: title.into(),
                values: r.numbers(column),
                colorbar_label: label.into(),
                ..base.clone()
            });
        }
    }
    if measure.criterion == Criterion::FullState {
        maps.push(HeatMap {
            title: "stable fixed point of the full-state map".into(),
            values: r.numbers("full_state_spectral_radius"),
            colorbar_label: "largest |eigenvalue| (the neutral one aside)".into(),
            value_range: Some((0.0, 1.0)),
            missing_label: MISSING_FULL_STATE.into(),
            ..base.clone()
        });
    }
    let subtitle = if d == Dynamics::Approximate {
        format!(
            "{}; {}",
            setting(s),
            hopsim::report::APPROXIMATE_STABILITY_NOTE_SHORT
        )
    } else {
        setting(s)
    };
    Heatmaps {
        title: format!("Stability, {d} dynamics"),
        subtitle,
        maps,
    }
}

/// The stable regions' outlines of every dynamics on one chart.
fn compare(s: &Scenario, axes: &Axes, results: &[(Dynamics, Columns)]) -> LineChart {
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
            let mask = r.mask();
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
        square: false,
        min_y_half_span: None,
        title: "Stable regions by dynamics".into(),
        subtitle: setting(s),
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
