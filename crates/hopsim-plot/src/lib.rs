//! Plotting layer: turns plain data (point series, value grids) into publication figures,
//! each written atomically as PNG and SVG, and PDF on request. It knows nothing about the
//! physics.
//!
//! A figure is laid out once, on a canvas of pixels at the [`Style`]'s resolution (300 dpi by
//! default) and of its physical size (one journal column, 85 mm wide, by default). Plotters
//! draws it as SVG (sized in mm, the canvas as its view box); the PNG is that SVG rendered
//! by resvg, the PDF that SVG converted by svg2pdf, both with the bundled DejaVu Sans, so
//! the three files show the same figure. Text sizes are set in points: tick labels are
//! 8 pt at font scale 1, and never below 7 pt.
//!
//! Layout is plotters' own: titles are drawn with its caption mechanism
//! ([`plotters::prelude::DrawingArea::titled`]), axis labels are its axis descriptions, the
//! legend is its series-label box. This layer adds what plotters lacks: the tick engine (our
//! axis type implements plotters' `Ranged`), range choice, clipping of out-of-range data,
//! the legend corner that covers the least data, and the colour bar of heat maps.
//!
//! Conventions shared by all figure kinds:
//! - A figure has a short `title` (bold) and an optional `subtitle` (a smaller second line,
//!   for the setting: scenario, parameters). Both are wrapped at word boundaries when wider
//!   than the figure, never cut, and the figure grows to keep its plots' size. They are also
//!   written into the files' metadata: SVG `<title>` / `<desc>`, PNG `Title` / `Description`
//!   text chunks.
//! - Non-finite points are skipped; on a log axis non-positive values are skipped too.
//! - A point `(f64::NAN, f64::NAN)` inside [`Series::points`] means "pen up": the line is split
//!   there into separate polylines (in line charts and in heat-map overlays alike).
//! - Degenerate ranges (empty data, all-equal values, a series constant up to float noise) are
//!   padded, never rejected; only
//!   structurally inconsistent input (e.g. a heat-map grid whose size does not match its values)
//!   is an error.

#![warn(missing_docs)]
// `!(x > 0.0)` is used on purpose: it rejects NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod axis;
mod draw;
mod font;
mod ground;
mod heatmap;
mod lines;
mod output;

use std::path::{Path, PathBuf};

pub use ground::ground_series;
pub use heatmap::{heat_color, mask_outline};
pub use output::{save, save_styled, Formats, Style};

/// Axis scale. `Log` needs positive values; non-positive points are dropped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Scale {
    /// Evenly spaced values.
    #[default]
    Linear,
    /// Evenly spaced decades.
    Log,
}

/// Point marker drawn at every data point of a series.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Marker {
    /// No marker.
    #[default]
    None,
    /// A filled disc.
    FilledCircle,
    /// Stroke only, so it stays distinguishable from [`Marker::FilledCircle`].
    HollowCircle,
    /// A diagonal cross.
    Cross,
}

/// How the points of a series are connected.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LineStyle {
    /// A continuous line.
    #[default]
    Solid,
    /// A dashed line (dash length grows with the width).
    Dashed,
    /// No line: markers only.
    None,
}

/// One data series. `color: None` takes the next colour of the default cycle (Tableau 10).
/// `width` is the line width in pixels (also the stroke of hollow markers).
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend label; empty for none. A label is listed once even if several series carry it.
    pub label: String,
    /// Data points; `(NaN, NaN)` lifts the pen (see the module documentation).
    pub points: Vec<(f64, f64)>,
    /// RGB colour, or `None` for the next colour of the default cycle.
    pub color: Option<(u8, u8, u8)>,
    /// How the points are connected.
    pub line: LineStyle,
    /// The marker drawn at every point.
    pub marker: Marker,
    /// Line width in pixels (also the stroke of hollow markers and crosses).
    pub width: u32,
}

