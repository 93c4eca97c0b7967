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
    let style = a.figure.style()?;
    // A bad athletes file is reported before anything is created.
    let athletes = paper::AthleteFile::load(&a.athletes).map_err(CliError::input)?;
    super::prepare(&a.out)?;
    let out = paper::generate_for(&a.out, &athletes, &a.athletes).map_err(|e| match e {
        paper::PaperError::Athletes { .. } | paper::PaperError::Io { .. } => CliError::input(e),
        other => CliError::runtime(other),
    })?;
    let mut written = out.files;
    if !a.no_plots {
        for f in out.data.figures() {
            let files = plot::save_styled(&to_plot(&f), &a.out.join(&f.id), &style)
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
    Ok(())
}
