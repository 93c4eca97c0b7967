//! What all figure kinds share, built on plotters: fonts and colours, the header (title and
//! subtitle lines drawn with [`DrawingArea::titled`]), the chart (plotters' label areas, mesh
//! and axis descriptions, over our [`Axis`]), clipped series and reference lines registered for
//! plotters' legend box, and the choice of the plot corner the legend covers least data in.

use std::cell::Cell;
use std::ops::Add;

use plotters::chart::SeriesAnno;
use plotters::coord::Shift;
use plotters::element::{DashedPathElement, IntoDynElement, MultiLineText};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::{visible_points, visible_polylines, Axis};
use super::font::FAMILY;
use super::{LineStyle, Marker, Series, VLine};

/// Internal drawing result; the message is wrapped into a [`super::PlotError`] with the path.
pub(crate) type DResult<T = ()> = Result<T, String>;

/// A backend pixel position, as plotters passes it to a legend sample.
type Px = (i32, i32);

/// A chart on our axes.
pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Axis, Axis>>;

// Font sizes are plotters sizes in design units: the SVG gets `font-size` = size / 1.24, and
// a design unit is half a point at font scale 1, so tick labels (20) are 8 pt, legend text
// (18) 7.3 pt, axis descriptions (22) 8.9 pt.
/// Font size of axis descriptions.
pub(crate) const AXIS_LABEL_SIZE: u32 = 22;
/// Font size of tick labels.
pub(crate) const TICK_SIZE: u32 = 20;
/// Smallest font size of any text (7 pt).
pub(crate) const MIN_TEXT_SIZE: u32 = 18;
/// Font size of legend labels.
pub(crate) const LEGEND_SIZE: u32 = 18;

/// Font sizes of a header: bold title, regular subtitle.
#[derive(Clone, Copy, Debug)]
pub(crate) struct HeaderStyle {
    pub title: u32,
    pub subtitle: u32,
}

/// The header of a whole figure.
pub(crate) const FIGURE_HEADER: HeaderStyle = HeaderStyle {
    title: 28,
    subtitle: 20,
};
/// The header of one panel (or one map) inside a figure.
pub(crate) const PANEL_HEADER: HeaderStyle = HeaderStyle {
    title: 23,
    subtitle: 19,
};

/// Margins of a figure around its content, in pixels: `(top, sides and bottom)`.
pub(crate) const FIGURE_MARGIN: (u32, u32) = (8, 4);

/// Tableau 10, the default colour cycle of line charts.
pub(crate) const TABLEAU10: [(u8, u8, u8); 10] = [
    (78, 121, 167),
    (242, 142, 43),
    (225, 87, 89),
    (118, 183, 178),
    (89, 161, 79),
    (237, 201, 72),
    (176, 122, 161),
    (255, 157, 167),
    (156, 117, 95),
    (186, 176, 172),
];

/// Default colour cycle for overlays on a (viridis) heat map: visible on dark and bright cells.
pub(crate) const OVERLAY_COLORS: [(u8, u8, u8); 4] =
    [(228, 26, 28), (255, 255, 255), (0, 0, 0), (255, 127, 0)];

/// Colours of vertical reference lines, in order, so that the legend tells them apart.
const VLINE_COLORS: [RGBColor; 4] = [
    RGBColor(70, 70, 70),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
];

thread_local! {
    /// Pixels per design unit of the figure being laid out (see [`with_scale`]).
    static SCALE: Cell<f64> = const { Cell::new(1.0) };
}

/// Runs `f` with `scale` pixels per design unit. Every size in this layer (fonts, margins,
/// strokes, markers, label areas) is given in design units, a design unit being half a point
/// at font scale 1: [`sc`] turns it into pixels of the figure being drawn.
pub(crate) fn with_scale<T>(scale: f64, f: impl FnOnce() -> T) -> T {
    struct Restore(f64);
    impl Drop for Restore {
        fn drop(&mut self) {
            SCALE.with(|s| s.set(self.0));
        }
    }
    let _restore = Restore(SCALE.with(|s| s.replace(scale)));
    f()
}

/// Pixels per design unit of the figure being laid out.
pub(crate) fn scale() -> f64 {
    SCALE.with(Cell::get)
}

/// A size in design units as pixels (rounded, at least 1 for a non-zero size).
pub(crate) fn sc(v: u32) -> u32 {
    if v == 0 {
        return 0;
    }
    ((f64::from(v) * scale()).round() as u32).max(1)
}

/// A signed size in design units as pixels.
pub(crate) fn sci(v: i32) -> i32 {
    (f64::from(v) * scale()).round() as i32
}

/// A drawing error as the message of a [`DResult`].
pub(crate) fn de<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Regular text of plotters size `size`.
/// (`size` in design units.)
pub(crate) fn font(size: u32) -> TextStyle<'static> {
    (FAMILY, f64::from(size) * scale())
        .into_font()
        .color(&BLACK)
}

fn bold_font(size: u32) -> TextStyle<'static> {
    (FAMILY, f64::from(size) * scale(), FontStyle::Bold)
        .into_font()
        .color(&BLACK)
}

/// Size in pixels of `text` in `style`, as the backends lay it out (0 if the font is missing).
pub(crate) fn text_size(style: &TextStyle, text: &str) -> (u32, u32) {
    style.font.box_size(text).unwrap_or((0, 0))
}

/// Splits `text` at spaces into as few lines as possible, each at most `max_w` wide as measured
/// by `width` (greedy). A single word wider than `max_w` gets a line of its own; words are
/// never broken.
pub(crate) fn wrap_words(text: &str, max_w: u32, width: impl Fn(&str) -> u32) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut cur = String::new();
    for word in text.split_whitespace() {
        if cur.is_empty() {
            cur.push_str(word);
            continue;
        }
        let candidate = format!("{cur} {word}");
        if width(&candidate) <= max_w {
            cur = candidate;
        } else {
            lines.push(std::mem::replace(&mut cur, word.to_string()));
        }
    }
    if !cur.is_empty() {
        lines.push(cur);
    }
    lines
}

/// Horizontal room left free on each side of a header line.
const HEADER_PAD: u32 = 6;

/// The header lines of `title` and `subtitle` in an area `width` pixels wide, each with its
/// style: both are wrapped at word boundaries to fit the width, never cut.
fn header_lines(
    title: &str,
    subtitle: &str,
    width: u32,
    style: HeaderStyle,
) -> Vec<(String, TextStyle<'static>)> {
    super::font::ensure_registered();
    let max_w = width.saturating_sub(2 * sc(HEADER_PAD)).max(1);
    let mut out = Vec::new();
    for (text, st) in [
        (title, bold_font(style.title)),
        (subtitle, font(style.subtitle).color(&RGBColor(60, 60, 60))),
    ] {
        for line in wrap_words(text, max_w, |t| text_size(&st, t).0) {
            out.push((line, st.clone()));
        }
    }
    out
}

