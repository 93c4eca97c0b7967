//! The figure of `viability` (the state-action space coloured by what each pair does, with
//! the measure of each state and the start state), drawn by `viability` and redrawn by `plot`
//! with the settings written beside the CSV.

use hopsim::apex::viability::FailureSet;
use hopsim::plot::{heat_color, HeatMap, Marker, Series};
use hopsim::stance::Dynamics;
use serde::Serialize;

/// What the figure needs besides `viability.csv`, written beside it as [`FIGURE_SETTINGS`] so
/// that `hopsim plot viability.csv` redraws it.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct FigureSettings {
    /// The scenario's name.
    pub scenario: String,
    /// The stance dynamics.
    pub dynamics: Dynamics,
    /// Dimensionless stiffness.
    #[serde(rename = "K")]
    pub k: f64,
    /// The energy (units of `m g l0`).
    pub energy: f64,
    /// The failure set.
    pub failure_set: FailureSet,
    /// The normalised apex heights of the grid.
    pub s: Vec<f64>,
    /// The angles of the grid, deg from the vertical.
    pub alpha_deg: Vec<f64>,
    /// The measure (viable fraction of the angles) of each state.
    pub measure: Vec<f64>,
    /// The start state.
    pub start_s: f64,
    /// The failure of each pair by name, state-major as in the CSV (`null` where the step
    /// succeeds).
    pub failures: Vec<Option<String>>,
}

/// The file name of the [`FigureSettings`] beside `viability.csv`.
pub const FIGURE_SETTINGS: &str = "viability_figure.json";

/// The state-action space: each pair coloured by its category (failed, by failure; survives a
/// step but leaves the viable set; viable), with the measure of each state and the start state;
/// `viable` per pair, state-major.
pub fn figure(f: &FigureSettings, viable: &[bool]) -> HeatMap {
    let alpha_deg = &f.alpha_deg;
    // Categories: the failures that occur (sorted by name), then not viable, then viable.
    let mut names: Vec<&str> = f.failures.iter().filter_map(|t| t.as_deref()).collect();
    names.sort_unstable();
    names.dedup();
    let category = |i: usize| -> usize {
        match f.failures[i].as_deref() {
            Some(x) => names.iter().position(|n| *n == x).unwrap_or(0),
            None if viable[i] => names.len() + 1,
            None => names.len(),
        }
    };
    let top = names.len() + 1;
    let range = (0.0, top.max(1) as f64);
    let label = |k: usize| -> String {
        if k < names.len() {
            format!("{k}: failed: {}", names[k])
        } else if k == names.len() {
            format!("{k}: not viable (leaves the viable set)")
        } else {
            format!("{k}: viable")
        }
    };
    let mut overlay: Vec<Series> = (0..=top)
        .rev()
        .map(|k| {
            Series::markers(label(k), Vec::new(), Marker::FilledCircle)
                .with_color(heat_color(k as f64, range))
        })
        .collect();
    let (a0, a1) = (alpha_deg[0], alpha_deg[alpha_deg.len() - 1]);
    let span = if a1 > a0 { a1 - a0 } else { 1.0 };
    let start_s = f.start_s;
    let measure: Vec<(f64, f64)> =
        f.s.iter()
            .zip(&f.measure)
            .map(|(&x, &q)| (x, a0 + q * span))
            .collect();
    overlay.push(
        Series::line(
            "measure per state (viable fraction: 0 at the bottom, 1 at the top)",
            measure,
        )
        .with_color((255, 255, 255)),
    );
    overlay.push(
        Series::dashed(
            format!("start state s = {start_s:.3}"),
            vec![(start_s, a0), (start_s, a1)],
        )
        .with_color((255, 0, 0)),
    );
    HeatMap {
        missing_label: String::new(),
        title: format!("Viable set, {} failure set", f.failure_set),
        subtitle: format!(
            "{}, {} dynamics, K = {:.2}, energy e = {:.4} (m g l0)",
            f.scenario, f.dynamics, f.k, f.energy
        ),
        x_label: "normalised apex height s = y / e".into(),
        y_label: "angle of attack (deg, from vertical)".into(),
        x_values: f.s.clone(),
        y_values: alpha_deg.to_vec(),
        // values[iy * nx + ix]: rows by angle, columns by state.
        values: (0..alpha_deg.len())
            .flat_map(|j| (0..f.s.len()).map(move |i| (i, j)))
            .map(|(i, j)| Some(category(i * alpha_deg.len() + j) as f64))
            .collect(),
        colorbar_label: "category (see the legend)".into(),
        value_range: Some(range),
        overlay,
    }
}
