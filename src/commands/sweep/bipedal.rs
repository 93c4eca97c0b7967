//! `hopsim sweep` of the bipedal model: any numeric scenario keys as axes, each cell's
//! periodic gaits (the full-state criterion on its Poincare section) with the stable gait as a
//! column, as `sweep_bipedal.csv`.

use super::Options;
use crate::commands::common::bipedal::{check_dynamics, setup};
use crate::commands::common::error::CommandError;
use crate::commands::common::output::Outputs;
use crate::commands::common::progress::Bar;
use crate::commands::common::work::check_work;
use anyhow::anyhow;
use hopsim::apex::par_map;
use hopsim::bipedal::analysis::{fixed_points, SearchOptions};
use hopsim::bipedal::ChartCell;
use hopsim::choice::Choice;
use hopsim::export::{csv_table, json_bytes, TableFormat};
use hopsim::param_sweep::{ParamGrid, MAX_SWEEP_CELLS};
use hopsim::scenario::{Criterion, Overlay};
use hopsim::stance::Dynamics;
use hopsim::table::{Table, Value};
use serde::Serialize;

/// Map evaluations a cell takes, about.
const WORK_PER_CELL: f64 = 150.0;

#[derive(Serialize)]
struct Summary<'a> {
    scenario: &'a str,
    model: &'static str,
    axes: Vec<String>,
    cells: usize,
    criterion: &'static str,
    stable_cells: usize,
    invalid_cells: usize,
    file: String,
}

/// One cell's result, or why its scenario is not valid.
enum Outcome {
    Cell {
        energy_j: f64,
        cell: ChartCell,
        speed: f64,
        length: f64,
    },
    Invalid(String),
}

/// Sweeps the bipedal scenario of `overlay` over `grid` and writes the table.
pub fn execute(
    a: &Options,
    overlay: &Overlay,
    grid: &ParamGrid,
    name: &str,
    outputs: &mut Outputs,
) -> Result<(), CommandError> {
    check_dynamics(a.dynamics)?;
    if !matches!(a.criterion, Criterion::FullState) {
        return Err(CommandError::input(anyhow!(
            "--criterion {}: the bipedal model's cells are judged by its periodic gaits on the Poincare section: use --criterion full-state",
            a.criterion
        )));
    }
    if a.shard.is_some() {
        return Err(CommandError::input(anyhow!(
            "--shard: the bipedal model's sweep is not sharded"
        )));
    }
    if a.format != TableFormat::Csv {
        return Err(CommandError::input(anyhow!(
            "--format: the bipedal model's sweep writes CSV"
        )));
    }
    let cells = grid.cells();
    if cells > MAX_SWEEP_CELLS {
        return Err(CommandError::input(anyhow!(
            "--axis: {cells} cells, more than the limit of {MAX_SWEEP_CELLS}"
        )));
    }
    check_work(
        "this sweep",
        &format!("{cells} cells x about {WORK_PER_CELL} map evaluations"),
        cells as f64 * WORK_PER_CELL,
        a.max_work,
    )?;
    let dir = a.out.join(name);
    outputs.prepare(&dir)?;
    let index: Vec<usize> = (0..cells).collect();
    let bar = Bar::new(a.report, cells, Dynamics::Numerical);
    let out: Vec<Outcome> = par_map(
        &index,
        |&i| {
            let more: Vec<_> = grid
                .indices(i)
                .iter()
                .zip(&grid.axes)
                .map(|(&j, ax)| ax.override_of(ax.range.values()[j]))
                .collect();
            let s = match overlay.with(&more) {
                Ok(s) => s,
                Err(e) => return Outcome::Invalid(e.to_string()),
            };
            match setup(&s) {
                Some(Ok(st)) => {
                    let points = fixed_points(&st.biped, st.energy, &SearchOptions::default());
                    let cell = ChartCell::of(&points);
                    Outcome::Cell {
                        energy_j: st.energy * s.body.energy_scale(),
                        speed: s.body.speed_scale(),
                        length: s.body.leg_length_m,
                        cell,
                    }
                }
                Some(Err(e)) => Outcome::Invalid(e.to_string()),
                None => Outcome::Invalid("simulation.model is not \"bipedal\"".to_string()),
            }
        },
        &bar,
    );
    let mut columns: Vec<String> = grid.axes.iter().map(|ax| ax.key.clone()).collect();
    for c in [
        "energy_j",
        "fixed_points",
        "stable",
        "gait",
        "spectral_radius",
        "mean_speed_m_s",
        "step_length_m",
        "in_stable_region",
        "reason",
    ] {
        columns.push(c.to_string());
    }
    let mut table = Table::new(columns.clone());
    let (mut stable, mut invalid) = (0, 0);
    for (i, o) in out.iter().enumerate() {
        let mut row: Vec<Value> = grid
            .indices(i)
            .iter()
            .zip(&grid.axes)
            .map(|(&j, ax)| match ax.names.get(j) {
                Some(n) => Value::Text(n.clone().into()),
                None => Value::Float(ax.range.values()[j]),
            })
            .collect();
        let opt = |v: Option<f64>| v.map_or(Value::Empty, Value::Float);
        match o {
            Outcome::Cell {
                energy_j,
                cell,
                speed,
                length,
            } => {
                stable += usize::from(cell.stable);
                row.extend([
                    Value::Float(*energy_j),
                    Value::Int(cell.fixed_points as u64),
                    Value::Bool(cell.stable),
                    Value::Text(cell.gait.map_or("", |g| g.name()).into()),
                    opt(cell.spectral_radius),
                    opt(cell.mean_speed.map(|v| v * speed)),
                    opt(cell.step_length.map(|l| l * length)),
                    Value::Bool(cell.stable),
                    Value::Text("".into()),
                ]);
            }
            Outcome::Invalid(why) => {
                invalid += 1;
                row.extend([
                    Value::Empty,
                    Value::Empty,
                    Value::Empty,
                    Value::Text("".into()),
                    Value::Empty,
                    Value::Empty,
                    Value::Empty,
                    Value::Bool(false),
                    Value::Text(why.clone().into()),
                ]);
            }
        }
        table.rows.push(row);
    }
    let file = "sweep_bipedal.csv";
    outputs.write(
        &dir,
        file,
        &csv_table(&table).map_err(CommandError::runtime)?,
    )?;
    let summary = Summary {
        scenario: name,
        model: "bipedal",
        axes: grid.axes.iter().map(|ax| ax.key.clone()).collect(),
        cells,
        criterion: a.criterion.name(),
        stable_cells: stable,
        invalid_cells: invalid,
        file: dir.join(file).display().to_string(),
    };
    if a.json {
        let bytes = json_bytes(&summary).map_err(CommandError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        println!(
            "{name}: bipedal model, {cells} cells ({stable} with a stable gait, {invalid} invalid)"
        );
        println!("results in {}", dir.display());
    }
    Ok(())
}