/// Gap between the header and what follows it.
const HEADER_GAP: u32 = 4;

/// Height of the line `text` drawn by [`DrawingArea::titled`] (padding included).
fn titled_height(style: &TextStyle, text: &str) -> u32 {
    let h = text_size(style, text).1;
    h + 2 * (h / 2).min(5)
}

/// Height the header of `title` and `subtitle` takes in an area `width` pixels wide (0 for
/// neither).
pub(crate) fn header_height(title: &str, subtitle: &str, width: u32, style: HeaderStyle) -> u32 {
    let lines = header_lines(title, subtitle, width, style);
    if lines.is_empty() {
        return 0;
    }
    lines
        .iter()
        .map(|(t, st)| titled_height(st, t))
        .sum::<u32>()
        + sc(HEADER_GAP)
}

/// Draws the title and subtitle lines (if any) at the top of `area`, centred, with plotters'
/// [`DrawingArea::titled`], and returns the area below them.
pub(crate) fn draw_header<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    subtitle: &str,
    style: HeaderStyle,
) -> DResult<DrawingArea<DB, Shift>> {
    let lines = header_lines(title, subtitle, area.dim_in_pixel().0, style);
    if lines.is_empty() {
        return Ok(area.clone());
    }
    let mut rest = area.clone();
    for (text, st) in &lines {
        rest = rest.titled(text, st.clone()).map_err(de)?;
    }
    Ok(rest.margin(sc(HEADER_GAP), 0, 0, 0))
}

/// Margins of a chart inside its area: `(top, right, bottom, left)`. The right margin leaves
/// room for the last x tick label.
pub(crate) const CHART_MARGINS: (u32, u32, u32, u32) = (12, 28, 6, 8);

/// Sizes of plotters' label areas of a chart (tick labels and axis descriptions).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct LabelAreas {
    /// Height of the area below the plot.
    pub x: u32,
    /// Width of the area left of the plot.
    pub y: u32,
}

impl LabelAreas {
    /// Room for the tick labels of `y` (plotters does not measure them itself) and for the
    /// axis descriptions that are present.
    pub fn new(y: &Axis, x_desc: bool, y_desc: bool) -> LabelAreas {
        super::font::ensure_registered();
        let style = font(TICK_SIZE);
        let tick_w = y
            .major_ticks()
            .iter()
            .map(|&t| text_size(&style, &y.format(t)).0)
            .max()
            .unwrap_or(0);
        LabelAreas {
            x: sc(if x_desc { 64 } else { 36 }),
            y: tick_w + sc(18) + if y_desc { sc(34) } else { 0 },
        }
    }
}

/// Extra width of the y label area for a second line of the y axis description.
pub(crate) const DESC_EXTRA_LINE: u32 = 24;

impl LabelAreas {
    /// Makes room for a second line of the y axis description `desc` if it is longer than
    /// the plot in an area `area_h` pixels high is tall (see [`draw_mesh`]).
    pub fn fit_y_desc(&mut self, desc: &str, area_h: u32) {
        let (top, _, bottom, _) = CHART_MARGINS;
        let plot_h = area_h.saturating_sub(self.x + sc(top) + sc(bottom));
        let n = y_desc_lines(desc, plot_h).len() as u32;
        self.y += sc(DESC_EXTRA_LINE) * n.saturating_sub(1);
    }
}

/// The y axis description `desc` in lines no longer than a plot `plot_h` pixels high (one
/// line if it fits; else the most balanced two, or three if two would be longer than the
/// plot even at 7 pt; one if it has no place to break).
pub(crate) fn y_desc_lines(desc: &str, plot_h: u32) -> Vec<String> {
    let desc = desc.trim();
    if desc.is_empty() {
        return Vec::new();
    }
    let style = font(AXIS_LABEL_SIZE);
    if text_size(&style, desc).0 <= plot_h {
        return vec![desc.to_string()];
    }
    let words: Vec<&str> = desc.split_whitespace().collect();
    // the most balanced split, between two plain words or before a symbol (alpha0, alpha_R)
    // that follows a plain word, so that a symbol, a formula or a unit in parentheses stays
    // whole with what follows it
    let plain = |w: &str| w.len() >= 2 && w.chars().all(char::is_alphabetic);
    let symbol = |w: &str| {
        w.chars().next().is_some_and(char::is_alphabetic)
            && w.chars().all(|c| c.is_alphanumeric() || c == '_')
            && w.chars().any(|c| c.is_ascii_digit() || c == '_')
    };
    let breaks: Vec<usize> = (1..words.len())
        .filter(|&i| plain(words[i - 1]) && (plain(words[i]) || symbol(words[i])))
        .collect();
    let lines_at = |cuts: &[usize]| -> Vec<String> {
        let mut bounds = vec![0];
        bounds.extend_from_slice(cuts);
        bounds.push(words.len());
        bounds
            .windows(2)
            .map(|w| words[w[0]..w[1]].join(" "))
            .collect()
    };
    let widest = |lines: &[String]| lines.iter().map(|l| text_size(&style, l).0).max();
    let Some(two) = breaks
        .iter()
        .map(|&i| lines_at(&[i]))
        .min_by_key(|l| widest(l))
    else {
        return vec![desc.to_string()];
    };
    // a third line only when two would still be longer than the plot at the smallest size
    let fits_small =
        |lines: &[String]| widest(lines).unwrap_or(0) * MIN_TEXT_SIZE <= plot_h * AXIS_LABEL_SIZE;
    if fits_small(&two) {
        return two;
    }
    let three = breaks
        .iter()
        .enumerate()
        .flat_map(|(k, &i)| breaks[k + 1..].iter().map(move |&j| [i, j]))
        .map(|cuts| lines_at(&cuts))
        .min_by_key(|l| widest(l));
    match three {
        Some(t) if widest(&t) < widest(&two) => t,
        _ => two,
    }
}

/// An x axis on `lo..hi` with about `target` major ticks, fewer if their labels would run into
/// each other on a plot `plot_w` pixels wide (a narrow plot, large text).
pub(crate) fn x_axis_fitting(lo: f64, hi: f64, log: bool, target: usize, plot_w: f64) -> Axis {
    let style = font(TICK_SIZE);
    let gap = f64::from(sc(8));
    let mut target = target;
    loop {
        let axis = Axis::new(lo, hi, log, target);
        let ticks = axis.major_ticks();
        let at = |v: f64| axis.frac_u(axis.to_u(v)) * plot_w;
        let half = |v: f64| f64::from(text_size(&style, &axis.format(v)).0) / 2.0;
        let clash = ticks
            .windows(2)
            .any(|w| at(w[1]) - at(w[0]) < half(w[0]) + half(w[1]) + gap);
        if !clash {
            return axis;
        }
        if target <= 2 {
            // still too close: keep every other label, from the first
            let mut kept: Vec<f64> = Vec::new();
            for &t in ticks {
                if kept
                    .last()
                    .is_none_or(|&k| at(t) - at(k) >= half(k) + half(t) + gap)
                {
                    kept.push(t);
                }
            }
            let mut axis = axis.clone();
            axis.keep_major(kept);
            return axis;
        }
        target -= 1;
    }
}

