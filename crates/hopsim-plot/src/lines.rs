//! Line charts, single and in a grid of panels: ranges and ticks chosen from the data, then
//! drawn through plotters' chart with a legend in the corner that covers the least data.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axis::{
    equalize, near_constant_range, resolve_range, visible_points, visible_polylines, Axis,
};
use super::draw::{
    best_corner, build_chart, draw_border, draw_header, draw_key, draw_legend, draw_mesh,
    draw_series, draw_vlines, fit_key_items, header_height, key_height, key_rows, legend_flags,
    legend_labels, legend_size, measure_plot, plot_size, sc, scale, series_colors,
    series_key_items, split_key, vline_key_items, x_axis_fitting, DResult, HeaderStyle, KeyItem,
    LabelAreas, FIGURE_HEADER, FIGURE_MARGIN, LEGEND_INSET, PANEL_HEADER, TABLEAU10,
};
use super::output::Canvas;
use super::{LineChart, Panels, Scale};

/// Height of the body (below the header) of a single line chart, in mm.
pub(crate) const CHART_BODY_MM: f64 = 60.0;
/// Height of one row of a [`Panels`] figure (the panels' own titles included), in mm.
const PANEL_ROW_MM: f64 = 58.0;
/// Narrowest panel, in design units: fewer columns are used when the figure is narrower.
const MIN_PANEL_W: f64 = 300.0;

/// Pixel size of a single line chart: the canvas width, and its height or the default body
/// below a header as high as its title and subtitle need, so that the plot keeps its size. A
/// square chart gets a body about as high as its plot is wide.
pub(crate) fn chart_size(c: &LineChart, cv: &Canvas) -> (u32, u32) {
    let c = &*visible_legend(c);
    let w = cv.width;
    let header = header_height(
        &c.title,
        &c.subtitle,
        w.saturating_sub(2 * sc(FIGURE_MARGIN.1)),
        FIGURE_HEADER,
    );
    let body = if c.square {
        // a plot as high as it is wide, and room for a key below it if the legend is long
        let entries = legend_labels(&c.series, &c.vlines).len();
        let key = if entries > 5 {
            let colors = series_colors(&c.series, &TABLEAU10);
            let mut items = series_key_items(&c.series, &colors);
            items.extend(vline_key_items(&c.vlines));
            // as wide as the key drawn under the plot (see draw_line_chart), its y label
            // area estimated from the data's range
            let (_, yr) = data_ranges(c);
            let y = Axis::new(yr.0, yr.1, c.y_scale == Scale::Log, 6);
            let mut areas = LabelAreas::new(&y, true, !c.y_label.trim().is_empty());
            if c.equal_aspect {
                areas.y += sc(12);
            }
            let left = sc(super::draw::CHART_MARGINS.3) + areas.y;
            let (_, rows, _) = key_layout(items, w.saturating_sub(2 * sc(FIGURE_MARGIN.1)), left);
            key_height(&rows)
        } else {
            0
        };
        w.saturating_sub(sc(40)) + key
    } else {
        // the body, and room for a key below the plot if the legend goes there
        let body = cv.body_mm(CHART_BODY_MM);
        let inner = w.saturating_sub(2 * sc(FIGURE_MARGIN.1));
        body + planned_key_height(c, inner, body.saturating_sub(sc(FIGURE_MARGIN.1)))
    };
    (w, cv.height.unwrap_or(body + sc(FIGURE_MARGIN.0) + header))
}

/// The chart with the labels of the series that show nothing in its view taken out, so that
/// the legend (or the key) lists only what the reader can see: a series is shown when one of
/// its points (a marker series) or a piece of its line lies inside the data ranges (given
/// limits, or the data range). The axes finally drawn only widen those ranges, so every listed
/// series is visible. (A zoomed return map, for example, lists no cobweb or fixed point that
/// lies outside the zoom.)
pub(crate) fn visible_legend(c: &LineChart) -> std::borrow::Cow<'_, LineChart> {
    let (xr, yr) = data_ranges(c);
    let x = Axis::new(xr.0, xr.1, c.x_scale == Scale::Log, 2);
    let y = Axis::new(yr.0, yr.1, c.y_scale == Scale::Log, 2);
    let hidden: Vec<usize> = c
        .series
        .iter()
        .enumerate()
        .filter(|(_, s)| {
            !s.label.trim().is_empty() && has_data(s, &x, &y) && !series_visible(s, &x, &y)
        })
        .map(|(i, _)| i)
        .collect();
    if hidden.is_empty() {
        return std::borrow::Cow::Borrowed(c);
    }
    let mut out = c.clone();
    for i in hidden {
        out.series[i].label.clear();
    }
    std::borrow::Cow::Owned(out)
}

