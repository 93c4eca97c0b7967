//! Line charts (single and in a grid of panels).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axis::{equalize, resolve_range, Axis};
use super::draw::{
    absolute, draw_axes, draw_border, draw_legend, draw_series, draw_vlines, legend_entries,
    series_colors, titled, DResult, Layout, SUBTITLE_SIZE, TABLEAU10, TITLE_SIZE,
};
use super::{LineChart, Panels, Scale};

/// Pixel size of a single line chart.
pub(crate) const CHART_SIZE: (u32, u32) = (1000, 700);
/// Pixel size of one cell of a [`Panels`] figure.
const PANEL_SIZE: (u32, u32) = (680, 500);

fn ticks_for(px: f64, per_tick: f64) -> usize {
    ((px / per_tick) as usize).clamp(3, 10)
}

/// Draws one chart (title included) into `area`.
pub(crate) fn draw_line_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: &LineChart,
    title_size: u32,
) -> DResult {
    let area = titled(area, &c.title, title_size)?;
    let dims = area.dim_in_pixel();

    let pts = || c.series.iter().flat_map(|s| s.points.iter().copied());
    let xr = resolve_range(
        pts().map(|p| p.0).chain(c.vlines.iter().map(|v| v.x)),
        c.x_scale,
        c.x_range,
    );
    let x_ok = |x: f64| {
        c.x_range.is_none() || (x >= xr.0 && x <= xr.1) || (c.x_scale == Scale::Log && x <= 0.0)
    };
    let yr = resolve_range(
        pts().filter(|p| x_ok(p.0)).map(|p| p.1),
        c.y_scale,
        c.y_range,
    );

    let y_log = c.y_scale == Scale::Log;
    let x_log = c.x_scale == Scale::Log;
    let ph0 = dims.1 as f64 - 80.0;
    let y_pre = Axis::new(yr.0, yr.1, y_log, ticks_for(ph0, 70.0));
    let mut layout = Layout::new(&area, &y_pre, !c.y_label.is_empty());
    let equal = c.equal_aspect && !x_log && !y_log;
    if equal {
        layout.y_area += 12;
    }
    let (pw, ph) = layout.plot_size(dims);
    let (xr, yr) = if equal {
        equalize(xr, yr, pw, ph)
    } else {
        (xr, yr)
    };
    let x = Axis::new(xr.0, xr.1, x_log, ticks_for(pw, 120.0));
    let y = Axis::new(yr.0, yr.1, y_log, ticks_for(ph, 70.0));

    let frame = draw_axes(&area, &layout, x, y, &c.x_label, &c.y_label)?;
    let abs = absolute(&area);
    let colors = series_colors(&c.series, &TABLEAU10);
    for (s, &col) in c.series.iter().zip(&colors) {
        draw_series(&abs, &frame, s, col)?;
    }
    draw_vlines(&abs, &frame, &c.vlines)?;
    draw_border(&abs, &frame)?;
    if c.series.len() > 1 {
        draw_legend(&abs, &frame, &legend_entries(&c.series, &colors), &c.series)?;
    }
    Ok(())
}

fn grid(p: &Panels) -> (usize, usize) {
    let n = p.panels.len().max(1);
    let cols = p.columns.clamp(1, n);
    (n.div_ceil(cols), cols)
}

/// Pixel size of a [`Panels`] figure.
pub(crate) fn panels_size(p: &Panels) -> (u32, u32) {
    let (rows, cols) = grid(p);
    let title = if p.title.trim().is_empty() { 0 } else { 50 };
    (
        PANEL_SIZE.0 * cols as u32,
        PANEL_SIZE.1 * rows as u32 + title,
    )
}

