//! Drawing primitives shared by all figure kinds: the axes frame (mesh, ticks, labels), series
//! drawn in pixel space with clipping, markers, the legend and vertical reference lines.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::{clip_polyline, split_pen_up, Axis};
use super::font::FAMILY;
use super::{LineStyle, Marker, Series, VLine};

/// Internal drawing result; the message is wrapped into a [`super::PlotError`] with the path.
pub(crate) type DResult<T = ()> = Result<T, String>;

// Font sizes are plotters sizes: the SVG gets `font-size` = size / 1.24, so 20 gives the
// 16 px minimum asked for tick labels and legend text.
pub(crate) const TITLE_SIZE: u32 = 32;
pub(crate) const SUBTITLE_SIZE: u32 = 26;
pub(crate) const AXIS_LABEL_SIZE: u32 = 24;
pub(crate) const TICK_SIZE: u32 = 20;
pub(crate) const LEGEND_SIZE: u32 = 20;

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

pub(crate) fn de<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

pub(crate) fn font(size: u32) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

pub(crate) fn bold_font(size: u32) -> TextStyle<'static> {
    (FAMILY, size, FontStyle::Bold).into_font().color(&BLACK)
}

/// Draws `title` (if not empty) at the top of `area` and returns the remaining area.
pub(crate) fn titled<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    size: u32,
) -> DResult<DrawingArea<DB, Shift>> {
    if title.trim().is_empty() {
        return Ok(area.clone());
    }
    let a = area.titled(title, bold_font(size)).map_err(de)?;
    Ok(a.margin(4, 0, 0, 0))
}

/// Width in pixels of the widest text.
pub(crate) fn max_text_width<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    texts: impl Iterator<Item = String>,
    style: &TextStyle,
) -> u32 {
    texts
        .map(|t| area.estimate_text_size(&t, style).map(|s| s.0).unwrap_or(0))
        .max()
        .unwrap_or(0)
}

/// The data-to-pixel mapping of one plot, in absolute backend pixels.
pub(crate) struct Frame {
    pub x: Axis,
    pub y: Axis,
    pub left: f64,
    pub right: f64,
    pub top: f64,
    pub bottom: f64,
}

impl Frame {
    /// Pixel position of a point given in u space (see [`Axis::to_u`]).
    pub fn px_u(&self, (u, v): (f64, f64)) -> (i32, i32) {
        let fx = self.x.frac_u(u);
        let fy = self.y.frac_u(v);
        (
            to_px(self.left + fx * (self.right - self.left)),
            to_px(self.bottom + fy * (self.top - self.bottom)),
        )
    }

    pub fn u_box(&self) -> ((f64, f64), (f64, f64)) {
        (self.x.u_range(), self.y.u_range())
    }

    /// Whether the point (u space) lies inside the plot, with a tolerance of a pixel.
    pub fn contains_u(&self, (u, v): (f64, f64)) -> bool {
        let fx = self.x.frac_u(u);
        let fy = self.y.frac_u(v);
        let tx = 1.0 / (self.right - self.left).abs().max(1.0);
        let ty = 1.0 / (self.bottom - self.top).abs().max(1.0);
        (-tx..=1.0 + tx).contains(&fx) && (-ty..=1.0 + ty).contains(&fy)
    }

    /// The visible polylines of a series, in pixels (pen-up split, non-drawable points skipped,
    /// clipped to the plot).
    pub fn polylines(&self, points: &[(f64, f64)]) -> Vec<Vec<(i32, i32)>> {
        let (bx, by) = self.u_box();
        let mut out = Vec::new();
        for piece in split_pen_up(points, &self.x, &self.y) {
            for clipped in clip_polyline(&piece, bx, by) {
                let mut px: Vec<(i32, i32)> = Vec::with_capacity(clipped.len());
                for p in clipped {
                    let q = self.px_u(p);
                    if px.last() != Some(&q) {
                        px.push(q);
                    }
                }
                if px.len() == 1 {
                    px.push(px[0]);
                }
                out.push(px);
            }
        }
        out
    }

    /// Pixel positions of the visible points of a series (for markers).
    pub fn marker_points(&self, points: &[(f64, f64)]) -> Vec<(i32, i32)> {
        points
            .iter()
            .filter(|p| self.x.admits(p.0) && self.y.admits(p.1))
            .map(|p| (self.x.to_u(p.0), self.y.to_u(p.1)))
            .filter(|&p| self.contains_u(p))
            .map(|p| self.px_u(p))
            .collect()
    }
}

fn to_px(p: f64) -> i32 {
    if p.is_nan() {
        -1_000_000
    } else {
        p.round().clamp(-1e6, 1e6) as i32
    }
}

