//! Writing figures: PNG and SVG rendering and atomic replacement of the output files.

use std::ffi::OsString;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::draw::{de, DResult, TITLE_SIZE};
use super::heatmap::{draw_heatmap, draw_heatmaps, heat_size, heatmaps_size, validate};
use super::lines::{chart_size, draw_line_chart, draw_panels, panels_size};
use super::{font, Figure, PlotError};

/// Pixel size of a figure (the SVG uses the same size in user units).
fn figure_size(fig: &Figure) -> (u32, u32) {
    match fig {
        Figure::Lines(c) => chart_size(c),
        Figure::Panels(p) => panels_size(p),
        Figure::Heat(h) => heat_size(h),
        Figure::Heats(h) => heatmaps_size(h),
    }
}

fn validate_figure(fig: &Figure) -> Result<(), String> {
    match fig {
        Figure::Lines(_) | Figure::Panels(_) => Ok(()),
        Figure::Heat(h) => validate(h),
        Figure::Heats(hs) => hs.maps.iter().try_for_each(validate),
    }
}

fn draw_figure<DB: DrawingBackend>(fig: &Figure, root: &DrawingArea<DB, Shift>) -> DResult {
    root.fill(&WHITE).map_err(de)?;
    let inner = root.margin(8, 4, 4, 4);
    match fig {
        Figure::Lines(c) => draw_line_chart(&inner, c, TITLE_SIZE)?,
        Figure::Panels(p) => draw_panels(&inner, p)?,
        Figure::Heat(h) => draw_heatmap(&inner, h, TITLE_SIZE)?,
        Figure::Heats(h) => draw_heatmaps(&inner, h)?,
    }
    root.present().map_err(de)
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

fn render_png(fig: &Figure, size: (u32, u32), tmp: &Path) -> DResult {
    guarded(|| {
        // The backend writes the file on `present` (and on drop), before we rename it.
        let root = BitMapBackend::new(tmp, size).into_drawing_area();
        draw_figure(fig, &root)
    })
}

fn render_svg(fig: &Figure, size: (u32, u32)) -> DResult<String> {
    guarded(|| {
        let mut out = String::new();
        {
            let root = SVGBackend::with_string(&mut out, size).into_drawing_area();
            draw_figure(fig, &root)?;
        }
        Ok(out)
    })
}

/// `base` with `.ext` appended (not replacing an existing extension such as `fig.v2`).
fn with_suffix(base: &Path, ext: &str) -> PathBuf {
    let mut s: OsString = base.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

/// A hidden temporary name next to `target`; it keeps the extension because the PNG encoder
/// picks the format from it.
fn temp_path(target: &Path, ext: &str) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    target.with_file_name(format!(".{name}.tmp-{}-{n}.{ext}", std::process::id()))
}

/// Writes `fig` as `base.png` and `base.svg` (`base` is the path without extension) and returns
/// both paths, PNG first.
///
/// Missing parent directories are created. Each file is first rendered to a hidden temporary
/// file in the same directory and then renamed over the target, so a reader never sees a partial
/// figure; on error the temporary files are removed and existing targets are left untouched.
pub fn save(fig: &Figure, base: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let png = with_suffix(base, "png");
    let svg = with_suffix(base, "svg");
    if base.file_name().is_none() {
        return Err(PlotError::InvalidData {
            path: png,
            message: "the output path has no file name".into(),
        });
    }
    validate_figure(fig).map_err(|message| PlotError::InvalidData {
        path: png.clone(),
        message,
    })?;
    if !font::ensure_registered() {
        return Err(PlotError::Render {
            path: png,
            message: "the bundled DejaVu Sans font could not be loaded".into(),
        });
    }
    if let Some(dir) = base.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| PlotError::Io {
            path: png.clone(),
            source,
        })?;
    }
    let size = figure_size(fig);
    let png_tmp = temp_path(&png, "png");
    let svg_tmp = temp_path(&svg, "svg");
    let result = (|| {
        render_png(fig, size, &png_tmp).map_err(|message| PlotError::Render {
            path: png.clone(),
            message,
        })?;
        let text = render_svg(fig, size).map_err(|message| PlotError::Render {
            path: svg.clone(),
            message,
        })?;
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| PlotError::Io { path, source }
        };
        std::fs::write(&svg_tmp, text).map_err(io(&svg))?;
        std::fs::rename(&png_tmp, &png).map_err(io(&png))?;
        std::fs::rename(&svg_tmp, &svg).map_err(io(&svg))?;
        Ok(vec![png.clone(), svg.clone()])
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&png_tmp);
        let _ = std::fs::remove_file(&svg_tmp);
    }
    result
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
        let t = temp_path(Path::new("/a/b/fig.png"), "png");
        assert_eq!(t.parent(), Some(Path::new("/a/b")));
        let name = t.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            name.starts_with(".fig.png.tmp-") && name.ends_with(".png"),
            "{name}"
        );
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