/// Builds a chart on the axes `x` and `y` in `area`. Nothing is drawn yet, so a chart can be
/// built just to measure its plot.
pub(crate) fn build_chart<'a, DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    areas: &LabelAreas,
    x: Axis,
    y: Axis,
) -> DResult<Chart<'a, DB>> {
    let (top, right, bottom, left) = CHART_MARGINS;
    Y_AREA.with(|c| c.set(Some(areas.y as i32)));
    X_AREA.with(|c| c.set(Some(areas.x as i32)));
    ChartBuilder::on(area)
        .margin_top(sc(top))
        .margin_right(sc(right))
        .margin_bottom(sc(bottom))
        .margin_left(sc(left))
        .x_label_area_size(areas.x)
        .y_label_area_size(areas.y)
        .build_cartesian_2d(x, y)
        .map_err(de)
}

/// Width and height in pixels of the plot of `chart`.
pub(crate) fn plot_size<'a, DB: DrawingBackend + 'a>(chart: &Chart<'a, DB>) -> (f64, f64) {
    let (w, h) = chart.plotting_area().dim_in_pixel();
    (f64::from(w.max(1)), f64::from(h.max(1)))
}

/// Width and height in pixels of the plot `areas` leave in `area` (by building a chart that
/// draws nothing).
pub(crate) fn measure_plot<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    areas: &LabelAreas,
) -> DResult<(f64, f64)> {
    let unit = || Axis::new(0.0, 1.0, false, 2);
    Ok(plot_size(&build_chart(area, areas, unit(), unit())?))
}

/// Draws the grid, the axes with their ticks and tick labels, and the axis descriptions
/// (plotters' `x_desc` / `y_desc`; empty ones are left out). A long x description may reach
/// `beside` pixels beyond the chart's right edge (room left free below a colour bar).
pub(crate) fn draw_mesh<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    x_desc: &str,
    y_desc: &str,
    beside: u32,
) -> DResult {
    let plot_h = chart.plotting_area().dim_in_pixel().1;
    let lines = y_desc_lines(y_desc, plot_h);
    // an x description wider than the plot may reach into the y label area and the right
    // margin, no further (it is moved, and made smaller if need be)
    let (px, py) = {
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        ((xr.start, xr.end), (yr.start, yr.end))
    };
    let room = (
        px.0 - chart_y_area(chart) - sci(CHART_MARGINS.3 as i32) + sci(2),
        px.1 + sci(CHART_MARGINS.1 as i32) - sci(2) + beside as i32,
    );
    let x_place = x_desc_place(x_desc.trim(), px, room);
    let mut mesh = chart.configure_mesh();
    mesh.x_labels(50)
        .y_labels(50)
        .label_style(font(TICK_SIZE))
        .axis_desc_style(font(AXIS_LABEL_SIZE))
        .bold_line_style(RGBColor(214, 214, 214))
        .light_line_style(RGBColor(240, 240, 240))
        .axis_style(BLACK.stroke_width(sc(1)))
        .set_all_tick_mark_size(sc(5))
        .x_label_offset(0)
        .bold_line_style(RGBColor(214, 214, 214).stroke_width(sc(1).div_ceil(2)))
        .light_line_style(RGBColor(240, 240, 240).stroke_width(sc(1).div_ceil(2)));
    if !x_desc.trim().is_empty() && x_place.is_none() {
        mesh.x_desc(x_desc.trim());
    }
    if lines.len() == 1 {
        mesh.y_desc(y_desc.trim());
    }
    mesh.draw().map_err(de)?;
    if let (Some((size, centre)), false) = (x_place, x_desc.trim().is_empty()) {
        let root = chart.plotting_area().strip_coord_spec();
        let (bx, by) = root.get_base_pixel();
        let bottom = py.1 + X_AREA.with(Cell::get).unwrap_or(0);
        let style = font(size).pos(Pos::new(HPos::Center, VPos::Bottom));
        root.draw_text(x_desc.trim(), &style, (centre - bx, bottom - by))
            .map_err(de)?;
    }
    if lines.len() > 1 {
        // two rotated lines at the left edge of the label area, centred on the plot
        let ((x0, _), (y0, y1)) = {
            let (xr, yr) = chart.plotting_area().get_pixel_range();
            ((xr.start, xr.end), (yr.start, yr.end))
        };
        let area_left = x0 - chart_y_area(chart);
        let style = font(desc_lines_size(&lines, plot_h))
            .transform(plotters::style::FontTransform::Rotate270)
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            ));
        let line_h = sc(DESC_EXTRA_LINE) as i32;
        let root = chart.plotting_area().strip_coord_spec();
        let (bx, by) = root.get_base_pixel();
        for (i, line) in lines.iter().enumerate() {
            let x = area_left + sci(2) + i as i32 * line_h;
            root.draw_text(line, &style, (x - bx, (y0 + y1) / 2 - by))
                .map_err(de)?;
        }
    }
    Ok(())
}

/// The font size of axis-description `lines` along a plot `plot_h` pixels long: that of axis
/// descriptions, smaller (down to 7 pt) for lines still longer than the plot.
pub(crate) fn desc_lines_size(lines: &[String], plot_h: u32) -> u32 {
    let longest = lines
        .iter()
        .map(|l| text_size(&font(AXIS_LABEL_SIZE), l).0)
        .max()
        .unwrap_or(1)
        .max(1);
    let fit = f64::from(plot_h) / f64::from(longest);
    if fit < 1.0 {
        ((f64::from(AXIS_LABEL_SIZE) * fit).floor() as u32).max(MIN_TEXT_SIZE)
    } else {
        AXIS_LABEL_SIZE
    }
}

/// Width of the y label area of `chart` (the plot's left edge minus the chart's left margin).
fn chart_y_area<'a, DB: DrawingBackend + 'a>(chart: &Chart<'a, DB>) -> i32 {
    Y_AREA
        .with(Cell::get)
        .unwrap_or_else(|| chart.plotting_area().get_pixel_range().0.start)
}

thread_local! {
    /// The y label area width of the chart being built (set by [`build_chart`]).
    static Y_AREA: Cell<Option<i32>> = const { Cell::new(None) };
    /// The x label area height of the chart being built (set by [`build_chart`]).
    static X_AREA: Cell<Option<i32>> = const { Cell::new(None) };
}

