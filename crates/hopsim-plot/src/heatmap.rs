//! Heat maps with a colour bar (which plotters lacks), and the outline of masked regions of a
//! grid. The map itself is a plotters chart: cells as rectangles, overlays clipped to it, and
//! plotters' legend box.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axis::Axis;
use super::draw::{
    build_chart, de, desc_lines_size, draw_border, draw_header, draw_key, draw_mesh, draw_series,
    fit_key_items, font, header_height, key_height, key_rows, measure_plot, sc, scale, sci,
    series_colors, series_key_items, split_key, text_size, unit_axis, x_axis_fitting, x_desc_place,
    y_desc_lines, Chart, DResult, HeaderStyle, KeyItem, KeySample, LabelAreas, AXIS_LABEL_SIZE,
    CHART_MARGINS, DESC_EXTRA_LINE, FIGURE_HEADER, FIGURE_MARGIN, OVERLAY_COLORS, PANEL_HEADER,
    TICK_SIZE,
};
use super::output::Canvas;
use super::{HeatMap, Heatmaps, Series};

/// Height of a heat map below its header, in mm.
pub(crate) const HEAT_BODY_MM: f64 = 66.0;
/// Narrowest map (colour bar included) of a [`Heatmaps`] figure, in design units: the maps
/// are put on more rows when the figure is narrower.
const MIN_MAP_W: f64 = 420.0;

/// Colour of cells without data.
const NO_DATA: RGBColor = RGBColor(222, 222, 222);

/// Cell edges from ascending cell centres: half-way between neighbours, the outer edges
/// extrapolated by half the neighbouring spacing. A single centre `c` gets `c ± 0.1|c|`
/// (`± 0.5` for zero).
pub(crate) fn cell_edges(centres: &[f64]) -> Vec<f64> {
    match centres.len() {
        0 => Vec::new(),
        1 => {
            let c = centres[0];
            let half = if c == 0.0 { 0.5 } else { c.abs() * 0.1 };
            vec![c - half, c + half]
        }
        n => {
            let mut e = Vec::with_capacity(n + 1);
            e.push(centres[0] - (centres[1] - centres[0]) / 2.0);
            for w in centres.windows(2) {
                e.push(w[0] + (w[1] - w[0]) / 2.0);
            }
            e.push(centres[n - 1] + (centres[n - 1] - centres[n - 2]) / 2.0);
            e
        }
    }
}

/// Structural checks of a heat map; the message explains what is wrong.
pub(crate) fn validate(h: &HeatMap) -> Result<(), String> {
    for (name, c) in [("x_values", &h.x_values), ("y_values", &h.y_values)] {
        if c.iter().any(|v| !v.is_finite()) {
            return Err(format!(
                "heat map {:?}: {name} contains non-finite values",
                h.title
            ));
        }
        if c.windows(2).any(|w| w[1] <= w[0]) {
            return Err(format!(
                "heat map {:?}: {name} must be strictly ascending",
                h.title
            ));
        }
        if cell_edges(c).iter().any(|v| !v.is_finite()) {
            return Err(format!(
                "heat map {:?}: {name} too large for cell edges",
                h.title
            ));
        }
    }
    let n = h.x_values.len() * h.y_values.len();
    if h.values.len() != n {
        return Err(format!(
            "heat map {:?}: {} values for a {}x{} grid (expected {n})",
            h.title,
            h.values.len(),
            h.x_values.len(),
            h.y_values.len()
        ));
    }
    Ok(())
}

/// The colour-scale limits: `value_range` if usable, else min..max of the finite values;
/// all-equal or missing values are padded.
pub(crate) fn color_range(h: &HeatMap) -> (f64, f64) {
    let pad = |v: f64| {
        let d = if v == 0.0 { 1.0 } else { v.abs() * 0.1 };
        (v - d, v + d)
    };
    if let Some((a, b)) = h.value_range {
        if a.is_finite() && b.is_finite() {
            let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
            return if lo < hi { (lo, hi) } else { pad(lo) };
        }
    }
    let finite = h.values.iter().flatten().copied().filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if lo > hi {
        (0.0, 1.0)
    } else if lo == hi || !(hi - lo).is_finite() {
        if lo == hi {
            pad(lo)
        } else {
            (lo, hi)
        }
    } else {
        (lo, hi)
    }
}

/// Viridis colour of `v` on the scale `lo..hi` (saturating outside it).
fn color_of(v: f64, (lo, hi): (f64, f64)) -> RGBColor {
    let t = (v - lo) / (hi - lo);
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else if t == f64::INFINITY {
        1.0
    } else if t == f64::NEG_INFINITY {
        0.0
    } else {
        0.5
    };
    ViridisRGB.get_color(t as f32)
}

/// The colour of a heat-map cell of value `v` on the colour scale `lo..hi` (viridis,
/// saturating outside it), e.g. for legend entries of a map of category codes.
pub fn heat_color(v: f64, range: (f64, f64)) -> (u8, u8, u8) {
    let c = color_of(v, range);
    (c.0, c.1, c.2)
}

