//! The plots of the paper's figures (one chart, or a grid of panels), drawn by `paper` and
//! redrawn by `plot` from their CSVs.

use hopsim::paper::{Figure as PaperFigure, Scale as PaperScale};
use hopsim::plot::{Figure, LineChart, Panels, Scale, Series, VLine};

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
