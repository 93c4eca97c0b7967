//! The file system: input files read with limits, results written atomically, result sets
//! staged in a folder and moved into place together under a lock, stale leftovers removed.

use super::{io_err, ExportError};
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

/// The directory a path lives in (`.` for a bare file name).
pub(super) fn parent_dir(path: &Path) -> &Path {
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