/// Draws one heat map (header, map with overlays and legend, colour bar) into `area`.
pub(crate) fn draw_heatmap<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    h: &HeatMap,
    header: HeaderStyle,
    align: Align,
) -> DResult {
    let full_h = area.dim_in_pixel().1;
    let area = draw_header(area, &h.title, &h.subtitle, header)?;
    // (a shorter header than its row's leaves the rest free, so that the plots line up)
    let own = full_h - area.dim_in_pixel().1;
    let area = area.margin(align.header.saturating_sub(own), 0, 0, 0);
    let full_w = area.dim_in_pixel().0;
    let items = fit_key_items(key_items(h), full_w.saturating_sub(sc(8)));
    let rows = key_rows(&items, full_w.saturating_sub(sc(8)));
    let (area, key) = split_key(&area, &rows);
    let (w, hgt) = area.dim_in_pixel();
    let bar = ColorBar::new(h, hgt, !h.x_label.is_empty());
    let own_bar = bar.width().min(w / 2);
    if bar_goes_below(h, (w, hgt), own_bar, align.y_area) {
        let (main, strip) = area.split_vertically(hgt.saturating_sub(bar.strip_height()));
        let areas = draw_map(&main, h, bar.range, 0, align.y_area)?;
        bar.draw_below(&strip, &areas)?;
    } else {
        let bar_w = own_bar.max(align.bar.min(w / 2));
        let (main, cb) = area.split_horizontally(w - bar_w);
        // (the x description may reach under the colour bar, whose bottom is free)
        let areas = draw_map(&main, h, bar.range, bar_w, align.y_area)?;
        bar.draw(&cb, &areas, bar_w - own_bar)?;
    }
    match key {
        Some(k) => draw_key(&k, &items, &rows),
        None => Ok(()),
    }
}

/// Draws a colour bar's axis, without grid lines: its ticks along the bar (x if `horizontal`,
/// else y) and the description `desc` if given.
fn draw_bar_axis<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    horizontal: bool,
    desc: Option<&str>,
) -> DResult {
    let mut mesh = chart.configure_mesh();
    mesh.disable_mesh();
    if horizontal {
        mesh.disable_y_axis().x_labels(50);
    } else {
        mesh.disable_x_axis().y_labels(50);
    }
    mesh.label_style(font(TICK_SIZE))
        .axis_desc_style(font(AXIS_LABEL_SIZE))
        .axis_style(BLACK.stroke_width(sc(1)))
        .set_all_tick_mark_size(sc(5));
    match (desc, horizontal) {
        (Some(d), true) => {
            mesh.x_desc(d);
        }
        (Some(d), false) => {
            mesh.y_desc(d);
        }
        (None, _) => {}
    }
    mesh.draw().map_err(de)
}

/// A map whose plot would get less than this share of its area's width beside its colour bar
/// (large text in a narrow figure) has the bar below it instead.
const MIN_PLOT_SHARE: f64 = 0.4;

/// Whether the colour bar of `h`, `bar` pixels wide, goes below the map in an area
/// `(w, hgt)` pixels large (y labels at least `min_y_area` wide).
fn bar_goes_below(h: &HeatMap, (w, hgt): (u32, u32), bar: u32, min_y_area: u32) -> bool {
    let (_, right, _, left) = CHART_MARGINS;
    let y_area = map_label_areas(h, hgt).y.max(min_y_area);
    let plot = w.saturating_sub(bar + y_area + sc(left) + sc(right));
    f64::from(plot) < MIN_PLOT_SHARE * f64::from(w)
}

/// What a map of a [`Heatmaps`] figure takes from its neighbours so that the plots line up:
/// the header height of its row, the colour bar's column and y label area widths of its
/// column (each at least the map's own; zero: the map's own).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Align {
    header: u32,
    bar: u32,
    y_area: u32,
}

impl Align {
    /// The map's own widths in an area `(w, hgt)` pixels large whose header is `header`
    /// pixels high.
    fn of(h: &HeatMap, (w, hgt): (u32, u32), header: u32) -> Align {
        let hgt = hgt.saturating_sub(header + map_key_height(h, w));
        let bar = ColorBar::new(h, hgt, !h.x_label.is_empty())
            .width()
            .min(w / 2);
        Align {
            header,
            // (a bar below the map takes no width)
            bar: if bar_goes_below(h, (w, hgt), bar, 0) {
                0
            } else {
                bar
            },
            y_area: map_label_areas(h, hgt).y,
        }
    }

    fn max(self, o: Align) -> Align {
        Align {
            header: self.header.max(o.header),
            bar: self.bar.max(o.bar),
            y_area: self.y_area.max(o.y_area),
        }
    }
}

/// The key's entries below a map: the labelled overlay series (each label once, an outline
/// over its halo), then the grey cells' meaning if any cell is grey. (A heat map is data
/// everywhere: its key is drawn below it, not over it.)
fn key_items(h: &HeatMap) -> Vec<KeyItem> {
    let colors = series_colors(&h.overlay, &OVERLAY_COLORS);
    let mut out = series_key_items(&h.overlay, &colors);
    if h.values.iter().any(|v| !v.is_some_and(f64::is_finite)) {
        out.push(KeyItem {
            label: missing_text(h).to_string(),
            sample: KeySample::Swatch(NO_DATA),
        });
    }
    out
}

/// The map: cells, clipped overlays, frame and legend, with `beside` pixels free on its right
/// below the colour bar. Returns the label areas (for the colour bar to line up with the plot).
fn draw_map<DB: DrawingBackend>(
    main: &DrawingArea<DB, Shift>,
    h: &HeatMap,
    range: (f64, f64),
    beside: u32,
    min_y_area: u32,
) -> DResult<LabelAreas> {
    let (xe, ye) = (cell_edges(&h.x_values), cell_edges(&h.y_values));
    let (xr, yr) = (edge_span(&xe), edge_span(&ye));
    let y = map_y_axis(yr, main.dim_in_pixel().1);
    let mut areas = map_label_areas(h, main.dim_in_pixel().1);
    areas.y = areas.y.max(min_y_area);
    let (pw, _) = measure_plot(main, &areas)?;
    let x = x_axis_fitting(
        xr.0,
        xr.1,
        false,
        (pw / scale() / 120.0).clamp(3.0, 10.0) as usize,
        pw,
    );
    let mut chart = build_chart(main, &areas, x, y)?;
    draw_mesh(&mut chart, &h.x_label, &h.y_label, beside)?;
    draw_cells(&mut chart, h, &xe, &ye, range)?;
    let colors = series_colors(&h.overlay, &OVERLAY_COLORS);
    for (s, &c) in h.overlay.iter().zip(&colors) {
        draw_series(&mut chart, s, c, false)?;
    }
    draw_border(&chart)?;
    Ok(areas)
}

