//! Bytes out: tables encoded as CSV, JSON or Parquet, one file per format behind one
//! [`TableEncoder`] trait ([`csv`], [`json`], [`parquet`]), and the file system ([`files`]:
//! input files, atomic writes, staged result sets and their locks).
//!
//! Encoders return bytes; [`write_atomic`] puts them on disk so that a reader never sees a
//! half-written file and a failed write leaves an existing file untouched.

pub use hopsim_core::table::fmt_f64;
pub use hopsim_core::text::{cut_text, fmt_num, MAX_QUOTED_CHARS};

pub mod csv;
pub mod files;
pub mod json;
#[cfg(feature = "parquet")]
pub mod parquet;

pub use self::csv::*;
pub use self::files::*;
pub use self::json::*;

use hopsim_core::table::{RecordError, Table};
use std::io;
use std::path::{Path, PathBuf};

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
    Csv(#[from] ::csv::Error),
    /// A row is not a flat record.
    #[error("{0}")]
    Record(#[from] RecordError),
    /// The JSON encoder failed.
    #[error("JSON encoding failed: {0}")]
    Json(#[from] serde_json::Error),
    /// The Parquet encoder or decoder failed.
    #[error("Parquet: {0}")]
    Parquet(String),
}

impl ExportError {
    /// Whether this is a file-system error of kind `NotFound` (a folder removed under us).
    pub fn is_not_found(&self) -> bool {
        matches!(self, ExportError::Io { source, .. } if source.kind() == io::ErrorKind::NotFound)
    }
}

pub(crate) fn io_err<'a>(
    path: &'a Path,
    action: &'static str,
) -> impl FnOnce(io::Error) -> ExportError + 'a {
    move |source| ExportError::Io {
        path: path.to_path_buf(),
        action,
        source,
    }
}

hopsim_core::choice! {
    /// The format of a table file.
    pub enum TableFormat: "format" {
        /// Comma-separated text.
        Csv = "csv": "CSV text (the default)",
        /// Apache Parquet, typed columns.
        Parquet = "parquet": "Apache Parquet with typed columns (for big sweeps; pandas, polars, pyarrow)",
    }
}

/// A table encoder fed chunk by chunk: the same bytes as the whole table encoded at once,
/// without holding its rows as values.
pub trait TableEncoder {
    /// Appends the rows of `chunk`, whose columns must be the encoder's.
    fn push(&mut self, chunk: &Table) -> Result<(), ExportError>;

    /// The encoded bytes of every row pushed.
    fn finish(self: Box<Self>) -> Result<Vec<u8>, ExportError>;
}

impl TableEncoder for CsvBuilder {
    fn push(&mut self, chunk: &Table) -> Result<(), ExportError> {
        CsvBuilder::push(self, chunk)
    }

    fn finish(self: Box<Self>) -> Result<Vec<u8>, ExportError> {
        CsvBuilder::finish(*self)
    }
}

#[cfg(feature = "parquet")]
impl TableEncoder for parquet::ColumnStore {
    fn push(&mut self, chunk: &Table) -> Result<(), ExportError> {
        parquet::ColumnStore::push(self, chunk)
    }

    fn finish(self: Box<Self>) -> Result<Vec<u8>, ExportError> {
        self.bytes()
    }
}

impl TableFormat {
    /// The file name extension of the format.
    pub fn extension(self) -> &'static str {
        self.name()
    }

    /// An encoder of a table with the columns `columns` in this format.
    pub fn encoder(
        self,
        columns: &[std::borrow::Cow<'static, str>],
    ) -> Result<Box<dyn TableEncoder>, ExportError> {
        match self {
            TableFormat::Csv => Ok(Box::new(CsvBuilder::new(columns)?)),
            #[cfg(feature = "parquet")]
            TableFormat::Parquet => Ok(Box::new(parquet::ColumnStore::new(columns))),
            #[cfg(not(feature = "parquet"))]
            TableFormat::Parquet => Err(ExportError::Parquet(
                "this build has no Parquet support (feature `parquet`)".into(),
            )),
        }
    }

    /// The bytes of the whole table `t` in this format.
    pub fn encode(self, t: &Table) -> Result<Vec<u8>, ExportError> {
        let mut e = self.encoder(&t.columns)?;
        e.push(t)?;
        e.finish()
    }
}

/// The Parquet bytes of a typed table (see [`parquet::table_bytes`]).
#[cfg(feature = "parquet")]
pub fn parquet_table(t: &Table) -> Result<Vec<u8>, ExportError> {
    parquet::table_bytes(t)
}

/// The Parquet bytes of the parts of a sharded table put together (see [`parquet::concat`]).
#[cfg(feature = "parquet")]
pub fn parquet_concat(parts: &[(&Path, &[u8], usize)]) -> Result<Vec<u8>, ExportError> {
    parquet::concat(parts)
}

