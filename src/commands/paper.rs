//! `hopsim paper`: the paper's figures 2-6 (CSV, PNG, SVG), tables 4-5 and `REPORT.md`.

use crate::cli::{CliError, PaperArgs};
use hopsim::paper::{self, Figure as PaperFigure, Scale as PaperScale};
use hopsim::plot::{self, Figure, LineChart, Panels, Scale, Series, VLine};

fn scale(s: PaperScale) -> Scale {
    match s {
        PaperScale::Linear => Scale::Linear,
        PaperScale::Log => Scale::Log,
    }
}

/// Approximations (`theta~`, `L~`, `K~`, `K~*`) and reference lines are drawn dashed.
fn is_dashed(label: &str) -> bool {
    label == "eps^2" || ["theta~", "L~", "K~"].iter().any(|p| label.starts_with(p))
}

/// The plot of one of the paper's figures: one chart, or a grid of panels.
pub fn to_plot(f: &PaperFigure) -> Figure {
    let charts: Vec<LineChart> = f
        .panels
        .iter()
        .map(|p| LineChart {
            title: p.title.clone(),
            x_label: p.x_label.clone(),
            y_label: p.y_label.clone(),
            x_scale: scale(p.x_scale),
            y_scale: scale(p.y_scale),
            series: p
                .series
                .iter()
                .map(|s| {
                    if is_dashed(&s.label) {
                        Series::dashed(s.label.clone(), s.points.clone())
                    } else {
                        Series::line(s.label.clone(), s.points.clone())
                    }
                })
                .collect(),
            vlines: p
                .markers
                .iter()
                .map(|m| VLine {
                    x: m.x,
                    label: m.label.clone(),
                })
                .collect(),
            ..Default::default()
        })
        .collect();
    // A short title; the caption (the setting) goes into the subtitle.
    if charts.len() == 1 {
        let mut c = charts.into_iter().next().unwrap_or_default();
        c.title = format!("{}: {}", f.id, c.title);
        c.subtitle = f.caption.clone();
        Figure::Lines(c)
    } else {
        Figure::Panels(Panels {
            title: f.id.clone(),
            subtitle: f.caption.clone(),
            columns: 2,
            panels: charts,
        })
    }
}

pub fn execute(a: &PaperArgs) -> Result<(), CliError> {
    // A bad athletes file is reported before anything is created. Without `--athletes`, the
    // shipped file compiled into the program, so that `hopsim paper` works from any folder.
    let (athletes, athletes_path) = match &a.athletes {
        Some(path) => (paper::AthleteFile::load(path), path.clone()),
        None => (
            paper::AthleteFile::shipped(),
            std::path::PathBuf::from(paper::DEFAULT_ATHLETES_PATH),
        ),
    };
    let athletes = athletes.map_err(|e| CliError::input(anyhow::anyhow!("--athletes: {e}")))?;
    let style = a.figure.style()?;
    super::prepare(&a.out)?;
    let staging = super::staged(&a.out);
    let out = paper::generate_for(&staging, &athletes, &athletes_path).map_err(|e| match e {
        paper::PaperError::Athletes { .. } => CliError::input(e),
        other => CliError::runtime(other),
    })?;
    let mut written = out.files;
    if !a.no_plots {
        for f in out.data.figures() {
            let files = plot::save_styled(&to_plot(&f), &staging.join(&f.id), &style)
                .map_err(CliError::runtime)?;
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
        super::commit_outputs()?;
        const SHOWN: usize = 5;
        let mut list: Vec<String> = failed.iter().take(SHOWN).map(|(_, w)| w.clone()).collect();
        if failed.len() > SHOWN {
            list.push(format!("and {} more", failed.len() - SHOWN));
        }
        return Err(CliError::input(anyhow::anyhow!(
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