impl Series {
    /// A solid line without markers.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series {
            label: label.into(),
            points,
            color: None,
            line: LineStyle::Solid,
            marker: Marker::None,
            width: 2,
        }
    }

    /// A dashed line without markers.
    pub fn dashed(label: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series {
            line: LineStyle::Dashed,
            ..Series::line(label, points)
        }
    }

    /// Unconnected markers.
    pub fn markers(label: impl Into<String>, points: Vec<(f64, f64)>, marker: Marker) -> Series {
        Series {
            line: LineStyle::None,
            marker,
            ..Series::line(label, points)
        }
    }

    /// Builder-style colour override.
    pub fn with_color(mut self, color: (u8, u8, u8)) -> Series {
        self.color = Some(color);
        self
    }
}

/// A vertical reference line at `x`, dashed across the plot. Each line of a chart gets its own
/// colour, and a labelled one (e.g. "T*") is listed in the legend under its label, so that lines
/// close together stay apart.
#[derive(Clone, Debug, PartialEq)]
pub struct VLine {
    /// Position on the x axis (lines outside the x range are not drawn).
    pub x: f64,
    /// Legend label; empty for none.
    pub label: String,
}

/// An x–y chart of several series.
///
/// `x_range` / `y_range` fix the axis limits (otherwise the data range plus 5 %; when only
/// `x_range` is given the automatic y range uses the points inside it). Data outside the limits
/// are clipped. `equal_aspect` makes one data unit equally long on both axes by widening one
/// range; it applies only when both axes are linear. A legend is drawn when there is more than
/// one series or a labelled reference line; it lists the labelled series (same label listed
/// once), then the labelled reference lines, and is placed in the plot corner covering the
/// least data. If every corner covers data and `y_range` is automatic, the top of the y range
/// is raised to leave a free band for the legend; a legend that still covers data and takes
/// more than a fifth of the plot is drawn as a key below the plot instead.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct LineChart {
    /// Short title (bold).
    pub title: String,
    /// The setting, as a smaller line under the title; empty for none.
    pub subtitle: String,
    /// Description of the x axis.
    pub x_label: String,
    /// Description of the y axis.
    pub y_label: String,
    /// Scale of the x axis.
    pub x_scale: Scale,
    /// Scale of the y axis.
    pub y_scale: Scale,
    /// The data, drawn in order (later series on top).
    pub series: Vec<Series>,
    /// Vertical reference lines.
    pub vlines: Vec<VLine>,
    /// Fixed x limits.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y limits.
    pub y_range: Option<(f64, f64)>,
    /// One data unit equally long on both axes.
    pub equal_aspect: bool,
    /// A square plot at the default height (which then follows the width; with `equal_aspect`
    /// and equal ranges: equal scales). An explicit height keeps the scales equal only.
    pub square: bool,
    /// Smallest half-height of an automatic linear y range around a series that is constant up
    /// to float noise (otherwise 1 % of its value); see the module documentation.
    pub min_y_half_span: Option<f64>,
}

/// Several charts in one figure, laid out row by row on a grid with `columns` columns
/// (`0` is treated as 1). Each panel keeps its own title (and subtitle) as a smaller caption.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Panels {
    /// Short title of the figure (bold).
    pub title: String,
    /// The setting, as a smaller line under the title; empty for none.
    pub subtitle: String,
    /// The charts, row by row.
    pub panels: Vec<LineChart>,
    /// Number of grid columns.
    pub columns: usize,
}

/// A heat map of values on a grid of cell centres, with a colour bar (viridis).
///
/// `x_values` / `y_values` are the cell centres, strictly ascending (non-uniform spacing is
/// fine: cell edges lie half-way between centres; a single centre gets a cell of width 1, or
/// 20 % of its magnitude). `values[iy * nx + ix]`; `None` or a non-finite value is drawn in light
/// grey, keyed under the colour bar as `missing_label` ("no data" when empty). Values outside
/// `value_range` saturate at the ends of the colour scale.
/// Overlay series are clipped to the map; a legend is drawn if any overlay has a label.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct HeatMap {
    /// Short title (bold).
    pub title: String,
    /// The setting, as a smaller line under the title; empty for none.
    pub subtitle: String,
    /// Description of the x axis.
    pub x_label: String,
    /// Description of the y axis.
    pub y_label: String,
    /// Cell centres along x, strictly ascending.
    pub x_values: Vec<f64>,
    /// Cell centres along y, strictly ascending.
    pub y_values: Vec<f64>,
    /// Cell values, row by row (`values[iy * nx + ix]`); `None` for no data.
    pub values: Vec<Option<f64>>,
    /// Description of the colour bar's axis.
    pub colorbar_label: String,
    /// Fixed colour-scale limits (otherwise the range of the finite values).
    pub value_range: Option<(f64, f64)>,
    /// Series drawn over the map (clipped to it).
    pub overlay: Vec<Series>,
    /// What grey cells mean (e.g. "no stable fixed point"); empty for "no data".
    pub missing_label: String,
}

