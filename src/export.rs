//! Bytes out: CSV and JSON encoding, float formatting, output directories and atomic writes.
//!
//! Encoders return bytes; [`write_atomic`] puts them on disk so that a reader never sees a
//! half-written file and a failed write leaves an existing file untouched.

pub use crate::table::fmt_f64;

use crate::table::{RecordError, Table, Value};
use serde::Serialize;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Why an export failed. File-system errors name the path and carry the OS error.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// A file-system operation on `path` failed.
    #[error("{}: {action}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// What was being done, e.g. "cannot create directory".
        action: &'static str,
        /// The OS error.
        source: io::Error,
    },
    /// The output directory exists but is not a directory.
    #[error("{}: cannot use as output directory: it exists and is not a directory", path.display())]
    NotADirectory {
        /// The path given as the output directory.
        path: PathBuf,
    },
    /// A CSV row does not have as many fields as the header.
    #[error("CSV row {row} has {got} fields, the header has {expected}")]
    CsvShape {
        /// The row, 1-based.
        row: usize,
        /// Its number of fields.
        got: usize,
        /// The header's.
        expected: usize,
    },
    /// The CSV encoder failed.
    #[error("CSV encoding failed: {0}")]
    Csv(#[from] csv::Error),
    /// A row is not a flat record.
    #[error("{0}")]
    Record(#[from] RecordError),
    /// The JSON encoder failed.
    #[error("JSON encoding failed: {0}")]
    Json(#[from] serde_json::Error),
}

fn io_err<'a>(path: &'a Path, action: &'static str) -> impl FnOnce(io::Error) -> ExportError + 'a {
    move |source| ExportError::Io {
        path: path.to_path_buf(),
        action,
        source,
    }
}

/// The directory a path lives in (`.` for a bare file name).
fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// A fresh name in `dir` for a temporary file next to `target` (unique within the process and
/// across processes).
fn temp_path(dir: &Path, target: &Path, tag: &str) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let stem = target
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    dir.join(format!(".{stem}.{tag}.{}.{n}", std::process::id()))
}

/// Write `bytes` to `path` atomically: a temporary file in the same directory, fsync'd, then
/// renamed over `path`. On any error the temporary file is removed and the target is untouched.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ExportError> {
    let dir = parent_dir(path);
    let tmp = temp_path(dir, path, "tmp");
    let mut file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)
        .map_err(io_err(path, "cannot create a temporary file next to it"))?;
    let written = file
        .write_all(bytes)
        .and_then(|_| file.sync_all())
        .map_err(io_err(path, "cannot write"));
    drop(file);
    let result =
        written.and_then(|_| fs::rename(&tmp, path).map_err(io_err(path, "cannot replace")));
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
        return result;
    }
    // Make the rename durable; not every platform lets a directory be opened and synced.
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Create the output directory (and parents) or fail with a clear error naming it (it exists
/// as a file, permission denied, ...); then check it is writable by creating and removing a
/// probe file.
pub fn prepare_dir(dir: &Path) -> Result<(), ExportError> {
    if dir.exists() && !dir.is_dir() {
        return Err(ExportError::NotADirectory {
            path: dir.to_path_buf(),
        });
    }
    fs::create_dir_all(dir).map_err(|source| {
        if dir.exists() && !dir.is_dir() {
            ExportError::NotADirectory {
                path: dir.to_path_buf(),
            }
        } else {
            ExportError::Io {
                path: dir.to_path_buf(),
                action: "cannot create directory",
                source,
            }
        }
    })?;
    let probe = temp_path(dir, Path::new("hopsim-write-probe"), "probe");
    let created = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .and_then(|mut f| f.write_all(b"probe"));
    let removed = fs::remove_file(&probe);
    created.map_err(io_err(dir, "directory is not writable"))?;
    removed.map_err(io_err(
        dir,
        "cannot remove the write probe from the directory",
    ))
}

/// CSV bytes of a typed table (RFC 4180 quoting, `\n` line ends), each value written by
/// [`Value::to_field`] (the one float format). Every row must have as many fields as the
/// header.
pub fn csv_table(t: &Table) -> Result<Vec<u8>, ExportError> {
    if let Some((i, r)) = t
        .rows
        .iter()
        .enumerate()
        .find(|(_, r)| r.len() != t.columns.len())
    {
        return Err(ExportError::CsvShape {
            row: i + 1,
            got: r.len(),
            expected: t.columns.len(),
        });
    }
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    w.write_record(t.columns.iter().map(|c| c.as_bytes()))?;
    for r in &t.rows {
        for v in r {
            w.write_field(v.to_field().as_bytes())?;
        }
        w.write_record(None::<&[u8]>)?;
    }
    w.into_inner()
        .map_err(|e| ExportError::Csv(csv::Error::from(e.into_error())))
}

/// CSV bytes of records (`#[derive(Serialize, Default)]` structs): one column per field.
pub fn csv_records<T: Serialize + Default>(rows: &[T]) -> Result<Vec<u8>, ExportError> {
    csv_table(&Table::from_records(rows)?)
}

/// CSV bytes from a header and rows of typed values.
pub fn csv_bytes(header: &[&str], rows: &[Vec<Value>]) -> Result<Vec<u8>, ExportError> {
    let mut t = Table::new(header.iter().map(|h| h.to_string()));
    t.rows = rows.to_vec();
    csv_table(&t)
}

/// Pretty JSON bytes of any `Serialize` value, with a trailing newline (floats round-trip;
/// NaN and infinities become `null`).
pub fn json_bytes<T: serde::Serialize + ?Sized>(value: &T) -> Result<Vec<u8>, ExportError> {
    let mut bytes = serde_json::to_vec_pretty(value)?;
    bytes.push(b'\n');
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn write_atomic_creates_and_replaces_without_leftovers() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.csv");
        write_atomic(&target, b"first\n").unwrap();
        assert_eq!(fs::read(&target).unwrap(), b"first\n");
        write_atomic(&target, b"second\n").unwrap();
        assert_eq!(fs::read(&target).unwrap(), b"second\n");
        write_atomic(&target, b"").unwrap();
        assert_eq!(fs::read(&target).unwrap(), b"");
        assert_eq!(entries(dir.path()), ["out.csv"]);
    }

    #[test]
    fn write_atomic_into_a_file_fails_cleanly() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("not_a_dir");
        fs::write(&file, b"old contents").unwrap();
        let target = file.join("out.csv");
        let e = write_atomic(&target, b"new").unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains(&*target.to_string_lossy()), "{msg}");
        assert!(matches!(e, ExportError::Io { .. }), "{msg}");
        assert_eq!(fs::read(&file).unwrap(), b"old contents");
        assert_eq!(entries(dir.path()), ["not_a_dir"]);
    }

    #[test]
    fn failed_rename_removes_the_temporary_file() {
        // The target is a non-empty directory: the temporary file is written, the rename fails.
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("taken");
        fs::create_dir(&target).unwrap();
        fs::write(target.join("inside"), b"keep").unwrap();
        let e = write_atomic(&target, b"new").unwrap_err();
        assert!(e.to_string().contains("cannot replace"), "{e}");
        assert_eq!(entries(dir.path()), ["taken"]);
        assert_eq!(fs::read(target.join("inside")).unwrap(), b"keep");
    }

    #[test]
    fn write_atomic_to_a_bare_file_name_uses_the_current_directory() {
        assert_eq!(parent_dir(Path::new("out.csv")), Path::new("."));
        assert_eq!(parent_dir(Path::new("a/out.csv")), Path::new("a"));
    }

    #[test]
    fn prepare_dir_creates_parents_and_leaves_no_probe() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("a").join("b");
        prepare_dir(&out).unwrap();
        assert!(out.is_dir());
        assert!(entries(&out).is_empty());
        prepare_dir(&out).unwrap();
    }

    #[test]
    fn prepare_dir_on_a_file_names_it() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("output");
        fs::write(&file, b"x").unwrap();
        let msg = prepare_dir(&file).unwrap_err().to_string();
        assert!(msg.contains(&*file.to_string_lossy()), "{msg}");
        assert!(msg.contains("not a directory"), "{msg}");
        let below = file.join("sub");
        let msg = prepare_dir(&below).unwrap_err().to_string();
        assert!(msg.contains(&*below.to_string_lossy()), "{msg}");
        assert!(msg.contains("cannot create directory"), "{msg}");
    }

    #[test]
    fn csv_quotes_fields_and_checks_row_lengths() {
        let rows = vec![
            vec![Value::Int(1), Value::from("a,b")],
            vec![Value::Float(f64::NAN), Value::from("say \"hi\"")],
        ];
        let bytes = csv_bytes(&["step", "note"], &rows).unwrap();
        assert_eq!(
            String::from_utf8(bytes).unwrap(),
            "step,note\n1,\"a,b\"\n,\"say \"\"hi\"\"\"\n"
        );
        assert_eq!(csv_bytes(&["x"], &[]).unwrap(), b"x\n");
        let e = csv_bytes(
            &["a", "b"],
            &[vec![Value::Int(1), Value::Int(2)], vec![Value::Int(1)]],
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "CSV row 2 has 1 fields, the header has 2");
    }

    #[test]
    fn json_is_pretty_with_trailing_newline_and_round_trips() {
        #[derive(serde::Serialize)]
        struct S {
            x: f64,
            y: Option<f64>,
        }
        let x = 0.1 + 0.2;
        let bytes = json_bytes(&S { x, y: None }).unwrap();
        let text = String::from_utf8(bytes).unwrap();
        assert!(text.ends_with("}\n"), "{text}");
        assert!(text.contains("\n  \"x\": "), "{text}");
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["x"].as_f64(), Some(x));
        assert!(v["y"].is_null());
        assert_eq!(json_bytes(&[1, 2]).unwrap(), b"[\n  1,\n  2\n]\n");
    }

    #[test]
    fn floats_round_trip_and_non_finite_are_empty() {
        assert_eq!(fmt_f64(1.0), "1");
        assert_eq!(fmt_f64(0.1), "0.1");
        assert_eq!(fmt_f64(-2.5), "-2.5");
        assert_eq!(fmt_f64(0.0), "0");
        assert_eq!(fmt_f64(1e-5), "0.00001");
        assert_eq!(fmt_f64(3.2e-13), "3.2e-13");
        assert_eq!(fmt_f64(1e300), "1e300");
        assert_eq!(fmt_f64(f64::NAN), "");
        assert_eq!(fmt_f64(f64::INFINITY), "");
        assert_eq!(fmt_f64(f64::NEG_INFINITY), "");
        assert_eq!(Value::from(None::<f64>).to_field(), "");
        assert_eq!(Value::from(Some(0.25)).to_field(), "0.25");
        assert_eq!(Value::from(Some(f64::NAN)).to_field(), "");
        let mut x = 0.1f64;
        for v in [
            0.1 + 0.2,
            1.0 / 3.0,
            std::f64::consts::PI,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            -f64::MAX,
            123_456_789.123_456_79,
            9.999_999_999_999_998e15,
            1e16,
        ] {
            assert_eq!(
                fmt_f64(v).parse::<f64>().unwrap().to_bits(),
                v.to_bits(),
                "{v}"
            );
        }
        // Negative zero is written as plain 0 (the same value, no stray sign in tables).
        assert_eq!(fmt_f64(-0.0), "0");
        for _ in 0..2000 {
            x = (x * 7.31 + 0.123).fract() * 10f64.powi((x * 1000.0) as i32 % 40 - 20);
            let s = fmt_f64(x);
            assert_eq!(s.parse::<f64>().unwrap(), x, "{s}");
            assert!(s.len() <= 24, "{s}");
        }
    }
}
