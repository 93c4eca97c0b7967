//! The figure of `basin` (the outcome of the runs from each start apex as a categorical heat
//! map, with the start apex's energy level and its exact basin), drawn by `basin` and redrawn
//! by `plot` with the settings written beside the CSV.

use hopsim::apex::basin::StartOutcome;
use hopsim::model::Failure;
use hopsim::plot::{heat_color, HeatMap, Marker, Series};
use hopsim::scenario::Range;
use hopsim::stance::Dynamics;
use serde::Serialize;

/// One grid axis as given or by default.
#[derive(Debug, Clone, Copy, Serialize, serde::Deserialize)]
pub struct Axis {
    /// The first value.
    pub from: f64,
    /// The last value.
    pub to: f64,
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
    pub fn values(&self) -> Vec<f64> {
        Range {
            from: self.from,
            to: self.to,
            count: self.count,
        }
        .values()
    }
}

/// What the chart's figure needs besides the CSV, written beside it as `basin_D_figure.json`
/// ([`figure_settings_name`]) so that `hopsim plot basin_D.csv` redraws it.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct FigureSettings {
    /// The scenario's name.
    pub scenario: String,
    /// The leg force law, when it is not the linear spring.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub leg_law: Option<String>,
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
pub fn figure_settings_name(d: Dynamics) -> String {
    format!("basin_{d}_figure.json")
}

/// The category of a cell, ordered failures (in the order of [`Failure::ALL`]), survived,
/// converged: `Failure::ALL.len() + 1` for converged.
pub fn category(outcome: StartOutcome, failure: Option<Failure>) -> usize {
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
pub fn figure(s: &FigureSettings, cats: &[usize]) -> HeatMap {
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
            "{}{}, K = {:.2}, alpha = {:.1} deg from vertical",
            s.scenario,
            s.leg_law
                .as_deref()
                .map_or(String::new(), |l| format!(", {l}")),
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
