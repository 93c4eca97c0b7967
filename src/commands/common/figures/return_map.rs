//! The figure of the apex return map (`P_e` with the diagonal, the fixed points and the
//! cobweb, over the `--zoom` range), drawn by `return-map` and redrawn by `plot`.

use crate::commands::common::style::dynamics_color;
use anyhow::anyhow;
use hopsim::apex::cobweb;
use hopsim::plot::{LineChart, Marker, Series};
use hopsim::stance::Dynamics;

/// What the return-map figure states beside the data.
pub struct MapMeta {
    pub scenario: String,
    pub k_kn_per_m: f64,
    pub alpha0_deg: f64,
    /// Dimensionless apex energy e = E / (m g l0).
    pub energy: f64,
    pub energy_j: f64,
}

/// One dynamics' curve as the figure draws it (heights in m).
pub struct MapCurve {
    pub dynamics: Dynamics,
    /// `(y, P_e(y))`, `None` where undefined.
    pub points: Vec<(f64, Option<f64>)>,
    /// Apex heights of the cobweb, start included.
    pub cobweb: Vec<f64>,
    /// `(height, stable)` of the fixed points.
    pub fixed: Vec<(f64, bool)>,
}

/// The apex heights a return-map figure shows (`--zoom`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Zoom {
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
pub fn zoom_range(curves: &[MapCurve], zoom: Zoom) -> Option<(f64, f64)> {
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
pub fn chart(meta: &MapMeta, curves: &[MapCurve], zoom: Zoom) -> LineChart {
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
pub fn outside_view(curves: &[MapCurve], range: Option<(f64, f64)>) -> usize {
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
pub fn plural(n: usize, what: &str) -> String {
    if n == 1 {
        format!("{n} {what}")
    } else {
        format!("{n} {what}s")
    }
}