/// The y axis of a map with cell edges spanning `yr` in an area `height` pixels high.
fn map_y_axis(yr: (f64, f64), height: u32) -> Axis {
    let ph_guess = (f64::from(height) - 80.0 * scale()) / scale();
    Axis::new(
        yr.0,
        yr.1,
        false,
        (ph_guess / 70.0).clamp(3.0, 10.0) as usize,
    )
}

/// The label areas of the map `h` in an area `height` pixels high.
fn map_label_areas(h: &HeatMap, height: u32) -> LabelAreas {
    let y = map_y_axis(edge_span(&cell_edges(&h.y_values)), height);
    let mut areas = LabelAreas::new(&y, !h.x_label.is_empty(), !h.y_label.is_empty());
    areas.fit_y_desc(&h.y_label, height);
    areas
}

/// The span of cell edges (a unit range when there are none).
fn edge_span(e: &[f64]) -> (f64, f64) {
    match (e.first(), e.last()) {
        (Some(&a), Some(&b)) if a < b => (a, b),
        _ => (0.0, 1.0),
    }
}

/// Fills the cells (edges `xe` × `ye`) with their colours.
fn draw_cells<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    h: &HeatMap,
    xe: &[f64],
    ye: &[f64],
    range: (f64, f64),
) -> DResult {
    let nx = h.x_values.len();
    let mut cells = Vec::with_capacity(h.values.len());
    for (iy, yw) in ye.windows(2).enumerate() {
        for (ix, xw) in xe.windows(2).enumerate() {
            let color = match h.values.get(iy * nx + ix).copied().flatten() {
                Some(v) if v.is_finite() => color_of(v, range),
                _ => NO_DATA,
            };
            cells.push(Rectangle::new(
                [(xw[0], yw[0]), (xw[1], yw[1])],
                color.filled(),
            ));
        }
    }
    chart.draw_series(cells).map_err(de)?;
    Ok(())
}

/// Width of the colour bar itself, and the gap on its left (design units).
const BAR_W: u32 = 22;
const BAR_GAP: u32 = 14;

/// The key text of a map's grey cells.
fn missing_text(h: &HeatMap) -> &str {
    match h.missing_label.trim() {
        "" => NO_DATA_TEXT,
        t => t,
    }
}

/// The colour bar of a map: a viridis gradient beside the map with the value axis on its
/// right (plotters' right label area and axis description).
struct ColorBar<'h> {
    range: (f64, f64),
    axis: Axis,
    label: &'h str,
    /// The label in lines along the bar: one if it fits, else two (see [`y_desc_lines`]).
    lines: Vec<String>,
    /// Width of plotters' label area right of the bar.
    label_area: u32,
}

