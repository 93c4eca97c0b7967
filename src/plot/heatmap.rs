//! Heat maps with a colour bar, and the outline of masked regions of a grid.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::Axis;
use super::draw::{
    absolute, de, draw_axes, draw_border, draw_legend, draw_series, fit_size, font, legend_entries,
    max_text_width, measure_plot, series_colors, text_at, title_extra_height, titled, DResult,
    Layout, AXIS_LABEL_SIZE, OVERLAY_COLORS, SUBTITLE_SIZE, TICK_SIZE, TITLE_SIZE,
};
use super::lines::FIGURE_SIDE_MARGINS;
use super::{HeatMap, Heatmaps, Series};

/// Pixel size of a single heat map figure (with a one-line title; see [`heat_size`]).
pub(crate) const HEAT_SIZE: (u32, u32) = (1000, 760);
/// Pixel width of one map in a [`Heatmaps`] figure.
const HEATS_CELL_W: u32 = 900;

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

/// Draws one heat map (title, map, overlays, colour bar) into `area`.
pub(crate) fn draw_heatmap<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    h: &HeatMap,
    title_size: u32,
) -> DResult {
    let area = titled(area, &h.title, title_size)?;
    let (w, hgt) = area.dim_in_pixel();
    let range = color_range(h);
    let cb_axis = Axis::new(range.0, range.1, false, ((hgt / 80) as usize).clamp(3, 10));
    let cb_tick_w = max_text_width(
        &area,
        cb_axis.major_ticks().iter().map(|&t| cb_axis.format(t)),
        &font(TICK_SIZE),
    );
    let bar_w = 28;
    let cb_label_w = if h.colorbar_label.is_empty() { 0 } else { 38 };
    let cb_area_w = cb_tick_w + 22 + cb_label_w;
    let cb_w = 18 + bar_w + cb_area_w + 8;
    let no_data_w = 18
        + bar_w
        + 8
        + max_text_width(&area, ["no data".to_string()].into_iter(), &font(TICK_SIZE))
        + 8;
    let cb_w = cb_w.max(no_data_w).min(w / 2);
    let (main, cb) = area.split_horizontally(w - cb_w);

    // the map
    let xe = cell_edges(&h.x_values);
    let ye = cell_edges(&h.y_values);
    let span = |e: &[f64]| match (e.first(), e.last()) {
        (Some(&a), Some(&b)) if a < b => (a, b),
        _ => (0.0, 1.0),
    };
    let (xr, yr) = (span(&xe), span(&ye));
    let (_, mh) = main.dim_in_pixel();
    let y_pre = Axis::new(
        yr.0,
        yr.1,
        false,
        ((mh as f64 - 80.0) / 70.0).clamp(3.0, 10.0) as usize,
    );
    let layout = Layout::new(&main, &y_pre, &h.x_label, !h.y_label.is_empty());
    let (l, r, _, _) = measure_plot(&main, &layout)?;
    let pw = (r - l).max(1.0);
    let x = Axis::new(xr.0, xr.1, false, (pw / 120.0).clamp(3.0, 10.0) as usize);
    let frame = draw_axes(&main, &layout, x, y_pre, &h.y_label)?;
    let abs = absolute(&main);
    let nx = h.x_values.len();
    let mut any_missing = false;
    for (iy, yw) in ye.windows(2).enumerate() {
        for (ix, xw) in xe.windows(2).enumerate() {
            let color = match h.values.get(iy * nx + ix).copied().flatten() {
                Some(v) if v.is_finite() => color_of(v, range),
                _ => {
                    any_missing = true;
                    NO_DATA
                }
            };
            let a = frame.px_u((xw[0], yw[0]));
            let b = frame.px_u((xw[1], yw[1]));
            abs.draw(&Rectangle::new([a, b], color.filled()))
                .map_err(de)?;
        }
    }
    let colors = series_colors(&h.overlay, &OVERLAY_COLORS);
    for (s, &c) in h.overlay.iter().zip(&colors) {
        draw_series(&abs, &frame, s, c)?;
    }
    draw_border(&abs, &frame)?;
    let entries = legend_entries(&h.overlay, &colors);
    draw_legend(&abs, &frame, &entries, &h.overlay, RGBColor(200, 200, 200))?;

    // the colour bar, vertically aligned with the map
    let mut chart = ChartBuilder::on(&cb)
        .margin_top(layout.margin_top)
        .margin_bottom(layout.margin_bottom + layout.x_area)
        .margin_left(18)
        .margin_right(8)
        .right_y_label_area_size(cb_area_w)
        .build_cartesian_2d(Axis::new(0.0, 1.0, false, 2), cb_axis.clone())
        .map_err(de)?;
    let mut mesh = chart.configure_mesh();
    mesh.disable_mesh()
        .disable_x_axis()
        .y_labels(50)
        .label_style(font(TICK_SIZE))
        .axis_desc_style(font(AXIS_LABEL_SIZE))
        .axis_style(BLACK.stroke_width(1));
    mesh.draw().map_err(de)?;
    let (l, b) = chart.backend_coord(&(0.0, range.0));
    let (r, t) = chart.backend_coord(&(1.0, range.1));
    let cb_abs = absolute(&cb);
    for py in t..b {
        let frac = (b - py) as f64 / (b - t).max(1) as f64;
        let c = color_of(range.0 + frac * (range.1 - range.0), range);
        cb_abs
            .draw(&Rectangle::new([(l, py), (r, py + 1)], c.filled()))
            .map_err(de)?;
    }
    cb_abs
        .draw(&Rectangle::new([(l, t), (r, b)], BLACK.stroke_width(1)))
        .map_err(de)?;
    if !h.colorbar_label.is_empty() {
        let (cx, _) = cb.get_base_pixel();
        let (cw, _) = cb.dim_in_pixel();
        // shrinks if longer than the bar
        let size = fit_size(&h.colorbar_label, (b - t).max(1) as u32, AXIS_LABEL_SIZE);
        let style = font(size)
            .transform(FontTransform::Rotate270)
            .pos(Pos::new(HPos::Center, VPos::Bottom));
        text_at(
            &cb_abs,
            &h.colorbar_label,
            &style,
            (cx + cw as i32 - 6, (t + b) / 2),
        )?;
    }
    if any_missing {
        let y = b + 18;
        cb_abs
            .draw(&Rectangle::new([(l, y), (r, y + 20)], NO_DATA.filled()))
            .map_err(de)?;
        cb_abs
            .draw(&Rectangle::new(
                [(l, y), (r, y + 20)],
                BLACK.stroke_width(1),
            ))
            .map_err(de)?;
        text_at(
            &cb_abs,
            "no data",
            &font(TICK_SIZE).pos(Pos::new(HPos::Left, VPos::Center)),
            (r + 8, y + 10),
        )?;
    }
    Ok(())
}

