//! The commands behind the command line: each reads its inputs, calls the library, prints and
//! writes its results (files through [`hopsim::export`], figures through [`hopsim::plot`]).

/// `print!` through the checked standard output ([`emit`]).
macro_rules! print {
    ($($arg:tt)*) => { $crate::commands::emit(format_args!($($arg)*)) };
}

/// `println!` through the checked standard output ([`emit`]).
macro_rules! println {
    () => { $crate::commands::emit(format_args!("\n")) };
    ($($arg:tt)*) => { $crate::commands::emit(format_args!("{}\n", format_args!($($arg)*))) };
}

pub mod basin;
pub mod continuation;
pub mod fixed_points;
pub mod merge;
pub mod paper;
pub mod plot;
pub mod return_map;
pub mod run;
pub mod solve;
pub mod stability;
pub mod sweep;
pub mod validity;
pub mod viability;

use crate::cli::CliError;
use hopsim::export;
use hopsim::scenario::{Override, Scenario};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The first error writing to standard output; once set, nothing more is written.
static STDOUT_ERROR: Mutex<Option<io::Error>> = Mutex::new(None);

/// Writes to standard output without panicking: the first failure (a closed pipe, a full
/// disk) is kept for [`finish_stdout`] and later output is dropped. The commands' `print!` and
/// `println!` are this.
pub(crate) fn emit(args: std::fmt::Arguments<'_>) {
    let mut error = STDOUT_ERROR.lock().unwrap_or_else(|p| p.into_inner());
    if error.is_some() {
        return;
    }
    if let Err(e) = io::stdout().lock().write_fmt(args) {
        *error = Some(e);
    }
}

/// Flushes standard output and returns the first error met writing to it, if any.
pub(crate) fn finish_stdout() -> io::Result<()> {
    let mut error = STDOUT_ERROR.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(e) = error.take() {
        return Err(e);
    }
    io::stdout().lock().flush()
}

/// Default of `--max-work`: the most evaluations of the apex map a command may ask for (about
/// half an hour on two cores at a few microseconds each).
pub(crate) const DEFAULT_MAX_WORK: f64 = 1e9;

/// Refuses a computation estimated at `work` evaluations of the apex map (`how` says how it
/// was counted) when that is more than `max` (`--max-work`).
pub(crate) fn check_work(what: &str, how: &str, work: f64, max: f64) -> Result<(), CliError> {
    if !(max > 0.0) {
        return Err(CliError::input(anyhow::anyhow!(
            "--max-work: expected a positive number of map evaluations, got {}",
            export::fmt_num(max)
        )));
    }
    if work > max {
        return Err(CliError::input(anyhow::anyhow!(
            "{what} needs about {} evaluations of the apex map ({how}), more than the limit of {}: \
             use a smaller grid or fewer steps, or raise the limit with --max-work N",
            export::fmt_num(work.round()),
            export::fmt_num(max)
        )));
    }
    Ok(())
}

/// The result sets being written: (output folder, its staging folder), committed together
/// when the command succeeds ([`commit_outputs`]) and discarded when it fails.
static STAGES: Mutex<Vec<(PathBuf, PathBuf)>> = Mutex::new(Vec::new());

fn stages() -> std::sync::MutexGuard<'static, Vec<(PathBuf, PathBuf)>> {
    STAGES.lock().unwrap_or_else(|p| p.into_inner())
}

/// Where the files of the output folder `dir` are written until the command succeeds: its
/// staging folder once [`prepare`]d, else `dir` itself.
pub(crate) fn staged(dir: &Path) -> PathBuf {
    stages()
        .iter()
        .find(|(d, _)| d == dir)
        .map_or_else(|| dir.to_path_buf(), |(_, s)| s.clone())
}

/// Writes `bytes` as `name` of the output folder `dir` (into its staging folder) atomically,
/// as a runtime error on failure.
pub(crate) fn write(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), CliError> {
    export::write_atomic(&staged(dir).join(name), bytes).map_err(CliError::runtime)
}

/// Gives the file `from` of the output folder `dir` the second name `to` (a hard link in its
/// staging folder, or a copy where links are not possible).
pub(crate) fn link(dir: &Path, from: &str, to: &str) -> Result<(), CliError> {
    let staging = staged(dir);
    let (a, b) = (staging.join(from), staging.join(to));
    let _ = std::fs::remove_file(&b);
    std::fs::hard_link(&a, &b)
        .or_else(|_| std::fs::copy(&a, &b).map(|_| ()))
        .map_err(|e| {
            CliError::runtime(anyhow::anyhow!(
                "{}: cannot write: {e}",
                dir.join(to).display()
            ))
        })
}

