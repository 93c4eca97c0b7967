//! Plotting layer: turns plain data (point series, value grids) into publication figures,
//! each written atomically as both PNG and SVG. It knows nothing about the physics.
//!
//! Conventions shared by all figure kinds:
//! - Non-finite points are skipped; on a log axis non-positive values are skipped too.
//! - A point `(f64::NAN, f64::NAN)` inside [`Series::points`] means "pen up": the line is split
//!   there into separate polylines (in line charts and in heat-map overlays alike).
//! - Text is never cut: titles too wide for their figure or panel are wrapped onto a second line
//!   at a word boundary (the figure grows to make room for a wrapped figure title) and shrink
//!   only if two lines do not fit; long axis labels are wrapped (x) or shrunk (y) likewise.
//! - Degenerate ranges (empty data, all-equal values) are padded, never rejected; only
//!   structurally inconsistent input (e.g. a heat-map grid whose size does not match its values)
//!   is an error.

mod axis;
mod draw;
mod font;
mod heatmap;
mod lines;
mod output;

use std::path::{Path, PathBuf};

pub use heatmap::mask_outline;
pub use output::save;

/// Axis scale. `Log` needs positive values; non-positive points are dropped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Scale {
    #[default]
    Linear,
    Log,
}

/// Point marker drawn at every data point of a series.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Marker {
    #[default]
    None,
    FilledCircle,
    /// Stroke only, so it stays distinguishable from [`Marker::FilledCircle`].
    HollowCircle,
    Cross,
}

/// How the points of a series are connected.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LineStyle {
    #[default]
    Solid,
    Dashed,
    None,
}

/// One data series. `color: None` takes the next colour of the default cycle (Tableau 10).
/// `width` is the line width in pixels (also the stroke of hollow markers).
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub label: String,
    /// Data points; `(NaN, NaN)` lifts the pen (see the module documentation).
    pub points: Vec<(f64, f64)>,
    pub color: Option<(u8, u8, u8)>,
    pub line: LineStyle,
    pub marker: Marker,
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

/// A vertical reference line at `x` (dashed), labelled just above the plot frame (e.g. "T*").
/// Labels that would overlap (lines closer than a label width apart) are stacked on separate
/// rows above the frame; the chart reserves the height they need.
#[derive(Clone, Debug, PartialEq)]
pub struct VLine {
    pub x: f64,
    pub label: String,
}

/// An x–y chart of several series.
///
/// `x_range` / `y_range` fix the axis limits (otherwise the data range plus 5 %; when only
/// `x_range` is given the automatic y range uses the points inside it). Data outside the limits
/// are clipped. `equal_aspect` makes one data unit equally long on both axes by widening one
/// range; it applies only when both axes are linear. A legend is drawn when there is more than
/// one series; it lists the labelled series (same label listed once) and is placed in the plot
/// corner covering the least data. If every corner covers data and `y_range` is automatic, the
/// top of the y range is raised to leave a free band for the legend.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct LineChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_scale: Scale,
    pub y_scale: Scale,
    pub series: Vec<Series>,
    pub vlines: Vec<VLine>,
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    pub equal_aspect: bool,
}

/// Several charts in one figure, laid out row by row on a grid with `columns` columns
/// (`0` is treated as 1). Each panel keeps its own title as a sub-caption.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Panels {
    pub title: String,
    pub panels: Vec<LineChart>,
    pub columns: usize,
}

/// A heat map of values on a grid of cell centres, with a colour bar (viridis).
///
/// `x_values` / `y_values` are the cell centres, strictly ascending (non-uniform spacing is
/// fine: cell edges lie half-way between centres; a single centre gets a cell of width 1, or
/// 20 % of its magnitude). `values[iy * nx + ix]`; `None` or a non-finite value is drawn in light
/// grey ("no data"). Values outside `value_range` saturate at the ends of the colour scale.
/// Overlay series are clipped to the map; a legend is drawn if any overlay has a label.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct HeatMap {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_values: Vec<f64>,
    pub y_values: Vec<f64>,
    pub values: Vec<Option<f64>>,
    pub colorbar_label: String,
    pub value_range: Option<(f64, f64)>,
    pub overlay: Vec<Series>,
}

