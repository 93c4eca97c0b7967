//! Bytes out: CSV and JSON encoding, output directories and atomic writes.
//!
//! Encoders return bytes; [`write_atomic`] puts them on disk so that a reader never sees a
//! half-written file and a failed write leaves an existing file untouched.

pub use hopsim_core::table::fmt_f64;

pub use hopsim_core::text::{cut_text, fmt_num, MAX_QUOTED_CHARS};

use hopsim_core::table::{RecordError, Table, Value};
use serde::Serialize;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Largest input file (scenario, athletes) read, in bytes: 10 MB.
pub const MAX_INPUT_BYTES: u64 = 10 * 1024 * 1024;

/// Reads an input file (a scenario, an athletes file) as UTF-8 text, refusing what is not a
/// regular file (a FIFO would block, `/dev/zero` never ends) and files over
/// [`MAX_INPUT_BYTES`]; the errors are `InvalidInput` I/O errors saying so.
pub fn read_input(path: &Path) -> io::Result<String> {
    use std::io::Read;
    let meta = fs::metadata(path)?;
    let ft = meta.file_type();
    if !ft.is_file() {
        let what = if ft.is_dir() {
            "a directory"
        } else if is_fifo(&ft) {
            "a FIFO (named pipe)"
        } else {
            "a special file"
        };
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("expected a regular file, got {what}"),
        ));
    }
    let too_big = || {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "the file is larger than {} MB, the limit for an input file",
                MAX_INPUT_BYTES / (1024 * 1024)
            ),
        )
    };
    if meta.len() > MAX_INPUT_BYTES {
        return Err(too_big());
    }
    // The file may have changed since: read at most one byte more than the limit.
    let mut bytes = Vec::new();
    File::open(path)?
        .take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(too_big());
    }
    String::from_utf8(bytes).map_err(|e| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!(
                "stream did not contain valid UTF-8 (byte {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

#[cfg(unix)]
fn is_fifo(ft: &fs::FileType) -> bool {
    std::os::unix::fs::FileTypeExt::is_fifo(ft)
}

#[cfg(not(unix))]
fn is_fifo(_: &fs::FileType) -> bool {
    false
}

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

/// Prefix of the staging folder a command writes its files into before they are moved into the
/// output folder together ([`create_staging`], [`commit_staging`]).
pub const STAGING_PREFIX: &str = ".hopsim-staging";
/// Name of the lock folder held while a result set is moved into place.
pub const LOCK_NAME: &str = ".hopsim-lock";

/// Creates a fresh staging folder inside `dir` (which must exist) for a result set:
/// `dir/.hopsim-staging.<pid>.<n>`.
pub fn create_staging(dir: &Path) -> Result<PathBuf, ExportError> {
    let staging = dir.join(format!(
        "{STAGING_PREFIX}.{}.{}",
        std::process::id(),
        unique()
    ));
    fs::create_dir(&staging).map_err(io_err(dir, "cannot create a staging folder in it"))?;
    Ok(staging)
}

fn unique() -> u64 {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    COUNTER.fetch_add(1, Ordering::Relaxed)
}

/// Moves every file of `staging` into `dir` (replacing files of the same name) while holding
/// `dir`'s lock, so that two runs into one folder leave one complete set, then removes
/// `staging`. Returns the files' new paths.
pub fn commit_staging(staging: &Path, dir: &Path) -> Result<Vec<PathBuf>, ExportError> {
    let mut names: Vec<_> = fs::read_dir(staging)
        .map_err(io_err(staging, "cannot list the staging folder"))?
        .filter_map(|e| e.ok())
        .filter(|e| e.file_type().map(|t| t.is_file()).unwrap_or(false))
        .map(|e| e.file_name())
        .collect();
    names.sort();
    let _lock = DirLock::acquire(dir)?;
    let mut moved = Vec::with_capacity(names.len());
    for name in names {
        let to = dir.join(&name);
        fs::rename(staging.join(&name), &to).map_err(io_err(&to, "cannot move into place"))?;
        moved.push(to);
    }
    fs::remove_dir_all(staging).map_err(io_err(staging, "cannot remove the staging folder"))?;
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(moved)
}

/// Whether the process `pid` may still be running (on systems without `/proc`, always).
fn process_alive(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.is_dir() || proc.join(pid.to_string()).exists() || pid == std::process::id()
}

/// The process id in a name of ours (`.NAME.TAG.PID.N`, `.hopsim-staging.PID.N`, the lock's
/// `owner.PID`), if it is one.
fn our_pid(name: &str) -> Option<u32> {
    if !name.starts_with('.') {
        return None;
    }
    let mut parts = name.rsplit('.');
    let n = parts.next()?;
    let pid = parts.next()?;
    let tag = parts.next()?;
    if n.is_empty() || !n.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let ours = matches!(tag, "tmp" | "probe" | "staging") || name.starts_with(STAGING_PREFIX);
    ours.then(|| pid.parse().ok()).flatten()
}

/// Removes what killed runs of hopsim left in `dir`: temporary files, write probes and staging
/// folders of our own naming whose process is gone. Errors are ignored (another run may be
/// removing the same file).
pub fn remove_stale(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        match our_pid(&name) {
            Some(pid) if !process_alive(pid) => {
                let p = e.path();
                if p.is_dir() {
                    let _ = fs::remove_dir_all(&p);
                } else {
                    let _ = fs::remove_file(&p);
                }
            }
            _ => {}
        }
    }
    // A lock left by a killed run.
    let lock = dir.join(LOCK_NAME);
    if let Some(pid) = DirLock::owner(&lock) {
        if !process_alive(pid) {
            let _ = fs::remove_dir_all(&lock);
        }
    }
}

/// Removes the folder `dir` if no run uses it: while holding its lock, and only when nothing but
/// that lock is in it (no file, no staging folder or write probe of another run). A run that
/// created `dir` and then failed calls this; a run preparing `dir` at the same moment may still
/// see it vanish between creating it and taking its lock, and prepares it again (the
/// `NotFound` of [`DirLock::acquire`]). Returns whether `dir` was removed.
pub fn remove_unused_dir(dir: &Path) -> bool {
    if !dir.is_dir() {
        return false;
    }
    let Ok(lock) = DirLock::acquire(dir) else {
        return false;
    };
    let unused = fs::read_dir(dir)
        .map(|entries| {
            entries
                .flatten()
                .all(|e| e.file_name() == std::ffi::OsStr::new(LOCK_NAME))
        })
        .unwrap_or(false);
    drop(lock);
    // `remove_dir` refuses a folder that another run wrote into since the check.
    unused && fs::remove_dir(dir).is_ok()
}

/// An exclusive lock on an output folder: the folder `dir/.hopsim-lock`, created atomically,
/// holding a file `owner.PID`; removed on drop. A lock whose owner is gone is broken.
pub struct DirLock(PathBuf);

impl DirLock {
    /// Waits (up to 2 minutes) for the lock of `dir`. An error of kind `NotFound` (see
    /// [`ExportError::is_not_found`]) means `dir` itself is gone.
    pub fn acquire(dir: &Path) -> Result<DirLock, ExportError> {
        let lock = dir.join(LOCK_NAME);
        let start = std::time::Instant::now();
        loop {
            match fs::create_dir(&lock) {
                Ok(()) => {
                    let _ = File::create(lock.join(format!("owner.{}", std::process::id())));
                    return Ok(DirLock(lock));
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {
                    if let Some(pid) = DirLock::owner(&lock) {
                        if !process_alive(pid) {
                            let _ = fs::remove_dir_all(&lock);
                            continue;
                        }
                    }
                    if start.elapsed() > std::time::Duration::from_secs(120) {
                        return Err(ExportError::Io {
                            path: lock,
                            action: "another run holds this lock for over 2 minutes",
                            source: io::Error::from(io::ErrorKind::WouldBlock),
                        });
                    }
                    std::thread::sleep(std::time::Duration::from_millis(5));
                }
                Err(e) => return Err(io_err(dir, "cannot lock the output folder")(e)),
            }
        }
    }

    /// The process holding the lock folder `lock`, if it says.
    fn owner(lock: &Path) -> Option<u32> {
        fs::read_dir(lock)
            .ok()?
            .flatten()
            .find_map(|e| e.file_name().to_str()?.strip_prefix("owner.")?.parse().ok())
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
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
    let mut b = CsvBuilder::new(&t.columns)?;
    b.push(t)?;
    b.finish()
}

/// Checks that `chunk` has the columns `columns` and rows as long; `before` rows came first
/// (for the row numbers of the error).
pub(crate) fn check_chunk(
    columns: &[std::borrow::Cow<'static, str>],
    chunk: &Table,
    before: usize,
) -> Result<(), ExportError> {
    if chunk.columns != columns {
        return Err(ExportError::CsvShape {
            row: before + 1,
            got: chunk.columns.len(),
            expected: columns.len(),
        });
    }
    match chunk
        .rows
        .iter()
        .enumerate()
        .find(|(_, r)| r.len() != columns.len())
    {
        Some((i, r)) => Err(ExportError::CsvShape {
            row: before + i + 1,
            got: r.len(),
            expected: columns.len(),
        }),
        None => Ok(()),
    }
}

/// A CSV table written as it is built, into any writer through a buffer: the header, then
/// rows one at a time or a chunk at a time; the same bytes as [`csv_table`] of the whole
/// table, without holding its rows. Into a `Vec<u8>` (the default) it builds the bytes.
pub struct CsvBuilder<W: Write = Vec<u8>> {
    w: csv::Writer<W>,
    columns: Vec<std::borrow::Cow<'static, str>>,
    rows: usize,
}

impl CsvBuilder {
    /// A builder of CSV bytes whose header is `columns`.
    pub fn new(columns: &[std::borrow::Cow<'static, str>]) -> Result<Self, ExportError> {
        Self::into_writer(Vec::new(), columns)
    }
}

impl<W: Write> CsvBuilder<W> {
    /// A builder writing into `out`, whose header is `columns`.
    pub fn into_writer(
        out: W,
        columns: &[std::borrow::Cow<'static, str>],
    ) -> Result<Self, ExportError> {
        let mut w = csv::WriterBuilder::new()
            .terminator(csv::Terminator::Any(b'\n'))
            .buffer_capacity(1 << 16)
            .from_writer(out);
        w.write_record(columns.iter().map(|c| c.as_bytes()))?;
        Ok(Self {
            w,
            columns: columns.to_vec(),
            rows: 0,
        })
    }

    /// Appends one row, which must have one value per column.
    pub fn write_row(&mut self, row: &[Value]) -> Result<(), ExportError> {
        if row.len() != self.columns.len() {
            return Err(ExportError::CsvShape {
                row: self.rows + 1,
                got: row.len(),
                expected: self.columns.len(),
            });
        }
        self.write_checked_row(row)
    }

    /// Appends one row whose length has been checked.
    fn write_checked_row(&mut self, row: &[Value]) -> Result<(), ExportError> {
        for v in row {
            self.w.write_field(v.to_field().as_bytes())?;
        }
        self.w.write_record(None::<&[u8]>)?;
        self.rows += 1;
        Ok(())
    }

    /// Appends the rows of `chunk`, whose columns must be the header's (checked, with every
    /// row's length, before any row is written).
    pub fn push(&mut self, chunk: &Table) -> Result<(), ExportError> {
        check_chunk(&self.columns, chunk, self.rows)?;
        for r in &chunk.rows {
            self.write_checked_row(r)?;
        }
        Ok(())
    }

    /// The number of rows written.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Flushes the buffer and returns the writer (the CSV bytes, for the default writer).
    pub fn finish(self) -> Result<W, ExportError> {
        self.w
            .into_inner()
            .map_err(|e| ExportError::Csv(csv::Error::from(e.into_error())))
    }
}

/// CSV bytes of records (`#[derive(Serialize, Default)]` structs): one column per field.
pub fn csv_records<T: Serialize + Default>(rows: &[T]) -> Result<Vec<u8>, ExportError> {
    csv_table(&Table::from_records(rows)?)
}

/// CSV rows of records written as they come, in the format of [`csv_records`] (the same rows
/// give the same bytes), through a buffer into any writer, so that a long table need not be
/// held in memory. [`CsvRecordWriter::finish`] flushes the buffer.
pub struct CsvRecordWriter<W: Write>(CsvBuilder<W>);

impl<W: Write> CsvRecordWriter<W> {
    /// Writes the header of the record type `T` (its field names, as [`Table::from_records`]
    /// names the columns) to `out`.
    pub fn new<T: Serialize + Default>(out: W) -> Result<Self, ExportError> {
        let columns = hopsim_core::table::record_columns(&T::default())?;
        Ok(CsvRecordWriter(CsvBuilder::into_writer(out, &columns)?))
    }

    /// Writes one record as the next row.
    pub fn write<T: Serialize>(&mut self, row: &T) -> Result<(), ExportError> {
        self.0.write_row(&hopsim_core::table::record_values(row)?)
    }

    /// The number of rows written.
    pub fn rows(&self) -> usize {
        self.0.rows()
    }

    /// Flushes the buffer and returns the writer.
    pub fn finish(self) -> Result<W, ExportError> {
        self.0.finish()
    }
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

/// Parquet encoding of typed tables (feature `parquet`): one row group, uncompressed, every
/// column optional (an empty value is a null), its type from its values: `BOOLEAN` for
/// booleans, `INT64` for integers, `DOUBLE` for floats (and for integers mixed with floats,
/// and for a column with no value at all), UTF-8 `BYTE_ARRAY` for text (and any other mix).
/// The bytes depend on the values only, so the same table gives the same file.
#[cfg(feature = "parquet")]
pub mod parquet {
    use super::ExportError;
    use ::parquet::basic::{LogicalType, Repetition, Type as PhysicalType};
    use ::parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
    use ::parquet::file::properties::WriterProperties;
    use ::parquet::file::reader::FileReader;
    use ::parquet::file::serialized_reader::SerializedFileReader;
    use ::parquet::file::writer::SerializedFileWriter;
    use ::parquet::record::Field;
    use ::parquet::schema::types::Type;
    use hopsim_core::table::{Table, Value};
    use std::borrow::Cow;
    use std::collections::HashMap;
    use std::path::Path;
    use std::sync::Arc;

    /// The Parquet type of a column.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum ColumnType {
        /// `BOOLEAN`.
        Bool,
        /// `INT64`.
        Int,
        /// `DOUBLE`.
        Double,
        /// UTF-8 `BYTE_ARRAY`.
        Text,
    }

    /// The type of a column with these values (see the module's rule).
    pub fn column_type<'a>(values: impl Iterator<Item = &'a Value>) -> ColumnType {
        let (mut b, mut i, mut f, mut t) = (false, false, false, false);
        for v in values {
            match v {
                Value::Bool(_) => b = true,
                Value::Int(_) | Value::SignedInt(_) => i = true,
                Value::Float(_) => f = true,
                Value::Text(_) => t = true,
                Value::Empty => {}
            }
        }
        type_of(b, i, f, t)
    }

    /// The module's rule, from which kinds of value a column holds (booleans, integers,
    /// floats, texts).
    fn type_of(bools: bool, ints: bool, floats: bool, texts: bool) -> ColumnType {
        match (bools, ints, floats, texts) {
            (true, false, false, false) => ColumnType::Bool,
            (false, true, false, false) => ColumnType::Int,
            (false, _, _, false) => ColumnType::Double,
            _ => ColumnType::Text,
        }
    }

    fn err(e: impl std::fmt::Display) -> ExportError {
        ExportError::Parquet(e.to_string())
    }

    /// Parquet bytes of a typed table. Every row must have as many values as the header.
    pub fn table_bytes(t: &Table) -> Result<Vec<u8>, ExportError> {
        let mut store = ColumnStore::new(&t.columns);
        store.push(t)?;
        store.bytes()
    }

    /// A table held column by column in a compact form (a tag byte and eight bytes a value,
    /// texts interned), built chunk by chunk, for tables too large to hold as rows of
    /// [`Value`]s. [`ColumnStore::bytes`] gives the same bytes as [`table_bytes`] of the whole
    /// table (the column types come from all the values).
    #[derive(Debug, Clone, Default)]
    pub struct ColumnStore {
        names: Vec<Cow<'static, str>>,
        columns: Vec<Column>,
        rows: usize,
    }

    #[derive(Debug, Clone, Default)]
    struct Column {
        tags: Vec<u8>,
        bits: Vec<u64>,
        texts: Vec<Box<str>>,
        ids: HashMap<Box<str>, u64>,
    }

    const EMPTY: u8 = 0;
    const FLOAT: u8 = 1;
    const INT: u8 = 2;
    const SIGNED: u8 = 3;
    const BOOL: u8 = 4;
    const TEXT: u8 = 5;

    impl Column {
        fn push(&mut self, v: &Value) {
            let (tag, bits) = match v {
                Value::Empty => (EMPTY, 0),
                Value::Float(x) => (FLOAT, x.to_bits()),
                Value::Int(x) => (INT, *x),
                Value::SignedInt(x) => (SIGNED, *x as u64),
                Value::Bool(b) => (BOOL, u64::from(*b)),
                Value::Text(s) => {
                    let id = match self.ids.get(s.as_ref()) {
                        Some(&id) => id,
                        None => {
                            let id = self.texts.len() as u64;
                            self.texts.push(s.as_ref().into());
                            self.ids.insert(s.as_ref().into(), id);
                            id
                        }
                    };
                    (TEXT, id)
                }
            };
            self.tags.push(tag);
            self.bits.push(bits);
        }

        fn value(&self, row: usize) -> Value {
            let b = self.bits[row];
            match self.tags[row] {
                FLOAT => Value::Float(f64::from_bits(b)),
                INT => Value::Int(b),
                SIGNED => Value::SignedInt(b as i64),
                BOOL => Value::Bool(b != 0),
                TEXT => Value::Text(Cow::Owned(self.texts[b as usize].to_string())),
                _ => Value::Empty,
            }
        }

        fn column_type(&self) -> ColumnType {
            let has = |t: u8| self.tags.contains(&t);
            type_of(has(BOOL), has(INT) || has(SIGNED), has(FLOAT), has(TEXT))
        }
    }

    impl ColumnStore {
        /// An empty store with these columns.
        pub fn new(columns: &[Cow<'static, str>]) -> Self {
            Self {
                names: columns.to_vec(),
                columns: vec![Column::default(); columns.len()],
                rows: 0,
            }
        }

        /// The number of rows pushed.
        pub fn rows(&self) -> usize {
            self.rows
        }

        /// Appends the rows of `chunk`, whose columns must be the store's.
        pub fn push(&mut self, chunk: &Table) -> Result<(), ExportError> {
            super::check_chunk(&self.names, chunk, self.rows)?;
            for r in &chunk.rows {
                for (c, v) in self.columns.iter_mut().zip(r) {
                    c.push(v);
                }
            }
            self.rows += chunk.rows.len();
            Ok(())
        }

        /// The Parquet bytes of the table: one row group, the types of [`column_type`].
        pub fn bytes(&self) -> Result<Vec<u8>, ExportError> {
            let types: Vec<ColumnType> = self.columns.iter().map(Column::column_type).collect();
            let mut fields = Vec::new();
            for (name, ty) in self.names.iter().zip(&types) {
                let (physical, logical) = match ty {
                    ColumnType::Bool => (PhysicalType::BOOLEAN, None),
                    ColumnType::Int => (PhysicalType::INT64, None),
                    ColumnType::Double => (PhysicalType::DOUBLE, None),
                    ColumnType::Text => (PhysicalType::BYTE_ARRAY, Some(LogicalType::String)),
                };
                let field = Type::primitive_type_builder(name, physical)
                    .with_repetition(Repetition::OPTIONAL)
                    .with_logical_type(logical)
                    .build()
                    .map_err(err)?;
                fields.push(Arc::new(field));
            }
            let schema = Type::group_type_builder("schema")
                .with_fields(fields)
                .build()
                .map_err(err)?;
            let props = WriterProperties::builder()
                .set_created_by(format!("hopsim {}", env!("CARGO_PKG_VERSION")))
                .build();
            let mut w = SerializedFileWriter::new(Vec::new(), Arc::new(schema), Arc::new(props))
                .map_err(err)?;
            let mut rg = w.next_row_group().map_err(err)?;
            let mut c = 0;
            while let Some(mut col) = rg.next_column().map_err(err)? {
                let column = &self.columns[c];
                let ty = types[c];
                // A value is present unless empty or, in a DOUBLE column, not finite.
                let present = |row: usize| match column.tags[row] {
                    EMPTY => false,
                    FLOAT if ty == ColumnType::Double => {
                        f64::from_bits(column.bits[row]).is_finite()
                    }
                    _ => true,
                };
                let defs: Vec<i16> = (0..self.rows).map(|r| i16::from(present(r))).collect();
                let rows = (0..self.rows).filter(|&r| present(r));
                match ty {
                    ColumnType::Bool => {
                        let v: Vec<bool> = rows.map(|r| column.bits[r] != 0).collect();
                        col.typed::<BoolType>().write_batch(&v, Some(&defs), None)
                    }
                    ColumnType::Int => {
                        // Only INT and SIGNED values: both are the i64 of their bits.
                        let v: Vec<i64> = rows.map(|r| column.bits[r] as i64).collect();
                        col.typed::<Int64Type>().write_batch(&v, Some(&defs), None)
                    }
                    ColumnType::Double => {
                        let v: Vec<f64> = rows.filter_map(|r| column.value(r).as_f64()).collect();
                        col.typed::<DoubleType>().write_batch(&v, Some(&defs), None)
                    }
                    ColumnType::Text => {
                        let v: Vec<ByteArray> = rows
                            .map(|r| {
                                ByteArray::from(column.value(r).to_field().as_bytes().to_vec())
                            })
                            .collect();
                        col.typed::<ByteArrayType>()
                            .write_batch(&v, Some(&defs), None)
                    }
                }
                .map_err(err)?;
                col.close().map_err(err)?;
                c += 1;
            }
            rg.close().map_err(err)?;
            w.into_inner().map_err(err)
        }
    }

    /// The table in Parquet bytes written by [`table_bytes`]: `DOUBLE` as floats, `INT64` as
    /// signed integers, `BOOLEAN` as booleans, text as text, nulls as empty values.
    pub fn read_table(bytes: &[u8]) -> Result<Table, ExportError> {
        let reader =
            SerializedFileReader::new(bytes::Bytes::copy_from_slice(bytes)).map_err(err)?;
        let schema = reader.metadata().file_metadata().schema_descr();
        let mut t = Table::new(
            schema
                .columns()
                .iter()
                .map(|c| c.name().to_string())
                .collect::<Vec<_>>(),
        );
        for row in reader.get_row_iter(None).map_err(err)? {
            let row = row.map_err(err)?;
            let values = row
                .get_column_iter()
                .map(|(_, f)| match f {
                    Field::Null => Ok(Value::Empty),
                    Field::Bool(b) => Ok(Value::Bool(*b)),
                    Field::Long(x) => Ok(Value::SignedInt(*x)),
                    Field::Double(x) => Ok(Value::Float(*x)),
                    Field::Str(s) => Ok(Value::Text(s.clone().into())),
                    other => Err(err(format!("unexpected value {other}"))),
                })
                .collect::<Result<Vec<_>, _>>()?;
            t.rows.push(values);
        }
        Ok(t)
    }

    /// The Parquet bytes of the table made of the parts' rows in order (the parts of a
    /// sharded table: `(file, bytes, rows)`), after checking that their columns agree and
    /// each has `rows` rows; the same bytes as [`table_bytes`] of the whole table.
    pub fn concat(parts: &[(&Path, &[u8], usize)]) -> Result<Vec<u8>, ExportError> {
        let mut whole: Option<(Table, &Path)> = None;
        for &(file, bytes, rows) in parts {
            let t = read_table(bytes)
                .map_err(|e| ExportError::Parquet(format!("{}: {e}", file.display())))?;
            if t.rows.len() != rows {
                return Err(ExportError::Parquet(format!(
                    "{}: {} rows, expected {rows} (one per cell of its shard): an incomplete part",
                    file.display(),
                    t.rows.len()
                )));
            }
            match &mut whole {
                None => whole = Some((t, file)),
                Some((w, first)) => {
                    if w.columns != t.columns {
                        return Err(ExportError::Parquet(format!(
                            "{}: foreign part: its columns differ from those of {}",
                            file.display(),
                            first.display()
                        )));
                    }
                    w.rows.extend(t.rows);
                }
            }
        }
        table_bytes(&whole.map(|(t, _)| t).unwrap_or_default())
    }
}

/// The Parquet bytes of a typed table (see [`parquet::table_bytes`]).
#[cfg(feature = "parquet")]
pub fn parquet_table(t: &Table) -> Result<Vec<u8>, ExportError> {
    self::parquet::table_bytes(t)
}

/// The Parquet bytes of the parts of a sharded table put together (see [`parquet::concat`]).
#[cfg(feature = "parquet")]
pub fn parquet_concat(parts: &[(&Path, &[u8], usize)]) -> Result<Vec<u8>, ExportError> {
    self::parquet::concat(parts)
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
