//! The bifurcation diagram of `continuation` (the apex height of the fixed points against the
//! parameter, one colour per dynamics), drawn by `continuation` and redrawn by `plot` from the
//! CSVs with the settings written beside them.

use crate::commands::common::style::dynamics_color;
use hopsim::apex::continuation::{Continuation, EventKind, Param};
use hopsim::plot::{LineChart, Marker, Scale, Series};
use hopsim::stance::Dynamics;
use serde::Serialize;

/// Columns of `continuation_<dynamics>.csv`.
pub const CONTINUATION_COLUMNS: [&str; 7] = [
    "branch",
    "param",
    "apex_height_m",
    "apex_height",
    "slope",
    "stable",
    "event",
];

/// What the bifurcation diagram needs besides the CSVs, written beside them as
/// [`FIGURE_SETTINGS`] so that `hopsim plot continuation_D.csv` redraws it.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct FigureSettings {
    /// The scenario's name.
    pub scenario: String,
    /// The parameter followed.
    pub param: Param,
    /// First value of the parameter.
    pub from: f64,
    /// Last value of the parameter.
    pub to: f64,
    /// The scenario's start apex height (dimensionless).
    pub start_apex_height: f64,
    /// The leg length in m (the unit of the dimensionless heights).
    pub leg_length_m: f64,
    /// The dynamics drawn, in order (one `continuation_D.csv` each).
    pub dynamics: Vec<Dynamics>,
}

/// The file name of the [`FigureSettings`] beside the continuation CSVs.
pub const FIGURE_SETTINGS: &str = "continuation_figure.json";

/// The bifurcation diagram: apex height of the fixed points against the parameter, stable
/// stretches solid and unstable ones dashed, events marked, one colour per dynamics.
pub fn chart(s: &FigureSettings, results: &[(Dynamics, Continuation)]) -> LineChart {
    let l0 = s.leg_length_m;
    let mut lines = Vec::new();
    let mut markers = Vec::new();
    for (d, c) in results {
        let color = dynamics_color(*d);
        for b in &c.branches {
            let pts = &b.points;
            // Stretches of one stability; an event point belongs to both sides.
            let mut run: Vec<(f64, f64)> = Vec::new();
            let mut run_stable = None;
            for w in pts.windows(2) {
                let stable = if w[0].event.is_some() {
                    w[1].stable
                } else {
                    w[0].stable
                };
                if run_stable.is_some_and(|s| s != stable) {
                    lines.push(stretch(*d, run_stable == Some(true), &run, color));
                    run = vec![*run.last().unwrap()];
                }
                if run.is_empty() {
                    run.push((w[0].param, w[0].apex_height * l0));
                }
                run.push((w[1].param, w[1].apex_height * l0));
                run_stable = Some(stable);
            }
            if run.len() > 1 {
                lines.push(stretch(*d, run_stable == Some(true), &run, color));
            } else if let [p] = pts.as_slice() {
                let marker = if p.stable {
                    Marker::FilledCircle
                } else {
                    Marker::HollowCircle
                };
                markers.push(
                    Series::markers(
                        format!("{d} fixed point"),
                        vec![(p.param, p.apex_height * l0)],
                        marker,
                    )
                    .with_color(color),
                );
            }
        }
        for (kind, marker, label) in [
            (EventKind::Fold, Marker::HollowCircle, "fold (slope +1)"),
            (EventKind::Flip, Marker::Cross, "flip (slope -1)"),
            (
                EventKind::Boundary,
                Marker::FilledCircle,
                "boundary (map undefined)",
            ),
        ] {
            let pts: Vec<(f64, f64)> = c
                .events
                .iter()
                .filter(|e| e.kind == kind)
                .map(|e| (e.param, e.apex_height * l0))
                .collect();
            if !pts.is_empty() {
                let mut m = Series::markers(label, pts, marker).with_color(color);
                m.width = 3;
                markers.push(m);
            }
        }
    }
    lines.extend(markers);
    LineChart {
        square: false,
        min_y_half_span: None,
        title: "Fixed points of the apex map".into(),
        subtitle: format!(
            "{}, in {}; start apex height {:.2} m",
            s.scenario,
            s.param.label(),
            s.start_apex_height * l0
        ),
        x_label: s.param.label().into(),
        y_label: "apex height of the fixed point (m)".into(),
        x_scale: Scale::Linear,
        y_scale: Scale::Linear,
        series: lines,
        vlines: Vec::new(),
        x_range: Some((s.from, s.to)),
        y_range: None,
        equal_aspect: false,
    }
}

/// One stretch of a branch: solid when stable, dashed when not.
fn stretch(d: Dynamics, stable: bool, pts: &[(f64, f64)], color: (u8, u8, u8)) -> Series {
    let s = if stable {
        Series::line(format!("{d}, stable"), pts.to_vec())
    } else {
        Series::dashed(format!("{d}, unstable"), pts.to_vec())
    };
    s.with_color(color)
}
