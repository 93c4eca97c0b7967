//! Writing figures: the figure drawn once by plotters' SVG backend on a canvas of pixels at
//! the style's resolution, then written as SVG (sized in mm, the canvas as its view box), as
//! PNG (that SVG rendered by resvg at one pixel per canvas pixel, with its resolution in the
//! `pHYs` chunk) and as PDF (that SVG converted by svg2pdf, with the text as embedded DejaVu
//! Sans). Each file carries the figure's title and subtitle as metadata and is put on disk with
//! the shared atomic writer [`hopsim_io::export::write_atomic`].

use std::ffi::OsString;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use plotters::coord::Shift;
use plotters::prelude::*;
use resvg::usvg;

use super::draw::{de, sc, with_scale, DResult, FIGURE_HEADER, FIGURE_MARGIN, TICK_SIZE};
use super::heatmap::{draw_heatmap, draw_heatmaps, heat_size, heatmaps_size, validate};
use super::lines::{chart_size, draw_line_chart, draw_panels, panels_size};
use super::{font, Figure, PlotError};
use hopsim_io::export::{write_atomic, ExportError};

/// The files a figure is written as.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Formats {
    /// `BASE.png`.
    pub png: bool,
    /// `BASE.svg`.
    pub svg: bool,
    /// `BASE.pdf`.
    pub pdf: bool,
}

impl Default for Formats {
    /// PNG and SVG. (PDF on request: svg2pdf orders a PDF's font objects differently from
    /// run to run, so a PDF is not byte-identical across runs, unlike the PNG and SVG.)
    fn default() -> Formats {
        Formats {
            png: true,
            svg: true,
            pdf: false,
        }
    }
}

impl Formats {
    /// PNG, SVG and PDF.
    pub fn all() -> Formats {
        Formats {
            png: true,
            svg: true,
            pdf: true,
        }
    }
}

impl std::str::FromStr for Formats {
    type Err = String;

    /// A comma-separated list of `png`, `svg` and `pdf` (at least one).
    fn from_str(s: &str) -> Result<Formats, String> {
        let mut f = Formats {
            png: false,
            svg: false,
            pdf: false,
        };
        for part in s.split(',').map(str::trim) {
            match part.to_ascii_lowercase().as_str() {
                "png" => f.png = true,
                "svg" => f.svg = true,
                "pdf" => f.pdf = true,
                _ => {
                    return Err(format!(
                        "unknown figure format '{}': expected a comma-separated list of png, svg and pdf",
                        hopsim_io::export::cut_text(part)
                    ))
                }
            }
        }
        Ok(f)
    }
}

/// How a figure is sized and written: its physical size, text size, resolution, whether the
/// title is drawn, and the files written.
#[derive(Clone, Debug, PartialEq)]
pub struct Style {
    /// Width in mm (default 85: one journal column).
    pub width_mm: f64,
    /// Height in mm; `None` for the figure kind's default (which grows with its title).
    pub height_mm: Option<f64>,
    /// Factor on every text size, and with it on strokes and spacing (default 1: tick labels
    /// of 8 pt).
    pub font_scale: f64,
    /// Whether the figure's title and subtitle are drawn (they stay in the metadata).
    pub titles: bool,
    /// Resolution of the PNG, in dots per inch (default 300); the layout is made on this grid.
    pub dpi: f64,
    /// The files written.
    pub formats: Formats,
}

impl Default for Style {
    fn default() -> Style {
        Style {
            width_mm: 85.0,
            height_mm: None,
            font_scale: 1.0,
            titles: true,
            dpi: 300.0,
            formats: Formats::default(),
        }
    }
}

/// Size of a design unit (the unit of every size in the layout) at font scale 1, in points.
pub(crate) const DESIGN_UNIT_PT: f64 = 0.5;
/// The SVG `font-size` of a plotters font size (plotters' SVG backend divides by 1.24).
const SVG_FONT_FACTOR: f64 = 1.0 / 1.24;
/// Smallest tick-label size, in points.
pub const MIN_TICK_PT: f64 = 7.0;
/// Accepted figure sizes in mm, and resolutions in dpi.
const MM_RANGE: (f64, f64) = (20.0, 1000.0);
const DPI_RANGE: (f64, f64) = (50.0, 1200.0);