/// Several heat maps side by side, each with its own colour bar.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Heatmaps {
    /// Short title of the figure (bold).
    pub title: String,
    /// The setting, as a smaller line under the title; empty for none.
    pub subtitle: String,
    /// The maps, left to right; each keeps its title as a smaller caption.
    pub maps: Vec<HeatMap>,
}

/// Any figure that [`save`] can write.
#[derive(Clone, Debug, PartialEq)]
pub enum Figure {
    /// One line chart.
    Lines(LineChart),
    /// A grid of line charts.
    Panels(Panels),
    /// One heat map.
    Heat(HeatMap),
    /// Heat maps side by side.
    Heats(Heatmaps),
}

/// Errors of the plotting layer; each names the file concerned.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The figure's data are inconsistent (e.g. a grid whose size does not match its values).
    #[error("cannot plot {}: {message}", .path.display())]
    InvalidData {
        /// The file that was to be written.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Drawing failed.
    #[error("failed to render {}: {message}", .path.display())]
    Render {
        /// The file that was to be written.
        path: PathBuf,
        /// What failed.
        message: String,
    },
    /// Writing the file failed.
    #[error("failed to write {}: {source}", .path.display())]
    Io {
        /// The file that was to be written.
        path: PathBuf,
        /// What failed, with the OS error.
        #[source]
        source: std::io::Error,
    },
}

impl PlotError {
    /// The file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            PlotError::InvalidData { path, .. }
            | PlotError::Render { path, .. }
            | PlotError::Io { path, .. } => path,
        }
    }
}

#[cfg(test)]
pub(crate) mod testutil {
    //! Helpers shared by the figure tests.
    use std::path::{Path, PathBuf};

    /// Checks the PNG signature, the IHDR size and the chunk structure up to IEND.
    pub fn assert_png(path: &Path, size: (u32, u32)) {
        let bytes = std::fs::read(path).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
        assert_eq!(&bytes[12..16], b"IHDR");
        let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        assert_eq!((w, h), size, "{}", path.display());
        let mut pos = 8;
        let mut saw_idat = false;
        loop {
            let len = u32::from_be_bytes(bytes[pos..pos + 4].try_into().unwrap()) as usize;
            let kind = &bytes[pos + 4..pos + 8];
            saw_idat |= kind == b"IDAT";
            pos += 12 + len;
            if kind == b"IEND" {
                break;
            }
            assert!(pos < bytes.len(), "truncated PNG {}", path.display());
        }
        assert!(saw_idat);
        assert_eq!(pos, bytes.len());
    }

    /// Reads the SVG and checks that every text occurs in its drawing (the metadata elements
    /// `<title>` and `<desc>` do not count). Returns the drawing.
    pub fn assert_svg_has(path: &Path, texts: &[&str]) -> String {
        let svg = std::fs::read_to_string(path).unwrap();
        assert!(svg.starts_with("<svg"), "{}", path.display());
        assert!(svg.trim_end().ends_with("</svg>"));
        let drawing = match svg.rfind("</desc>").or_else(|| svg.rfind("</title>")) {
            Some(i) => svg[i..].to_string(),
            None => svg,
        };
        for t in texts {
            assert!(drawing.contains(t), "{} lacks {t:?}", path.display());
        }
        drawing
    }

    /// Pixel size of `fig` in `style`.
    pub fn size_in(fig: &super::Figure, style: &super::Style) -> (u32, u32) {
        super::output::figure_size(fig, style)
    }

    /// Pixel size of `fig` in the default style.
    pub fn size_of(fig: &super::Figure) -> (u32, u32) {
        size_in(fig, &super::Style::default())
    }

    /// Width of a figure in the default style: 85 mm at 300 dpi.
    pub const DEFAULT_W: u32 = 1004;