/// Where the x axis description `desc` goes below a plot spanning `plot` (pixels, left to
/// right) in a chart whose text may span `room` (pixels, left to right): `None` when it fits
/// centred on the plot (plotters draws it); else its font size (smaller, down to 7 pt, if it
/// is wider than the room) and centre, moved just enough to stay inside the room.
pub(crate) fn x_desc_place(desc: &str, plot: (i32, i32), room: (i32, i32)) -> Option<(u32, i32)> {
    let w = |size: u32| text_size(&font(size), desc).0 as i32;
    let cx = (plot.0 + plot.1) / 2;
    let full = w(AXIS_LABEL_SIZE);
    if cx - full / 2 >= room.0 && cx + (full + 1) / 2 <= room.1 {
        return None;
    }
    let avail = (room.1 - room.0).max(1);
    let mut size = AXIS_LABEL_SIZE;
    while size > MIN_TEXT_SIZE && w(size) > avail {
        size -= 1;
    }
    let half = (w(size) + 1) / 2;
    let centre = if 2 * half >= avail {
        (room.0 + room.1) / 2
    } else {
        cx.clamp(room.0 + half, room.1 - half)
    };
    Some((size, centre))
}

/// The two axes of a chart.
fn axes<'c, 'a, DB: DrawingBackend + 'a>(chart: &'c Chart<'a, DB>) -> (&'c Axis, &'c Axis) {
    let spec = chart.as_coord_spec();
    (spec.x_spec(), spec.y_spec())
}

/// Draws the frame rectangle around the plot (after the data, so it stays on top).
pub(crate) fn draw_border<'a, DB: DrawingBackend + 'a>(chart: &Chart<'a, DB>) -> DResult {
    let (x, y) = axes(chart);
    let frame = Rectangle::new([(x.lo, y.hi), (x.hi, y.lo)], BLACK.stroke_width(sc(1)));
    chart.plotting_area().draw(&frame).map_err(de)
}

fn rgb(c: (u8, u8, u8)) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// Assigns the colour of every series: its own, or the next one of `cycle`.
pub(crate) fn series_colors(series: &[Series], cycle: &[(u8, u8, u8)]) -> Vec<RGBColor> {
    let mut next = 0;
    series
        .iter()
        .map(|s| match s.color {
            Some(c) => rgb(c),
            None => {
                let c = cycle[next % cycle.len()];
                next += 1;
                rgb(c)
            }
        })
        .collect()
}

fn marker_radius(width: u32) -> i32 {
    sci((3 + width as i32).clamp(4, 12))
}

/// Dash and gap lengths of a dashed line of width `width`.
fn dash_pattern(width: u32) -> (u32, u32) {
    (sc(8 + 2 * width), sc(4 + 2 * width))
}

/// Width of the line sample in the legend.
const LEGEND_KEY_W: i32 = 40;

/// Registers the legend sample of a series on its annotation: its line (a solid one for a
/// series with neither line nor marker) with its marker in the middle. Plotters draws the
/// sample relative to the point it passes; each combination is its own element type.
fn set_legend_key<'a, DB: DrawingBackend + 'a>(
    anno: &mut SeriesAnno<'a, DB>,
    line: LineStyle,
    marker: Marker,
    color: RGBColor,
    width: u32,
) {
    let style = color.stroke_width(sc(width.max(1)));
    let key_w = sci(LEGEND_KEY_W);
    let ends = move || vec![(0, 0), (key_w, 0)];
    match line {
        LineStyle::None if marker != Marker::None => {
            with_marker(anno, EmptyElement::at, marker, color, width)
        }
        LineStyle::Solid | LineStyle::None => with_marker(
            anno,
            move |at| EmptyElement::at(at) + PathElement::new(ends(), style),
            marker,
            color,
            width,
        ),
        LineStyle::Dashed => {
            let (dash, gap) = dash_pattern(width);
            with_marker(
                anno,
                move |at| EmptyElement::at(at) + DashedPathElement::new(ends(), dash, gap, style),
                marker,
                color,
                width,
            )
        }
    }
}

/// Completes a legend sample `base` with the marker of the series.
fn with_marker<'a, DB, L, F>(
    anno: &mut SeriesAnno<'a, DB>,
    base: F,
    marker: Marker,
    color: RGBColor,
    width: u32,
) where
    DB: DrawingBackend + 'a,
    F: Fn(Px) -> L + 'a,
    L: IntoDynElement<'a, DB, Px> + Add<Circle<Px, i32>> + Add<Cross<Px, i32>>,
    <L as Add<Circle<Px, i32>>>::Output: IntoDynElement<'a, DB, Px>,
    <L as Add<Cross<Px, i32>>>::Output: IntoDynElement<'a, DB, Px>,
{
    let at = (sci(LEGEND_KEY_W) / 2, 0);
    let r = marker_radius(width);
    let stroke = color.stroke_width(sc(width.clamp(1, 4)));
    match marker {
        Marker::None => anno.legend(base),
        Marker::FilledCircle => anno.legend(move |p| base(p) + Circle::new(at, r, color.filled())),
        Marker::HollowCircle => anno.legend(move |p| base(p) + Circle::new(at, r, stroke)),
        Marker::Cross => anno.legend(move |p| base(p) + Cross::new(at, r, stroke)),
    };
}

/// Draws the markers of a series at the (visible) `points`.
fn draw_markers<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    points: Vec<(f64, f64)>,
    marker: Marker,
    color: RGBColor,
    width: u32,
) -> DResult {
    let r = marker_radius(width);
    let stroke = color.stroke_width(sc(width.clamp(1, 4)));
    let pts = points.into_iter();
    match marker {
        Marker::None => return Ok(()),
        Marker::FilledCircle => chart.draw_series(pts.map(|p| Circle::new(p, r, color.filled()))),
        Marker::HollowCircle => chart.draw_series(pts.map(|p| Circle::new(p, r, stroke))),
        Marker::Cross => chart.draw_series(pts.map(|p| Cross::new(p, r, stroke))),
    }
    .map(|_| ())
    .map_err(de)
}

/// Draws one series (its clipped lines, then its markers) and, if `in_legend`, registers its
/// label and sample for plotters' legend.
pub(crate) fn draw_series<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    s: &Series,
    color: RGBColor,
    in_legend: bool,
) -> DResult {
    let (x, y) = axes(chart);
    let pieces = visible_polylines(&s.points, x, y);
    let points = visible_points(&s.points, x, y);
    let style = color.stroke_width(sc(s.width.max(1)));
    let anno = match s.line {
        LineStyle::Solid => {
            chart.draw_series(pieces.into_iter().map(|p| PathElement::new(p, style)))
        }
        LineStyle::Dashed => {
            let (dash, gap) = dash_pattern(s.width);
            chart.draw_series(
                pieces
                    .into_iter()
                    .map(|p| DashedPathElement::new(p, dash, gap, style)),
            )
        }
        // an empty series only to keep the legend in series order
        LineStyle::None => chart.draw_series(std::iter::empty::<PathElement<(f64, f64)>>()),
    }
    .map_err(de)?;
    if in_legend {
        anno.label(s.label.trim());
        set_legend_key(anno, s.line, s.marker, color, s.width);
    }
    draw_markers(chart, points, s.marker, color, s.width)
}