impl<'h> ColorBar<'h> {
    /// The bar of `h` for an area `height` pixels high, beside a map with an x axis
    /// description (`x_desc`) or without.
    fn new(h: &'h HeatMap, height: u32, x_desc: bool) -> ColorBar<'h> {
        let range = color_range(h);
        let rows = f64::from(height) / scale() / 80.0;
        let axis = Axis::new(range.0, range.1, false, rows.clamp(3.0, 10.0) as usize);
        let tick_w = axis
            .major_ticks()
            .iter()
            .map(|&t| text_size(&font(TICK_SIZE), &axis.format(t)).0)
            .max()
            .unwrap_or(0);
        let label = h.colorbar_label.trim();
        let lines = y_desc_lines(label, Self::bar_height(height, x_desc));
        let label_area = tick_w
            + sc(18)
            + if label.is_empty() { 0 } else { sc(34) }
            + sc(DESC_EXTRA_LINE) * (lines.len() as u32).saturating_sub(1);
        ColorBar {
            range,
            axis,
            label,
            lines,
            label_area,
        }
    }

    /// Height of the bar in an area `height` pixels high: that of the map's plot (the label
    /// areas of [`LabelAreas::new`] below it).
    fn bar_height(height: u32, x_desc: bool) -> u32 {
        let (top, _, bottom, _) = CHART_MARGINS;
        let x_area = sc(if x_desc { 64 } else { 36 });
        height.saturating_sub(sc(top) + sc(bottom) + x_area)
    }

    /// Width of the bar's column: the bar and its axis.
    fn width(&self) -> u32 {
        sc(BAR_GAP + BAR_W + 6) + self.label_area
    }

    /// Draws the bar into `cb`, its ends level with the plot of a map laid out with `areas`.
    /// `extra` pixels beyond the bar's own width stay free on its right.
    fn draw<DB: DrawingBackend>(
        &self,
        cb: &DrawingArea<DB, Shift>,
        areas: &LabelAreas,
        extra: u32,
    ) -> DResult {
        let (top, _, bottom, _) = CHART_MARGINS;
        let mut chart = ChartBuilder::on(cb)
            .margin_top(sc(top))
            .margin_bottom(sc(bottom) + areas.x)
            .margin_left(sc(BAR_GAP))
            .margin_right(sc(6) + extra)
            .right_y_label_area_size(self.label_area)
            .build_cartesian_2d(unit_axis(), self.axis.clone())
            .map_err(de)?;
        let desc = (self.lines.len() == 1).then_some(self.label);
        draw_bar_axis(&mut chart, false, desc)?;
        if self.lines.len() > 1 {
            self.draw_label_lines(cb, &chart)?;
        }
        self.draw_gradient(&mut chart, false)
    }

    /// A label in two lines, rotated as plotters' right axis description (reading downwards)
    /// at the right edge of the label area, centred on the bar; the first line outermost.
    fn draw_label_lines<'a, DB: DrawingBackend + 'a>(
        &self,
        cb: &DrawingArea<DB, Shift>,
        chart: &Chart<'a, DB>,
    ) -> DResult {
        use plotters::style::text_anchor::{HPos, Pos, VPos};
        let (_, yr) = chart.plotting_area().get_pixel_range();
        let (_, by) = cb.get_base_pixel();
        let bar_h = u32::try_from(yr.end - yr.start).unwrap_or(0);
        let style = font(desc_lines_size(&self.lines, bar_h))
            .transform(plotters::style::FontTransform::Rotate90)
            .pos(Pos::new(HPos::Center, VPos::Top));
        let right = cb.dim_in_pixel().0 as i32 - sci(6) - sci(2);
        let line_h = sc(DESC_EXTRA_LINE) as i32;
        for (i, line) in self.lines.iter().enumerate() {
            let x = right - i as i32 * line_h;
            cb.draw_text(line, &style, (x, (yr.start + yr.end) / 2 - by))
                .map_err(de)?;
        }
        Ok(())
    }

    /// Height of the strip that holds the bar below a map: the bar, its tick labels and its
    /// description.
    fn strip_height(&self) -> u32 {
        sc(10 + BAR_W + 36 + 6) + if self.label.is_empty() { 0 } else { sc(34) }
    }

    /// Draws the bar horizontally into the strip `strip` below a map laid out with `areas`, its
    /// ends level with the map's plot.
    fn draw_below<DB: DrawingBackend>(
        &self,
        strip: &DrawingArea<DB, Shift>,
        areas: &LabelAreas,
    ) -> DResult {
        let (_, right, _, left) = CHART_MARGINS;
        let (lo, hi) = self.range;
        let pw = strip
            .dim_in_pixel()
            .0
            .saturating_sub(sc(left) + areas.y + sc(right));
        let target = (f64::from(pw) / scale() / 120.0).clamp(3.0, 10.0) as usize;
        let x = x_axis_fitting(lo, hi, false, target, f64::from(pw));
        let label_area = sc(36) + if self.label.is_empty() { 0 } else { sc(34) };
        let mut chart = ChartBuilder::on(strip)
            .margin_top(sc(10))
            .margin_bottom(sc(6))
            .margin_left(sc(left) + areas.y)
            .margin_right(sc(right))
            .x_label_area_size(label_area)
            .build_cartesian_2d(x, unit_axis())
            .map_err(de)?;
        // (a description wider than the plot may use the strip's width, made smaller if need be)
        let (px, _) = chart.plotting_area().get_pixel_range();
        let (bx, _) = strip.get_base_pixel();
        let (sw, sh) = strip.dim_in_pixel();
        let room = (bx + sci(2), bx + sw as i32 - sci(2));
        let place = x_desc_place(self.label, (px.start, px.end), room);
        let desc = (!self.label.is_empty() && place.is_none()).then_some(self.label);
        draw_bar_axis(&mut chart, true, desc)?;
        if let (Some((size, centre)), false) = (place, self.label.is_empty()) {
            use plotters::style::text_anchor::{HPos, Pos, VPos};
            let style = font(size).pos(Pos::new(HPos::Center, VPos::Bottom));
            strip
                .draw_text(self.label, &style, (centre - bx, sh as i32 - sci(6)))
                .map_err(de)?;
        }
        self.draw_gradient(&mut chart, true)
    }

    /// The gradient, one band per pixel row (per column if `horizontal`), and its frame.
    fn draw_gradient<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut Chart<'a, DB>,
        horizontal: bool,
    ) -> DResult {
        let (lo, hi) = self.range;
        let (cols, rows) = chart.plotting_area().dim_in_pixel();
        let n = if horizontal { cols } else { rows }.max(1);
        let bands = (0..n).map(|k| {
            let v = |k: u32| lo + f64::from(k) / f64::from(n) * (hi - lo);
            let mid = lo + (f64::from(k) + 0.5) / f64::from(n) * (hi - lo);
            let corners = if horizontal {
                [(v(k), 0.0), (v(k + 1), 1.0)]
            } else {
                [(0.0, v(k)), (1.0, v(k + 1))]
            };
            Rectangle::new(corners, color_of(mid, self.range).filled())
        });
        chart.draw_series(bands).map_err(de)?;
        draw_border(chart)
    }
}

/// Label of the key for cells without data.
const NO_DATA_TEXT: &str = "no data";

/// Pixel size of a single heat map: the canvas width, and its height or the default body
/// below a header as high as its title and subtitle need.
pub(crate) fn heat_size(h: &HeatMap, cv: &Canvas) -> (u32, u32) {
    let w = cv.width;
    let header = header_height(
        &h.title,
        &h.subtitle,
        w.saturating_sub(2 * sc(FIGURE_MARGIN.1)),
        FIGURE_HEADER,
    );
    let inner = w.saturating_sub(2 * sc(FIGURE_MARGIN.1));
    let key = map_key_height(h, inner);
    let body = cv.body_mm(HEAT_BODY_MM);
    (
        w,
        cv.height
            .unwrap_or(body + strip_below(h, inner, body) + key + sc(FIGURE_MARGIN.0) + header),
    )
}

/// The height a map `h` drawn `w` pixels wide with a body `body` pixels high adds for its
/// colour bar: the strip below it when the bar goes there (so that the map keeps its size),
/// else nothing.
fn strip_below(h: &HeatMap, w: u32, body: u32) -> u32 {
    let bar = ColorBar::new(h, body, !h.x_label.is_empty());
    let strip = bar.strip_height();
    if bar_goes_below(h, (w, body + strip), bar.width().min(w / 2), 0) {
        strip
    } else {
        0
    }
}

/// Height of the key below the map `h` drawn in an area `width` pixels wide (as
/// [`draw_heatmap`] lays it out), so that the default height keeps the map's size.
fn map_key_height(h: &HeatMap, width: u32) -> u32 {
    let key_w = width.saturating_sub(sc(8));
    key_height(&key_rows(&fit_key_items(key_items(h), key_w), key_w))
}