impl Style {
    /// The tick-label size in points.
    pub fn tick_label_pt(&self) -> f64 {
        f64::from(TICK_SIZE) * SVG_FONT_FACTOR * DESIGN_UNIT_PT * self.font_scale
    }

    /// Checks the style; the message names the option (as `--width-mm` etc.) and the
    /// accepted values.
    pub fn validate(&self) -> Result<(), String> {
        let in_range = |v: f64, (lo, hi): (f64, f64)| v.is_finite() && v >= lo && v <= hi;
        if !in_range(self.width_mm, MM_RANGE) {
            return Err(format!(
                "--width-mm: expected a width from {} to {} mm, got {}",
                MM_RANGE.0, MM_RANGE.1, self.width_mm
            ));
        }
        if let Some(h) = self.height_mm {
            if !in_range(h, MM_RANGE) {
                return Err(format!(
                    "--height-mm: expected a height from {} to {} mm, got {h}",
                    MM_RANGE.0, MM_RANGE.1
                ));
            }
        }
        if !in_range(self.dpi, DPI_RANGE) {
            return Err(format!(
                "--dpi: expected a resolution from {} to {} dpi, got {}",
                DPI_RANGE.0, DPI_RANGE.1, self.dpi
            ));
        }
        let min_scale = MIN_TICK_PT / Style::default().tick_label_pt();
        if !(self.font_scale.is_finite() && self.font_scale >= min_scale - 1e-12)
            || self.font_scale > 4.0
        {
            return Err(format!(
                "--font-scale: expected a factor from {min_scale:.3} (tick labels of {MIN_TICK_PT} pt) to 4, got {}",
                self.font_scale
            ));
        }
        if !(self.formats.png || self.formats.svg || self.formats.pdf) {
            return Err("--format: expected at least one of png, svg and pdf".into());
        }
        Ok(())
    }

    /// Canvas pixels per mm.
    fn px_per_mm(&self) -> f64 {
        self.dpi / 25.4
    }

    /// Canvas pixels per design unit.
    fn scale(&self) -> f64 {
        self.dpi / 72.0 * DESIGN_UNIT_PT * self.font_scale
    }

    /// The canvas of a figure in this style (for the layout tests).
    #[cfg(test)]
    pub(crate) fn canvas_for_tests(&self) -> Canvas {
        self.canvas()
    }

    /// The canvas of a figure in this style.
    fn canvas(&self) -> Canvas {
        let px = |mm: f64| ((mm * self.px_per_mm()).round() as u32).max(1);
        Canvas {
            width: px(self.width_mm),
            height: self.height_mm.map(px),
            px_per_mm: self.px_per_mm(),
            font_scale: self.font_scale,
        }
    }
}

/// The pixel grid a figure is laid out on: its width, and its height if given.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Canvas {
    pub width: u32,
    pub height: Option<u32>,
    px_per_mm: f64,
    font_scale: f64,
}

impl Canvas {
    /// A length in mm as pixels.
    pub fn mm(&self, mm: f64) -> u32 {
        (mm * self.px_per_mm).round() as u32
    }

    /// A default body height of `mm` at font scale 1 as pixels, grown in proportion to a
    /// larger font scale, so that the plot keeps its share of the figure beside larger text.
    pub fn body_mm(&self, mm: f64) -> u32 {
        if self.font_scale > 1.0 {
            self.mm(mm * self.font_scale)
        } else {
            self.mm(mm)
        }
    }
}

impl Figure {
    /// Pixel size of the figure on the canvas.
    fn size(&self, cv: &Canvas) -> (u32, u32) {
        match self {
            Figure::Lines(c) => chart_size(c, cv),
            Figure::Panels(p) => panels_size(p, cv),
            Figure::Heat(h) => heat_size(h, cv),
            Figure::Heats(h) => heatmaps_size(h, cv),
        }
    }

    /// The figure's title and subtitle, written into the files' metadata.
    fn caption(&self) -> (&str, &str) {
        match self {
            Figure::Lines(c) => (&c.title, &c.subtitle),
            Figure::Panels(p) => (&p.title, &p.subtitle),
            Figure::Heat(h) => (&h.title, &h.subtitle),
            Figure::Heats(h) => (&h.title, &h.subtitle),
        }
    }

