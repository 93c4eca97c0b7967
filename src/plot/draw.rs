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

/// Smallest size text is shrunk to when it does not fit (SVG `font-size` 16 px).
pub(crate) const MIN_TEXT_SIZE: u32 = 20;
/// Last-resort size, used only when a single word is wider than the space at
/// [`MIN_TEXT_SIZE`]; text is never cut.
const FLOOR_TEXT_SIZE: u32 = 8;

/// Width in pixels of `text` in `style`, as the backends lay it out (0 if the font is missing).
pub(crate) fn text_width(style: &TextStyle, text: &str) -> u32 {
    style.font.box_size(text).map(|s| s.0).unwrap_or(0)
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

/// The split of `text` into two lines at a word boundary whose wider line is narrowest, with
/// that width (`None` for a single word).
pub(crate) fn split_in_two(
    text: &str,
    width: impl Fn(&str) -> u32,
) -> Option<(String, String, u32)> {
    let words: Vec<&str> = text.split_whitespace().collect();
    (1..words.len())
        .map(|k| {
            let (a, b) = (words[..k].join(" "), words[k..].join(" "));
            let w = width(&a).max(width(&b));
            (a, b, w)
        })
        .min_by_key(|t| t.2)
}

/// Text fitted into a given width: its font size and lines.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct FittedText {
    pub size: u32,
    pub lines: Vec<String>,
}

impl FittedText {
    /// Baseline-to-baseline distance of the lines (the bitmap glyphs are `size` pixels high).
    pub fn line_height(&self) -> u32 {
        self.size + self.size / 8
    }
}

/// Fits `text` into `max_w` pixels: one line at `size` if it fits, else two lines split at a
/// word boundary; only if two lines do not fit either the font shrinks (down to
/// [`MIN_TEXT_SIZE`]), and at that size the text is wrapped onto as many lines as needed.
pub(crate) fn fit_text(text: &str, max_w: u32, size: u32, bold: bool) -> FittedText {
    super::font::ensure_registered();
    let style = |s: u32| if bold { bold_font(s) } else { font(s) };
    let text = text.trim();
    let min = MIN_TEXT_SIZE.min(size);
    for s in (min..=size).rev() {
        let st = style(s);
        let w = |t: &str| text_width(&st, t);
        if w(text) <= max_w {
            return FittedText {
                size: s,
                lines: vec![text.to_string()],
            };
        }
        if let Some((a, b, wmax)) = split_in_two(text, w) {
            if wmax <= max_w {
                return FittedText {
                    size: s,
                    lines: vec![a, b],
                };
            }
        }
    }
    // more than two lines; shrink further only if a single word is too wide
    let floor = FLOOR_TEXT_SIZE.min(min);
    let mut lines = Vec::new();
    for s in (floor..=min).rev() {
        let st = style(s);
        lines = wrap_words(text, max_w, |t| text_width(&st, t));
        if lines.iter().all(|l| text_width(&st, l) <= max_w) || s == floor {
            return FittedText { size: s, lines };
        }
    }
    FittedText { size: floor, lines }
}

/// The largest size (at most `size`, at least [`MIN_TEXT_SIZE`] unless even that is too wide)
/// at which the single line `text` is at most `max_w` wide.
pub(crate) fn fit_size(text: &str, max_w: u32, size: u32) -> u32 {
    super::font::ensure_registered();
    let floor = FLOOR_TEXT_SIZE.min(size);
    (floor..=size)
        .rev()
        .find(|&s| text_width(&font(s), text) <= max_w)
        .unwrap_or(floor)
}

/// Gap between a title and the edges of its area, and above its first line.
const TITLE_PAD: u32 = 5;

/// How `title` is laid out in an area `area_w` pixels wide.
pub(crate) fn fit_title(title: &str, area_w: u32, size: u32) -> FittedText {
    fit_text(
        title,
        area_w.saturating_sub(2 * TITLE_PAD).max(1),
        size,
        true,
    )
}

/// Height taken by a fitted title (padding included).
fn title_height(t: &FittedText) -> u32 {
    let n = t.lines.len().max(1) as u32;
    2 * TITLE_PAD + (n - 1) * t.line_height() + (t.size as f64 / 1.24) as u32
}