/// Draws a grid of charts under a common title.
pub(crate) fn draw_panels<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panels,
) -> DResult {
    let area = titled(area, &p.title, TITLE_SIZE)?;
    let (rows, cols) = grid(p);
    let cells = area.split_evenly((rows, cols));
    for (cell, chart) in cells.iter().zip(&p.panels) {
        let cell = cell.margin(4, 10, 6, 6);
        draw_line_chart(&cell, chart, SUBTITLE_SIZE)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::testutil::{assert_outputs, assert_png, assert_svg_has};
    use super::super::*;
    use super::CHART_SIZE;

    fn sample_chart() -> LineChart {
        let xs: Vec<f64> = (0..=50).map(|i| i as f64 * 0.1).collect();
        LineChart {
            title: "Apex height per step".into(),
            x_label: "time t [s]".into(),
            y_label: "height y [m]".into(),
            series: vec![
                Series::line("simulated", xs.iter().map(|&x| (x, x.sin())).collect()),
                Series::dashed("reference", xs.iter().map(|&x| (x, x.cos())).collect()),
                Series::markers("apex", vec![(1.0, 0.5), (2.0, 0.9)], Marker::HollowCircle),
                Series::markers("touchdown", vec![(3.0, -0.5)], Marker::FilledCircle),
            ],
            vlines: vec![VLine {
                x: 2.5,
                label: "T*".into(),
            }],
            ..Default::default()
        }
    }

    #[test]
    fn line_chart_writes_png_and_svg() {
        let dir = tempfile::tempdir().unwrap();
        let base = dir.path().join("lines");
        let files = save(&Figure::Lines(sample_chart()), &base).unwrap();
        let (png, svg) = assert_outputs(&base, &files);
        assert_png(&png, CHART_SIZE);
        let svg = assert_svg_has(
            &svg,
            &[
                "Apex height per step",
                "time t [s]",
                "height y [m]",
                "simulated",
                "reference",
                "T*",
            ],
        );
        // hollow markers are stroked only, filled ones filled: both kinds are in the SVG
        assert!(svg.contains("<circle"));
        // saving again overwrites in place
        save(&Figure::Lines(sample_chart()), &base).unwrap();
    }

    #[test]
    fn odd_data_does_not_panic() {
        let dir = tempfile::tempdir().unwrap();
        let nan = f64::NAN;
        let charts = vec![
            LineChart::default(),
            LineChart {
                title: "nan".into(),
                series: vec![
                    Series::line("empty", vec![]),
                    Series::line("nan", vec![(nan, nan), (nan, 1.0), (f64::INFINITY, 2.0)]),
                    Series::markers("one", vec![(1.0, 1.0)], Marker::Cross),
                ],
                vlines: vec![VLine {
                    x: nan,
                    label: "nan".into(),
                }],
                ..Default::default()
            },
            LineChart {
                title: "flat".into(),
                series: vec![Series::line("flat", vec![(2.0, 3.0), (2.0, 3.0)])],
                x_range: Some((nan, 1.0)),
                y_range: Some((5.0, 5.0)),
                equal_aspect: true,
                ..Default::default()
            },
            LineChart {
                title: "huge".into(),
                series: vec![Series::line(
                    "huge",
                    vec![(-1e308, 1e-308), (1e308, -1e308)],
                )],
                ..Default::default()
            },
            LineChart {
                title: "log nothing".into(),
                x_scale: Scale::Log,
                y_scale: Scale::Log,
                series: vec![Series::line("neg", vec![(-1.0, -2.0), (0.0, 0.0)])],
                ..Default::default()
            },
        ];
        for (i, c) in charts.into_iter().enumerate() {
            let base = dir.path().join(format!("odd{i}"));
            let files = save(&Figure::Lines(c), &base).unwrap();
            let (png, _) = assert_outputs(&base, &files);
            assert_png(&png, CHART_SIZE);
        }
    }

    #[test]
    fn log_axes_drop_non_positive_points() {
        let chart = LineChart {
            title: "Convergence".into(),
            x_label: "step size h [s]".into(),
            y_label: "error [m]".into(),
            x_scale: Scale::Log,
            y_scale: Scale::Log,
            series: vec![Series::line(
                "error",
                vec![
                    (1e-4, 1e-12),
                    (1e-3, 0.0),
                    (1e-2, 1e-6),
                    (-1.0, 1.0),
                    (1e-1, 1e-3),
                ],
            )],
            ..Default::default()
        };
        let f = super::super::draw::Frame {
            x: super::Axis::new(1e-5, 1.0, true, 6),
            y: super::Axis::new(1e-13, 1e-2, true, 6),
            left: 0.0,
            right: 500.0,
            top: 0.0,
            bottom: 500.0,
        };
        let lines = f.polylines(&chart.series[0].points);
        assert_eq!(lines.len(), 1);
        assert_eq!(lines[0].len(), 3, "the two non-positive points are dropped");
        assert_eq!(f.marker_points(&chart.series[0].points).len(), 3);

        let dir = tempfile::tempdir().unwrap();
        let base = dir.path().join("log");
        let files = save(&Figure::Lines(chart), &base).unwrap();
        let (png, svg) = assert_outputs(&base, &files);
        assert_png(&png, CHART_SIZE);
        assert_svg_has(
            &svg,
            &["Convergence", "step size h [s]", "error [m]", "1e-6"],
        );
    }

    #[test]
    fn panels_layout_and_titles() {
        let mut second = sample_chart();
        second.title = "Second panel".into();
        second.x_label = "x position [m]".into();
        second.equal_aspect = true;
        let p = Panels {
            title: "Overview".into(),
            panels: vec![sample_chart(), second.clone(), second],
            columns: 2,
        };
        assert_eq!(super::panels_size(&p), (1360, 1050));
        let dir = tempfile::tempdir().unwrap();
        let base = dir.path().join("panels");
        let files = save(&Figure::Panels(p), &base).unwrap();
        let (png, svg) = assert_outputs(&base, &files);
        assert_png(&png, (1360, 1050));
        assert_svg_has(
            &svg,
            &[
                "Overview",
                "Apex height per step",
                "Second panel",
                "x position [m]",
            ],
        );
        // an empty panel list and zero columns are fine
        let empty = Panels {
            title: "Nothing".into(),
            panels: vec![],
            columns: 0,
        };
        let base = dir.path().join("empty");
        save(&Figure::Panels(empty), &base).unwrap();
    }
}