    /// The figure without its title and subtitle (panel and map captions stay).
    fn untitled(&self) -> Figure {
        let mut f = self.clone();
        match &mut f {
            Figure::Lines(c) => (c.title, c.subtitle) = (String::new(), String::new()),
            Figure::Panels(p) => (p.title, p.subtitle) = (String::new(), String::new()),
            Figure::Heat(h) => (h.title, h.subtitle) = (String::new(), String::new()),
            Figure::Heats(h) => (h.title, h.subtitle) = (String::new(), String::new()),
        }
        f
    }

    fn validate(&self) -> Result<(), String> {
        match self {
            Figure::Lines(_) | Figure::Panels(_) => Ok(()),
            Figure::Heat(h) => validate(h),
            Figure::Heats(hs) => hs.maps.iter().try_for_each(validate),
        }
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DResult {
        root.fill(&WHITE).map_err(de)?;
        let (top, side) = FIGURE_MARGIN;
        let inner = root.margin(sc(top), sc(side), sc(side), sc(side));
        match self {
            Figure::Lines(c) => draw_line_chart(&inner, c, FIGURE_HEADER)?,
            Figure::Panels(p) => draw_panels(&inner, p)?,
            Figure::Heat(h) => draw_heatmap(&inner, h, FIGURE_HEADER, Default::default())?,
            Figure::Heats(h) => draw_heatmaps(&inner, h)?,
        }
        root.present().map_err(de)
    }
}

/// Pixel size of `fig` laid out in `style` (titles as the style says).
#[cfg(test)]
pub(crate) fn figure_size(fig: &Figure, style: &Style) -> (u32, u32) {
    let shown = if style.titles {
        fig.clone()
    } else {
        fig.untitled()
    };
    with_scale(style.scale(), || shown.size(&style.canvas()))
}

/// Runs a renderer, turning an unexpected panic inside the drawing library into an error.
fn guarded<T>(f: impl FnOnce() -> DResult<T>) -> DResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(p) => {
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            Err(format!("drawing failed: {msg}"))
        }
    }
}

/// A figure drawn on its canvas: the SVG body (everything inside the root element), its
/// pixel size and the style.
struct Drawn {
    body: String,
    size: (u32, u32),
    dpi: f64,
    /// The size in mm the style asked for (`None`: from the pixels).
    mm: (Option<f64>, Option<f64>),
}

impl Drawn {
    /// The SVG document, its root sized in `width` and `height` (e.g. `85mm`).
    fn document(&self, width: &str, height: &str, caption: (&str, &str)) -> String {
        let (w, h) = self.size;
        let mut out = format!(
            "<svg width=\"{width}\" height=\"{height}\" viewBox=\"0 0 {w} {h}\" xmlns=\"http://www.w3.org/2000/svg\">"
        );
        for (tag, text) in [("title", caption.0), ("desc", caption.1)] {
            if !text.trim().is_empty() {
                out.push_str(&format!("\n<{tag}>{}</{tag}>", xml_escape(text.trim())));
            }
        }
        out.push_str(&self.body);
        out
    }

    /// The SVG file: sized in mm.
    fn svg(&self, caption: (&str, &str)) -> String {
        let mm = |given: Option<f64>, px: u32| {
            fmt_mm(given.unwrap_or_else(|| f64::from(px) / self.dpi * 25.4))
        };
        let (w, h) = (mm(self.mm.0, self.size.0), mm(self.mm.1, self.size.1));
        self.document(&w, &h, caption)
    }
}

/// A length in mm for an SVG attribute: at most four decimals, no trailing zeros.
fn fmt_mm(mm: f64) -> String {
    let s = format!("{mm:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    format!("{s}mm")
}

/// Draws `fig` with plotters' SVG backend on a canvas `size` pixels large.
fn draw_svg(fig: &Figure, size: (u32, u32), dpi: f64) -> DResult<Drawn> {
    let mut out = String::new();
    guarded(|| {
        let root = SVGBackend::with_string(&mut out, size).into_drawing_area();
        fig.draw(&root)
    })?;
    // plotters' own root element is replaced by ours (sized in mm, with metadata)
    let body = match out.find('>') {
        Some(i) if out.starts_with("<svg") => out[i + 1..].to_string(),
        _ => return Err("unexpected SVG from the drawing library".into()),
    };
    Ok(Drawn {
        body,
        size,
        dpi,
        mm: (None, None),
    })
}

/// The font database of the PNG and PDF: the bundled DejaVu Sans (regular and bold), also
/// as the generic `sans-serif` family plotters writes.
fn fontdb() -> Arc<usvg::fontdb::Database> {
    static DB: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(dejavu::sans::regular().to_vec());
        db.load_font_data(dejavu::sans::bold().to_vec());
        db.set_sans_serif_family(font::PDF_FAMILY);
        Arc::new(db)
    })
    .clone()
}