/// Extra height a title needs in an area `area_w` wide compared to a one-line title of `size`
/// (0 for titles that fit on one line). Figures grow by this so that their plots keep their size.
pub(crate) fn title_extra_height(title: &str, area_w: u32, size: u32) -> u32 {
    if title.trim().is_empty() {
        return 0;
    }
    let one = FittedText {
        size,
        lines: vec![String::new()],
    };
    title_height(&fit_title(title, area_w, size)).saturating_sub(title_height(&one))
}

/// Draws `title` (if not empty) at the top of `area`, wrapped or shrunk to fit its width (see
/// [`fit_text`]), and returns the remaining area.
pub(crate) fn titled<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    size: u32,
) -> DResult<DrawingArea<DB, Shift>> {
    if title.trim().is_empty() {
        return Ok(area.clone());
    }
    let (w, _) = area.dim_in_pixel();
    let fitted = fit_title(title, w, size);
    let style = bold_font(fitted.size).pos(Pos::new(HPos::Center, VPos::Top));
    for (i, line) in fitted.lines.iter().enumerate() {
        let y = TITLE_PAD + i as u32 * fitted.line_height();
        area.draw_text(line, &style, ((w / 2) as i32, y as i32))
            .map_err(de)?;
    }
    let (_, rest) = area.split_vertically(title_height(&fitted));
    Ok(rest.margin(4, 0, 0, 0))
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
    /// The x-axis label fitted to the plot width (wrapped or shrunk; `x_area` has room for it).
    pub x_label: FittedText,
}

/// Slack left when fitting the x label, for a y tick area that grows a little later.
const X_LABEL_SLACK: u32 = 16;

impl Layout {
    pub fn new<DB: DrawingBackend>(
        area: &DrawingArea<DB, Shift>,
        y_ticks: &Axis,
        x_label: &str,
        has_y_label: bool,
    ) -> Layout {
        let tick_w = max_text_width(
            area,
            y_ticks.major_ticks().iter().map(|&t| y_ticks.format(t)),
            &font(TICK_SIZE),
        );
        let mut layout = Layout {
            margin_top: 12,
            margin_right: 28,
            margin_left: 8,
            margin_bottom: 6,
            x_area: 72,
            y_area: tick_w + 22 + if has_y_label { 38 } else { 0 },
            x_label: FittedText {
                size: AXIS_LABEL_SIZE,
                lines: Vec::new(),
            },
        };
        if !x_label.trim().is_empty() {
            let w = layout.plot_width(area).saturating_sub(X_LABEL_SLACK).max(1);
            layout.x_label = fit_text(x_label, w, AXIS_LABEL_SIZE, false);
            let n = layout.x_label.lines.len() as u32;
            layout.x_area += (n - 1) * layout.x_label.line_height();
        }
        layout
    }