    /// Checks that `save` returned exactly `base.png` and `base.svg` and that no temporary
    /// (hidden) file is left.
    pub fn assert_outputs(base: &Path, files: &[PathBuf]) -> (PathBuf, PathBuf) {
        let png = PathBuf::from(format!("{}.png", base.display()));
        let svg = PathBuf::from(format!("{}.svg", base.display()));
        assert_eq!(files, &[png.clone(), svg.clone()]);
        assert!(png.is_file() && svg.is_file());
        let dir = base.parent().unwrap();
        for e in std::fs::read_dir(dir).unwrap() {
            let name = e.unwrap().file_name();
            assert!(
                !name.to_string_lossy().starts_with('.'),
                "temp file left: {name:?}"
            );
        }
        (png, svg)
    }
}

#[cfg(test)]
mod examples {
    //! Renders one example of each figure kind for visual inspection:
    //! `PLOT_EXAMPLES_DIR=/tmp/plot-examples cargo test --release --lib plot::examples -- --ignored`
    use super::*;

    #[test]
    #[ignore = "writes example figures to $PLOT_EXAMPLES_DIR for visual inspection"]
    fn render_examples() {
        let dir = PathBuf::from(
            std::env::var("PLOT_EXAMPLES_DIR").unwrap_or_else(|_| "/tmp/plot-examples".into()),
        );
        let (lines, conv) = (hops(), convergence());
        save(&Figure::Lines(lines.clone()), &dir.join("lines")).unwrap();
        save(&Figure::Lines(conv.clone()), &dir.join("log")).unwrap();
        let panels = Panels {
            title: "Panel figure".into(),
            subtitle: "three charts on a grid of two columns".into(),
            panels: vec![lines, conv, orbit()],
            columns: 2,
        };
        save(&Figure::Panels(panels), &dir.join("panels")).unwrap();

        let heat = bowl();
        save(&Figure::Heat(heat.clone()), &dir.join("heat")).unwrap();
        let mut second = heat.clone();
        second.title = "Second map".into();
        second.colorbar_label = "period [s]".into();
        second.value_range = None;
        let heats = Heatmaps {
            title: "Two maps side by side".into(),
            subtitle: String::new(),
            maps: vec![heat, second],
        };
        save(&Figure::Heats(heats), &dir.join("heats")).unwrap();

        // a long subtitle (wrapped) and close vertical lines (told apart in the legend)
        let fig3 = Panels {
            title: "figure3".into(),
            subtitle: "theta and L from the numerical solution at K* = 246.403 against \
                       (18) and (20) (at K = K* and at K = K~ = 250.1); alpha = 0.1, V_X = 1, \
                       V_Y = 0.1; T* = 0.2004, T~c = 0.2037."
                .into(),
            panels: vec![
                close_lines("theta at K = K* = 246.403 against (18) and (20)", 0.0),
                close_lines("L at K = K~ = 250.1", 1.0),
            ],
            columns: 2,
        };
        save(&Figure::Panels(fig3), &dir.join("long-titles")).unwrap();
        let mut seyfarth = close_lines("Centre-of-mass path", 0.5);
        seyfarth.subtitle =
            "seyfarth2002, numerical dynamics, K = 25.48, alpha0 = 68.0 deg from horizontal".into();
        save(&Figure::Lines(seyfarth), &dir.join("long-title")).unwrap();
    }

    /// Three hops: lines (one with a pen-up gap), markers of both kinds, reference lines.
    fn hops() -> LineChart {
        let t: Vec<f64> = (0..=200).map(|i| i as f64 * 0.005).collect();
        let hop = |phase: f64| -> Vec<(f64, f64)> {
            t.iter()
                .map(|&t| (t, 1.0 + 0.1 * (8.0 * t + phase).sin().abs()))
                .collect()
        };
        let mut gap = hop(0.5);
        gap.insert(100, (f64::NAN, f64::NAN));
        let vline = |x: f64, label: &str| VLine {
            x,
            label: label.into(),
        };
        LineChart {
            title: "Centre-of-mass height over three hops".into(),
            x_label: "time t [s]".into(),
            y_label: "height y [m]".into(),
            series: vec![
                Series::line("k = 20 kN/m", hop(0.0)),
                Series::dashed("k = 25 kN/m (pen up at t = 0.5 s)", gap),
                Series::markers(
                    "apex",
                    vec![(0.196, 1.1), (0.589, 1.1), (0.982, 1.1)],
                    Marker::FilledCircle,
                ),
                Series::markers(
                    "touchdown",
                    vec![(0.0, 1.0), (0.393, 1.0), (0.785, 1.0)],
                    Marker::HollowCircle,
                ),
            ],
            vlines: vec![vline(0.3, "T*"), vline(0.7, "2 T*")],
            ..Default::default()
        }
    }