/// Draws the sample of series `s` (its line from `x0` to `x1` at height `y`, its marker in the
/// middle) on `area`, e.g. for a key outside the plot.
pub(crate) fn draw_sample<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    (x0, x1, y): (i32, i32, i32),
    s: &Series,
    color: RGBColor,
) -> DResult {
    let style = color.stroke_width(sc(s.width.max(1)));
    let ends = vec![(x0, y), (x1, y)];
    match s.line {
        LineStyle::Solid => area.draw(&PathElement::new(ends, style)).map_err(de)?,
        LineStyle::Dashed => {
            let (dash, gap) = dash_pattern(s.width);
            area.draw(&DashedPathElement::new(ends, dash, gap, style))
                .map_err(de)?
        }
        LineStyle::None if s.marker == Marker::None => {
            area.draw(&PathElement::new(ends, style)).map_err(de)?
        }
        LineStyle::None => {}
    }
    let at = ((x0 + x1) / 2, y);
    let r = marker_radius(s.width);
    let stroke = color.stroke_width(sc(s.width.clamp(1, 4)));
    match s.marker {
        Marker::None => Ok(()),
        Marker::FilledCircle => area.draw(&Circle::new(at, r, color.filled())).map_err(de),
        Marker::HollowCircle => area.draw(&Circle::new(at, r, stroke)).map_err(de),
        Marker::Cross => area.draw(&Cross::new(at, r, stroke)).map_err(de),
    }
}

/// Height of a row of a key drawn outside a plot (design units).
const KEY_ROW_H: u32 = 24;
/// Length of a line sample in such a key, and the gaps after a sample and after an entry.
const KEY_SAMPLE_W: u32 = 24;
const KEY_GAP: u32 = 6;
const KEY_ENTRY_GAP: u32 = 16;

/// The sample of a key entry.
#[derive(Clone)]
pub(crate) enum KeySample {
    /// A series' line and marker in its colour, over a halo (an unlabelled series with the
    /// same points drawn before it) if any.
    Series(Series, RGBColor, Option<(Series, RGBColor)>),
    /// A dashed reference line.
    VLine(RGBColor),
    /// A filled swatch (e.g. of a heat map's grey cells).
    Swatch(RGBColor),
    /// None: the next line of the entry before it, whose label was too long for one row.
    Continuation,
}

/// An entry of a key drawn outside a plot.
#[derive(Clone)]
pub(crate) struct KeyItem {
    pub label: String,
    pub sample: KeySample,
}

/// The key entries of the labelled `series` (each label once) with their `colors`.
pub(crate) fn series_key_items(series: &[Series], colors: &[RGBColor]) -> Vec<KeyItem> {
    legend_flags(series)
        .into_iter()
        .enumerate()
        .filter(|(_, f)| *f)
        .map(|(i, _)| {
            let s = &series[i];
            let halo = series[..i]
                .iter()
                .zip(colors)
                .find(|(o, _)| o.label.trim().is_empty() && o.points == s.points)
                .map(|(o, &c)| (o.clone(), c));
            KeyItem {
                label: s.label.trim().to_string(),
                sample: KeySample::Series(s.clone(), colors[i], halo),
            }
        })
        .collect()
}

/// The key entries of the labelled reference lines, in their colours.
pub(crate) fn vline_key_items(vlines: &[VLine]) -> Vec<KeyItem> {
    vlines
        .iter()
        .zip(VLINE_COLORS.iter().cycle())
        .filter(|(v, _)| !v.label.trim().is_empty())
        .map(|(v, &c)| KeyItem {
            label: v.label.trim().to_string(),
            sample: KeySample::VLine(c),
        })
        .collect()
}

/// The key entries for a key `width` pixels wide: an entry whose label does not fit on one
/// row is wrapped at word boundaries, its further lines [`KeySample::Continuation`] entries.
pub(crate) fn fit_key_items(items: Vec<KeyItem>, width: u32) -> Vec<KeyItem> {
    let style = font(LEGEND_SIZE);
    let text_w = width.saturating_sub(sc(4 + KEY_SAMPLE_W + KEY_GAP + KEY_ENTRY_GAP));
    let mut out = Vec::with_capacity(items.len());
    for it in items {
        if text_size(&style, &it.label).0 <= text_w {
            out.push(it);
            continue;
        }
        let mut lines = wrap_words(&it.label, text_w.max(1), |t| text_size(&style, t).0);
        if lines.len() < 2 {
            out.push(it);
            continue;
        }
        let rest = lines.split_off(1);
        out.push(KeyItem {
            label: lines.remove(0),
            sample: it.sample,
        });
        out.extend(rest.into_iter().map(|label| KeyItem {
            label,
            sample: KeySample::Continuation,
        }));
    }
    out
}

/// The entries (indices) on each row of a key `width` pixels wide, filled greedily; a
/// continuation line (see [`fit_key_items`]) has a row of its own, under its entry.
pub(crate) fn key_rows(items: &[KeyItem], width: u32) -> Vec<Vec<usize>> {
    let style = font(LEGEND_SIZE);
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut used = 0;
    for (i, it) in items.iter().enumerate() {
        let w = sc(KEY_SAMPLE_W + KEY_GAP + KEY_ENTRY_GAP) + text_size(&style, &it.label).0;
        let alone = matches!(it.sample, KeySample::Continuation);
        let wrapped = items
            .get(i + 1)
            .is_some_and(|n| matches!(n.sample, KeySample::Continuation));
        match rows.last_mut() {
            Some(row) if used + w <= width && !alone && !wrapped => {
                row.push(i);
                used += w;
            }
            _ => {
                rows.push(vec![i]);
                // (nothing beside a continuation line)
                used = if alone { u32::MAX / 2 } else { sc(4) + w };
            }
        }
    }
    rows
}

/// Height in pixels of a key of `rows` (0 for none).
pub(crate) fn key_height(rows: &[Vec<usize>]) -> u32 {
    if rows.is_empty() {
        0
    } else {
        sc(KEY_ROW_H) * rows.len() as u32 + sc(4)
    }
}

/// `area` split into what stays above and a strip at its bottom for a key of `rows` (none
/// for no rows).
pub(crate) fn split_key<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    rows: &[Vec<usize>],
) -> (DrawingArea<DB, Shift>, Option<DrawingArea<DB, Shift>>) {
    if rows.is_empty() {
        return (area.clone(), None);
    }
    let h = area.dim_in_pixel().1;
    let key_h = key_height(rows);
    let (a, k) = area.split_vertically(h.saturating_sub(key_h));
    (a, Some(k))
}