/// Fixed layout of one plot inside its area.
pub(crate) struct Layout {
    pub margin_top: u32,
    pub margin_right: u32,
    pub margin_left: u32,
    pub margin_bottom: u32,
    pub x_area: u32,
    pub y_area: u32,
}

impl Layout {
    pub fn new<DB: DrawingBackend>(
        area: &DrawingArea<DB, Shift>,
        y_ticks: &Axis,
        has_y_label: bool,
    ) -> Layout {
        let tick_w = max_text_width(
            area,
            y_ticks.major_ticks().iter().map(|&t| y_ticks.format(t)),
            &font(TICK_SIZE),
        );
        Layout {
            margin_top: 12,
            margin_right: 28,
            margin_left: 8,
            margin_bottom: 6,
            x_area: 72,
            y_area: tick_w + 22 + if has_y_label { 38 } else { 0 },
        }
    }
}

/// The pixel rectangle `(left, right, top, bottom)` of the plot for `layout` in `area`, as
/// plotters lays it out (building a chart draws nothing until the mesh is configured).
pub(crate) fn measure_plot<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    layout: &Layout,
) -> DResult<(f64, f64, f64, f64)> {
    let unit = || Axis::new(0.0, 1.0, false, 2);
    let chart = builder(area, layout)
        .build_cartesian_2d(unit(), unit())
        .map_err(de)?;
    let (l, b) = chart.backend_coord(&(0.0, 0.0));
    let (r, t) = chart.backend_coord(&(1.0, 1.0));
    Ok((l as f64, r as f64, t as f64, b as f64))
}

fn builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    layout: &Layout,
) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.margin_top(layout.margin_top)
        .margin_right(layout.margin_right)
        .margin_left(layout.margin_left)
        .margin_bottom(layout.margin_bottom)
        .x_label_area_size(layout.x_area)
        .y_label_area_size(layout.y_area);
    b
}

/// Draws axes, ticks, tick labels, axis labels, a light grid and a frame. Returns the pixel
/// mapping for the plotted data.
pub(crate) fn draw_axes<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    layout: &Layout,
    x: Axis,
    y: Axis,
    x_label: &str,
    y_label: &str,
) -> DResult<Frame> {
    let mut chart = builder(area, layout)
        .build_cartesian_2d(x.clone(), y.clone())
        .map_err(de)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_labels(50)
        .y_labels(50)
        .label_style(font(TICK_SIZE))
        .axis_desc_style(font(AXIS_LABEL_SIZE))
        .bold_line_style(RGBColor(214, 214, 214))
        .light_line_style(RGBColor(240, 240, 240))
        .axis_style(BLACK.stroke_width(1));
    if !x_label.is_empty() {
        mesh.x_desc(x_label);
    }
    if !y_label.is_empty() {
        mesh.y_desc(y_label);
    }
    mesh.draw().map_err(de)?;
    let (l, b) = chart.backend_coord(&(x.lo, y.lo));
    let (r, t) = chart.backend_coord(&(x.hi, y.hi));
    let frame = Frame {
        x,
        y,
        left: l as f64,
        right: r as f64,
        top: t as f64,
        bottom: b as f64,
    };
    Ok(frame)
}

/// Draws the frame rectangle around the plot (after the data, so it stays on top).
pub(crate) fn draw_border<DB: DrawingBackend>(abs: &DrawingArea<DB, Shift>, f: &Frame) -> DResult {
    let r = Rectangle::new(
        [
            (f.left as i32, f.top as i32),
            (f.right as i32, f.bottom as i32),
        ],
        BLACK.stroke_width(1),
    );
    abs.draw(&r).map_err(de)
}

/// Draws text at an absolute backend pixel position. (`DrawingArea::draw_text` offsets by the
/// area's rectangle, not by its coordinate spec, so the offset is undone here.)
pub(crate) fn text_at<DB: DrawingBackend>(
    abs: &DrawingArea<DB, Shift>,
    text: &str,
    style: &TextStyle,
    (x, y): (i32, i32),
) -> DResult {
    let (bx, by) = abs.get_base_pixel();
    abs.draw_text(text, style, (x - bx, y - by)).map_err(de)
}

/// An area on the same backend whose coordinates are absolute backend pixels.
pub(crate) fn absolute<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
) -> DrawingArea<DB, Shift> {
    area.apply_coord_spec(Shift((0, 0)))
}

