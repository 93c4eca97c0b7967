//! The stability figures (the heat maps of each dynamics and the comparison of their stable
//! regions), drawn from the stability CSVs by `stability`, by `merge` of its shards and by
//! `plot`, with the settings written beside the CSVs for them.

use crate::commands::common::error::CommandError;
use crate::commands::common::style::dynamics_color;
use anyhow::anyhow;
use hopsim::apex::measure::{CriterionMeasure, MinSpeedMeasure};
use hopsim::apex::Measure;
use hopsim::plot::{mask_outline, HeatMap, Heatmaps, LineChart, Scale, Series};
use hopsim::scenario::{Range, Scenario, StabilityGrid};
use hopsim::setting::{self, Axes};
use hopsim::stance::Dynamics;
use serde::Serialize;
use std::path::PathBuf;

/// What `hopsim plot stability_D.csv` needs to redraw the stability figures exactly as the
/// command drew them (the grid, the criterion and its settings, the scenario for the subtitle),
/// written beside the CSVs as [`FIGURE_SETTINGS`].
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct FigureSettings {
    /// The scenario (with its `--set` overrides; without its file's path).
    pub scenario: Scenario,
    /// The grid.
    pub grid: StabilityGrid,
    /// `--speed-range`, m/s.
    pub speed_range_m_s: (f64, f64),
    /// `--retraction-deg-s`, the retraction-rate axis in place of the stiffness axis.
    pub retraction_deg_s: Option<Range>,
}

/// The file name of the [`FigureSettings`] beside the stability CSVs.
pub const FIGURE_SETTINGS: &str = "stability_figure.json";

impl FigureSettings {
    /// The settings of a run of `scenario` (its source path left out, so that a merge of
    /// shards writes the same file).
    pub fn new(
        scenario: &Scenario,
        grid: &StabilityGrid,
        speed_range_m_s: (f64, f64),
        retraction_deg_s: Option<Range>,
    ) -> FigureSettings {
        let mut scenario = scenario.clone();
        scenario.source = PathBuf::new();
        FigureSettings {
            scenario,
            grid: *grid,
            speed_range_m_s,
            retraction_deg_s,
        }
    }

    /// The axes and the measure of the figures of dynamics `d`, as the command builds them.
    pub fn axes_and_measure(&self, d: Dynamics) -> Result<(Axes, CriterionMeasure), CommandError> {
        let s = &self.scenario;
        let mut measure = CriterionMeasure::new(self.grid.criterion, self.grid.steps);
        measure.min_speed = MinSpeedMeasure::new(&s.body, self.speed_range_m_s);
        let mut axes = Axes::new(&self.grid, &s.body);
        if let Some(r) = &self.retraction_deg_s {
            let k = setting::MapSetting::of(s, d)
                .map_err(CommandError::input)?
                .k;
            axes = axes.with_retraction(r.values(), k, &s.body);
        }
        Ok((axes, measure))
    }

    /// The stability figure of dynamics `d` from its CSV `bytes`, as the command draws it.
    pub fn figure(&self, d: Dynamics, bytes: &[u8]) -> anyhow::Result<Heatmaps> {
        let (axes, measure) = self.axes_and_measure(d).map_err(|e| anyhow!("{e}"))?;
        let cols = grid_columns(&axes, bytes)?;
        Ok(heat_maps(&self.scenario, &axes, d, &cols, &measure))
    }

    /// The comparison of the stable regions of the dynamics of `tables` (each with its CSV's
    /// bytes, in the command's order), as the command draws it.
    pub fn compare_figure(&self, tables: &[(Dynamics, Vec<u8>)]) -> anyhow::Result<LineChart> {
        let Some((first, _)) = tables.first() else {
            return Err(anyhow!("no stability CSV to compare"));
        };
        let (axes, _) = self.axes_and_measure(*first).map_err(|e| anyhow!("{e}"))?;
        let mut columns = Vec::new();
        for (d, bytes) in tables {
            let cols = grid_columns(&axes, bytes).map_err(|e| anyhow!("stability_{d}.csv: {e}"))?;
            columns.push((*d, cols));
        }
        Ok(compare(&self.scenario, &axes, &columns))
    }
}

/// The columns of a stability CSV's `bytes`, whose rows must fill the grid of `axes`.
fn grid_columns(axes: &Axes, bytes: &[u8]) -> anyhow::Result<Columns> {
    let cols = Columns::parse(bytes)?;
    if cols.rows.len() != axes.k_axis.len() * axes.a_axis.len() {
        return Err(anyhow!(
            "{} rows, but the settings in {FIGURE_SETTINGS} give a grid of {} x {} cells",
            cols.rows.len(),
            axes.k_axis.len(),
            axes.a_axis.len()
        ));
    }
    Ok(cols)
}