/// Rows and columns of the maps of a [`Heatmaps`] figure `width` pixels wide: side by side
/// when each map gets at least [`MIN_MAP_W`], else on as many rows as needed.
fn heat_grid(n: usize, width: u32) -> (usize, usize) {
    let n = n.max(1);
    let fit = ((f64::from(width) / scale() / MIN_MAP_W) as usize).max(1);
    let cols = n.min(fit);
    (n.div_ceil(cols), cols)
}

/// Pixel size of a [`Heatmaps`] figure: the maps (each with its own header) on a grid below
/// the figure's header.
pub(crate) fn heatmaps_size(h: &Heatmaps, cv: &Canvas) -> (u32, u32) {
    let w = cv.width;
    let (rows, cols) = heat_grid(h.maps.len(), w);
    let header = header_height(
        &h.title,
        &h.subtitle,
        w.saturating_sub(2 * sc(FIGURE_MARGIN.1)),
        FIGURE_HEADER,
    );
    let cell_w = (w / cols as u32).saturating_sub(sc(8));
    let map_header = h
        .maps
        .iter()
        .map(|m| header_height(&m.title, &m.subtitle, cell_w, PANEL_HEADER))
        .max()
        .unwrap_or(0);
    let key = h
        .maps
        .iter()
        .map(|m| map_key_height(m, cell_w.saturating_sub(sc(8))))
        .max()
        .unwrap_or(0);
    let body = cv.body_mm(HEAT_BODY_MM);
    let strip = h
        .maps
        .iter()
        .map(|m| strip_below(m, cell_w.saturating_sub(sc(8)), body))
        .max()
        .unwrap_or(0);
    let row = body + strip + key + map_header + sc(8) + row_gap(rows);
    (
        w,
        cv.height
            .unwrap_or(row * rows as u32 + sc(FIGURE_MARGIN.0) + header),
    )
}

/// Draws heat maps on a grid (side by side if they fit) under a common header.
pub(crate) fn draw_heatmaps<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    h: &Heatmaps,
) -> DResult {
    let area = draw_header(area, &h.title, &h.subtitle, FIGURE_HEADER)?;
    if h.maps.is_empty() {
        return Ok(());
    }
    let grid = heat_grid(h.maps.len(), area.dim_in_pixel().0);
    let m = sc(4);
    let cells: Vec<_> = area
        .split_evenly(grid)
        .into_iter()
        .map(|c| c.margin(m + row_gap(grid.0), m, m, m))
        .collect();
    // The plots line up: those of a row start below the tallest header of the row, those of
    // a column have the widest colour bar and y labels of the column.
    let (rows, cols) = grid;
    let headers: Vec<u32> = cells
        .iter()
        .zip(&h.maps)
        .map(|(c, map)| header_height(&map.title, &map.subtitle, c.dim_in_pixel().0, PANEL_HEADER))
        .collect();
    let row_header = |r: usize| headers.iter().skip(r * cols).take(cols).max().copied();
    let own: Vec<Align> = cells
        .iter()
        .zip(&h.maps)
        .enumerate()
        .map(|(i, (c, map))| Align::of(map, c.dim_in_pixel(), row_header(i / cols).unwrap_or(0)))
        .collect();
    for (i, (cell, map)) in cells.iter().zip(&h.maps).enumerate() {
        let column = (0..rows)
            .filter_map(|r| own.get(r * cols + i % cols))
            .fold(Align::default(), |a, &b| a.max(b));
        let align = Align {
            header: own[i].header,
            ..column
        };
        draw_heatmap(cell, map, PANEL_HEADER, align)?;
    }
    Ok(())
}

/// Extra room above each map of a figure with maps stacked on `rows` rows, so that a map's
/// title stands apart from the key of the map above it.
fn row_gap(rows: usize) -> u32 {
    if rows > 1 {
        sc(14)
    } else {
        0
    }
}

/// Outline of the cells where `mask` is true on the grid `x_values × y_values` (row-major,
/// `mask[iy * nx + ix]`, like [`HeatMap::values`]).
///
/// Returns one 2-point segment for every cell side that separates a true cell from a false
/// cell or from the outside of the grid; cell edges are those of the heat map (half-way between
/// centres). Each segment runs in the direction of increasing x or y. Cells are visited row by
/// row and, per cell, the sides in the order bottom, right, top, left. A `mask` whose length
/// does not match the grid gives no segments. Use [`Series::segments`] to draw them as one
/// series.
pub fn mask_outline(x_values: &[f64], y_values: &[f64], mask: &[bool]) -> Vec<[(f64, f64); 2]> {
    let (nx, ny) = (x_values.len(), y_values.len());
    if mask.len() != nx * ny || nx == 0 || ny == 0 {
        return Vec::new();
    }
    let xe = cell_edges(x_values);
    let ye = cell_edges(y_values);
    let at = |ix: isize, iy: isize| -> bool {
        ix >= 0
            && iy >= 0
            && (ix as usize) < nx
            && (iy as usize) < ny
            && mask[iy as usize * nx + ix as usize]
    };
    let mut out = Vec::new();
    for iy in 0..ny {
        for ix in 0..nx {
            if !mask[iy * nx + ix] {
                continue;
            }
            let (x0, x1, y0, y1) = (xe[ix], xe[ix + 1], ye[iy], ye[iy + 1]);
            let (i, j) = (ix as isize, iy as isize);
            if !at(i, j - 1) {
                out.push([(x0, y0), (x1, y0)]);
            }
            if !at(i + 1, j) {
                out.push([(x1, y0), (x1, y1)]);
            }
            if !at(i, j + 1) {
                out.push([(x0, y1), (x1, y1)]);
            }
            if !at(i - 1, j) {
                out.push([(x0, y0), (x0, y1)]);
            }
        }
    }
    out
}

