//! What a command writes: standard output through a checked `print!`/`println!` ([`emit`]),
//! and its result sets, each staged in a folder of its own until the command succeeds and
//! then moved into place whole ([`Outputs`]).

use super::error::CommandError;
use hopsim::export;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// `print!` through the checked standard output ([`emit`]).
macro_rules! print {
    ($($arg:tt)*) => { $crate::commands::common::output::emit(format_args!($($arg)*)) };
}

/// `println!` through the checked standard output ([`emit`]).
macro_rules! println {
    () => { $crate::commands::common::output::emit(format_args!("\n")) };
    ($($arg:tt)*) => {
        $crate::commands::common::output::emit(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// The first error writing to standard output; once set, nothing more is written. (Standard
/// output is the process's, so this is too: whatever prints, from any thread, shares it.)
static STDOUT_ERROR: Mutex<Option<io::Error>> = Mutex::new(None);

/// Writes to standard output without panicking: the first failure (a closed pipe, a full
/// disk) is kept for [`finish_stdout`] and later output is dropped. The commands' `print!` and
/// `println!` are this.
pub fn emit(args: std::fmt::Arguments<'_>) {
    let mut error = STDOUT_ERROR.lock().unwrap_or_else(|p| p.into_inner());
    if error.is_some() {
        return;
    }
    if let Err(e) = io::stdout().lock().write_fmt(args) {
        *error = Some(e);
    }
}

/// Flushes standard output and returns the first error met writing to it, if any.
pub fn finish_stdout() -> io::Result<()> {
    let mut error = STDOUT_ERROR.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(e) = error.take() {
        return Err(e);
    }
    io::stdout().lock().flush()
}

/// The result sets a command is writing: each output folder with its staging folder, committed
/// together when the command succeeds and discarded when it fails ([`Outputs::finish`]).
#[derive(Debug, Default)]
pub struct Outputs {
    /// (output folder, its staging folder), in the order they were prepared.
    stages: Vec<(PathBuf, PathBuf)>,
    /// The folders [`Outputs::prepare`] created, deepest first for each output folder.
    created: Vec<PathBuf>,
}

impl Outputs {
    /// No result set yet.
    pub fn new() -> Outputs {
        Outputs::default()
    }

    /// The end of a command that gave `result`: on success every prepared result set is moved
    /// into place ([`Outputs::commit`]); on failure the staged files are discarded (the output
    /// folders keep their previous complete sets) and the folders the command created and
    /// left empty are removed.
    pub fn finish(mut self, result: Result<(), CommandError>) -> Result<(), CommandError> {
        match result {
            Ok(()) => self.commit(),
            Err(e) => {
                self.discard();
                Err(e)
            }
        }
    }

    /// Where the files of the output folder `dir` are written until the command succeeds: its
    /// staging folder once [`prepare`](Outputs::prepare)d, else `dir` itself.
    pub fn staged(&self, dir: &Path) -> PathBuf {
        self.stages
            .iter()
            .find(|(d, _)| d == dir)
            .map_or_else(|| dir.to_path_buf(), |(_, s)| s.clone())
    }

    /// Writes `bytes` as `name` of the output folder `dir` (into its staging folder)
    /// atomically, as a runtime error on failure.
    pub fn write(&self, dir: &Path, name: &str, bytes: &[u8]) -> Result<(), CommandError> {
        export::write_atomic(&self.staged(dir).join(name), bytes).map_err(CommandError::runtime)
    }

    /// Gives the file `from` of the output folder `dir` the second name `to` (a hard link in
    /// its staging folder, or a copy where links are not possible).
    pub fn link(&self, dir: &Path, from: &str, to: &str) -> Result<(), CommandError> {
        let staging = self.staged(dir);
        let (a, b) = (staging.join(from), staging.join(to));
        let _ = std::fs::remove_file(&b);
        std::fs::hard_link(&a, &b)
            .or_else(|_| std::fs::copy(&a, &b).map(|_| ()))
            .map_err(|e| {
                CommandError::runtime(anyhow::anyhow!(
                    "{}: cannot write: {e}",
                    dir.join(to).display()
                ))
            })
    }

    /// Creates the output folder or fails with a clear error (an input error, but a full disk
    /// is a runtime error), removes what killed runs left in it, and opens the staging folder
    /// its files are written to until they are moved into place together. The last two hold
    /// the folder's lock; a folder that a failing run removes before that (it created it and
    /// found it unused, [`Outputs::finish`]) is created again.
    pub fn prepare(&mut self, dir: &Path) -> Result<(), CommandError> {
        // The folders this creates (deepest first), removed again if the command fails while
        // they are empty.
        let mut missing: Vec<PathBuf> = dir
            .ancestors()
            .take_while(|d| !d.as_os_str().is_empty() && !d.exists())
            .map(Path::to_path_buf)
            .collect();
        self.created.append(&mut missing);
        let mut attempts = 0;
        let staging = loop {
            attempts += 1;
            let retry = |e: &export::ExportError| e.is_not_found() && attempts < 100;
            match export::prepare_dir(dir) {
                Err(e) if retry(&e) => continue,
                Err(e) if disk_full(&e) => return Err(CommandError::runtime(e)),
                Err(e) => return Err(CommandError::input(e)),
                Ok(()) => {}
            }
            prepare_pause();
            let lock = match export::DirLock::acquire(dir) {
                Err(e) if retry(&e) => continue,
                Err(e) => return Err(CommandError::runtime(e)),
                Ok(lock) => lock,
            };
            export::remove_stale(dir);
            let staging = export::create_staging(dir).map_err(CommandError::runtime)?;
            drop(lock);
            break staging;
        };
        self.stages.push((dir.to_path_buf(), staging));
        Ok(())
    }

    /// Moves every prepared result set into place (each one as a whole), after the command
    /// succeeded (or, as `paper` does, once its files are complete before it reports a
    /// failure of part of its input).
    pub fn commit(&mut self) -> Result<(), CommandError> {
        let all = std::mem::take(&mut self.stages);
        let mut result = Ok(());
        for (dir, staging) in all {
            if result.is_ok() {
                result = export::commit_staging(&staging, &dir)
                    .map(|_| ())
                    .map_err(CommandError::runtime);
            }
            let _ = std::fs::remove_dir_all(&staging);
        }
        result
    }

    /// Removes the staging folders of a failed command: the output folders keep their
    /// previous complete sets.
    fn discard(&mut self) {
        for (_, staging) in std::mem::take(&mut self.stages) {
            let _ = std::fs::remove_dir_all(&staging);
        }
        // Output folders the command created and left empty, each removed only while holding
        // its lock and when no other run has anything in it (`export::remove_unused_dir`).
        for d in std::mem::take(&mut self.created) {
            export::remove_unused_dir(&d);
        }
    }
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
