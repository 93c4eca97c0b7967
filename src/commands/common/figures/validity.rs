//! The validity figures (the errors of an approximate stance's apex map as heat maps, with the
//! stable regions and the paper's conditions drawn), drawn by `validity` and redrawn by `plot`
//! with the settings written beside the CSVs.

use super::stability::setting;
use crate::commands::common::style::dynamics_color;
use hopsim::apex::validity::{paper_33_boundary, paper_34_crossings};
use hopsim::model::{alpha_from_horizontal_deg, Apex};
use hopsim::plot::{mask_outline, HeatMap, Heatmaps, Series};
use hopsim::scenario::{Scenario, StabilityGrid};
use hopsim::setting::Axes;
use hopsim::stance::Dynamics;
use serde::Serialize;

/// The setting of the figures, for their subtitle.
fn setting_line(s: &Scenario) -> String {
    format!("{}; against the numerical stance", setting(s))
}

/// Colour of the paper's validity lines.
const PAPER_LINE: (u8, u8, u8) = (255, 0, 255);

/// Angle-axis values (in the axis's unit) to angles from the vertical, rad.
fn alpha_of(axes: &Axes, a: f64) -> f64 {
    if axes.physical.1 {
        alpha_from_horizontal_deg(a)
    } else {
        a
    }
}

/// The paper's conditions as lines on the map: (33)'s boundary stiffness along the angle
/// axis, and (34)'s boundaries (horizontal lines) where they cross the angle range.
fn paper_lines(s: &Scenario, axes: &Axes, start: Apex) -> Vec<Series> {
    let (a_lo, a_hi) = (axes.a_axis[0], axes.a_axis[axes.a_axis.len() - 1]);
    let n = 400;
    let a_values: Vec<f64> = (0..n)
        .map(|i| a_lo + (a_hi - a_lo) * i as f64 / (n - 1) as f64)
        .collect();
    let alphas: Vec<f64> = a_values.iter().map(|&a| alpha_of(axes, a)).collect();
    let to_x = |k: f64| {
        if axes.physical.0 {
            s.body.physical_stiffness(k) / 1000.0
        } else {
            k
        }
    };
    let points = paper_33_boundary(start, &alphas)
        .into_iter()
        .zip(&a_values)
        .map(|(k, &a)| k.map_or((f64::NAN, f64::NAN), |k| (to_x(k), a)))
        .collect();
    let mut lines = vec![Series::dashed(
        "paper (33): V_Y = V_X^2 / sqrt(K) (holds to the right)",
        points,
    )
    .with_color(PAPER_LINE)];
    let (al0, al1) = (alphas[0].min(alphas[n - 1]), alphas[0].max(alphas[n - 1]));
    let (x0, x1) = (axes.k_axis[0], axes.k_axis[axes.k_axis.len() - 1]);
    let mut crossing = Vec::new();
    for alpha in paper_34_crossings(start, (al0, al1), 400) {
        let a = if axes.physical.1 {
            hopsim::model::alpha0_deg_from_vertical(alpha)
        } else {
            alpha
        };
        if !crossing.is_empty() {
            crossing.push((f64::NAN, f64::NAN));
        }
        crossing.extend([(2.0 * x0 - x1, a), (2.0 * x1 - x0, a)]);
    }
    if !crossing.is_empty() {
        lines.push(Series::dashed("paper (34) boundary", crossing).with_color((255, 255, 0)));
    }
    lines
}

/// What the figures need besides the CSVs, written beside them as [`FIGURE_SETTINGS`] so that
/// `hopsim plot validity_D.csv` redraws them.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct FigureSettings {
    /// The scenario (with its `--set` overrides; without its file's path).
    pub scenario: Scenario,
    /// The grid.
    pub grid: StabilityGrid,
}

/// The file name of the [`FigureSettings`] beside the validity CSVs.
pub const FIGURE_SETTINGS: &str = "validity_figure.json";

/// What the figures of one dynamics draw, per cell in the order of the CSV's rows.
pub struct Cells {
    /// The numerical map has a stable fixed point.
    pub numerical: Vec<bool>,
    /// The model's map has one.
    pub model: Vec<bool>,
    /// `max_rel_err_map`.
    pub max_rel_err_map: Vec<Option<f64>>,
    /// `fixed_point_err_m`.
    pub fixed_point_err_m: Vec<Option<f64>>,
    /// `slope_err`.
    pub slope_err: Vec<Option<f64>>,
}

/// The errors of one dynamics' map as heat maps (log10), with the numerical and the model's
/// stable regions outlined and the paper's conditions drawn.
pub fn heat_maps(s: &Scenario, axes: &Axes, d: Dynamics, r: &Cells) -> Heatmaps {
    let (numerical, model) = (&r.numerical, &r.model);
    let mut overlay = Series::outline_with_halo(
        "numerical stable region",
        &mask_outline(&axes.k_axis, &axes.a_axis, numerical),
    )
    .to_vec();
    overlay.extend([{
        let mut o = Series::segments(
            format!("{d} stable region"),
            &mask_outline(&axes.k_axis, &axes.a_axis, model),
        )
        .with_color(dynamics_color(d));
        o.width = 2;
        o
    }]);
    overlay.extend(paper_lines(s, axes, s.start_apex()));
    let base = HeatMap {
        x_label: axes.x_label().into(),
        y_label: axes.y_label().into(),
        x_values: axes.k_axis.clone(),
        y_values: axes.a_axis.clone(),
        overlay,
        ..Default::default()
    };
    let log = |v: &[Option<f64>]| -> Vec<Option<f64>> {
        v.iter().map(|v| v.map(|v| v.abs().log10())).collect()
    };
    let both = r.fixed_point_err_m.iter().any(|e| e.is_some());
    let fp_title = |what: &str| {
        if both {
            format!("stable fixed point: {what} error")
        } else {
            format!("stable fixed point: {what} error (no cell where both have one)")
        }
    };
    let maps = vec![
        HeatMap {
            title: "largest relative error of P_e over the admissible range".into(),
            values: log(&r.max_rel_err_map),
            colorbar_label: "log10 max |P~(y) - P(y)| / P(y)".into(),
            missing_label: "P_e not comparable (undefined for one)".into(),
            ..base.clone()
        },
        HeatMap {
            title: fp_title("height"),
            values: log(&r.fixed_point_err_m),
            colorbar_label: "log10 |y~* - y*| (m)".into(),
            missing_label: "no stable fixed point for one or both".into(),
            ..base.clone()
        },
        HeatMap {
            title: fp_title("slope"),
            values: log(&r.slope_err),
            colorbar_label: "log10 |P~'(y~*) - P'(y*)|".into(),
            missing_label: "no stable fixed point for one or both".into(),
            ..base
        },
    ];
    Heatmaps {
        title: format!("Validity of the {d} stance's apex map"),
        subtitle: setting_line(s),
        maps,
    }
}
