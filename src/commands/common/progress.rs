//! How a long computation reports its progress on stderr: a bar on a terminal, else a line
//! every few seconds ([`Bar`], the [`hopsim::apex::Progress`] of the sweeps).

use hopsim::apex::Progress;
use hopsim::stance::Dynamics;
use std::io::IsTerminal;

/// How a long computation reports its progress (`stability`, `validity`, `sweep`, `basin`,
/// `viability`).
#[derive(Debug, Clone, Copy, Default)]
pub struct ProgressOptions {
    /// No progress bar.
    pub quiet: bool,
    /// Progress lines on stderr even when it is not a terminal (without this flag, a long
    /// computation prints a line every few seconds there once it has run for a while).
    pub progress: bool,
}

/// Progress of one dynamics' sweep: a bar on a terminal; elsewhere (a log file, a batch job)
/// a line every few seconds once the sweep has run that long, from the start with `--progress`.
pub struct Bar(Option<Shown>);

enum Shown {
    Terminal(indicatif::ProgressBar),
    Lines(Lines),
}

/// Progress as lines on stderr.
pub struct Lines {
    name: &'static str,
    total: usize,
    done: std::sync::atomic::AtomicUsize,
    start: std::time::Instant,
    last: std::sync::Mutex<std::time::Instant>,
    forced: bool,
}

/// Seconds between progress lines.
const LINE_INTERVAL_S: u64 = 5;

impl Lines {
    fn line(&self, done: usize) {
        let s = self.start.elapsed().as_secs_f64();
        let pct = 100.0 * done as f64 / self.total.max(1) as f64;
        eprintln!(
            "{}: {done}/{} cells ({pct:.0} %), {s:.0} s",
            self.name, self.total
        );
    }
}

impl Bar {
    /// `--quiet`: nothing; `--progress`: lines from the start when stderr is not a terminal.
    pub fn new(report: ProgressOptions, cells: usize, d: Dynamics) -> Bar {
        let progress = report.progress;
        if report.quiet {
            return Bar(None);
        }
        if std::io::stderr().is_terminal() {
            let b = indicatif::ProgressBar::new(cells as u64);
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{prefix:>12} [{bar:40}] {pos}/{len} cells, {elapsed} (eta {eta})",
            ) {
                b.set_style(style.progress_chars("=> "));
            }
            b.set_prefix(d.name());
            return Bar(Some(Shown::Terminal(b)));
        }
        let now = std::time::Instant::now();
        let lines = Lines {
            name: d.name(),
            total: cells,
            done: Default::default(),
            start: now,
            last: std::sync::Mutex::new(now),
            forced: progress,
        };
        if progress {
            lines.line(0);
        }
        Bar(Some(Shown::Lines(lines)))
    }
}

impl Progress for Bar {
    fn cell_done(&self) {
        match &self.0 {
            Some(Shown::Terminal(b)) => b.inc(1),
            Some(Shown::Lines(l)) => {
                let done = l.done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                let interval = std::time::Duration::from_secs(LINE_INTERVAL_S);
                if let Ok(mut last) = l.last.try_lock() {
                    if last.elapsed() >= interval {
                        *last = std::time::Instant::now();
                        l.line(done);
                    }
                }
            }
            None => {}
        }
    }

    fn finish(&self) {
        match &self.0 {
            Some(Shown::Terminal(b)) => b.finish_and_clear(),
            Some(Shown::Lines(l)) => {
                let long = l.start.elapsed().as_secs() >= LINE_INTERVAL_S;
                if l.forced || long {
                    l.line(l.done.load(std::sync::atomic::Ordering::Relaxed));
                }
            }
            None => {}
        }
    }
}
