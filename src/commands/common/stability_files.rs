//! The files of a stability run (the CSV of each dynamics, the settings of its figures beside
//! them and the figures drawn from the CSVs), written alike by `stability` and by `merge` of
//! its shards, and the settings its shards carry for the merge.

use super::error::CommandError;
use super::figures::stability::{compare, heat_maps, Columns, FigureSettings, FIGURE_SETTINGS};
use super::output::Outputs;
use hopsim::apex::measure::{CriterionMeasure, MinSpeedMeasure};
use hopsim::export::json_bytes;
use hopsim::plot::{self, Figure};
use hopsim::scenario::{Scenario, StabilityGrid};
use hopsim::setting::Axes;
use hopsim::stance::Dynamics;
use serde::Serialize;
use std::path::Path;

/// The settings a merge of `stability` shards needs to write what an unsharded run writes.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct ShardSettings {
    /// The scenario (with its `--set` overrides; without its file's path).
    pub scenario: Scenario,
    /// The grid.
    pub grid: StabilityGrid,
    /// `--speed-range`, m/s.
    pub speed_range_m_s: (f64, f64),
    /// Whether plots are written.
    pub plots: bool,
}

impl ShardSettings {
    /// The axes and the measure of the run.
    pub fn axes_and_measure(&self) -> (Axes, CriterionMeasure) {
        let s = &self.scenario;
        let mut measure = CriterionMeasure::new(self.grid.criterion, self.grid.steps);
        measure.min_speed = MinSpeedMeasure::new(&s.body, self.speed_range_m_s);
        (Axes::new(&self.grid, &s.body), measure)
    }
}

/// Writes the CSV of each dynamics and, with `plots`, the figures drawn from those CSVs (so
/// that a merge of shards, which has only the tables, draws the same figures).
/// The [`FigureSettings`] are written beside them, for `hopsim plot`.
pub fn write_outputs(
    outputs: &Outputs,
    dir: &Path,
    settings: &FigureSettings,
    axes: &Axes,
    measure: &CriterionMeasure,
    tables: &[(Dynamics, Vec<u8>)],
    plots: bool,
) -> Result<(), CommandError> {
    let style = hopsim::plot::Style::default();
    write_outputs_styled(
        outputs,
        dir,
        settings,
        axes,
        measure,
        tables,
        plots.then_some(&style),
    )
}

/// [`write_outputs`] with the figures in `style` (none for `None`).
pub fn write_outputs_styled(
    outputs: &Outputs,
    dir: &Path,
    settings: &FigureSettings,
    axes: &Axes,
    measure: &CriterionMeasure,
    tables: &[(Dynamics, Vec<u8>)],
    style: Option<&hopsim::plot::Style>,
) -> Result<(), CommandError> {
    let s = &settings.scenario;
    outputs.write(
        dir,
        FIGURE_SETTINGS,
        &json_bytes(settings).map_err(CommandError::runtime)?,
    )?;
    let mut columns = Vec::new();
    for (d, bytes) in tables {
        outputs.write(dir, &format!("stability_{d}.csv"), bytes)?;
        if let Some(style) = style {
            let cols = Columns::parse(bytes).map_err(CommandError::runtime)?;
            let fig = heat_maps(s, axes, *d, &cols, measure);
            plot::save_styled(
                &Figure::Heats(fig),
                &outputs.staged(dir).join(format!("stability_{d}")),
                style,
            )
            .map_err(CommandError::runtime)?;
            columns.push((*d, cols));
        }
    }
    if let (Some(style), true) = (style, columns.len() > 1) {
        let fig = compare(s, axes, &columns);
        plot::save_styled(
            &Figure::Lines(fig),
            &outputs.staged(dir).join("stability_compare"),
            style,
        )
        .map_err(CommandError::runtime)?;
    }
    Ok(())
}