    /// Width of the plot (inside the axes) in `area`.
    fn plot_width<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> u32 {
        area.dim_in_pixel()
            .0
            .saturating_sub(self.margin_left + self.margin_right + self.y_area)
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
/// mapping for the plotted data. The x label is the one fitted in `layout`.
pub(crate) fn draw_axes<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    layout: &Layout,
    x: Axis,
    y: Axis,
    y_label: &str,
) -> DResult<Frame> {
    let mut chart = builder(area, layout)
        .build_cartesian_2d(x.clone(), y.clone())
        .map_err(de)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_labels(50)
        .y_labels(50)
        .label_style(font(TICK_SIZE))
        .bold_line_style(RGBColor(214, 214, 214))
        .light_line_style(RGBColor(240, 240, 240))
        .axis_style(BLACK.stroke_width(1));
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
    // axis labels where plotters would put them, but fitted to the plot: the x label as laid
    // out (wrapped or shrunk), the y label shrunk if longer than the plot is high
    let abs = absolute(area);
    let xl = &layout.x_label;
    let n = xl.lines.len() as i32;
    let style = font(xl.size).pos(Pos::new(HPos::Center, VPos::Bottom));
    for (i, line) in xl.lines.iter().enumerate() {
        let y = b + layout.x_area as i32 - (n - 1 - i as i32) * xl.line_height() as i32;
        text_at(&abs, line, &style, ((l + r) / 2, y))?;
    }
    if !y_label.trim().is_empty() {
        let size = fit_size(y_label, (b - t).max(1) as u32, AXIS_LABEL_SIZE);
        let style = font(size)
            .transform(FontTransform::Rotate270)
            .pos(Pos::new(HPos::Center, VPos::Top));
        let (x0, _) = area.get_base_pixel();
        text_at(
            &abs,
            y_label.trim(),
            &style,
            (x0 + layout.margin_left as i32, (t + b) / 2),
        )?;
    }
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

/// Extra top margin needed for the first row of labels of vertical reference lines.
pub(crate) const VLINE_LABEL_SPACE: u32 = 28;
/// Extra top margin for each further row of vertical-line labels.
pub(crate) const VLINE_ROW_HEIGHT: u32 = 24;
/// Least horizontal gap between two vertical-line labels in the same row.
const VLINE_LABEL_GAP: i32 = 8;

/// Where a label of a vertical reference line goes: its left edge and width in pixels, and its
/// row (0 just above the plot frame, 1 above that, ...).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct LabelSlot {
    pub left: i32,
    pub width: i32,
    pub row: usize,
}

/// Lays out labels given as `(centre, width)` in pixels: each is centred on its line, shifted
/// sideways if needed to stay within `bounds` (`(left, right)`, when it is wide enough), and put
/// into the lowest row where it keeps at least `gap` pixels from the labels already there.
/// Labels are placed from left to right; the result is in the order of `labels`.
pub(crate) fn stagger_labels(
    labels: &[(i32, i32)],
    bounds: (i32, i32),
    gap: i32,
) -> Vec<LabelSlot> {
    let mut order: Vec<usize> = (0..labels.len()).collect();
    order.sort_by_key(|&i| labels[i].0);
    let mut rows: Vec<Vec<(i32, i32)>> = Vec::new();
    let mut out = vec![
        LabelSlot {
            left: 0,
            width: 0,
            row: 0
        };
        labels.len()
    ];
    for i in order {
        let (c, w) = labels[i];
        let mut left = c - w / 2;
        if bounds.1 - bounds.0 >= w {
            left = left.clamp(bounds.0, bounds.1 - w);
        }
        let free = |row: &Vec<(i32, i32)>| {
            row.iter()
                .all(|&(a, b)| left + w + gap <= a || left >= b + gap)
        };
        let row = match rows.iter().position(free) {
            Some(r) => r,
            None => {
                rows.push(Vec::new());
                rows.len() - 1
            }
        };
        rows[row].push((left, left + w));
        out[i] = LabelSlot {
            left,
            width: w,
            row,
        };
    }
    out
}

/// Colour of vertical reference lines and their labels.
const VLINE_COLOR: RGBColor = RGBColor(70, 70, 70);

fn vline_style() -> (RGBColor, TextStyle<'static>) {
    (VLINE_COLOR, font(LEGEND_SIZE).color(&VLINE_COLOR))
}

/// The vertical lines that are drawn, with their pixel x position.
fn visible_vlines<'a>(f: &Frame, vlines: &'a [VLine]) -> Vec<(&'a VLine, i32)> {
    let (_, (v0, _)) = f.u_box();
    vlines
        .iter()
        .filter(|vl| f.x.admits(vl.x))
        .map(|vl| (vl, f.x.to_u(vl.x)))
        .filter(|&(_, u)| f.contains_u((u, v0)))
        .map(|(vl, u)| (vl, f.px_u((u, v0)).0))
        .collect()
}

/// Label slots for the labelled visible lines of `vlines` (in that order), kept within the
/// horizontal pixel range `bounds`.
fn vline_label_slots<'a>(
    f: &Frame,
    vlines: &'a [VLine],
    bounds: (i32, i32),
) -> Vec<(&'a VLine, LabelSlot)> {
    let (_, style) = vline_style();
    let shown: Vec<(&VLine, i32)> = visible_vlines(f, vlines)
        .into_iter()
        .filter(|(vl, _)| !vl.label.is_empty())
        .collect();
    let labels: Vec<(i32, i32)> = shown
        .iter()
        .map(|(vl, px)| (*px, text_width(&style, &vl.label) as i32))
        .collect();
    let slots = stagger_labels(&labels, bounds, VLINE_LABEL_GAP);
    shown.into_iter().map(|(vl, _)| vl).zip(slots).collect()
}