/// Draws the key `rows` of `items` into the strip `key`.
pub(crate) fn draw_key<DB: DrawingBackend>(
    key: &DrawingArea<DB, Shift>,
    items: &[KeyItem],
    rows: &[Vec<usize>],
) -> DResult {
    let style = font(LEGEND_SIZE).pos(Pos::new(HPos::Left, VPos::Center));
    let row_h = sc(KEY_ROW_H) as i32;
    for (r, row) in rows.iter().enumerate() {
        let yc = row_h * r as i32 + row_h / 2 + sci(2);
        let mut x = sci(4);
        for &i in row {
            let it = &items[i];
            let x1 = x + sci(KEY_SAMPLE_W as i32);
            match &it.sample {
                KeySample::Series(s, c, halo) => {
                    // a very light sample (e.g. a white line drawn on a map) on a grey ground
                    let light = |c: &RGBColor| {
                        0.299 * f64::from(c.0) + 0.587 * f64::from(c.1) + 0.114 * f64::from(c.2)
                            > 215.0
                    };
                    if light(c) && halo.is_none() {
                        let bg = [(x - sci(2), yc - sci(8)), (x1 + sci(2), yc + sci(8))];
                        key.draw(&Rectangle::new(bg, RGBColor(120, 120, 120).filled()))
                            .map_err(de)?;
                    }
                    if let Some((h, hc)) = halo {
                        draw_sample(key, (x, x1, yc), h, *hc)?;
                    }
                    draw_sample(key, (x, x1, yc), s, *c)?;
                }
                KeySample::VLine(c) => {
                    let line = DashedPathElement::new(
                        vec![(x, yc), (x1, yc)],
                        sc(8),
                        sc(5),
                        c.stroke_width(sc(2)),
                    );
                    key.draw(&line).map_err(de)?;
                }
                KeySample::Continuation => {}
                KeySample::Swatch(c) => {
                    let sw = [(x, yc - sci(7)), (x1, yc + sci(7))];
                    key.draw(&Rectangle::new(sw, c.filled())).map_err(de)?;
                    key.draw(&Rectangle::new(
                        sw,
                        RGBColor(90, 90, 90).stroke_width(sc(1)),
                    ))
                    .map_err(de)?;
                }
            }
            let tx = x1 + sci(KEY_GAP as i32);
            key.draw_text(&it.label, &style, (tx, yc)).map_err(de)?;
            x = tx + text_size(&font(LEGEND_SIZE), &it.label).0 as i32 + sci(KEY_ENTRY_GAP as i32);
        }
    }
    Ok(())
}

/// Whether each series gets a legend entry: labelled, and the first with its label.
pub(crate) fn legend_flags(series: &[Series]) -> Vec<bool> {
    let mut seen: Vec<&str> = Vec::new();
    series
        .iter()
        .map(|s| {
            let label = s.label.trim();
            let first = !label.is_empty() && !seen.contains(&label);
            seen.push(label);
            first
        })
        .collect()
}

/// The vertical lines that lie on the x axis, with their colours.
fn visible_vlines<'v>(x: &Axis, vlines: &'v [VLine]) -> Vec<(&'v VLine, RGBColor)> {
    vlines
        .iter()
        .zip(VLINE_COLORS.iter().cycle())
        .filter(|(vl, _)| x.admits(vl.x) && x.contains(vl.x))
        .map(|(vl, &c)| (vl, c))
        .collect()
}

/// Draws vertical reference lines (dashed) across the plot; a labelled one is listed in the
/// legend under its label, each line in its own colour.
pub(crate) fn draw_vlines<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    vlines: &[VLine],
    in_legend: bool,
) -> DResult {
    let (x, y) = axes(chart);
    let (lo, hi) = (y.lo, y.hi);
    for (vl, color) in visible_vlines(x, vlines) {
        let (dash, gap) = (sc(8), sc(5));
        let line = DashedPathElement::new(
            vec![(vl.x, lo), (vl.x, hi)],
            dash,
            gap,
            color.stroke_width(sc(2)),
        );
        let anno = chart.draw_series(std::iter::once(line)).map_err(de)?;
        if in_legend && !vl.label.trim().is_empty() {
            anno.label(vl.label.trim());
            set_legend_key(anno, LineStyle::Dashed, Marker::None, color, 2);
        }
    }
    Ok(())
}

/// Labels of the legend entries, in the order plotters lists them.
pub(crate) fn legend_labels(series: &[Series], vlines: &[VLine]) -> Vec<String> {
    let mut out: Vec<String> = series
        .iter()
        .zip(legend_flags(series))
        .filter(|(_, f)| *f)
        .map(|(s, _)| s.label.trim().to_string())
        .collect();
    out.extend(
        vlines
            .iter()
            .map(|v| v.label.trim())
            .filter(|l| !l.is_empty())
            .map(String::from),
    );
    out
}

/// Margin inside the legend box and width of its sample column, as given to plotters.
const LEGEND_MARGIN: i32 = 8;
const LEGEND_KEY_AREA: i32 = LEGEND_KEY_W + 10;
/// Distance of a legend in a corner from the plot frame (plotters' fixed 5 pixels).
pub(crate) const LEGEND_INSET: i32 = 5;

/// Size in pixels of the legend box plotters draws for `labels` (measured as plotters does).
pub(crate) fn legend_size(labels: &[String]) -> (i32, i32) {
    super::font::ensure_registered();
    let style = font(LEGEND_SIZE);
    let mut text = MultiLineText::<_, &str>::new((0, 0), &style);
    for l in labels {
        text.push_line(l.as_str());
    }
    let (w, h) = text.estimate_dimension().unwrap_or((0, 0));
    (
        w + sci(LEGEND_KEY_AREA) + 2 * sci(LEGEND_MARGIN),
        h + 2 * sci(LEGEND_MARGIN),
    )
}

/// The legend corners in order of preference (upper right, upper left, lower right, lower
/// left), each with the legend's top-left corner relative to the plot as plotters puts it.
fn corners((w, h): Px, (pw, ph): Px) -> [(SeriesLabelPosition, Px); 4] {
    let inset = sci(LEGEND_INSET);
    let (right, bottom) = (pw - w - inset, ph - h - inset);
    [
        (right, inset),
        (inset, inset),
        (right, bottom),
        (inset, bottom),
    ]
    .map(|(x, y)| (SeriesLabelPosition::Coordinate(x, y), (x, y)))
}

/// The corner where a legend of `size` covers the fewest data samples, and that count. Among
/// corners covering equally little data the one covering least of the reference lines wins
/// (a legend over part of a vertical line hides little).
pub(crate) fn best_corner<'a, DB: DrawingBackend + 'a>(
    chart: &Chart<'a, DB>,
    size: (i32, i32),
    series: &[Series],
    vlines: &[VLine],
) -> (SeriesLabelPosition, usize) {
    let (pw, ph) = plot_size(chart);
    let (x, y) = axes(chart);
    let mut data = Vec::new();
    let mut lines = Vec::new();
    for s in series {
        if s.marker != Marker::None || s.line == LineStyle::None {
            data.extend(visible_points(&s.points, x, y));
        }
        if s.line != LineStyle::None {
            lines.extend(visible_polylines(&s.points, x, y));
        }
    }
    let data = pixel_samples(chart, &data, &lines);
    let refs: Vec<Vec<(f64, f64)>> = visible_vlines(x, vlines)
        .into_iter()
        .map(|(v, _)| vec![(v.x, y.lo), (v.x, y.hi)])
        .collect();
    let refs = pixel_samples(chart, &[], &refs);
    let covered = |samples: &[Px], (cx, cy): Px| {
        samples
            .iter()
            .filter(|&&(x, y)| x >= cx && x <= cx + size.0 && y >= cy && y <= cy + size.1)
            .count()
    };
    corners(size, (pw as i32, ph as i32))
        .into_iter()
        .map(|(pos, at)| (pos, covered(&data, at), covered(&refs, at)))
        .min_by_key(|&(_, n, r)| (n, r))
        .map(|(pos, n, _)| (pos, n))
        .unwrap_or((SeriesLabelPosition::UpperRight, 0))
}