/// Parses an SVG document with the bundled fonts.
fn parse_svg(svg: &str) -> DResult<usvg::Tree> {
    let opts = usvg::Options {
        font_family: font::PDF_FAMILY.to_string(),
        fontdb: fontdb(),
        ..Default::default()
    };
    usvg::Tree::from_str(svg, &opts).map_err(|e| format!("SVG not readable: {e}"))
}

/// The figure as PNG bytes: the SVG rendered at one pixel per canvas pixel.
fn render_png(d: &Drawn, caption: (&str, &str)) -> DResult<Vec<u8>> {
    let (w, h) = d.size;
    let doc = d.document(&w.to_string(), &h.to_string(), ("", ""));
    let tree = parse_svg(&doc)?;
    let mut pixmap =
        resvg::tiny_skia::Pixmap::new(w, h).ok_or_else(|| format!("no {w}x{h} image"))?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    guarded(|| {
        resvg::render(
            &tree,
            resvg::tiny_skia::Transform::identity(),
            &mut pixmap.as_mut(),
        );
        Ok(())
    })?;
    // opaque (white background): premultiplied RGBA is plain RGBA
    let rgb: Vec<u8> = pixmap
        .data()
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    encode_png(&rgb, (w, h), d.dpi, caption)
}

/// The figure as PDF bytes: the SVG (sized in mm) converted, text as embedded fonts.
fn render_pdf(svg: &str) -> DResult<Vec<u8>> {
    let tree = parse_svg(svg)?;
    // usvg reads mm at 96 px per inch: the same for the page gives the size in mm
    let page = svg2pdf::PageOptions { dpi: 96.0 };
    guarded(|| {
        svg2pdf::to_pdf(&tree, svg2pdf::ConversionOptions::default(), page)
            .map_err(|e| format!("PDF conversion failed: {e:?}"))
    })
}