pub(crate) fn rgb(c: (u8, u8, u8)) -> RGBColor {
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

pub(crate) fn marker_radius(width: u32) -> i32 {
    (3 + width as i32).clamp(4, 12)
}

fn draw_marker<DB: DrawingBackend>(
    abs: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    marker: Marker,
    color: RGBColor,
    width: u32,
) -> DResult {
    let r = marker_radius(width);
    let stroke = width.clamp(1, 4);
    match marker {
        Marker::None => Ok(()),
        Marker::FilledCircle => abs.draw(&Circle::new(at, r, color.filled())).map_err(de),
        Marker::HollowCircle => abs
            .draw(&Circle::new(at, r, color.stroke_width(stroke)))
            .map_err(de),
        Marker::Cross => abs
            .draw(&Cross::new(at, r, color.stroke_width(stroke)))
            .map_err(de),
    }
}

fn draw_polyline<DB: DrawingBackend>(
    abs: &DrawingArea<DB, Shift>,
    pts: Vec<(i32, i32)>,
    line: LineStyle,
    color: RGBColor,
    width: u32,
) -> DResult {
    let style = color.stroke_width(width.max(1));
    match line {
        LineStyle::None => Ok(()),
        LineStyle::Solid => abs.draw(&PathElement::new(pts, style)).map_err(de),
        LineStyle::Dashed => {
            let dash = 8 + 2 * width as i32;
            let gap = 4 + 2 * width as i32;
            abs.draw(&DashedPathElement::new(pts, dash, gap, style))
                .map_err(de)
        }
    }
}

/// Draws one series (lines, then markers) into the frame.
pub(crate) fn draw_series<DB: DrawingBackend>(
    abs: &DrawingArea<DB, Shift>,
    f: &Frame,
    s: &Series,
    color: RGBColor,
) -> DResult {
    if s.line != LineStyle::None {
        for pl in f.polylines(&s.points) {
            draw_polyline(abs, pl, s.line, color, s.width)?;
        }
    }
    if s.marker != Marker::None {
        for p in f.marker_points(&s.points) {
            draw_marker(abs, p, s.marker, color, s.width)?;
        }
    }
    Ok(())
}

/// Extra top margin needed for the labels of vertical reference lines.
pub(crate) const VLINE_LABEL_SPACE: u32 = 28;

/// Vertical reference lines (dashed, dark grey). Their labels are written just above the plot
/// frame, centred on the line (inside the margin reserved with [`VLINE_LABEL_SPACE`]), so they
/// never cover data or the legend.
pub(crate) fn draw_vlines<DB: DrawingBackend>(
    abs: &DrawingArea<DB, Shift>,
    f: &Frame,
    vlines: &[VLine],
) -> DResult {
    let color = RGBColor(70, 70, 70);
    let style = font(LEGEND_SIZE).color(&color);
    let (_, (v0, v1)) = f.u_box();
    for vl in vlines {
        if !f.x.admits(vl.x) {
            continue;
        }
        let u = f.x.to_u(vl.x);
        if !f.contains_u((u, v0)) {
            continue;
        }
        let (px, top) = f.px_u((u, v1));
        let (_, bottom) = f.px_u((u, v0));
        abs.draw(&DashedPathElement::new(
            vec![(px, top), (px, bottom)],
            10,
            6,
            color.stroke_width(2),
        ))
        .map_err(de)?;
        if !vl.label.is_empty() {
            text_at(
                abs,
                &vl.label,
                &style.pos(Pos::new(HPos::Center, VPos::Bottom)),
                (px, top - 4),
            )?;
        }
    }
    Ok(())
}

/// One legend row.
pub(crate) struct LegendEntry {
    pub label: String,
    pub color: RGBColor,
    pub line: LineStyle,
    pub marker: Marker,
    pub width: u32,
}

/// Legend entries for the labelled series (first occurrence of each label).
pub(crate) fn legend_entries(series: &[Series], colors: &[RGBColor]) -> Vec<LegendEntry> {
    let mut out: Vec<LegendEntry> = Vec::new();
    for (s, &c) in series.iter().zip(colors) {
        if s.label.trim().is_empty() || out.iter().any(|e| e.label == s.label) {
            continue;
        }
        out.push(LegendEntry {
            label: s.label.clone(),
            color: c,
            line: s.line,
            marker: s.marker,
            width: s.width,
        });
    }
    out
}

/// Box size and row layout of a legend.
pub(crate) struct LegendBox {
    pub w: i32,
    pub h: i32,
    row_h: i32,
}

const LEGEND_SAMPLE_W: i32 = 40;
const LEGEND_PAD: i32 = 8;
/// Distance of the legend from the plot frame.
pub(crate) const LEGEND_INSET: i32 = 10;

/// Measures the legend for `entries` (`None` when there is nothing to show).
pub(crate) fn legend_box<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
) -> DResult<Option<LegendBox>> {
    if entries.is_empty() {
        return Ok(None);
    }
    let style = font(LEGEND_SIZE);
    let mut text_w = 0;
    let mut row_h = 0;
    for e in entries {
        let (w, h) = area.estimate_text_size(&e.label, &style).map_err(de)?;
        text_w = text_w.max(w as i32);
        row_h = row_h.max(h as i32);
    }
    let r_max = entries
        .iter()
        .map(|e| marker_radius(e.width))
        .max()
        .unwrap_or(4);
    row_h = row_h.max(2 * r_max) + 6;
    Ok(Some(LegendBox {
        w: LEGEND_PAD * 3 + LEGEND_SAMPLE_W + text_w,
        h: LEGEND_PAD * 2 + row_h * entries.len() as i32,
        row_h,
    }))
}