impl Series {
    /// One series drawing all `segments` (joined by `(NaN, NaN)` pen-up separators), e.g. the
    /// output of [`mask_outline`]. Solid line of width 3.
    pub fn segments(label: impl Into<String>, segments: &[[(f64, f64); 2]]) -> Series {
        let mut points = Vec::with_capacity(segments.len() * 3);
        for (i, s) in segments.iter().enumerate() {
            if i > 0 {
                points.push((f64::NAN, f64::NAN));
            }
            points.extend_from_slice(s);
        }
        Series {
            width: 3,
            ..Series::line(label, points)
        }
    }

    /// An outline drawn so that it shows on any colour: `segments` in dark grey (width 2)
    /// over a white halo (width 5, no legend entry). Returns the halo first.
    pub fn outline_with_halo(
        label: impl Into<String>,
        segments: &[[(f64, f64); 2]],
    ) -> [Series; 2] {
        let mut halo = Series::segments("", segments).with_color((255, 255, 255));
        halo.width = 5;
        let mut line = Series::segments(label, segments).with_color((20, 20, 20));
        line.width = 2;
        [halo, line]
    }
}

#[cfg(test)]
mod tests {
    use super::super::testutil::{assert_outputs, assert_png, assert_svg_has, size_of, DEFAULT_W};
    use super::super::*;
    use super::*;

    fn sample_map(title: &str) -> HeatMap {
        let xs: Vec<f64> = (0..20).map(|i| 0.1 + i as f64 * 0.05).collect();
        let ys: Vec<f64> = (0..15).map(|i| 10.0 + i as f64 * 2.0).collect();
        let mut values = Vec::new();
        for &y in &ys {
            for &x in &xs {
                values.push(if x > 0.9 && y > 30.0 {
                    None
                } else {
                    Some((x * 6.0).sin() * y)
                });
            }
        }
        let mask: Vec<bool> = values.iter().map(|v| v.is_some_and(|v| v > 5.0)).collect();
        let outline = mask_outline(&xs, &ys, &mask);
        HeatMap {
            title: title.into(),
            subtitle: String::new(),
            x_label: "leg angle [rad]".into(),
            y_label: "stiffness k [kN/m]".into(),
            x_values: xs,
            y_values: ys,
            values,
            colorbar_label: "eigenvalue |λ|".into(),
            value_range: None,
            overlay: vec![
                Series::segments("stable region", &outline),
                Series::markers("chosen", vec![(0.5, 20.0)], Marker::Cross),
            ],
            missing_label: String::new(),
        }
    }

    #[test]
    fn heat_map_writes_png_and_svg() {
        let dir = tempfile::tempdir().unwrap();
        let base = dir.path().join("heat");
        let mut map = sample_map("Return map");
        map.subtitle = "seyfarth2002, 20 x 15 grid".into();
        let size = size_of(&Figure::Heat(map.clone()));
        assert_eq!(size.0, DEFAULT_W);
        let mut untitled = map.clone();
        untitled.subtitle.clear();
        let short = size_of(&Figure::Heat(untitled));
        assert!(size.1 > short.1 + 40, "{size:?} {short:?}");
        let files = save(&Figure::Heat(map), &base).unwrap();
        let (png, svg) = assert_outputs(&base, &files);
        assert_png(&png, size);
        assert_svg_has(
            &svg,
            &[
                "Return map",
                "seyfarth2002, 20 x 15 grid",
                "leg angle [rad]",
                "stiffness k [kN/m]",
                "eigenvalue |λ|",
                "no data",
                "stable region",
            ],
        );
    }

    #[test]
    fn a_colour_bar_label_longer_than_the_bar_goes_on_two_lines_along_it() {
        let dir = tempfile::tempdir().unwrap();
        let mut map = sample_map("Basin");
        map.colorbar_label = "basin width / admissible range of apex heights".into();
        let files = save(&Figure::Heat(map.clone()), &dir.path().join("long")).unwrap();
        let svg = std::fs::read_to_string(&files[1]).unwrap();
        let (first, second) = ("basin width / admissible range", "of apex heights");
        // two text elements, each no longer than the bar (the map's plot) is high
        let lines = super::super::draw::with_scale(300.0 / 72.0 * 0.5, || {
            let h = heat_size(&map, &crate::Style::default().canvas_for_tests());
            let bar = ColorBar::new(&map, h.1, true);
            let short_map = HeatMap {
                colorbar_label: "width".into(),
                ..map.clone()
            };
            let short = ColorBar::new(&short_map, h.1, true);
            assert!(
                bar.label_area > short.label_area,
                "room for the second line"
            );
            let bar_h = ColorBar::bar_height(h.1, true);
            let style = font(desc_lines_size(&bar.lines, bar_h));
            for l in &bar.lines {
                assert!(text_size(&style, l).0 <= bar_h, "{l:?} longer than the bar");
            }
            bar.lines
        });
        assert_eq!(lines.len(), 2, "{lines:?}");
        let drawing = assert_svg_has(&files[1], &[]);
        for l in &lines {
            assert!(drawing.contains(&format!(">\n{l}\n<")), "{l:?} not drawn");
        }
        assert!(lines.join(" ") == map.colorbar_label, "{lines:?}");
        assert!(lines
            .iter()
            .any(|l| l.contains(first) || l.contains(second)));
        assert!(svg.contains("rotate(90"), "drawn along the bar");
        // a short label stays one line (plotters' own axis description)
        let short = save(
            &Figure::Heat(sample_map("Short")),
            &dir.path().join("short"),
        )
        .unwrap();
        assert_svg_has(&short[1], &["eigenvalue |λ|"]);
    }

