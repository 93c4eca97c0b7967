//! The figures as plain data (figures, panels, series, markers, scales), ready for a thin
//! plotting layer, and the helpers the figures share: grids, fits and CSV rows.

pub(super) use hopsim_analysis::apex::sweep::linspace;
use hopsim_core::table::Value;
use serde::Serialize;

/// Axis scale.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// Linear.
    Linear,
    /// Logarithmic.
    Log,
}

/// One curve: `(x, y)` points in drawing order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Series {
    /// Legend entry.
    pub label: String,
    /// The points.
    pub points: Vec<(f64, f64)>,
}

/// A marked value on the x axis (drawn as a vertical line).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Marker {
    /// What the value is.
    pub label: String,
    /// Where it is on the x axis.
    pub x: f64,
}

/// One set of axes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Panel {
    /// Title above the axes.
    pub title: String,
    /// Label of the x axis.
    pub x_label: String,
    /// Label of the y axis.
    pub y_label: String,
    /// Scale of the x axis.
    pub x_scale: Scale,
    /// Scale of the y axis.
    pub y_scale: Scale,
    /// The curves.
    pub series: Vec<Series>,
    /// Marked x values.
    pub markers: Vec<Marker>,
}

/// A figure: its file stem (`figure2`, ...), caption and panels.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Figure {
    /// File stem: `figure2`, ...
    pub id: String,
    /// What the figure shows, with its key numbers.
    pub caption: String,
    /// The sets of axes.
    pub panels: Vec<Panel>,
}

/// A panel without markers.
pub(super) fn panel(
    title: &str,
    x: &str,
    y: &str,
    xs: Scale,
    ys: Scale,
    series: Vec<Series>,
) -> Panel {
    Panel {
        title: title.into(),
        x_label: x.into(),
        y_label: y.into(),
        x_scale: xs,
        y_scale: ys,
        series,
        markers: Vec::new(),
    }
}

/// A series labelled `label`.
pub(super) fn series(label: &str, points: Vec<(f64, f64)>) -> Series {
    Series {
        label: label.into(),
        points,
    }
}

/// `n` logarithmically spaced values from `a` to `b` inclusive (both positive, `n >= 2`).
pub(super) fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    linspace(a.ln(), b.ln(), n)
        .into_iter()
        .map(f64::exp)
        .collect()
}

/// Least-squares slope and intercept of `y` against `x`, and the coefficient of determination.
pub fn linear_fit(pts: &[(f64, f64)]) -> (f64, f64, f64) {
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let syy: f64 = pts.iter().map(|p| (p.1 - my).powi(2)).sum();
    let slope = sxy / sxx;
    let r2 = if syy > 0.0 {
        sxy * sxy / (sxx * syy)
    } else {
        1.0
    };
    (slope, my - slope * mx, r2)
}

/// Slope of `log y` against `log x`.
pub fn log_log_slope(pts: &[(f64, f64)]) -> f64 {
    let l: Vec<(f64, f64)> = pts.iter().map(|p| (p.0.ln(), p.1.ln())).collect();
    linear_fit(&l).0
}

/// A CSV row of floats (typed values; their text is [`hopsim_core::table::fmt_f64`]'s).
pub(super) fn floats(values: impl IntoIterator<Item = f64>) -> Vec<Value> {
    values.into_iter().map(Value::Float).collect()
}