/// Whether `s` has a point that could be drawn on axes of the scales of `x` and `y` (a series
/// without any keeps its entry: e.g. "approximate (0 stable cells)" says there is nothing).
fn has_data(s: &super::Series, x: &Axis, y: &Axis) -> bool {
    s.points
        .iter()
        .any(|&(px, py)| x.admits(px) && y.admits(py))
}

/// Whether any of `s` is drawn on the axes `x` and `y`: a marker or a piece of its line.
fn series_visible(s: &super::Series, x: &Axis, y: &Axis) -> bool {
    let markers = s.marker != super::Marker::None || s.line == super::LineStyle::None;
    (markers && !visible_points(&s.points, x, y).is_empty())
        || (s.line != super::LineStyle::None
            && visible_polylines(&s.points, x, y)
                .iter()
                .any(|p| p.len() >= 2))
}

/// The key below a chart in an area `width` pixels wide: its entries (long labels wrapped),
/// rows and left edge. It starts under the plot's left edge (`plot_left`), or at the area's
/// left edge when it needs fewer rows there (a narrow figure, large text).
fn key_layout(
    items: Vec<KeyItem>,
    width: u32,
    plot_left: u32,
) -> (Vec<KeyItem>, Vec<Vec<usize>>, u32) {
    let at = |left: u32| {
        let w = width.saturating_sub(left + sc(8));
        let items = fit_key_items(items.clone(), w);
        let rows = key_rows(&items, w);
        (items, rows, left)
    };
    let aligned = at(plot_left);
    let wide = at(0);
    if wide.1.len() < aligned.1.len() {
        wide
    } else {
        aligned
    }
}

/// A tick count for an axis `px` pixels long with about `per_tick` design units per tick.
fn ticks_for(px: f64, per_tick: f64) -> usize {
    ((px / scale() / per_tick) as usize).clamp(3, 10)
}

/// Whether the chart shows a legend: for more than one series, or for labelled reference
/// lines (their labels are only in the legend).
fn has_legend(c: &LineChart) -> bool {
    c.series.len() > 1 || c.vlines.iter().any(|v| !v.label.trim().is_empty())
}

/// Draws one chart (header included) into `area`.
pub(crate) fn draw_line_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: &LineChart,
    header: HeaderStyle,
) -> DResult {
    let c = &*visible_legend(c);
    let full = draw_header(area, &c.title, &c.subtitle, header)?;
    let colors = series_colors(&c.series, &TABLEAU10);
    let mut legend = has_legend(c).then(|| legend_size(&legend_labels(&c.series, &c.vlines)));
    let key = plan_key(&full, c)?;
    if key.is_some() {
        legend = None;
    }
    let (area, strip) = match &key {
        Some((_, rows, _)) => split_key(&full, rows),
        None => (full.clone(), None),
    };
    let (x, y, areas) = plan_axes(&area, c, legend)?;
    let mut chart = build_chart(&area, &areas, x, y)?;
    draw_mesh(&mut chart, &c.x_label, &c.y_label, 0)?;
    for ((s, &col), labelled) in c.series.iter().zip(&colors).zip(legend_flags(&c.series)) {
        draw_series(&mut chart, s, col, labelled && legend.is_some())?;
    }
    draw_vlines(&mut chart, &c.vlines, legend.is_some())?;
    draw_border(&chart)?;
    if let Some(size) = legend {
        let (corner, _) = best_corner(&chart, size, &c.series, &c.vlines);
        draw_legend(&mut chart, corner, WHITE)?;
    }
    if let (Some((items, rows, left)), Some(strip)) = (&key, strip) {
        let strip = strip.margin(0, 0, *left, 0);
        draw_key(&strip, items, rows)?;
    }
    Ok(())
}

/// A key below a plot: its entries, rows and left edge (see [`key_layout`]).
type Key = (Vec<KeyItem>, Vec<Vec<usize>>, u32);