    #[test]
    fn heat_maps_side_by_side() {
        let h = Heatmaps {
            title: "Two maps".into(),
            subtitle: String::new(),
            maps: vec![sample_map("left map"), sample_map("right map")],
        };
        let size = size_of(&Figure::Heats(h.clone()));
        assert_eq!(size.0, DEFAULT_W);
        // one column at 85 mm: two maps stacked, each 66 mm high (779 px) with its title and
        // its key below it (two rows)
        assert!(size.1 > 2 * 779 && size.1 < 2 * 779 + 500, "{size:?}");
        // side by side at 200 mm
        let wide = Style {
            width_mm: 200.0,
            ..Style::default()
        };
        let size2 = super::super::testutil::size_in(&Figure::Heats(h.clone()), &wide);
        assert_eq!(size2.0, 2362);
        assert!(size2.1 < 779 + 400, "{size2:?}");
        let dir = tempfile::tempdir().unwrap();
        let base = dir.path().join("heats");
        let files = save(&Figure::Heats(h), &base).unwrap();
        let (png, svg) = assert_outputs(&base, &files);
        assert_png(&png, size);
        assert_svg_has(
            &svg,
            &["Two maps", "left map", "right map", "eigenvalue |λ|"],
        );
    }

    /// The PNG at `path` as rows of RGB pixels.
    fn png_rows(path: &std::path::Path) -> Vec<Vec<[u8; 3]>> {
        let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(info.color_type, png::ColorType::Rgb);
        buf[..info.buffer_size()]
            .chunks_exact(info.line_size)
            .map(|l| l.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect())
            .collect()
    }

    /// The longest run among `pixels` of those that `is`.
    fn run_of(pixels: impl Iterator<Item = [u8; 3]>, is: fn(&[u8; 3]) -> bool) -> usize {
        let (mut best, mut run) = (0, 0);
        for p in pixels {
            run = if is(&p) { run + 1 } else { 0 };
            best = best.max(run);
        }
        best
    }

    /// The longest run of dark pixels (the frame of a plot) among `pixels`.
    fn dark_run(pixels: impl Iterator<Item = [u8; 3]>) -> usize {
        run_of(pixels, |p| p.iter().all(|&c| c < 60))
    }

    /// The longest run of pixels that are not white (the cells of a map) among `pixels`.
    fn ink_run(pixels: impl Iterator<Item = [u8; 3]>) -> usize {
        run_of(pixels, |p| p.iter().any(|&c| c < 200))
    }

    #[test]
    fn plots_of_side_by_side_and_stacked_maps_line_up() {
        let mut right = sample_map(
            "a right map whose title is long enough to take two lines, or even three, where \
             the left one's takes only one line at this width",
        );
        right.y_label = "a longer stiffness description k [kN/m]".into();
        // (wider tick labels)
        right.y_values = right.y_values.iter().map(|y| 1000.0 * y + 0.5).collect();
        right.overlay.clear();
        right.colorbar_label = "a longer colour bar label".into();
        // (no overlays: the frames are the only long dark lines)
        let mut left = sample_map("left map");
        left.overlay.clear();
        let h = Figure::Heats(Heatmaps {
            title: "Two maps".into(),
            subtitle: String::new(),
            maps: vec![left, right],
        });
        let dir = tempfile::tempdir().unwrap();
        // Side by side: the plots' top rows of cells are on the same pixel row.
        let wide = Style {
            width_mm: 200.0,
            ..Style::default()
        };
        let base = dir.path().join("wide");
        save_styled(&h, &base, &wide).unwrap();
        let rows = png_rows(&base.with_extension("png"));
        let half = rows[0].len() / 2;
        let top = |cols: std::ops::Range<usize>| {
            rows.iter()
                .position(|r| ink_run(r[cols.clone()].iter().copied()) > half / 4)
                .unwrap()
        };
        assert_eq!(top(0..half), top(half..2 * half), "tops of the plots");
        // Stacked: the plots' left frame lines are on the same pixel column.
        let base = dir.path().join("stacked");
        save_styled(&h, &base, &Style::default()).unwrap();
        let rows = png_rows(&base.with_extension("png"));
        let mid = rows.len() / 2;
        let left = |r: std::ops::Range<usize>| {
            (0..rows[0].len())
                .position(|x| dark_run(rows[r.clone()].iter().map(|row| row[x])) > mid / 4)
                .unwrap()
        };
        assert_eq!(
            left(0..mid),
            left(mid..rows.len()),
            "left sides of the plots"
        );
    }

    #[test]
    fn large_text_in_a_narrow_figure_puts_the_colour_bar_below_the_map() {
        let mut map = sample_map("a map");
        map.overlay.clear();
        let fig = Figure::Heat(map);
        let dir = tempfile::tempdir().unwrap();
        // The widest stretch of cells on any row, as a share of the figure's width.
        let plot_share = |style: &Style, name: &str| {
            let base = dir.path().join(name);
            save_styled(&fig, &base, style).unwrap();
            let rows = png_rows(&base.with_extension("png"));
            let widest = rows
                .iter()
                .map(|r| ink_run(r.iter().copied()))
                .max()
                .unwrap();
            (widest as f64 / rows[0].len() as f64, rows.len())
        };
        let (beside, h1) = plot_share(&Style::default(), "beside");
        let large = Style {
            font_scale: 1.5,
            ..Style::default()
        };
        let (below, h2) = plot_share(&large, "below");
        // Beside: the map's cells are less than the width; below, they and the bar under
        // them take over 40 % of it, and the figure grows by the bar's strip.
        assert!(beside < 0.75, "{beside}");
        assert!(below > 0.4, "{below}");
        assert!(h2 > h1, "{h1} {h2}");
        let svg = std::fs::read_to_string(dir.path().join("below.svg")).unwrap();
        assert!(svg.contains("eigenvalue |λ|"));
    }

