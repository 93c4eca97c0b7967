//! Line charts (single and in a grid of panels).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axis::{equalize, resolve_range, Axis};
use super::draw::{
    absolute, draw_axes, draw_border, draw_legend, draw_series, draw_vlines, legend_box,
    legend_corner, legend_entries, measure_plot, series_colors, title_extra_height, titled,
    vline_label_rows, vline_label_space, DResult, Frame, Layout, LegendBox, LegendEntry,
    LEGEND_INSET, SUBTITLE_SIZE, TABLEAU10, TITLE_SIZE,
};
use super::{LineChart, Panels, Scale};

/// Pixel size of a single line chart (with a one-line title; see [`chart_size`]).
pub(crate) const CHART_SIZE: (u32, u32) = (1000, 700);
/// Horizontal margin of the figure around its content (see `output::draw_figure`).
pub(crate) const FIGURE_SIDE_MARGINS: u32 = 8;

/// Pixel size of a single line chart: [`CHART_SIZE`], taller by the extra lines of a title
/// that has to be wrapped.
pub(crate) fn chart_size(c: &LineChart) -> (u32, u32) {
    let extra = title_extra_height(&c.title, CHART_SIZE.0 - FIGURE_SIDE_MARGINS, TITLE_SIZE);
    (CHART_SIZE.0, CHART_SIZE.1 + extra)
}
/// Pixel size of one cell of a [`Panels`] figure.
const PANEL_SIZE: (u32, u32) = (720, 540);

fn ticks_for(px: f64, per_tick: f64) -> usize {
    ((px / per_tick) as usize).clamp(3, 10)
}

/// The axes and layout of a chart, before anything is drawn.
struct Plan {
    layout: Layout,
    x: Axis,
    y: Axis,
}

/// Draws one chart (title included) into `area`.
pub(crate) fn draw_line_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: &LineChart,
    title_size: u32,
) -> DResult {
    let area = titled(area, &c.title, title_size)?;
    let colors = series_colors(&c.series, &TABLEAU10);
    let entries = if c.series.len() > 1 {
        legend_entries(&c.series, &colors)
    } else {
        Vec::new()
    };
    let (ax, _) = area.get_base_pixel();
    let bounds = (ax, ax + area.dim_in_pixel().0 as i32);
    // close vertical lines may need more than one row of labels, which takes height from the
    // plot and may change the axes; re-plan until the reserved rows suffice
    let mut rows = usize::from(c.vlines.iter().any(|v| !v.label.is_empty()));
    let mut plan = plan_chart(&area, c, &entries, rows)?;
    for _ in 0..4 {
        let (l, r, t, b) = measure_plot(&area, &plan.layout)?;
        let frame = Frame {
            x: plan.x.clone(),
            y: plan.y.clone(),
            left: l,
            right: r,
            top: t,
            bottom: b,
        };
        let need = vline_label_rows(&frame, &c.vlines, bounds);
        if need <= rows {
            break;
        }
        rows = need;
        plan = plan_chart(&area, c, &entries, rows)?;
    }

    let frame = draw_axes(&area, &plan.layout, plan.x, plan.y, &c.y_label)?;
    let abs = absolute(&area);
    for (s, &col) in c.series.iter().zip(&colors) {
        draw_series(&abs, &frame, s, col)?;
    }
    draw_vlines(&abs, &frame, &c.vlines)?;
    draw_border(&abs, &frame)?;
    draw_legend(&abs, &frame, &entries, &c.series, WHITE)?;
    Ok(())
}

/// Ranges, ticks and layout of a chart whose vertical-line labels take `label_rows` rows.
fn plan_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: &LineChart,
    entries: &[LegendEntry],
    label_rows: usize,
) -> DResult<Plan> {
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
    let equal = c.equal_aspect && !x_log && !y_log;
    let label_space = vline_label_space(label_rows);
    let ph_guess = dims.1 as f64 - 80.0;
    let y_pre = Axis::new(yr.0, yr.1, y_log, ticks_for(ph_guess, 70.0));
    let mut layout = Layout::new(area, &y_pre, &c.x_label, !c.y_label.is_empty());
    layout.margin_top += label_space;
    if equal {
        // tick labels of the widened range may be longer; the layout must not change after
        // the ranges are equalised
        layout.y_area += 12;
    }
    let (l, r, t, b) = measure_plot(area, &layout)?;
    let (pw, ph) = ((r - l).max(1.0), (b - t).max(1.0));

    let (x, y) = if equal {
        let (xr, yr) = equalize(xr, yr, pw, ph);
        (
            Axis::new(xr.0, xr.1, false, ticks_for(pw, 120.0)),
            Axis::new(yr.0, yr.1, false, ticks_for(ph, 70.0)),
        )
    } else {
        let x = Axis::new(xr.0, xr.1, x_log, ticks_for(pw, 120.0));
        let mut y = y_pre;
        if c.y_range.is_none() {
            if let Some(lb) = legend_box(area, entries)? {
                y = make_room_for_legend(&c.series, &lb, x.clone(), y, (l, r, t, b));
            }
        }
        // final layout for the final y tick labels; re-measure the plot width
        layout.y_area = Layout::new(area, &y, "", !c.y_label.is_empty()).y_area;
        let (l, r, _, _) = measure_plot(area, &layout)?;
        let x = Axis::new(x.lo, x.hi, x_log, ticks_for((r - l).max(1.0), 120.0));
        (x, y)
    };
    Ok(Plan { layout, x, y })
}