/// A stability CSV read back: its header and its fields, for the figures.
pub struct Columns {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Columns {
    pub fn parse(bytes: &[u8]) -> anyhow::Result<Columns> {
        let mut r = csv::ReaderBuilder::new().from_reader(bytes);
        let header = r.headers()?.iter().map(str::to_string).collect();
        let mut rows = Vec::new();
        for rec in r.records() {
            rows.push(rec?.iter().map(str::to_string).collect());
        }
        Ok(Columns { header, rows })
    }

    fn field(&self, name: &str) -> Vec<&str> {
        match self.header.iter().position(|h| h == name) {
            Some(i) => self.rows.iter().map(|r| r[i].as_str()).collect(),
            None => vec![""; self.rows.len()],
        }
    }

    /// The numbers of a column (`None` for an empty field).
    fn numbers(&self, name: &str) -> Vec<Option<f64>> {
        self.field(name)
            .into_iter()
            .map(|f| f.parse::<f64>().ok())
            .collect()
    }

    /// The stable region (`in_stable_region`).
    fn mask(&self) -> Vec<bool> {
        self.field("in_stable_region")
            .into_iter()
            .map(|f| f == "true")
            .collect()
    }
}

/// The setting of the stability figures, for their subtitle.
pub fn setting(s: &Scenario) -> String {
    let leg = s
        .law
        .describe()
        .map_or_else(String::new, |l| format!(" ({l} leg)"));
    format!(
        "{}{leg}, start apex {:.2} m at {:.2} m/s",
        s.name,
        s.start_apex().height * s.body.leg_length_m,
        s.start_apex().speed * s.body.speed_scale()
    )
}

// What grey cells mean, as the measures declare it.
pub use hopsim::apex::measure::{MISSING_FIXED_POINT, MISSING_RUN};

/// The heat maps of the measure's panels (steps survived, |slope| of the stable fixed point,
/// and those of the criterion's own measure), with the stable region's outline on each.
pub fn heat_maps(
    s: &Scenario,
    axes: &Axes,
    d: Dynamics,
    r: &Columns,
    measure: &CriterionMeasure,
) -> Heatmaps {
    let mask = r.mask();
    let max_steps = measure.steps.max_steps;
    let outline = mask_outline(&axes.k_axis, &axes.a_axis, &mask);
    let region = measure.criterion.region(max_steps);
    let overlay = Series::outline_with_halo(region, &outline).to_vec();
    let base = HeatMap {
        x_label: axes.x_label().into(),
        y_label: axes.y_label().into(),
        x_values: axes.k_axis.clone(),
        y_values: axes.a_axis.clone(),
        overlay,
        ..Default::default()
    };
    // The panels each measure declares, drawn from the CSV's columns by name.
    let maps = measure
        .panels()
        .into_iter()
        .map(|p| HeatMap {
            title: p.title,
            values: p.value.read(r.numbers(p.column), |c| r.numbers(c)),
            colorbar_label: p.colorbar_label.into(),
            value_range: p.value_range.or(base.value_range),
            missing_label: if p.missing_label.is_empty() {
                base.missing_label.clone()
            } else {
                p.missing_label.into()
            },
            ..base.clone()
        })
        .collect();
    let subtitle = match d.stability_note_short() {
        Some(note) => format!("{}; {note}", setting(s)),
        None => setting(s),
    };
    Heatmaps {
        title: format!("Stability, {d} dynamics"),
        subtitle,
        maps,
    }
}

/// The stable regions' outlines of every dynamics on one chart.
pub fn compare(s: &Scenario, axes: &Axes, results: &[(Dynamics, Columns)]) -> LineChart {
    let edges = |v: &[f64]| -> (f64, f64) {
        let (a, b) = (v[0], v[v.len() - 1]);
        if v.len() > 1 {
            (
                a - 0.5 * (v[1] - v[0]),
                b + 0.5 * (v[v.len() - 1] - v[v.len() - 2]),
            )
        } else {
            let w = if a != 0.0 { 0.1 * a.abs() } else { 0.5 };
            (a - w, a + w)
        }
    };
    let series = results
        .iter()
        .enumerate()
        .map(|(i, (d, r))| {
            let mask = r.mask();
            let outline = mask_outline(&axes.k_axis, &axes.a_axis, &mask);
            let n = mask.iter().filter(|&&x| x).count();
            let mut line = Series::segments(format!("{d} ({n} stable cells)"), &outline)
                .with_color(dynamics_color(*d));
            // Later outlines thinner, so that coinciding edges show every colour.
            line.width = (6 - 2 * i as u32).max(2);
            line
        })
        .collect();
    LineChart {
        square: false,
        min_y_half_span: None,
        title: "Stable regions by dynamics".into(),
        subtitle: setting(s),
        x_label: axes.x_label().into(),
        y_label: axes.y_label().into(),
        x_scale: Scale::Linear,
        y_scale: Scale::Linear,
        series,
        vlines: Vec::new(),
        x_range: Some(edges(&axes.k_axis)),
        y_range: Some(edges(&axes.a_axis)),
        equal_aspect: false,
    }
}