/// Pixel size of a single heat map: [`HEAT_SIZE`], taller by the extra lines of a title that
/// has to be wrapped.
pub(crate) fn heat_size(h: &HeatMap) -> (u32, u32) {
    let extra = title_extra_height(&h.title, HEAT_SIZE.0 - FIGURE_SIDE_MARGINS, TITLE_SIZE);
    (HEAT_SIZE.0, HEAT_SIZE.1 + extra)
}

/// Pixel size of a [`Heatmaps`] figure (taller if its title has to be wrapped).
pub(crate) fn heatmaps_size(h: &Heatmaps) -> (u32, u32) {
    let w = HEATS_CELL_W * h.maps.len().max(1) as u32;
    let title = if h.title.trim().is_empty() {
        0
    } else {
        56 + title_extra_height(&h.title, w - FIGURE_SIDE_MARGINS, TITLE_SIZE)
    };
    (w, HEAT_SIZE.1 + title)
}

/// Draws heat maps side by side under a common title.
pub(crate) fn draw_heatmaps<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    h: &Heatmaps,
) -> DResult {
    let area = titled(area, &h.title, TITLE_SIZE)?;
    if h.maps.is_empty() {
        return Ok(());
    }
    let cells = area.split_evenly((1, h.maps.len()));
    for (cell, map) in cells.iter().zip(&h.maps) {
        draw_heatmap(&cell.margin(4, 4, 4, 4), map, SUBTITLE_SIZE)?;
    }
    Ok(())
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
}

#[cfg(test)]
mod tests {
    use super::super::testutil::{assert_outputs, assert_png, assert_svg_has};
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
        }
    }

    #[test]
    fn heat_map_writes_png_and_svg() {
        let dir = tempfile::tempdir().unwrap();
        let base = dir.path().join("heat");
        let files = save(&Figure::Heat(sample_map("Return map")), &base).unwrap();
        let (png, svg) = assert_outputs(&base, &files);
        assert_png(&png, HEAT_SIZE);
        assert_svg_has(
            &svg,
            &[
                "Return map",
                "leg angle [rad]",
                "stiffness k [kN/m]",
                "eigenvalue |λ|",
                "no data",
                "stable region",
            ],
        );
    }

    #[test]
    fn heat_maps_side_by_side() {
        let h = Heatmaps {
            title: "Two maps".into(),
            maps: vec![sample_map("left map"), sample_map("right map")],
        };
        let size = heatmaps_size(&h);
        assert_eq!(size, (1800, 816));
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

    #[test]
    fn long_heat_map_titles_render_completely() {
        let title = "Return-map eigenvalue over angle of attack and leg stiffness for the \
                     spring-mass model with damping (numerical dynamics, 201 x 201 grid)";
        let dir = tempfile::tempdir().unwrap();
        let map = sample_map(title);
        let size = heat_size(&map);
        assert!(size.1 > HEAT_SIZE.1);
        let base = dir.path().join("heat-long");
        let files = save(&Figure::Heat(map.clone()), &base).unwrap();
        let (png, svg) = assert_outputs(&base, &files);
        assert_png(&png, size);
        let words: Vec<&str> = title.split_whitespace().collect();
        assert_svg_has(&svg, &words);
        let h = Heatmaps {
            title: title.into(),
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
            let files = save(&Figure::Heat(m), &base).unwrap();
            let (png, _) = assert_outputs(&base, &files);
            assert_png(&png, HEAT_SIZE);
        }
        let empty = Heatmaps {
            title: "none".into(),
            maps: vec![],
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