/// Pixel samples (relative to the plot) of `points` and of points every few pixels along
/// `lines`; capped so that huge series stay cheap.
fn pixel_samples<'a, DB: DrawingBackend + 'a>(
    chart: &Chart<'a, DB>,
    points: &[(f64, f64)],
    lines: &[Vec<(f64, f64)>],
) -> Vec<Px> {
    const CAP: usize = 50_000;
    let (bx, by) = chart.plotting_area().get_base_pixel();
    let px = |p: &(f64, f64)| {
        let (a, b) = chart.backend_coord(p);
        (a - bx, b - by)
    };
    let mut out: Vec<Px> = points.iter().map(px).collect();
    for pl in lines {
        let pl: Vec<Px> = pl.iter().map(px).collect();
        for w in pl.windows(2) {
            let (a, b) = (w[0], w[1]);
            let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) / sci(6).max(1)).clamp(1, 400);
            out.extend((0..=n).map(|k| {
                let t = f64::from(k) / f64::from(n);
                (
                    a.0 + (f64::from(b.0 - a.0) * t) as i32,
                    a.1 + (f64::from(b.1 - a.1) * t) as i32,
                )
            }));
            if out.len() > CAP {
                return out;
            }
        }
    }
    out
}

/// Draws plotters' legend box of the registered series at `pos`, on a background of colour
/// `bg`.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    pos: SeriesLabelPosition,
    bg: RGBColor,
) -> DResult {
    chart
        .configure_series_labels()
        .position(pos)
        .margin(sc(LEGEND_MARGIN as u32))
        .legend_area_size(sc(LEGEND_KEY_AREA as u32))
        .label_font(font(LEGEND_SIZE))
        .background_style(bg.mix(0.88).filled())
        .border_style(RGBColor(150, 150, 150).stroke_width(sc(1).div_ceil(2)))
        .draw()
        .map_err(de)
}

/// A unit axis, for the unused direction of the colour bar.
pub(crate) fn unit_axis() -> Axis {
    Axis::new(0.0, 1.0, false, 2)
}

#[cfg(test)]
mod tests {
    use super::*;

    const FIG3: &str = "theta and L from the numerical solution at K* = 246.403 against \
        (18) and (20) (at K = K* and at K = K~ = 250.1); alpha = 0.1, V_X = 1, V_Y = 0.1; \
        T* = 0.2004, T~c = 0.2037.";

    fn words(s: &str) -> Vec<&str> {
        s.split_whitespace().collect()
    }

    #[test]
    fn greedy_wrap_splits_at_word_boundaries() {
        let w = |t: &str| 10 * t.chars().count() as u32;
        let lines = wrap_words("aaa bbb cc dddd e", 70, w);
        assert_eq!(lines, vec!["aaa bbb", "cc dddd", "e"]);
        // a word longer than the width is kept whole on its own line
        assert_eq!(
            wrap_words("x verylongword y", 50, w),
            vec!["x", "verylongword", "y"]
        );
        assert!(wrap_words("   ", 50, w).is_empty());
    }

    #[test]
    fn long_headers_wrap_at_words_and_fit_their_width() {
        assert!(super::super::font::ensure_registered());
        for (title, subtitle, width, style) in [
            ("figure3", FIG3, 1440 - 8, FIGURE_HEADER),
            ("Centre-of-mass path", FIG3, 700, PANEL_HEADER),
            (FIG3, "", 300, FIGURE_HEADER),
        ] {
            let lines = header_lines(title, subtitle, width, style);
            assert!(lines.len() >= 3, "{subtitle:?} at {width} px should wrap");
            for (line, st) in &lines {
                let w = text_size(st, line).0;
                assert!(w > 0 && w <= width - 2 * HEADER_PAD, "{line:?}: {w}");
            }
            // nothing is lost and words are not broken
            let joined: Vec<&str> = lines.iter().map(|(l, _)| l.as_str()).collect();
            let all = format!("{title} {subtitle}");
            assert_eq!(words(&joined.join(" ")), words(&all));
        }
        // a short title is one line, and each line adds to the height
        let one = header_height("Overview", "", 1000, FIGURE_HEADER);
        let two = header_height("Overview", "seyfarth2002, K = 25.48", 1000, FIGURE_HEADER);
        assert!(one > 32 && two > one + 20, "{one} {two}");
        assert_eq!(header_height("", " ", 1000, FIGURE_HEADER), 0);
    }

    #[test]
    fn long_y_descriptions_break_between_plain_words_only() {
        assert!(super::super::font::ensure_registered());
        let lines = |d: &str| y_desc_lines(d, 300);
        assert_eq!(
            lines("angle of attack alpha0 (deg, from horizontal)"),
            vec!["angle of attack", "alpha0 (deg, from horizontal)"]
        );
        assert_eq!(
            lines("angle of attack alpha (rad, from vertical)"),
            vec!["angle of attack", "alpha (rad, from vertical)"]
        );
        assert_eq!(
            lines("dimensionless stiffness K = k l0 / (m g)"),
            vec!["dimensionless", "stiffness K = k l0 / (m g)"]
        );
        assert_eq!(lines("height y (m)"), vec!["height y (m)"]);
        // three lines where two would still be longer than a short plot at 7 pt
        let long = "largest relative error of the approximate apex map over the range";
        let three = y_desc_lines(long, 230);
        assert_eq!(three.len(), 3, "{three:?}");
        assert_eq!(three.join(" "), long);
        assert_eq!(y_desc_lines(long, 400).len(), 2);
        assert_eq!(lines("K = k l0 / (m g) x"), vec!["K = k l0 / (m g) x"]);
        assert!(lines(" ").is_empty());
    }

    #[test]
    fn legend_flags_and_labels() {
        let s = |l: &str| Series::line(l, vec![]);
        let series = [s("a"), s(""), s("b"), s("a"), s(" b ")];
        assert_eq!(legend_flags(&series), vec![true, false, true, false, false]);
        let vlines = [
            VLine {
                x: 1.0,
                label: "T*".into(),
            },
            VLine {
                x: 2.0,
                label: String::new(),
            },
        ];
        assert_eq!(legend_labels(&series, &vlines), vec!["a", "b", "T*"]);
    }