/// The key below the plot of `c` drawn in `full` (the area below its header), if its legend
/// goes there: a large legend that would cover data in every corner, or one larger than the
/// plot.
fn plan_key<DB: DrawingBackend>(
    full: &DrawingArea<DB, Shift>,
    c: &LineChart,
) -> DResult<Option<Key>> {
    if !has_legend(c) {
        return Ok(None);
    }
    let size = legend_size(&legend_labels(&c.series, &c.vlines));
    let (x, y, areas) = plan_axes(full, c, Some(size))?;
    let trial = build_chart(full, &areas, x, y)?;
    let (pw, ph) = plot_size(&trial);
    let big = f64::from(size.0) * f64::from(size.1) > 0.2 * pw * ph;
    // (a legend wider or higher than the plot cannot go inside it)
    let inset = 2.0 * f64::from(LEGEND_INSET) * scale();
    let too_large = f64::from(size.0) > pw - inset || f64::from(size.1) > ph - inset;
    if !(too_large || (big && best_corner(&trial, size, &c.series, &c.vlines).1 > 0)) {
        return Ok(None);
    }
    let colors = series_colors(&c.series, &TABLEAU10);
    let mut items = series_key_items(&c.series, &colors);
    items.extend(vline_key_items(&c.vlines));
    let left = sc(super::draw::CHART_MARGINS.3) + areas.y;
    Ok(Some(key_layout(items, full.dim_in_pixel().0, left)))
}

/// Height of the key the default body of `c` would draw below its plot (0 for none), laid out
/// on a trial drawing `width` pixels wide and `body` high.
fn planned_key_height(c: &LineChart, width: u32, body: u32) -> u32 {
    let mut svg = String::new();
    let root = SVGBackend::with_string(&mut svg, (width.max(1), body.max(1))).into_drawing_area();
    match plan_key(&root, c) {
        Ok(Some((_, rows, _))) => key_height(&rows),
        _ => 0,
    }
}

/// The data ranges of a chart: given limits, or the data (and reference lines) with a margin;
/// with only `x_range` given the y range spans the points inside it.
fn data_ranges(c: &LineChart) -> ((f64, f64), (f64, f64)) {
    let pts = || c.series.iter().flat_map(|s| s.points.iter().copied());
    let xr = resolve_range(
        pts().map(|p| p.0).chain(c.vlines.iter().map(|v| v.x)),
        c.x_scale,
        c.x_range,
    );
    let x_ok = |x: f64| {
        c.x_range.is_none() || (x >= xr.0 && x <= xr.1) || (c.x_scale == Scale::Log && x <= 0.0)
    };
    let ys = || pts().filter(|p| x_ok(p.0)).map(|p| p.1);
    let mut yr = resolve_range(ys(), c.y_scale, c.y_range);
    if c.y_range.is_none() && c.y_scale == Scale::Linear {
        let finite = ys().filter(|v| v.is_finite());
        let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        if let Some(r) = near_constant_range(lo, hi, c.min_y_half_span.unwrap_or(0.0)) {
            yr = r;
        }
    }
    (xr, yr)
}

/// The axes of a chart and the label areas they need, for a legend of pixel size `legend`.
fn plan_axes<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: &LineChart,
    legend: Option<(i32, i32)>,
) -> DResult<(Axis, Axis, LabelAreas)> {
    let (xr, yr) = data_ranges(c);
    let (x_log, y_log) = (c.x_scale == Scale::Log, c.y_scale == Scale::Log);
    let descs = (!c.x_label.trim().is_empty(), !c.y_label.trim().is_empty());
    let ph_guess = f64::from(area.dim_in_pixel().1) - 80.0 * scale();
    let y = Axis::new(yr.0, yr.1, y_log, ticks_for(ph_guess, 70.0));
    let mut areas = LabelAreas::new(&y, descs.0, descs.1);
    areas.fit_y_desc(&c.y_label, area.dim_in_pixel().1);
    if c.equal_aspect && !x_log && !y_log {
        // tick labels of the widened range may be longer; the areas stay as they are
        areas.y += sc(12);
        let (pw, ph) = measure_plot(area, &areas)?;
        let (xr, yr) = equalize(xr, yr, pw, ph);
        // the same spacing on both axes, so that equal scales get equal tick steps
        let per_tick = if c.square { 90.0 } else { 120.0 };
        let x = x_axis_fitting(xr.0, xr.1, false, ticks_for(pw, per_tick), pw);
        let y = Axis::new(
            yr.0,
            yr.1,
            false,
            ticks_for(ph, if c.square { 90.0 } else { 70.0 }),
        );
        return Ok((x, y, areas));
    }
    let (pw, _) = measure_plot(area, &areas)?;
    let x = Axis::new(xr.0, xr.1, x_log, ticks_for(pw, 120.0));
    let y = match legend {
        Some(size) if c.y_range.is_none() => make_room_for_legend(area, &areas, c, size, &x, y)?,
        _ => y,
    };
    // final label areas for the final y tick labels; re-measure the plot width
    let mut areas = LabelAreas::new(&y, descs.0, descs.1);
    areas.fit_y_desc(&c.y_label, area.dim_in_pixel().1);
    let (pw, _) = measure_plot(area, &areas)?;
    let x = x_axis_fitting(x.lo, x.hi, x_log, ticks_for(pw, 120.0), pw);
    Ok((x, y, areas))
}