/// Several heat maps side by side, each with its own colour bar.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Heatmaps {
    pub title: String,
    pub maps: Vec<HeatMap>,
}

/// Any figure that [`save`] can write.
#[derive(Clone, Debug, PartialEq)]
pub enum Figure {
    Lines(LineChart),
    Panels(Panels),
    Heat(HeatMap),
    Heats(Heatmaps),
}

/// Errors of the plotting layer; each names the file concerned.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("cannot plot {}: {message}", .path.display())]
    InvalidData { path: PathBuf, message: String },
    #[error("failed to render {}: {message}", .path.display())]
    Render { path: PathBuf, message: String },
    #[error("failed to write {}: {source}", .path.display())]
    Io {
        path: PathBuf,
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

    /// Reads the SVG and checks that every text occurs in it.
    pub fn assert_svg_has(path: &Path, texts: &[&str]) -> String {
        let svg = std::fs::read_to_string(path).unwrap();
        assert!(svg.starts_with("<svg"), "{}", path.display());
        assert!(svg.trim_end().ends_with("</svg>"));
        for t in texts {
            assert!(svg.contains(t), "{} lacks {t:?}", path.display());
        }
        svg
    }

    /// Checks that `save` returned exactly `base.png` and `base.svg` and that no temp file is left.
    pub fn assert_outputs(base: &Path, files: &[PathBuf]) -> (PathBuf, PathBuf) {
        let png = PathBuf::from(format!("{}.png", base.display()));
        let svg = PathBuf::from(format!("{}.svg", base.display()));
        assert_eq!(files, &[png.clone(), svg.clone()]);
        assert!(png.is_file() && svg.is_file());
        let dir = base.parent().unwrap();
        for e in std::fs::read_dir(dir).unwrap() {
            let name = e.unwrap().file_name();
            assert!(
                !name.to_string_lossy().contains(".tmp-"),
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
        let t: Vec<f64> = (0..=200).map(|i| i as f64 * 0.005).collect();
        let hop = |phase: f64| -> Vec<(f64, f64)> {
            t.iter()
                .map(|&t| (t, 1.0 + 0.1 * (8.0 * t + phase).sin().abs()))
                .collect()
        };
        let mut gap = hop(0.5);
        gap.insert(100, (f64::NAN, f64::NAN));
        let lines = LineChart {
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
            vlines: vec![
                VLine {
                    x: 0.3,
                    label: "T*".into(),
                },
                VLine {
                    x: 0.7,
                    label: "2 T*".into(),
                },
            ],
            ..Default::default()
        };
        save(&Figure::Lines(lines.clone()), &dir.join("lines")).unwrap();

        let h: Vec<f64> = (0..12).map(|i| 10f64.powf(-4.0 + i as f64 * 0.3)).collect();
        let conv = LineChart {
            title: "Step-size convergence".into(),
            x_label: "step size h [s]".into(),
            y_label: "apex error [m]".into(),
            x_scale: Scale::Log,
            y_scale: Scale::Log,
            series: vec![
                Series::line("DOP853", h.iter().map(|&h| (h, 1e3 * h.powi(8))).collect()),
                Series::dashed("h^8", h.iter().map(|&h| (h, 2e3 * h.powi(8))).collect()),
                Series::markers(
                    "RK4",
                    h.iter().map(|&h| (h, 10.0 * h.powi(4))).collect(),
                    Marker::Cross,
                ),
            ],
            ..Default::default()
        };
        let theta: Vec<f64> = (0..=100)
            .map(|i| i as f64 * std::f64::consts::TAU / 100.0)
            .collect();
        let orbit = LineChart {
            title: "Leg trajectory (equal aspect)".into(),
            x_label: "x [m]".into(),
            y_label: "y [m]".into(),
            series: vec![Series::line(
                "foot",
                theta
                    .iter()
                    .map(|&a| (0.3 * a.cos(), 1.0 + 0.1 * a.sin()))
                    .collect(),
            )],
            equal_aspect: true,
            ..Default::default()
        };
        let panels = Panels {
            title: "Panel figure".into(),
            panels: vec![lines, conv.clone(), orbit],
            columns: 2,
        };
        save(&Figure::Panels(panels), &dir.join("panels")).unwrap();
        save(&Figure::Lines(conv), &dir.join("log")).unwrap();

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
        let heat = HeatMap {
            title: "Return-map eigenvalue".into(),
            x_label: "angle of attack α₀ [deg]".into(),
            y_label: "stiffness k [kN/m]".into(),
            x_values: xs,
            y_values: ys,
            values,
            colorbar_label: "max |λ|".into(),
            value_range: Some((0.0, 2.5)),
            overlay: vec![
                Series::segments("stable (|λ| < 1)", &mask_outline_from(&mask)),
                Series::markers("nominal", vec![(68.0, 25.0)], Marker::Cross)
                    .with_color((255, 255, 255)),
            ],
        };
        save(&Figure::Heat(heat.clone()), &dir.join("heat")).unwrap();
        let mut second = heat.clone();
        second.title = "Second map".into();
        second.colorbar_label = "period [s]".into();
        second.value_range = None;
        let heats = Heatmaps {
            title: "Two maps side by side".into(),
            maps: vec![heat, second],
        };
        save(&Figure::Heats(heats), &dir.join("heats")).unwrap();

        // long titles (wrapped onto two lines) and labels of close vertical lines (staggered)
        let tt: Vec<f64> = (0..=100).map(|i| 0.18 + i as f64 * 0.0004).collect();
        let close = |title: &str, phase: f64| LineChart {
            title: title.into(),
            x_label: "hop period T [s]".into(),
            y_label: "leg angle θ [rad]".into(),
            series: vec![
                Series::line(
                    "numerical",
                    tt.iter().map(|&t| (t, (60.0 * t + phase).sin())).collect(),
                ),
                Series::dashed(
                    "(18)",
                    tt.iter()
                        .map(|&t| (t, 0.9 * (60.0 * t + phase).sin()))
                        .collect(),
                ),
            ],
            vlines: vec![
                VLine {
                    x: 0.2004,
                    label: "T*".into(),
                },
                VLine {
                    x: 0.2037,
                    label: "T~c (19)".into(),
                },
                VLine {
                    x: 0.2196,
                    label: "edge".into(),
                },
            ],
            ..Default::default()
        };
        let fig3 = Panels {
            title: "figure3: theta and L from the numerical solution at K* = 246.403 against \
                    (18) and (20) (at K = K* and at K = K~ = 250.1); alpha = 0.1, V_X = 1, \
                    V_Y = 0.1; T* = 0.2004, T~c = 0.2037."
                .into(),
            panels: vec![
                close("theta at K = K* = 246.403 against (18) and (20)", 0.0),
                close("L at K = K~ = 250.1", 1.0),
            ],
            columns: 2,
        };
        save(&Figure::Panels(fig3), &dir.join("long-titles")).unwrap();
        let mut seyfarth = close(
            "seyfarth2002: centre-of-mass path (numerical dynamics, K = 25.48, alpha0 = 68.0 deg)",
            0.5,
        );
        seyfarth.x_label = "horizontal position of the centre of mass x [m] in the world frame, \
                            measured from the first touchdown of the leg"
            .into();
        save(&Figure::Lines(seyfarth), &dir.join("long-title")).unwrap();

        fn mask_outline_from(mask: &[bool]) -> Vec<[(f64, f64); 2]> {
            let xs: Vec<f64> = (0..40).map(|i| 60.0 + i as f64 * 0.5).collect();
            let ys: Vec<f64> = (0..30).map(|i| 10.0 + i as f64).collect();
            mask_outline(&xs, &ys, mask)
        }
    }
}