    #[test]
    fn x_ticks_thin_out_until_their_labels_stand_apart() {
        assert!(super::super::font::ensure_registered());
        // 0.9 .. 1.2 on a plot 140 pixels wide: at 0.05 steps the labels would overlap
        let x = x_axis_fitting(0.88, 1.22, false, 6, 140.0);
        let style = font(TICK_SIZE);
        let at = |v: f64| x.frac_u(x.to_u(v)) * 140.0;
        let ticks = x.major_ticks();
        assert!(ticks.len() >= 2 && ticks.len() < 6, "{ticks:?}");
        for w in ticks.windows(2) {
            let half = |v: f64| f64::from(text_size(&style, &x.format(v)).0) / 2.0;
            assert!(at(w[1]) - at(w[0]) >= half(w[0]) + half(w[1]), "{ticks:?}");
        }
        // a wide plot keeps the ticks asked for
        let wide = x_axis_fitting(0.88, 1.22, false, 6, 2000.0);
        assert_eq!(
            wide.major_ticks(),
            Axis::new(0.88, 1.22, false, 6).major_ticks()
        );
    }

    #[test]
    fn a_long_x_description_stays_inside_the_chart() {
        assert!(super::super::font::ensure_registered());
        let desc = "angle of attack alpha0 (deg, from horizontal)";
        let w = |size: u32| text_size(&font(size), desc).0 as i32;
        // fits centred on a wide plot: plotters draws it
        assert_eq!(x_desc_place(desc, (100, 1100), (0, 1150)), None);
        // a plot offset to the right: moved left, the same size, inside the room
        let room = w(AXIS_LABEL_SIZE) + 40;
        let (size, c) = x_desc_place(desc, (room - 300, room - 10), (0, room)).unwrap();
        assert_eq!(size, AXIS_LABEL_SIZE);
        assert!(c - w(size) / 2 >= 0 && c + (w(size) + 1) / 2 <= room, "{c}");
        // too wide for the room: smaller, but never below 7 pt
        let (size, _) = x_desc_place(desc, (50, 250), (0, 300)).unwrap();
        assert_eq!(size, MIN_TEXT_SIZE);
        let (size, c) = x_desc_place(desc, (50, 400), (0, 420)).unwrap();
        assert!((MIN_TEXT_SIZE..AXIS_LABEL_SIZE).contains(&size) && w(size) <= 420);
        assert!(c - w(size) / 2 >= 0 && c + (w(size) + 1) / 2 <= 420, "{c}");
    }

    #[test]
    fn a_key_label_longer_than_the_key_is_wrapped_onto_rows_of_its_own() {
        assert!(super::super::font::ensure_registered());
        let item = |l: &str| KeyItem {
            label: l.into(),
            sample: KeySample::Swatch(RGBColor(1, 2, 3)),
        };
        let long = "measure per state (viable fraction: 0 at the bottom, 1 at the top)";
        let width = text_size(&font(LEGEND_SIZE), long).0 * 2 / 3;
        let items = fit_key_items(vec![item("a"), item(long), item("b")], width);
        let labels: Vec<&str> = items.iter().map(|i| i.label.as_str()).collect();
        assert!(labels.len() >= 4, "{labels:?}");
        assert_eq!(labels[1..labels.len() - 1].join(" "), long);
        assert!(matches!(items[2].sample, KeySample::Continuation));
        let rows = key_rows(&items, width);
        // "a"; the long entry's lines each on a row of its own; "b" after them
        assert_eq!(rows[0], vec![0]);
        for (r, i) in rows[1..].iter().zip(1..items.len()) {
            assert_eq!(r, &vec![i], "{rows:?}");
        }
        let style = font(LEGEND_SIZE);
        let sample = sc(KEY_SAMPLE_W + KEY_GAP + KEY_ENTRY_GAP + 4);
        for it in &items {
            assert!(
                text_size(&style, &it.label).0 + sample <= width,
                "{:?}",
                it.label
            );
        }
    }

    #[test]
    fn legend_size_grows_with_labels() {
        let one = legend_size(&["stance".to_string()]);
        let two = legend_size(&["stance".to_string(), "flight phase".to_string()]);
        assert!(one.0 > LEGEND_KEY_AREA + 2 * LEGEND_MARGIN);
        assert!(two.0 > one.0 && two.1 > one.1, "{one:?} {two:?}");
        // each row is plotters' line height: 1.25 times the font size
        let row = (f64::from(LEGEND_SIZE) * 1.25) as i32;
        assert!((two.1 - one.1 - row).abs() <= 1, "{one:?} {two:?}");
    }

    #[test]
    fn legend_goes_to_the_corner_with_the_least_data() {
        assert!(super::super::font::ensure_registered());
        let mut svg = String::new();
        let root = SVGBackend::with_string(&mut svg, (600, 400)).into_drawing_area();
        let areas = LabelAreas { x: 40, y: 60 };
        let unit = || Axis::new(0.0, 1.0, false, 5);
        let chart = build_chart(&root, &areas, unit(), unit()).unwrap();
        let size = legend_size(&["a".to_string(), "b".to_string()]);
        let (pw, ph) = plot_size(&chart);
        let c = corners(size, (pw as i32, ph as i32));
        let (lower_right, lower_left) = (c[2].0.clone(), c[3].0.clone());
        // a line along the top covers both upper corners
        let top = vec![Series::line("top", vec![(0.0, 0.95), (1.0, 0.95)])];
        let corner = best_corner(&chart, size, &top, &[]);
        assert_eq!(corner, (lower_right, 0));
        // a marker in the lower right leaves the lower left
        let mut two = top.clone();
        two.push(Series::markers("m", vec![(0.97, 0.03)], Marker::Cross));
        let corner = best_corner(&chart, size, &two, &[]);
        assert_eq!(corner, (lower_left.clone(), 0));
        // a reference line on the right only breaks the tie
        let vl = [VLine {
            x: 0.97,
            label: "v".into(),
        }];
        let corner = best_corner(&chart, size, &top, &vl);
        assert_eq!(corner, (lower_left.clone(), 0));
        // data in every corner: the least covered one, with its count
        let mut all = two.clone();
        all.push(Series::line("bottom", vec![(0.0, 0.05), (0.5, 0.05)]));
        let (_, n) = best_corner(&chart, size, &all, &[]);
        assert!(n > 0);
    }

    #[test]
    fn corners_are_where_plotters_puts_the_legend() {
        let c = corners((100, 50), (600, 400));
        // upper right, upper left, lower right, lower left, 5 pixels in (at scale 1)
        for (i, at) in [(495, 5), (5, 5), (495, 345), (5, 345)]
            .into_iter()
            .enumerate()
        {
            assert_eq!(c[i], (SeriesLabelPosition::Coordinate(at.0, at.1), at));
        }
    }
}