/// Creates the output folder or fails with a clear error (an input error, but a full disk is a
/// runtime error), removes what killed runs left in it, and opens the staging folder its files
/// are written to until they are moved into place together. The last two hold the folder's
/// lock; a folder that a failing run removes before that (it created it and found it unused,
/// [`discard_outputs`]) is created again.
pub(crate) fn prepare(dir: &Path) -> Result<(), CliError> {
    // The folders this creates (deepest first), removed again if the command fails while
    // they are empty.
    let mut missing: Vec<PathBuf> = dir
        .ancestors()
        .take_while(|d| !d.as_os_str().is_empty() && !d.exists())
        .map(Path::to_path_buf)
        .collect();
    CREATED
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .append(&mut missing);
    let mut attempts = 0;
    let staging = loop {
        attempts += 1;
        let retry = |e: &export::ExportError| e.is_not_found() && attempts < 100;
        match export::prepare_dir(dir) {
            Err(e) if retry(&e) => continue,
            Err(e) if disk_full(&e) => return Err(CliError::runtime(e)),
            Err(e) => return Err(CliError::input(e)),
            Ok(()) => {}
        }
        prepare_pause();
        let lock = match export::DirLock::acquire(dir) {
            Err(e) if retry(&e) => continue,
            Err(e) => return Err(CliError::runtime(e)),
            Ok(lock) => lock,
        };
        export::remove_stale(dir);
        let staging = export::create_staging(dir).map_err(CliError::runtime)?;
        drop(lock);
        break staging;
    };
    stages().push((dir.to_path_buf(), staging));
    Ok(())
}

/// A pause between creating an output folder and locking it, from the environment variable
/// `HOPSIM_TEST_PREPARE_WAIT_FOR`: wait there until the file it names exists (at most a
/// minute). That is the moment where another run's failure may remove the folder, held open
/// so that the tests can put that failure there.
fn prepare_pause() {
    let Some(path) = std::env::var_os("HOPSIM_TEST_PREPARE_WAIT_FOR") else {
        return;
    };
    let start = std::time::Instant::now();
    while !Path::new(&path).exists() && start.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// Whether an export failed for want of space.
fn disk_full(e: &export::ExportError) -> bool {
    matches!(e, export::ExportError::Io { source, .. }
        if matches!(source.kind(), io::ErrorKind::StorageFull | io::ErrorKind::QuotaExceeded))
}

/// Moves every prepared result set into place (each one as a whole), after a command succeeded.
pub(crate) fn commit_outputs() -> Result<(), CliError> {
    let all = std::mem::take(&mut *stages());
    let mut result = Ok(());
    for (dir, staging) in all {
        if result.is_ok() {
            result = export::commit_staging(&staging, &dir)
                .map(|_| ())
                .map_err(CliError::runtime);
        }
        let _ = std::fs::remove_dir_all(&staging);
    }
    result
}

/// Removes the staging folders of a failed command: the output folders keep their previous
/// complete sets.
pub(crate) fn discard_outputs() {
    for (_, staging) in std::mem::take(&mut *stages()) {
        let _ = std::fs::remove_dir_all(&staging);
    }
    // Output folders the command created and left empty, each removed only while holding its
    // lock and when no other run has anything in it (`export::remove_unused_dir`).
    for d in std::mem::take(&mut *CREATED.lock().unwrap_or_else(|p| p.into_inner())) {
        export::remove_unused_dir(&d);
    }
}

/// The folders [`prepare`] created, deepest first for each output folder.
static CREATED: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// The `--set KEY=VALUE` overrides, parsed.
pub(crate) fn overrides(sets: &[String]) -> Result<Vec<Override>, CliError> {
    sets.iter()
        .map(|t| Override::parse_set(t).map_err(CliError::input))
        .collect()
}

/// Reads a scenario file with its `--set` overrides, as an input error on failure.
pub(crate) fn load_scenario(path: &Path, sets: &[String]) -> Result<Scenario, CliError> {
    Scenario::from_file_with(path, &overrides(sets)?).map_err(CliError::input)
}

/// The shard of `--shard I/N|slurm`, if given.
pub(crate) fn shard_arg(arg: Option<&str>) -> Result<Option<hopsim::shard::Shard>, CliError> {
    arg.map(hopsim::shard::Shard::parse_arg)
        .transpose()
        .map_err(CliError::input)
}