/// Encodes an RGB buffer as PNG, with the resolution (`pHYs`) and the title and subtitle as
/// the standard `Title` and `Description` text chunks (`tEXt` if Latin-1, else UTF-8 `iTXt`).
fn encode_png(
    rgb: &[u8],
    (w, h): (u32, u32),
    dpi: f64,
    (title, subtitle): (&str, &str),
) -> DResult<Vec<u8>> {
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let per_metre = (dpi / 0.0254).round() as u32;
    enc.set_pixel_dims(Some(png::PixelDimensions {
        xppu: per_metre,
        yppu: per_metre,
        unit: png::Unit::Meter,
    }));
    for (key, text) in [("Title", title), ("Description", subtitle)] {
        let text = text.trim();
        if text.is_empty() {
            continue;
        }
        if text.chars().all(|c| u32::from(c) <= 0xff) {
            enc.add_text_chunk(key.into(), text.into())
        } else {
            enc.add_itxt_chunk(key.into(), text.into())
        }
        .map_err(de)?;
    }
    let mut writer = enc.write_header().map_err(de)?;
    writer.write_image_data(rgb).map_err(de)?;
    writer.finish().map_err(de)?;
    Ok(out)
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// `base` with `.ext` appended (not replacing an existing extension such as `fig.v2`).
fn with_suffix(base: &Path, ext: &str) -> PathBuf {
    let mut s: OsString = base.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

/// The plotting layer's error for a failed write of `path`.
fn write_error(path: &Path, e: ExportError) -> PlotError {
    let source = match e {
        ExportError::Io { action, source, .. } => {
            std::io::Error::new(source.kind(), format!("{action}: {source}"))
        }
        other => std::io::Error::other(other.to_string()),
    };
    PlotError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `fig` in the default [`Style`] (85 mm wide, PNG and SVG); see [`save_styled`].
pub fn save(fig: &Figure, base: &Path) -> Result<Vec<PathBuf>, PlotError> {
    save_styled(fig, base, &Style::default())
}

/// Writes `fig` as `base.png`, `base.svg` and `base.pdf` (those of `style.formats`; `base` is
/// the path without extension) and returns their paths in that order.
///
/// Missing parent directories are created. Every file is rendered in memory first and then
/// written with [`write_atomic`] (a temporary file, fsync'd, renamed over the target), so a
/// reader never sees a partial figure; on error no temporary file is left and an existing
/// target is left untouched.
pub fn save_styled(fig: &Figure, base: &Path, style: &Style) -> Result<Vec<PathBuf>, PlotError> {
    let png = with_suffix(base, "png");
    let svg = with_suffix(base, "svg");
    let pdf = with_suffix(base, "pdf");
    let first = if style.formats.png {
        png.clone()
    } else if style.formats.svg {
        svg.clone()
    } else {
        pdf.clone()
    };
    if base.file_name().is_none() {
        return Err(PlotError::InvalidData {
            path: first,
            message: "the output path has no file name".into(),
        });
    }
    let invalid = |message| PlotError::InvalidData {
        path: first.clone(),
        message,
    };
    style.validate().map_err(invalid)?;
    fig.validate().map_err(invalid)?;
    if !font::ensure_registered() {
        return Err(PlotError::Render {
            path: first,
            message: "the bundled DejaVu Sans font could not be loaded".into(),
        });
    }
    let render_error = |path: &Path| {
        let path = path.to_path_buf();
        move |message| PlotError::Render { path, message }
    };
    let caption = fig.caption();
    let shown = if style.titles {
        fig.clone()
    } else {
        fig.untitled()
    };
    let drawn = with_scale(style.scale(), || {
        let size = shown.size(&style.canvas());
        draw_svg(&shown, size, style.dpi)
    })
    .map_err(render_error(&first))?;
    let drawn = Drawn {
        mm: (Some(style.width_mm), style.height_mm),
        ..drawn
    };
    let svg_text = drawn.svg(caption);
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    if style.formats.png {
        let bytes = render_png(&drawn, caption).map_err(render_error(&png))?;
        files.push((png, bytes));
    }
    if style.formats.svg {
        files.push((svg, svg_text.clone().into_bytes()));
    }
    if style.formats.pdf {
        let bytes = render_pdf(&svg_text).map_err(render_error(&pdf))?;
        files.push((pdf, bytes));
    }
    if let Some(dir) = base.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| PlotError::Io {
            path: files[0].0.clone(),
            source,
        })?;
    }
    for (path, bytes) in &files {
        write_atomic(path, bytes).map_err(|e| write_error(path, e))?;
    }
    Ok(files.into_iter().map(|(p, _)| p).collect())
}

#[cfg(test)]
mod tests {
    use super::super::*;
    use super::*;

    #[test]
    fn suffix_is_appended() {
        assert_eq!(
            with_suffix(Path::new("out/fig.v2"), "png"),
            PathBuf::from("out/fig.v2.png")
        );
    }

    /// The text chunks of a PNG as `(type, keyword, text)`, read independently of the encoder.
    fn png_text_chunks(bytes: &[u8]) -> Vec<(String, String, String)> {
        let mut out = Vec::new();
        let mut pos = 8;
        while pos + 8 <= bytes.len() {
            let len = u32::from_be_bytes(bytes[pos..pos + 4].try_into().unwrap()) as usize;
            let kind = String::from_utf8_lossy(&bytes[pos + 4..pos + 8]).into_owned();
            let data = &bytes[pos + 8..pos + 8 + len];
            if kind == "tEXt" || kind == "iTXt" {
                let nul = data.iter().position(|&b| b == 0).unwrap();
                let key = String::from_utf8_lossy(&data[..nul]).into_owned();
                let text = if kind == "tEXt" {
                    data[nul + 1..].iter().map(|&b| b as char).collect()
                } else {
                    // compression flag, method, then empty language tag and translated keyword
                    let rest = &data[nul + 3..];
                    let a = rest.iter().position(|&b| b == 0).unwrap();
                    let rest = &rest[a + 1..];
                    let b = rest.iter().position(|&b| b == 0).unwrap();
                    String::from_utf8(rest[b + 1..].to_vec()).unwrap()
                };
                out.push((kind, key, text));
            }
            pos += 12 + len;
        }
        out
    }

    #[test]
    fn title_and_subtitle_go_into_the_metadata() {
        let dir = tempfile::tempdir().unwrap();
        let chart = LineChart {
            title: "Centre-of-mass path".into(),
            subtitle: "seyfarth2002, K = 25.48, alpha0 = 68.0 deg, max |λ| < 1 & T > 0".into(),
            ..Default::default()
        };
        let base = dir.path().join("meta");
        let files = save(&Figure::Lines(chart), &base).unwrap();
        let png = std::fs::read(&files[0]).unwrap();
        assert_eq!(
            png_text_chunks(&png),
            vec![
                ("tEXt".into(), "Title".into(), "Centre-of-mass path".into()),
                (
                    "iTXt".into(),
                    "Description".into(),
                    "seyfarth2002, K = 25.48, alpha0 = 68.0 deg, max |λ| < 1 & T > 0".into()
                ),
            ]
        );
        let svg = std::fs::read_to_string(&files[1]).unwrap();
        let head = &svg[..svg.find("<desc>").unwrap() + 100];
        assert!(svg.starts_with("<svg"), "{head}");
        assert!(
            svg.contains("\n<title>Centre-of-mass path</title>\n<desc>"),
            "{head}"
        );
        assert!(
            svg.contains("<desc>seyfarth2002, K = 25.48, alpha0 = 68.0 deg, max |λ| &lt; 1 &amp; T &gt; 0</desc>"),
            "{head}"
        );
        // no metadata for an untitled figure
        let files = save(&Figure::Lines(LineChart::default()), &base).unwrap();
        assert!(png_text_chunks(&std::fs::read(&files[0]).unwrap()).is_empty());
        let svg = std::fs::read_to_string(&files[1]).unwrap();
        assert!(!svg.contains("<title>") && !svg.contains("<desc>"));
    }

    fn chart() -> LineChart {
        LineChart {
            title: "Apex height per step".into(),
            subtitle: "a setting".into(),
            x_label: "step".into(),
            y_label: "apex height (m)".into(),
            series: vec![Series::line("a", vec![(0.0, 1.0), (1.0, 2.0)])],
            ..Default::default()
        }
    }

    fn png_size(bytes: &[u8]) -> (u32, u32) {
        let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        (w, h)
    }

    #[test]
    fn sizes_come_from_mm_and_dpi_and_every_format_is_written() {
        let dir = tempfile::tempdir().unwrap();
        let style = Style {
            width_mm: 120.0,
            height_mm: Some(60.0),
            dpi: 200.0,
            formats: Formats::all(),
            ..Style::default()
        };
        let files = save_styled(&Figure::Lines(chart()), &dir.path().join("f"), &style).unwrap();
        assert_eq!(files.len(), 3);
        let png = std::fs::read(&files[0]).unwrap();
        // 120 mm and 60 mm at 200 dpi
        assert_eq!(png_size(&png), (945, 472));
        let svg = std::fs::read_to_string(&files[1]).unwrap();
        assert!(
            svg.starts_with(r#"<svg width="120mm" height="60mm" viewBox="0 0 945 472""#),
            "{}",
            &svg[..120]
        );
        let pdf = std::fs::read(&files[2]).unwrap();
        assert!(pdf.starts_with(b"%PDF-"));
        let text = String::from_utf8_lossy(&pdf);
        assert!(text.contains("DejaVuSans"), "the font is embedded");
        // the page is 120 x 60 mm: 340.16 x 170.08 pt
        let mb = text.find("/MediaBox").expect("a media box");
        let nums: Vec<f64> = text[mb + 9..]
            .trim_start_matches([' ', '['])
            .split([' ', ']'])
            .take(4)
            .map(|v| v.parse().unwrap())
            .collect();
        assert!(
            (nums[2] - 340.157).abs() < 0.1 && (nums[3] - 170.079).abs() < 0.1,
            "{nums:?}"
        );
        // the default: 85 mm at 300 dpi, height from the kind
        let files = save(&Figure::Lines(chart()), &dir.path().join("d")).unwrap();
        assert_eq!(png_size(&std::fs::read(&files[0]).unwrap()).0, 1004);
    }

    #[test]
    fn tick_labels_are_at_least_7_pt_at_the_chosen_size() {
        let dir = tempfile::tempdir().unwrap();
        for (scale, width) in [(1.0, 85.0), (0.875, 170.0), (1.5, 60.0)] {
            let style = Style {
                width_mm: width,
                font_scale: scale,
                ..Style::default()
            };
            let files =
                save_styled(&Figure::Lines(chart()), &dir.path().join("t"), &style).unwrap();
            let svg = std::fs::read_to_string(&files[1]).unwrap();
            let vb_w: f64 = svg
                .split("viewBox=\"0 0 ")
                .nth(1)
                .unwrap()
                .split(' ')
                .next()
                .unwrap()
                .parse()
                .unwrap();
            let pt_per_unit = width / 25.4 * 72.0 / vb_w;
            // the smallest font-size in the drawing, in points
            let smallest = svg
                .split("font-size=\"")
                .skip(1)
                .map(|r| r.split('"').next().unwrap().parse::<f64>().unwrap())
                .fold(f64::INFINITY, f64::min)
                * pt_per_unit;
            assert!(smallest >= 7.0 - 1e-9, "{scale} {width}: {smallest} pt");
            assert!((style.tick_label_pt() - 8.0645 * scale).abs() < 1e-3);
        }
        let small = Style {
            font_scale: 0.8,
            ..Style::default()
        };
        let err = small.validate().unwrap_err();
        assert!(
            err.contains("--font-scale") && err.contains("7 pt"),
            "{err}"
        );
        for bad in [
            Style {
                width_mm: 5.0,
                ..Style::default()
            },
            Style {
                height_mm: Some(f64::NAN),
                ..Style::default()
            },
            Style {
                dpi: 10.0,
                ..Style::default()
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
    }

    #[test]
    fn formats_parse_and_select_the_files() {
        assert_eq!("png,svg,pdf".parse::<Formats>().unwrap(), Formats::all());
        assert_eq!("png,svg".parse::<Formats>().unwrap(), Formats::default());
        let f: Formats = " PDF ".parse().unwrap();
        assert!(f.pdf && !f.png && !f.svg);
        assert!("png,jpeg"
            .parse::<Formats>()
            .unwrap_err()
            .contains("'jpeg'"));
        let dir = tempfile::tempdir().unwrap();
        let style = Style {
            formats: f,
            ..Style::default()
        };
        let files = save_styled(&Figure::Lines(chart()), &dir.path().join("only"), &style).unwrap();
        assert_eq!(files, vec![dir.path().join("only.pdf")]);
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn no_title_leaves_the_title_out_of_the_drawing_only() {
        let dir = tempfile::tempdir().unwrap();
        let style = Style {
            titles: false,
            ..Style::default()
        };
        let files = save_styled(&Figure::Lines(chart()), &dir.path().join("n"), &style).unwrap();
        let svg = std::fs::read_to_string(&files[1]).unwrap();
        let drawing = &svg[svg.find("</desc>").unwrap()..];
        assert!(!drawing.contains("Apex height per step") && drawing.contains("apex height (m)"));
        assert!(svg.contains("<title>Apex height per step</title>"));
        let titled = super::figure_size(&Figure::Lines(chart()), &Style::default());
        let untitled = super::figure_size(&Figure::Lines(chart()), &style);
        assert!(untitled.1 + 60 < titled.1, "{titled:?} {untitled:?}");
    }

    #[test]
    fn creates_missing_directories() {
        let dir = tempfile::tempdir().unwrap();
        let base = dir.path().join("a/b/chart");
        let files = save(&Figure::Lines(LineChart::default()), &base).unwrap();
        assert!(files.iter().all(|f| f.is_file()));
    }

    #[test]
    fn write_failure_is_reported_with_the_file_and_leaves_no_temp() {
        // (the PNG target is written first, so the SVG is not attempted)
        let dir = tempfile::tempdir().unwrap();
        // a directory in the way of the PNG target makes the final rename fail
        let base = dir.path().join("blocked");
        std::fs::create_dir(dir.path().join("blocked.png")).unwrap();
        std::fs::write(dir.path().join("blocked.png/keep"), "x").unwrap();
        let err = save(&Figure::Lines(LineChart::default()), &base).unwrap_err();
        assert!(matches!(err, PlotError::Io { .. }), "{err}");
        assert!(err.to_string().contains("blocked.png"), "{err}");
        let names: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, vec!["blocked.png".to_string()]);
        let err = save(&Figure::Lines(LineChart::default()), Path::new("/")).unwrap_err();
        assert!(matches!(err, PlotError::InvalidData { .. }));
    }
}