#[cfg(test)]
mod tests {
    use super::files::parent_dir;
    use super::*;
    use hopsim_core::table::Value;
    use serde::Serialize;
    use std::fs;

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[derive(Serialize, Default)]
    struct Rec {
        a: f64,
        b: Option<f64>,
        name: String,
        ok: bool,
    }

    #[test]
    fn streamed_csv_rows_are_the_bytes_of_csv_records() {
        let rows: Vec<Rec> = (0..500)
            .map(|i| Rec {
                a: i as f64 / 7.0 * if i % 3 == 0 { 1e-9 } else { 1.0 },
                b: (i % 4 != 0).then_some(i as f64 * 1e17),
                name: ["plain", "with, comma", "quote \" in", ""][i % 4].to_string(),
                ok: i % 2 == 0,
            })
            .collect();
        let mut w = CsvRecordWriter::new::<Rec>(Vec::new()).unwrap();
        for r in &rows {
            w.write(r).unwrap();
        }
        assert_eq!(w.rows(), 500);
        assert_eq!(w.finish().unwrap(), csv_records(&rows).unwrap());
        // No rows: the header alone, as csv_records writes it.
        let w = CsvRecordWriter::new::<Rec>(Vec::new()).unwrap();
        assert_eq!(w.finish().unwrap(), csv_records::<Rec>(&[]).unwrap());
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
    fn an_output_folder_is_removed_only_when_no_run_uses_it() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        // Another run's staging folder or a file: kept.
        prepare_dir(&out).unwrap();
        let staging = create_staging(&out).unwrap();
        assert!(!remove_unused_dir(&out));
        assert!(staging.is_dir());
        fs::remove_dir(&staging).unwrap();
        fs::write(out.join("steps.csv"), "x").unwrap();
        assert!(!remove_unused_dir(&out));
        fs::remove_file(out.join("steps.csv")).unwrap();
        // Unused: removed, and the lock taken for the check is not left behind.
        assert!(remove_unused_dir(&out));
        assert!(!out.exists());
        assert!(!remove_unused_dir(&out));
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

    /// A table whose column types show only in its later rows: `n` is empty, then an
    /// integer; `x` a float, then empty and infinite; `why` empty, then text.
    fn mixed_table(rows: usize) -> Table {
        let mut t = Table::new(["n", "x", "ok", "why"]);
        for i in 0..rows {
            t.rows.push(vec![
                if i < rows / 2 {
                    Value::Empty
                } else {
                    Value::Int(i as u64)
                },
                match i % 3 {
                    0 => Value::Float(i as f64 / 7.0),
                    1 => Value::Empty,
                    _ => Value::Float(f64::INFINITY),
                },
                Value::Bool(i % 2 == 0),
                if i % 5 == 4 {
                    Value::Text(format!("reason {}", i % 3).into())
                } else {
                    Value::Empty
                },
            ]);
        }
        t
    }

    fn chunks(t: &Table, size: usize) -> Vec<Table> {
        t.rows
            .chunks(size)
            .map(|rows| Table {
                columns: t.columns.clone(),
                rows: rows.to_vec(),
            })
            .collect()
    }

    #[test]
    fn csv_built_in_chunks_equals_the_whole_table() {
        let t = mixed_table(23);
        let mut b = CsvBuilder::new(&t.columns).unwrap();
        for c in chunks(&t, 4) {
            b.push(&c).unwrap();
        }
        assert_eq!(b.finish().unwrap(), csv_table(&t).unwrap());
        // A chunk with other columns is refused.
        let mut b = CsvBuilder::new(&t.columns).unwrap();
        assert!(b.push(&Table::new(["n"])).is_err());
    }

    #[cfg(feature = "parquet")]
    #[test]
    fn parquet_built_in_chunks_equals_the_whole_table() {
        use super::parquet::{read_table, ColumnStore};
        let t = mixed_table(23);
        let mut store = ColumnStore::new(&t.columns);
        for c in chunks(&t, 4) {
            store.push(&c).unwrap();
        }
        assert_eq!(store.rows(), 23);
        let bytes = store.bytes().unwrap();
        assert_eq!(bytes, parquet_table(&t).unwrap());
        // The types come from every chunk: `n` is INT64 although its first chunks are empty,
        // `why` text although most of it is empty; infinities are nulls.
        let back = read_table(&bytes).unwrap();
        assert_eq!(back.rows[22][0], Value::SignedInt(22));
        assert_eq!(back.rows[0][0], Value::Empty);
        assert_eq!(back.rows[4][3], Value::Text("reason 1".into()));
        assert_eq!(back.rows[2][1], Value::Empty);
        assert_eq!(back.rows[3][1], Value::Float(3.0 / 7.0));
        assert_eq!(back.rows[1][2], Value::Bool(false));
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