/// Number of label rows the vertical lines need in frame `f` (0 if none is labelled).
pub(crate) fn vline_label_rows(f: &Frame, vlines: &[VLine], bounds: (i32, i32)) -> usize {
    vline_label_slots(f, vlines, bounds)
        .iter()
        .map(|(_, s)| s.row + 1)
        .max()
        .unwrap_or(0)
}

/// Top margin reserved for `rows` rows of vertical-line labels.
pub(crate) fn vline_label_space(rows: usize) -> u32 {
    match rows {
        0 => 0,
        n => VLINE_LABEL_SPACE + (n as u32 - 1) * VLINE_ROW_HEIGHT,
    }
}

/// Vertical reference lines (dashed, dark grey). Their labels are written above the plot frame,
/// centred on the line (inside the margin reserved with [`vline_label_space`]), so they never
/// cover data or the legend; labels that would overlap go onto separate rows
/// ([`stagger_labels`]), and labels stay inside the area `abs`.
pub(crate) fn draw_vlines<DB: DrawingBackend>(
    abs: &DrawingArea<DB, Shift>,
    f: &Frame,
    vlines: &[VLine],
) -> DResult {
    let (color, style) = vline_style();
    let (_, (v0, v1)) = f.u_box();
    let top = f.px_u((0.0, v1)).1;
    let bottom = f.px_u((0.0, v0)).1;
    for (_, px) in visible_vlines(f, vlines) {
        abs.draw(&DashedPathElement::new(
            vec![(px, top), (px, bottom)],
            10,
            6,
            color.stroke_width(2),
        ))
        .map_err(de)?;
    }
    let (x0, _) = abs.get_base_pixel();
    let (w, _) = abs.dim_in_pixel();
    for (vl, slot) in vline_label_slots(f, vlines, (x0, x0 + w as i32)) {
        let y = top - 4 - (slot.row as u32 * VLINE_ROW_HEIGHT) as i32;
        text_at(
            abs,
            &vl.label,
            &style.pos(Pos::new(HPos::Left, VPos::Bottom)),
            (slot.left, y),
        )?;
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

#[cfg(test)]
mod tests {
    use super::*;

    const FIG3: &str = "figure3: theta and L from the numerical solution at K* = 246.403 against \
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
        let (a, b, m) = split_in_two("one two three four", w).unwrap();
        assert_eq!((a.as_str(), b.as_str(), m), ("one two", "three four", 100));
        assert!(split_in_two("single", w).is_none());
    }

    #[test]
    fn long_titles_wrap_at_words_and_fit_their_width() {
        for (text, area_w, size) in [
            (FIG3, 1440 - 8, TITLE_SIZE),
            (
                "seyfarth2002: centre-of-mass path (numerical dynamics, K = 25.48, alpha0 = 68.0 deg)",
                1000 - 8,
                TITLE_SIZE,
            ),
            (FIG3, 700, SUBTITLE_SIZE),
            (FIG3, 300, TITLE_SIZE),
        ] {
            let t = fit_title(text, area_w, size);
            let max_w = area_w - 2 * TITLE_PAD;
            assert!(t.lines.len() >= 2, "{text:?} at {area_w} px should wrap");
            assert!(t.size <= size && t.size >= MIN_TEXT_SIZE);
            if t.lines.len() > 2 {
                assert_eq!(t.size, MIN_TEXT_SIZE, "shrinks before a third line");
            }
            for line in &t.lines {
                let w = text_width(&bold_font(t.size), line);
                assert!(w > 0 && w <= max_w, "{line:?}: {w} > {max_w}");
            }
            // nothing is lost and words are not broken
            let joined = t.lines.join(" ");
            assert_eq!(words(&joined), words(text));
        }
        // the two real titles fit on two lines without shrinking
        let t = fit_title(FIG3, 1440 - 8, TITLE_SIZE);
        assert_eq!((t.lines.len(), t.size), (2, TITLE_SIZE));
        // a short title stays on one line; an empty one takes no extra space
        let t = fit_title("Overview", 1000, TITLE_SIZE);
        assert_eq!(t.lines, vec!["Overview"]);
        assert_eq!(title_extra_height("Overview", 1000, TITLE_SIZE), 0);
        assert!(title_extra_height(FIG3, 1432, TITLE_SIZE) > 0);
        // a word that does not fit even at the minimum size is shrunk, not cut
        let t = fit_title("Supercalifragilisticexpialidocious", 300, TITLE_SIZE);
        assert!(t.size < MIN_TEXT_SIZE);
        assert!(text_width(&bold_font(t.size), &t.lines[0]) <= 290);
    }

    /// Pixel rectangle `(left, right, top, bottom)` of a label placed in `slot` above a frame
    /// whose top is at y = 0, as `draw_vlines` draws it (glyphs are `LEGEND_SIZE` high).
    fn label_rect(slot: &LabelSlot) -> (i32, i32, i32, i32) {
        let bottom = -4 - (slot.row as u32 * VLINE_ROW_HEIGHT) as i32;
        (
            slot.left,
            slot.left + slot.width,
            bottom - LEGEND_SIZE as i32,
            bottom,
        )
    }

    fn overlap(a: (i32, i32, i32, i32), b: (i32, i32, i32, i32)) -> bool {
        a.0 < b.1 && b.0 < a.1 && a.2 < b.3 && b.2 < a.3
    }

    #[test]
    fn close_vline_labels_are_staggered() {
        assert!(ensure_font());
        let style = font(LEGEND_SIZE);
        let w = |t: &str| text_width(&style, t) as i32;
        let slots = stagger_labels(&[(500, w("T*")), (501, w("T~c (19)"))], (0, 1000), 8);
        assert_ne!(slots[0].row, slots[1].row);
        assert!(!overlap(label_rect(&slots[0]), label_rect(&slots[1])));
        // far apart: both stay on the first row, centred on their lines
        let far = stagger_labels(&[(100, 40), (600, 40)], (0, 1000), 8);
        assert_eq!((far[0].row, far[1].row), (0, 0));
        assert_eq!((far[0].left, far[1].left), (80, 580));
        // three lines close together need three rows; a free slot in a lower row is reused
        let three = stagger_labels(&[(500, 60), (505, 60), (510, 60), (700, 60)], (0, 1000), 8);
        let rows: Vec<usize> = three.iter().map(|s| s.row).collect();
        assert_eq!(rows, vec![0, 1, 2, 0]);
        for i in 0..three.len() {
            for j in i + 1..three.len() {
                assert!(!overlap(label_rect(&three[i]), label_rect(&three[j])));
            }
        }
        // labels are kept inside the bounds
        let edge = stagger_labels(&[(995, 80), (3, 80)], (0, 1000), 8);
        assert_eq!((edge[0].left, edge[1].left), (920, 0));
    }

    #[test]
    fn vlines_one_pixel_apart_in_a_frame() {
        assert!(ensure_font());
        let f = Frame {
            x: Axis::new(0.0, 1000.0, false, 5),
            y: Axis::new(0.0, 1.0, false, 5),
            left: 0.0,
            right: 1000.0,
            top: 100.0,
            bottom: 600.0,
        };
        let vlines = [
            VLine {
                x: 400.0,
                label: "T*".into(),
            },
            VLine {
                x: 401.0,
                label: "T~c (19)".into(),
            },
            VLine {
                x: 800.0,
                label: String::new(),
            },
        ];
        let slots = vline_label_slots(&f, &vlines, (0, 1000));
        assert_eq!(slots.len(), 2, "unlabelled lines get no slot");
        assert!(!overlap(label_rect(&slots[0].1), label_rect(&slots[1].1)));
        assert_eq!(vline_label_rows(&f, &vlines, (0, 1000)), 2);
        assert_eq!(vline_label_space(2), VLINE_LABEL_SPACE + VLINE_ROW_HEIGHT);
    }

    fn ensure_font() -> bool {
        super::super::font::ensure_registered()
    }
}