    #[test]
    fn long_heat_map_titles_render_completely() {
        let title = "Return-map eigenvalue over angle of attack and leg stiffness for the \
                     spring-mass model with damping (numerical dynamics, 201 x 201 grid)";
        let dir = tempfile::tempdir().unwrap();
        let map = sample_map(title);
        let size = size_of(&Figure::Heat(map.clone()));
        assert!(
            size.1 > size_of(&Figure::Heat(sample_map("short"))).1,
            "room for the wrapped title"
        );
        let base = dir.path().join("heat-long");
        let files = save(&Figure::Heat(map.clone()), &base).unwrap();
        let (png, svg) = assert_outputs(&base, &files);
        assert_png(&png, size);
        let words: Vec<&str> = title.split_whitespace().collect();
        assert_svg_has(&svg, &words);
        let h = Heatmaps {
            title: title.into(),
            subtitle: title.into(),
            maps: vec![map.clone(), map],
        };
        let base = dir.path().join("heats-long");
        let files = save(&Figure::Heats(h), &base).unwrap();
        let (_, svg) = assert_outputs(&base, &files);
        assert_svg_has(&svg, &words);
    }

    #[test]
    fn degenerate_heat_maps_do_not_panic() {
        let dir = tempfile::tempdir().unwrap();
        let maps = vec![
            HeatMap::default(),
            HeatMap {
                title: "single".into(),
                x_values: vec![0.0],
                y_values: vec![3.0],
                values: vec![Some(1.0)],
                ..Default::default()
            },
            HeatMap {
                title: "flat and nan".into(),
                x_values: vec![1.0, 2.0],
                y_values: vec![1.0, 2.0],
                values: vec![Some(2.0), Some(f64::NAN), None, Some(2.0)],
                value_range: Some((f64::NAN, 1.0)),
                overlay: vec![Series::line("", vec![(f64::NAN, f64::NAN)])],
                ..Default::default()
            },
            HeatMap {
                title: "all missing".into(),
                x_values: vec![1.0, 2.0],
                y_values: vec![1.0],
                values: vec![None, None],
                value_range: Some((4.0, 4.0)),
                ..Default::default()
            },
        ];
        for (i, m) in maps.into_iter().enumerate() {
            let base = dir.path().join(format!("deg{i}"));
            let size = size_of(&Figure::Heat(m.clone()));
            let files = save(&Figure::Heat(m), &base).unwrap();
            let (png, _) = assert_outputs(&base, &files);
            assert_png(&png, size);
        }
        let empty = Heatmaps {
            title: "none".into(),
            ..Default::default()
        };
        save(&Figure::Heats(empty), &dir.path().join("none")).unwrap();
    }

    #[test]
    fn inconsistent_heat_map_is_an_error_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let base = dir.path().join("bad");
        let bad = HeatMap {
            title: "bad".into(),
            x_values: vec![1.0, 2.0],
            y_values: vec![1.0],
            values: vec![Some(1.0)],
            ..Default::default()
        };
        let err = save(&Figure::Heat(bad), &base).unwrap_err();
        assert!(matches!(err, PlotError::InvalidData { .. }));
        assert!(err.to_string().contains("bad.png"), "{err}");
        let unsorted = HeatMap {
            x_values: vec![2.0, 1.0],
            y_values: vec![1.0],
            values: vec![None, None],
            ..Default::default()
        };
        assert!(save(&Figure::Heat(unsorted), &base).is_err());
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            0,
            "nothing written"
        );
    }

    #[test]
    fn edges_of_cells() {
        assert_eq!(cell_edges(&[1.0, 2.0, 4.0]), vec![0.5, 1.5, 3.0, 5.0]);
        assert_eq!(cell_edges(&[0.0]), vec![-0.5, 0.5]);
        assert!(cell_edges(&[]).is_empty());
    }

    #[test]
    fn outline_of_single_cell_in_3x3() {
        // centres 0,1,2 -> edges -0.5,0.5,1.5,2.5; the centre cell spans [0.5,1.5]^2
        let c = [0.0, 1.0, 2.0];
        let mut mask = [false; 9];
        mask[4] = true;
        let segs = mask_outline(&c, &c, &mask);
        assert_eq!(
            segs,
            vec![
                [(0.5, 0.5), (1.5, 0.5)], // bottom
                [(1.5, 0.5), (1.5, 1.5)], // right
                [(0.5, 1.5), (1.5, 1.5)], // top
                [(0.5, 0.5), (0.5, 1.5)], // left
            ]
        );
    }

    #[test]
    fn outline_of_full_2x2_is_the_outer_boundary() {
        let x = [0.0, 1.0];
        let y = [10.0, 20.0];
        let segs = mask_outline(&x, &y, &[true; 4]);
        // 8 unit sides of the outer boundary, none of the 4 interior sides
        let mut expected = vec![
            [(-0.5, 5.0), (0.5, 5.0)],
            [(0.5, 5.0), (1.5, 5.0)],
            [(1.5, 5.0), (1.5, 15.0)],
            [(1.5, 15.0), (1.5, 25.0)],
            [(-0.5, 25.0), (0.5, 25.0)],
            [(0.5, 25.0), (1.5, 25.0)],
            [(-0.5, 5.0), (-0.5, 15.0)],
            [(-0.5, 15.0), (-0.5, 25.0)],
        ];
        let key = |s: &[(f64, f64); 2]| format!("{s:?}");
        let mut got = segs.clone();
        got.sort_by_key(key);
        expected.sort_by_key(key);
        assert_eq!(got, expected);
    }

    #[test]
    fn outline_edge_cases() {
        let c = [0.0, 1.0];
        assert!(mask_outline(&c, &c, &[false; 4]).is_empty());
        assert!(
            mask_outline(&c, &c, &[true; 3]).is_empty(),
            "length mismatch"
        );
        // an L-shape of three cells: perimeter of 8 unit sides
        let segs = mask_outline(&c, &c, &[true, true, true, false]);
        assert_eq!(segs.len(), 8);
        let s = Series::segments("outline", &segs);
        assert_eq!(s.points.len(), 8 * 3 - 1);
    }
}
