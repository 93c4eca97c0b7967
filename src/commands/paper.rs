//! `hopsim paper`: the paper's figures 2-6 (CSV, PNG, SVG), tables 4-5 and `REPORT.md`.

use super::common::error::CommandError;
use super::common::figures::paper::to_plot;
use super::common::output::Outputs;
use super::common::style::FigureOptions;
use hopsim::paper;
use hopsim::plot;
use std::path::PathBuf;

/// The options of `hopsim paper`.
#[derive(Debug, Clone)]
pub struct Options {
    /// Output folder.
    pub out: PathBuf,
    /// Athletes' data (TOML): Tables 2-3 inputs, and optionally the video and published values
    /// (default: the shipped scenarios/athletes.toml, compiled in).
    pub athletes: Option<PathBuf>,
    /// Write no plots (CSV and REPORT.md only).
    pub no_plots: bool,
    /// How the figures are sized and written.
    pub figure: FigureOptions,
}

/// Computes the paper's results, writes them and prints how they compare with the published
/// values.
pub fn execute(o: Options) -> Result<(), CommandError> {
    let mut outputs = Outputs::new();
    let result = execute_with(&o, &mut outputs);
    outputs.finish(result)
}

fn execute_with(a: &Options, outputs: &mut Outputs) -> Result<(), CommandError> {
    // A bad athletes file is reported before anything is created. Without `--athletes`, the
    // shipped file compiled into the program, so that `hopsim paper` works from any folder.
    let (athletes, athletes_path) = match &a.athletes {
        Some(path) => (paper::AthleteFile::load(path), path.clone()),
        None => (
            paper::AthleteFile::shipped(),
            std::path::PathBuf::from(paper::DEFAULT_ATHLETES_PATH),
        ),
    };
    let athletes = athletes.map_err(|e| CommandError::input(anyhow::anyhow!("--athletes: {e}")))?;
    let style = a.figure.style()?;
    outputs.prepare(&a.out)?;
    let staging = outputs.staged(&a.out);
    let out = paper::generate_for(&staging, &athletes, &athletes_path).map_err(|e| match e {
        paper::PaperError::Athletes { .. } => CommandError::input(e),
        other => CommandError::runtime(other),
    })?;
    let mut written = out.files;
    if !a.no_plots {
        for f in out.data.figures() {
            let files = plot::save_styled(&to_plot(&f), &staging.join(&f.id), &style)
                .map_err(CommandError::runtime)?;
            written.extend(files);
        }
    }
    let flagged = out.data.flagged_k_star_ids();
    println!(
        "section 4 example: K* = {:.4} (published 15.493), T* = {:.4} (published 0.622)",
        out.data.example.0, out.data.example.1
    );
    println!(
        "athletes' K* differing from the published value by more than 1 %: {}",
        if flagged.is_empty() {
            "none".to_string()
        } else {
            flagged.join(", ")
        }
    );
    println!(
        "wrote {} files to {} (see REPORT.md)",
        written.len(),
        a.out.display()
    );
    // Athletes the solver cannot handle are in REPORT.md by name; the exit status is that of
    // `hopsim solve` for the same touchdown (2), once the files of the others are in place.
    let failed = &out.data.tables.not_computable;
    if !failed.is_empty() {
        outputs.commit()?;
        const SHOWN: usize = 5;
        let mut list: Vec<String> = failed.iter().take(SHOWN).map(|(_, w)| w.clone()).collect();
        if failed.len() > SHOWN {
            list.push(format!("and {} more", failed.len() - SHOWN));
        }
        return Err(CommandError::input(anyhow::anyhow!(
            "--athletes {}: {} of {} athletes could not be computed (recorded in REPORT.md; the \
             others are computed): {}",
            athletes_path.display(),
            failed.len(),
            failed.len() + out.data.tables.rows.len(),
            list.join("; ")
        )));
    }
    Ok(())
}