/// If a legend of pixel size `size` would cover data in every corner, raises the top of the
/// (automatic) y range so that a band as high as the legend stays free of data at the top.
fn make_room_for_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    areas: &LabelAreas,
    c: &LineChart,
    size: (i32, i32),
    x: &Axis,
    y: Axis,
) -> DResult<Axis> {
    let chart = build_chart(area, areas, x.clone(), y.clone())?;
    let (_, covered) = best_corner(&chart, size, &c.series, &c.vlines);
    let (_, ph) = plot_size(&chart);
    let band = f64::from(size.1) + 2.0 * f64::from(LEGEND_INSET) * scale();
    if covered == 0 || band > 0.4 * ph {
        return Ok(y);
    }
    let (ua, ub) = y.u_range();
    let hi = y.value_at_u(ub + (ub - ua) * band / (ph - band));
    if !(hi.is_finite() && hi > y.hi) {
        return Ok(y);
    }
    Ok(Axis::new(y.lo, hi, y.log, ticks_for(ph, 70.0)))
}

/// Rows and columns of the panel grid in a figure `width` pixels wide: the figure's columns,
/// fewer if the panels would be narrower than [`MIN_PANEL_W`].
fn grid(p: &Panels, width: u32) -> (usize, usize) {
    let n = p.panels.len().max(1);
    let fit = ((f64::from(width) / scale() / MIN_PANEL_W) as usize).max(1);
    let cols = p.columns.clamp(1, n).min(fit);
    (n.div_ceil(cols), cols)
}

/// Pixel size of a [`Panels`] figure: the grid of cells below the figure's header.
pub(crate) fn panels_size(p: &Panels, cv: &Canvas) -> (u32, u32) {
    let w = cv.width;
    let (rows, _) = grid(p, w);
    let header = header_height(
        &p.title,
        &p.subtitle,
        w.saturating_sub(2 * sc(FIGURE_MARGIN.1)),
        FIGURE_HEADER,
    );
    let body = cv.body_mm(PANEL_ROW_MM) * rows as u32;
    (w, cv.height.unwrap_or(body + sc(FIGURE_MARGIN.0) + header))
}