    /// A log-log chart.
    fn convergence() -> LineChart {
        let h: Vec<f64> = (0..12).map(|i| 10f64.powf(-4.0 + i as f64 * 0.3)).collect();
        let curve = |c: f64, p: i32| h.iter().map(|&h| (h, c * h.powi(p))).collect();
        LineChart {
            title: "Step-size convergence".into(),
            x_label: "step size h [s]".into(),
            y_label: "apex error [m]".into(),
            x_scale: Scale::Log,
            y_scale: Scale::Log,
            series: vec![
                Series::line("DOP853", curve(1e3, 8)),
                Series::dashed("h^8", curve(2e3, 8)),
                Series::markers("RK4", curve(10.0, 4), Marker::Cross),
            ],
            ..Default::default()
        }
    }

    /// An ellipse with equal aspect.
    fn orbit() -> LineChart {
        let theta = (0..=100).map(|i| i as f64 * std::f64::consts::TAU / 100.0);
        LineChart {
            title: "Leg trajectory (equal aspect)".into(),
            x_label: "x [m]".into(),
            y_label: "y [m]".into(),
            series: vec![Series::line(
                "foot",
                theta
                    .map(|a| (0.3 * a.cos(), 1.0 + 0.1 * a.sin()))
                    .collect(),
            )],
            equal_aspect: true,
            ..Default::default()
        }
    }

    /// A heat map with missing cells, an outline and a marker.
    fn bowl() -> HeatMap {
        let xs: Vec<f64> = (0..40).map(|i| 60.0 + i as f64 * 0.5).collect();
        let ys: Vec<f64> = (0..30).map(|i| 10.0 + i as f64).collect();
        let mut values = Vec::new();
        for &y in &ys {
            for &x in &xs {
                let v = ((x - 68.0) / 6.0).powi(2) + ((y - 25.0) / 10.0).powi(2);
                values.push(if v > 2.5 { None } else { Some(v) });
            }
        }
        let mask: Vec<bool> = values.iter().map(|v| v.is_some_and(|v| v < 1.0)).collect();
        let outline = mask_outline(&xs, &ys, &mask);
        HeatMap {
            title: "Return-map eigenvalue".into(),
            subtitle: "a made-up bowl, cut off above 2.5".into(),
            x_label: "angle of attack α₀ [deg]".into(),
            y_label: "stiffness k [kN/m]".into(),
            x_values: xs,
            y_values: ys,
            values,
            colorbar_label: "max |λ|".into(),
            value_range: Some((0.0, 2.5)),
            overlay: vec![
                Series::segments("stable (|λ| < 1)", &outline),
                Series::markers("nominal", vec![(68.0, 25.0)], Marker::Cross)
                    .with_color((255, 255, 255)),
            ],
            missing_label: "no stable fixed point".into(),
        }
    }

    /// Two curves with three vertical lines, two of them close together.
    fn close_lines(title: &str, phase: f64) -> LineChart {
        let tt: Vec<f64> = (0..=100).map(|i| 0.18 + i as f64 * 0.0004).collect();
        let wave = |a: f64| {
            tt.iter()
                .map(|&t| (t, a * (60.0 * t + phase).sin()))
                .collect()
        };
        let vline = |x: f64, label: &str| VLine {
            x,
            label: label.into(),
        };
        LineChart {
            title: title.into(),
            x_label: "hop period T [s]".into(),
            y_label: "leg angle θ [rad]".into(),
            series: vec![
                Series::line("numerical", wave(1.0)),
                Series::dashed("(18)", wave(0.9)),
            ],
            vlines: vec![
                vline(0.2004, "T*"),
                vline(0.2037, "T~c (19)"),
                vline(0.2196, "edge"),
            ],
            ..Default::default()
        }
    }
}
