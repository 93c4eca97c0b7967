//! Writing figures: rendering to PNG (plotters' bitmap backend drawing into a buffer, encoded
//! in memory) and to SVG (plotters' SVG backend drawing into a string), each with the figure's
//! title and subtitle as metadata, then put on disk with the shared atomic writer
//! [`crate::export::write_atomic`].

use std::ffi::OsString;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::draw::{de, DResult, FIGURE_HEADER, FIGURE_MARGIN};
use super::heatmap::{draw_heatmap, draw_heatmaps, heat_size, heatmaps_size, validate};
use super::lines::{chart_size, draw_line_chart, draw_panels, panels_size};
use super::{font, Figure, PlotError};
use crate::export::{write_atomic, ExportError};

impl Figure {
    /// Pixel size of the figure (the SVG uses the same size in user units).
    fn size(&self) -> (u32, u32) {
        match self {
            Figure::Lines(c) => chart_size(c),
            Figure::Panels(p) => panels_size(p),
            Figure::Heat(h) => heat_size(h),
            Figure::Heats(h) => heatmaps_size(h),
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
        let inner = root.margin(top, side, side, side);
        match self {
            Figure::Lines(c) => draw_line_chart(&inner, c, FIGURE_HEADER)?,
            Figure::Panels(p) => draw_panels(&inner, p)?,
            Figure::Heat(h) => draw_heatmap(&inner, h, FIGURE_HEADER)?,
            Figure::Heats(h) => draw_heatmaps(&inner, h)?,
        }
        root.present().map_err(de)
    }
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

/// The figure as PNG bytes.
fn render_png(fig: &Figure) -> DResult<Vec<u8>> {
    let (w, h) = fig.size();
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    guarded(|| {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        fig.draw(&root)
    })?;
    encode_png(&rgb, (w, h), fig.caption())
}

/// Encodes an RGB buffer as PNG, with the title and subtitle as the standard `Title` and
/// `Description` text chunks (`tEXt` if Latin-1, else UTF-8 `iTXt`).
fn encode_png(rgb: &[u8], (w, h): (u32, u32), (title, subtitle): (&str, &str)) -> DResult<Vec<u8>> {
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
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

/// The figure as SVG text, with `<title>` and `<desc>` elements.
fn render_svg(fig: &Figure) -> DResult<String> {
    let mut out = String::new();
    guarded(|| {
        let root = SVGBackend::with_string(&mut out, fig.size()).into_drawing_area();
        fig.draw(&root)
    })?;
    Ok(with_svg_metadata(out, fig.caption()))
}

/// Inserts `<title>` and `<desc>` (when not empty) right after the opening `<svg ...>` tag.
fn with_svg_metadata(svg: String, (title, subtitle): (&str, &str)) -> String {
    let Some(end) = svg.find('>') else {
        return svg;
    };
    let mut meta = String::new();
    for (tag, text) in [("title", title), ("desc", subtitle)] {
        if !text.trim().is_empty() {
            meta.push_str(&format!("\n<{tag}>{}</{tag}>", xml_escape(text.trim())));
        }
    }
    let mut out = svg;
    out.insert_str(end + 1, &meta);
    out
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

/// Writes `fig` as `base.png` and `base.svg` (`base` is the path without extension) and returns
/// both paths, PNG first.
///
/// Missing parent directories are created. Both files are rendered in memory first and then
/// each is written with [`write_atomic`] (a temporary file, fsync'd, renamed over the target),
/// so a reader never sees a partial figure; on error no temporary file is left and an existing
/// target is left untouched.
pub fn save(fig: &Figure, base: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let png = with_suffix(base, "png");
    let svg = with_suffix(base, "svg");
    if base.file_name().is_none() {
        return Err(PlotError::InvalidData {
            path: png,
            message: "the output path has no file name".into(),
        });
    }
    fig.validate().map_err(|message| PlotError::InvalidData {
        path: png.clone(),
        message,
    })?;
    if !font::ensure_registered() {
        return Err(PlotError::Render {
            path: png,
            message: "the bundled DejaVu Sans font could not be loaded".into(),
        });
    }
    let render_error = |path: &Path| {
        let path = path.to_path_buf();
        move |message| PlotError::Render { path, message }
    };
    let png_bytes = render_png(fig).map_err(render_error(&png))?;
    let svg_text = render_svg(fig).map_err(render_error(&svg))?;
    if let Some(dir) = base.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| PlotError::Io {
            path: png.clone(),
            source,
        })?;
    }
    write_atomic(&png, &png_bytes).map_err(|e| write_error(&png, e))?;
    write_atomic(&svg, svg_text.as_bytes()).map_err(|e| write_error(&svg, e))?;
    Ok(vec![png, svg])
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