/// The plot corner where the legend covers the fewest data samples, and that count.
/// Corners are tried in the order upper right, upper left, lower right, lower left.
pub(crate) fn legend_corner(f: &Frame, b: &LegendBox, series: &[Series]) -> ((i32, i32), usize) {
    let (l, r, t, bot) = (f.left as i32, f.right as i32, f.top as i32, f.bottom as i32);
    let corners = [
        (r - LEGEND_INSET - b.w, t + LEGEND_INSET),
        (l + LEGEND_INSET, t + LEGEND_INSET),
        (r - LEGEND_INSET - b.w, bot - LEGEND_INSET - b.h),
        (l + LEGEND_INSET, bot - LEGEND_INSET - b.h),
    ];
    let samples = data_samples(f, series);
    corners
        .iter()
        .map(|&(cx, cy)| {
            let n = samples
                .iter()
                .filter(|&&(x, y)| x >= cx && x <= cx + b.w && y >= cy && y <= cy + b.h)
                .count();
            ((cx, cy), n)
        })
        .min_by_key(|&(_, n)| n)
        .unwrap_or((corners[0], 0))
}

/// Draws the legend in the plot corner that covers the fewest data samples, on a background of
/// colour `bg`.
pub(crate) fn draw_legend<DB: DrawingBackend>(
    abs: &DrawingArea<DB, Shift>,
    f: &Frame,
    entries: &[LegendEntry],
    series: &[Series],
    bg: RGBColor,
) -> DResult {
    let Some(lb) = legend_box(abs, entries)? else {
        return Ok(());
    };
    let ((x0, y0), _) = legend_corner(f, &lb, series);
    abs.draw(&Rectangle::new(
        [(x0, y0), (x0 + lb.w, y0 + lb.h)],
        bg.mix(0.88).filled(),
    ))
    .map_err(de)?;
    abs.draw(&Rectangle::new(
        [(x0, y0), (x0 + lb.w, y0 + lb.h)],
        RGBColor(150, 150, 150).stroke_width(1),
    ))
    .map_err(de)?;
    let style = font(LEGEND_SIZE);
    for (i, e) in entries.iter().enumerate() {
        let cy = y0 + LEGEND_PAD + lb.row_h * i as i32 + lb.row_h / 2;
        let sx = x0 + LEGEND_PAD;
        let line = if e.line == LineStyle::None && e.marker == Marker::None {
            LineStyle::Solid
        } else {
            e.line
        };
        draw_polyline(
            abs,
            vec![(sx, cy), (sx + LEGEND_SAMPLE_W, cy)],
            line,
            e.color,
            e.width,
        )?;
        draw_marker(
            abs,
            (sx + LEGEND_SAMPLE_W / 2, cy),
            e.marker,
            e.color,
            e.width,
        )?;
        text_at(
            abs,
            &e.label,
            &style.pos(Pos::new(HPos::Left, VPos::Center)),
            (sx + LEGEND_SAMPLE_W + LEGEND_PAD, cy),
        )?;
    }
    Ok(())
}

/// Pixel samples of everything drawn (vertices, and points every few pixels along lines),
/// used to place the legend; capped so that huge series stay cheap.
fn data_samples(f: &Frame, series: &[Series]) -> Vec<(i32, i32)> {
    const CAP: usize = 50_000;
    let mut out = Vec::new();
    for s in series {
        if s.marker != Marker::None || s.line == LineStyle::None {
            out.extend(f.marker_points(&s.points));
        }
        if s.line != LineStyle::None {
            for pl in f.polylines(&s.points) {
                for w in pl.windows(2) {
                    let (a, b) = (w[0], w[1]);
                    let len = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) / 6).clamp(1, 400);
                    for k in 0..=len {
                        let t = k as f64 / len as f64;
                        out.push((
                            a.0 + ((b.0 - a.0) as f64 * t) as i32,
                            a.1 + ((b.1 - a.1) as f64 * t) as i32,
                        ));
                    }
                    if out.len() > CAP {
                        return out;
                    }
                }
            }
        }
    }
    out
}