/// If the legend would cover data in every corner, raises the top of the (automatic) y range
/// so that a band as high as the legend stays free of data at the top of the plot.
fn make_room_for_legend(
    series: &[super::Series],
    lb: &LegendBox,
    x: Axis,
    y: Axis,
    (left, right, top, bottom): (f64, f64, f64, f64),
) -> Axis {
    let ph = bottom - top;
    let frame = Frame {
        x,
        y: y.clone(),
        left,
        right,
        top,
        bottom,
    };
    let (_, covered) = legend_corner(&frame, lb, series);
    let band = (lb.h + 2 * LEGEND_INSET) as f64;
    if covered == 0 || band > 0.4 * ph {
        return y;
    }
    let (ua, ub) = y.u_range();
    let new_ub = ub + (ub - ua) * band / (ph - band);
    let hi = if y.log { 10f64.powf(new_ub) } else { new_ub };
    if !(hi.is_finite() && hi > y.hi) {
        return y;
    }
    Axis::new(y.lo, hi, y.log, ticks_for(ph, 70.0))
}

fn grid(p: &Panels) -> (usize, usize) {
    let n = p.panels.len().max(1);
    let cols = p.columns.clamp(1, n);
    (n.div_ceil(cols), cols)
}

/// Pixel size of a [`Panels`] figure (taller if its title has to be wrapped).
pub(crate) fn panels_size(p: &Panels) -> (u32, u32) {
    let (rows, cols) = grid(p);
    let w = PANEL_SIZE.0 * cols as u32;
    let title = if p.title.trim().is_empty() {
        0
    } else {
        56 + title_extra_height(&p.title, w - FIGURE_SIDE_MARGINS, TITLE_SIZE)
    };
    (w, PANEL_SIZE.1 * rows as u32 + title)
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

    const FIG3: &str = "figure3: theta and L from the numerical solution at K* = 246.403 against \
        (18) and (20) (at K = K* and at K = K~ = 250.1); alpha = 0.1, V_X = 1, V_Y = 0.1; \
        T* = 0.2004, T~c = 0.2037.";
    const SEYFARTH: &str =
        "seyfarth2002: centre-of-mass path (numerical dynamics, K = 25.48, alpha0 = 68.0 deg)";

    #[test]
    fn very_long_titles_render_completely() {
        let dir = tempfile::tempdir().unwrap();
        let words = |t: &str| t.split_whitespace().map(String::from).collect::<Vec<_>>();

        let mut chart = sample_chart();
        chart.title = SEYFARTH.into();
        chart.vlines = vec![
            VLine {
                x: 2.004,
                label: "T*".into(),
            },
            VLine {
                x: 2.037,
                label: "T~c (19)".into(),
            },
        ];
        let size = super::chart_size(&chart);
        assert!(size.1 > CHART_SIZE.1, "room is made for the second line");
        let base = dir.path().join("long");
        let files = save(&Figure::Lines(chart.clone()), &base).unwrap();
        let (png, svg) = assert_outputs(&base, &files);
        assert_png(&png, size);
        let w = words(SEYFARTH);
        let svg = assert_svg_has(&svg, &w.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(svg.contains("T~c (19)"));

        let mut panel = chart;
        panel.title = FIG3.into();
        let p = Panels {
            title: FIG3.into(),
            panels: vec![panel.clone(), panel],
            columns: 2,
        };
        let size = super::panels_size(&p);
        assert!(size.1 > 540 + 56);
        let base = dir.path().join("long-panels");
        let files = save(&Figure::Panels(p), &base).unwrap();
        let (png, svg) = assert_outputs(&base, &files);
        assert_png(&png, size);
        let w = words(FIG3);
        assert_svg_has(&svg, &w.iter().map(String::as_str).collect::<Vec<_>>());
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
        assert_eq!(super::panels_size(&p), (1440, 1136));
        let dir = tempfile::tempdir().unwrap();
        let base = dir.path().join("panels");
        let files = save(&Figure::Panels(p), &base).unwrap();
        let (png, svg) = assert_outputs(&base, &files);
        assert_png(&png, (1440, 1136));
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