/// Draws a grid of charts under a common header.
pub(crate) fn draw_panels<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panels,
) -> DResult {
    let area = draw_header(area, &p.title, &p.subtitle, FIGURE_HEADER)?;
    let (rows, cols) = grid(p, area.dim_in_pixel().0);
    let cells = area.split_evenly((rows, cols));
    for (cell, chart) in cells.iter().zip(&p.panels) {
        let cell = cell.margin(sc(4), sc(10), sc(6), sc(6));
        draw_line_chart(&cell, chart, PANEL_HEADER)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::testutil::{assert_outputs, assert_png, assert_svg_has};
    use super::super::testutil::{size_of, DEFAULT_W};
    use super::super::*;

    fn sample_chart() -> LineChart {
        let xs: Vec<f64> = (0..=50).map(|i| i as f64 * 0.1).collect();
        LineChart {
            title: "Apex height per step".into(),
            subtitle: "seyfarth2002, numerical dynamics".into(),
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
        assert_png(&png, size_of(&Figure::Lines(sample_chart())));
        let svg = assert_svg_has(
            &svg,
            &[
                "Apex height per step",
                "seyfarth2002, numerical dynamics",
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

    const FIG3: &str = "theta and L from the numerical solution at K* = 246.403 against \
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
        chart.subtitle = FIG3.into();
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
        let size = size_of(&Figure::Lines(chart.clone()));
        let short = size_of(&Figure::Lines(sample_chart()));
        assert!(size.1 > short.1 + 40, "room is made for the wrapped lines");
        let base = dir.path().join("long");
        let files = save(&Figure::Lines(chart.clone()), &base).unwrap();
        let (png, svg) = assert_outputs(&base, &files);
        assert_png(&png, size);
        let w = [words(SEYFARTH), words(FIG3)].concat();
        let svg = assert_svg_has(&svg, &w.iter().map(String::as_str).collect::<Vec<_>>());
        // both reference lines are in the legend, under their labels
        for label in ["T*", "T~c (19)"] {
            assert!(svg.lines().any(|l| l.trim() == label), "{label} not drawn");
        }

        let mut panel = chart;
        panel.title = FIG3.into();
        let p = Panels {
            title: "figure3".into(),
            subtitle: FIG3.into(),
            panels: vec![panel.clone(), panel],
            columns: 2,
        };
        let size = size_of(&Figure::Panels(p.clone()));
        assert!(size.1 > 685 + 100, "{size:?}");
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
            let size = size_of(&Figure::Lines(c.clone()));
            assert_eq!(size.0, DEFAULT_W);
            assert!(size.1 >= 709, "{size:?}");
            let files = save(&Figure::Lines(c), &base).unwrap();
            let (png, _) = assert_outputs(&base, &files);
            assert_png(&png, size);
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
        let x = super::Axis::new(1e-5, 1.0, true, 6);
        let y = super::Axis::new(1e-13, 1e-2, true, 6);
        let lines = super::super::axis::visible_polylines(&chart.series[0].points, &x, &y);
        assert_eq!(lines.len(), 1);
        assert_eq!(lines[0].len(), 3, "the two non-positive points are dropped");
        assert_eq!(lines[0][1], (1e-2, 1e-6));
        let points = super::super::axis::visible_points(&chart.series[0].points, &x, &y);
        assert_eq!(points.len(), 3);

        let dir = tempfile::tempdir().unwrap();
        let base = dir.path().join("log");
        let size = size_of(&Figure::Lines(chart.clone()));
        let files = save(&Figure::Lines(chart), &base).unwrap();
        let (png, svg) = assert_outputs(&base, &files);
        assert_png(&png, size);
        assert_svg_has(
            &svg,
            &["Convergence", "step size h [s]", "error [m]", "1e-"],
        );
    }

    #[test]
    fn the_legend_lists_only_what_lies_in_the_view() {
        let chart = LineChart {
            series: vec![
                Series::line("inside", vec![(0.2, 0.2), (0.8, 0.8)]),
                // a line crossing the view with both ends outside it is seen
                Series::line("crossing", vec![(-1.0, 0.5), (2.0, 0.5)]),
                Series::line("outside", vec![(1.5, 1.5), (1.8, 1.9)]),
                // nothing to draw at all: the entry stays (it says there is nothing)
                Series::line("none (0 cells)", vec![]),
                Series::markers("marker out", vec![(1.5, 1.5)], Marker::HollowCircle),
                Series::markers("marker in", vec![(2.0, 2.0), (0.5, 0.4)], Marker::Cross),
                // a line leaving the view to the right, with its marker outside
                Series {
                    marker: Marker::FilledCircle,
                    ..Series::line("edge", vec![(0.9, 0.1), (1.4, 0.1)])
                },
            ],
            x_range: Some((0.0, 1.0)),
            y_range: Some((0.0, 1.0)),
            ..Default::default()
        };
        let shown = super::visible_legend(&chart);
        let labels: Vec<&str> = shown.series.iter().map(|s| s.label.as_str()).collect();
        assert_eq!(
            labels,
            vec![
                "inside",
                "crossing",
                "",
                "none (0 cells)",
                "",
                "marker in",
                "edge"
            ]
        );
        // the data are all kept (clipping draws what is inside)
        assert_eq!(shown.series.len(), 7);
        assert_eq!(shown.series[2].points, chart.series[2].points);
        // automatic ranges show everything: the chart is not copied
        let auto = LineChart {
            x_range: None,
            y_range: None,
            ..chart
        };
        assert!(matches!(
            super::visible_legend(&auto),
            std::borrow::Cow::Borrowed(_)
        ));
    }

    #[test]
    fn panels_layout_and_titles() {
        let mut second = sample_chart();
        second.title = "Second panel".into();
        second.x_label = "x position [m]".into();
        second.equal_aspect = true;
        let p = Panels {
            title: "Overview".into(),
            subtitle: "three panels on a grid of two columns".into(),
            panels: vec![sample_chart(), second.clone(), second],
            columns: 2,
        };
        let size = size_of(&Figure::Panels(p.clone()));
        assert_eq!(size.0, DEFAULT_W);
        // one column at 85 mm: three rows of 58 mm (685 px) below a header of two lines
        let header = size.1 - 3 * 685;
        assert!((100..=250).contains(&header), "{size:?}");
        let dir = tempfile::tempdir().unwrap();
        let base = dir.path().join("panels");
        let files = save(&Figure::Panels(p), &base).unwrap();
        let (png, svg) = assert_outputs(&base, &files);
        assert_png(&png, size);
        assert_svg_has(
            &svg,
            &[
                "Overview",
                "three panels on a grid of two columns",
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
            ..Default::default()
        };
        let base = dir.path().join("empty");
        save(&Figure::Panels(empty), &base).unwrap();
    }
}
