//! Sweeps over any numeric scenario keys (`hopsim sweep`): one to four axes `KEY=A:B:N`,
//! each cell the scenario file with the `--set` overrides and the cell's axis values
//! ([`crate::scenario::Overlay`]), validated like a file. A cell that is not a valid
//! scenario (or whose model cannot be set up) is kept, with its reason, rather than ending
//! the sweep. Cells are numbered with the first axis varying slowest and the last fastest.
//!
//! ```
//! use hopsim_io::param_sweep::{ParamAxis, ParamGrid};
//! let g = ParamGrid::new(vec![
//!     "leg.k_kn_per_m=10:20:3".parse::<ParamAxis>().unwrap(),
//!     "leg.alpha0_deg=60:70:2".parse().unwrap(),
//! ])
//! .unwrap();
//! assert_eq!(g.cells(), 6);
//! assert_eq!(g.point(3), vec![15.0, 70.0]);
//! ```

use crate::scenario::overrides::are_alternatives;
use crate::scenario::{keys, Overlay, Override, Range, RangeError, Scenario, ScenarioError};
use crate::setting::{MapSetting, SettingError};
use hopsim_analysis::apex::measure::{CriterionMeasure, MinSpeedMeasure};
use hopsim_analysis::apex::{ApexMap, Measure, Progress};
use hopsim_core::model::Body;
use hopsim_core::stance::{Dynamics, Stance};
use hopsim_core::table::{Table, Value};
use rayon::prelude::*;
use serde::Serialize;
use std::str::FromStr;

/// Most axes of a sweep.
pub const MAX_AXES: usize = 4;
/// Most cells of a sweep.
pub const MAX_SWEEP_CELLS: usize = 100_000_000;

/// One axis: a dotted scenario key and the range `A:B:N` of its values, or for a key whose
/// values are names (`leg.law`, [`NAMED`]) the list `NAME,NAME,...` of them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParamAxis {
    /// Dotted scenario key, e.g. `leg.k_kn_per_m`.
    pub key: String,
    /// Its values; for an axis of names, their indices `0:N-1:N`.
    pub range: Range,
    /// The names of an axis of names (empty for a numeric axis).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub names: Vec<String>,
}

/// The keys whose values are names that a sweep may take as an axis (`KEY=NAME,NAME,...`).
/// `simulation.dynamics` is not one: a sweep's dynamics is `--dynamics`.
pub const NAMED: &[&str] = &["leg.law", "leg.policy", "simulation.integrator"];

/// Why an axis or a grid of axes is not valid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AxisSpecError {
    /// Not `KEY=A:B:N`.
    #[error("--axis: expected KEY=A:B:N with a dotted scenario key, e.g. leg.k_kn_per_m=5:50:46, got {:?}", crate::export::cut_text(.0))]
    Syntax(String),
    /// The range does not parse.
    #[error("--axis {}: {error}", crate::export::cut_text(text))]
    Range {
        /// The axis as given.
        text: String,
        /// Why.
        error: RangeError,
    },
    /// The key is not a key of scenario files that holds a number.
    #[error(
        "--axis {}: {} is not a key of scenario files that holds a number ({why})",
        crate::export::cut_text(text),
        crate::export::cut_text(key)
    )]
    Key {
        /// The axis as given.
        text: String,
        /// The key.
        key: String,
        /// Why.
        why: String,
    },
    /// An axis of names with an empty name.
    #[error(
        "--axis {}: {} takes names: expected {}=NAME,NAME,..., e.g. leg.law=linear,segmented",
        crate::export::cut_text(text),
        crate::export::cut_text(key),
        crate::export::cut_text(key)
    )]
    Names {
        /// The axis as given.
        text: String,
        /// The key.
        key: String,
    },
    /// No axis, or too many.
    #[error("expected 1 to {MAX_AXES} --axis, got {0}")]
    Count(usize),
    /// Two axes on one key, or on two keys that exclude each other.
    #[error("--axis {a} and --axis {b}: {why}")]
    Clash {
        /// One key.
        a: String,
        /// The other.
        b: String,
        /// Why.
        why: &'static str,
    },
    /// Too many cells.
    #[error("the axes make {cells} cells, more than the {MAX_SWEEP_CELLS} a sweep may have")]
    TooManyCells {
        /// Their product.
        cells: u128,
    },
}

impl FromStr for ParamAxis {
    type Err = AxisSpecError;

    /// `KEY=A:B:N`, or `KEY=NAME,NAME,...` for a key of [`NAMED`].
    fn from_str(text: &str) -> Result<ParamAxis, AxisSpecError> {
        let (key, range) = text
            .split_once('=')
            .map(|(k, r)| (k.trim(), r.trim()))
            .filter(|(k, _)| !k.is_empty())
            .ok_or_else(|| AxisSpecError::Syntax(text.to_string()))?;
        if NAMED.contains(&key) {
            let names: Vec<String> = range.split(',').map(|n| n.trim().to_string()).collect();
            if names.iter().any(|n| n.is_empty()) {
                return Err(AxisSpecError::Names {
                    text: text.to_string(),
                    key: key.to_string(),
                });
            }
            return Ok(ParamAxis {
                key: key.to_string(),
                range: Range {
                    from: 0.0,
                    to: (names.len() - 1) as f64,
                    count: names.len(),
                },
                names,
            });
        }
        let range = range
            .parse::<Range>()
            .map_err(|error| AxisSpecError::Range {
                text: text.to_string(),
                error,
            })?;
        let why = match keys::key(key) {
            None => Some(format!(
                "the keys are those of the README's key table, e.g. {}",
                NUMERIC_EXAMPLES.join(", ")
            )),
            Some(k) if k.is_table() => Some("it is a table".to_string()),
            Some(_) if NOT_NUMERIC.contains(&key) => Some("its values are not numbers".into()),
            Some(_) => None,
        };
        if let Some(why) = why {
            return Err(AxisSpecError::Key {
                text: text.to_string(),
                key: key.to_string(),
                why,
            });
        }
        Ok(ParamAxis {
            key: key.to_string(),
            range,
            names: Vec::new(),
        })
    }
}

/// Keys a sweep is typically over (for messages).
const NUMERIC_EXAMPLES: &[&str] = &[
    "leg.k_kn_per_m",
    "leg.K",
    "leg.alpha0_deg",
    "leg.alpha_rad",
    "start.apex_speed_m_s",
    "start.apex_height_m",
    "body.mass_kg",
];

/// Keys of the key table whose values are not numbers.
const NOT_NUMERIC: &[&str] = &[
    "name",
    "description",
    "leg.stiffness",
    "leg.force_table",
    "simulation.dynamics",
    "output.plots",
    "stability.k_kn_per_m",
    "stability.K",
    "stability.alpha0_deg",
    "stability.alpha_rad",
    "stability.criterion",
    "viability.s",
    "viability.alpha_deg",
    "viability.failure_set",
];

impl ParamAxis {
    /// `KEY=A:B:N` (or `KEY=NAME,NAME,...`), as given on the command line.
    pub fn text(&self) -> String {
        if self.names.is_empty() {
            format!("{}={}", self.key, self.range)
        } else {
            format!("{}={}", self.key, self.names.join(","))
        }
    }

    /// The axis value `v` as an override of its key: an integer when the range's values are
    /// all integers (for integer keys such as `simulation.steps`), else a float.
    pub fn value(&self, v: f64) -> toml::Value {
        if !self.names.is_empty() {
            return toml::Value::String(self.names[v as usize].clone());
        }
        let integral = |x: f64| x.fract() == 0.0 && x.abs() < 9e15;
        if integral(self.range.from)
            && integral(self.range.to)
            && integral(v)
            && self.integer_steps()
        {
            toml::Value::Integer(v as i64)
        } else {
            toml::Value::Float(v)
        }
    }

    fn integer_steps(&self) -> bool {
        self.range.values().iter().all(|x| x.fract() == 0.0)
    }

    /// The override of value `v`, named `--axis KEY=A:B:N (value v)` in messages.
    pub fn override_of(&self, v: f64) -> Override {
        let shown = match self.names.get(v as usize) {
            Some(name) if !self.names.is_empty() => format!("\"{name}\""),
            _ => v.to_string(),
        };
        Override::new(
            self.key.clone(),
            self.value(v),
            format!("--axis {} (value {shown})", self.text()),
        )
    }

    /// The table value of the axis at its `j`-th value: the number, or the name.
    fn cell_value(&self, values: &[f64], j: usize) -> Value {
        match self.names.get(j) {
            Some(name) => Value::Text(name.clone().into()),
            None => Value::Float(values[j]),
        }
    }
}

/// The axes of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParamGrid {
    /// The axes, the first varying slowest.
    pub axes: Vec<ParamAxis>,
}

impl ParamGrid {
    /// One to [`MAX_AXES`] axes on distinct keys that do not exclude each other, with at most
    /// [`MAX_SWEEP_CELLS`] cells.
    pub fn new(axes: Vec<ParamAxis>) -> Result<ParamGrid, AxisSpecError> {
        if axes.is_empty() || axes.len() > MAX_AXES {
            return Err(AxisSpecError::Count(axes.len()));
        }
        for (i, a) in axes.iter().enumerate() {
            for b in &axes[..i] {
                let why = if a.key == b.key {
                    Some("two axes on one key")
                } else if are_alternatives(&a.key, &b.key) {
                    Some("the keys exclude each other (a scenario gives one of them)")
                } else {
                    None
                };
                if let Some(why) = why {
                    return Err(AxisSpecError::Clash {
                        a: b.text(),
                        b: a.text(),
                        why,
                    });
                }
            }
        }
        let cells: u128 = axes.iter().map(|a| a.range.count as u128).product();
        if cells > MAX_SWEEP_CELLS as u128 {
            return Err(AxisSpecError::TooManyCells { cells });
        }
        Ok(ParamGrid { axes })
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.axes.iter().map(|a| a.range.count).product()
    }

    /// The axis indices of cell `i` (the last axis varying fastest).
    pub fn indices(&self, mut i: usize) -> Vec<usize> {
        let mut out = vec![0; self.axes.len()];
        for (k, a) in self.axes.iter().enumerate().rev() {
            out[k] = i % a.range.count;
            i /= a.range.count;
        }
        out
    }

    /// The axis values of cell `i`.
    pub fn point(&self, i: usize) -> Vec<f64> {
        let values: Vec<Vec<f64>> = self.axes.iter().map(|a| a.range.values()).collect();
        self.indices(i)
            .iter()
            .zip(&values)
            .map(|(&j, v)| v[j])
            .collect()
    }

    /// The axes as `KEY=A:B:N` texts.
    pub fn texts(&self) -> Vec<String> {
        self.axes.iter().map(ParamAxis::text).collect()
    }
}

/// What a sweep computes per cell: the criterion's measure with its settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepSpec {
    /// The measure (its `min_speed` part is set per cell for the cell's body).
    pub measure: CriterionMeasure,
    /// Start apex speeds of the `min-speed` criterion, m/s.
    pub speed_range_m_s: (f64, f64),
    /// The stance dynamics.
    pub dynamics: Dynamics,
}

impl SweepSpec {
    /// The measure of a cell whose runner is `body`.
    pub fn measure_for(&self, body: &Body) -> CriterionMeasure {
        let mut m = self.measure;
        m.min_speed = MinSpeedMeasure::new(body, self.speed_range_m_s);
        m
    }
}

/// One cell's result.
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum CellOutcome {
    /// The measure of a valid cell, with its runner (for the SI columns).
    Done {
        /// The cell's runner.
        body: Body,
        /// What the measure gave.
        output: <CriterionMeasure as Measure>::Output,
        /// In the stable region by the measure's rule.
        stable: bool,
    },
    /// Not a valid scenario, or its model could not be set up: why.
    Invalid(String),
}

/// Why a cell is invalid, in the words of the error without the file (the table says which
/// file): `KEY: problem`.
fn reason(e: &ScenarioError) -> String {
    match e {
        ScenarioError::Override { key, problem, .. }
        | ScenarioError::Invalid { key, problem, .. } => {
            format!("{key}: {problem}")
        }
        e => e.to_string(),
    }
}

fn setting_reason(e: &SettingError) -> String {
    match e {
        SettingError::Symmetric { source, .. } => {
            format!("leg.stiffness = \"symmetric\": {source}")
        }
        #[allow(unreachable_patterns)]
        e => e.to_string(),
    }
}

/// Each axis value of a grid checked on its own, once: the override it makes and, when it is
/// not valid, the reason of every cell that has it ([`AxisChecks::of`]).
#[derive(Debug, Clone)]
pub struct AxisChecks(Vec<Vec<(Override, Option<String>)>>);

impl AxisChecks {
    /// The checks of every value of every axis of `grid` against `overlay`.
    pub fn of(overlay: &Overlay, grid: &ParamGrid) -> Self {
        AxisChecks(
            grid.axes
                .iter()
                .map(|a| {
                    a.range
                        .values()
                        .into_iter()
                        .map(|v| {
                            let o = a.override_of(v);
                            let bad = overlay.check(&o).err().map(|e| reason(&e));
                            (o, bad)
                        })
                        .collect()
                })
                .collect(),
        )
    }
}

/// Sweeps the cells `cells` of `grid` (all of them for `0..grid.cells()`): each cell's
/// scenario is `overlay` with the cell's axis values, validated; its measure is computed on the
/// map the scenario defines for `spec.dynamics`, in parallel on the current rayon pool (the
/// results do not depend on the number of threads). Each axis value is checked once.
pub fn sweep_cells(
    overlay: &Overlay,
    grid: &ParamGrid,
    spec: &SweepSpec,
    cells: std::ops::Range<usize>,
    progress: &dyn Progress,
) -> Vec<CellOutcome> {
    let checks = AxisChecks::of(overlay, grid);
    progress.start(cells.len());
    let out = sweep_checked_cells(overlay, grid, &checks, spec, cells, progress);
    progress.finish();
    out
}

/// [`sweep_cells`] with the axis values already checked (`checks`, of this `overlay` and
/// `grid`), for a sweep taken in consecutive slices of its cells: `progress` hears of each
/// cell done (the caller starts and finishes it, once for the whole sweep).
pub fn sweep_checked_cells(
    overlay: &Overlay,
    grid: &ParamGrid,
    checks: &AxisChecks,
    spec: &SweepSpec,
    cells: std::ops::Range<usize>,
    progress: &dyn Progress,
) -> Vec<CellOutcome> {
    // Groups of consecutive cells, so that cells that differ only in their leg (a sweep over
    // stiffness or angle) have their stances computed side by side.
    let groups: Vec<std::ops::Range<usize>> = cells
        .clone()
        .step_by(GROUP_CELLS)
        .map(|a| a..(a + GROUP_CELLS).min(cells.end))
        .collect();
    let out: Vec<Vec<CellOutcome>> = groups
        .par_iter()
        .map(|g| {
            let r = sweep_group(overlay, grid, checks, spec, g.clone());
            for _ in g.clone() {
                progress.cell_done();
            }
            r
        })
        .collect();
    out.into_iter().flatten().collect()
}

/// Cells computed together by [`sweep_checked_cells`]: as many as the lanes of the side by
/// side stances.
const GROUP_CELLS: usize = 4;

/// The scenario and map of a cell, or why it has none (the reason of an invalid cell).
fn prepare_cell(
    overlay: &Overlay,
    grid: &ParamGrid,
    checks: &AxisChecks,
    spec: &SweepSpec,
    i: usize,
) -> Result<(Scenario, ApexMap<Stance>), String> {
    let idx = grid.indices(i);
    let picked: Vec<&(Override, Option<String>)> =
        idx.iter().zip(&checks.0).map(|(&j, c)| &c[j]).collect();
    if let Some(bad) = picked.iter().find_map(|(_, b)| b.clone()) {
        return Err(bad);
    }
    let more: Vec<Override> = picked.iter().map(|(o, _)| o.clone()).collect();
    let s = overlay.with(&more).map_err(|e| reason(&e))?;
    let setting = MapSetting::of(&s, spec.dynamics).map_err(|e| setting_reason(&e))?;
    let map = setting.apex_map(&s);
    Ok((s, map))
}

/// The outcomes of the cells `g`: computed together ([`Measure::compute_many`], the same
/// results as one by one) when their valid cells share the stance model, the start apex and
/// the measure, else one by one.
fn sweep_group(
    overlay: &Overlay,
    grid: &ParamGrid,
    checks: &AxisChecks,
    spec: &SweepSpec,
    g: std::ops::Range<usize>,
) -> Vec<CellOutcome> {
    let prepared: Vec<Result<(Scenario, ApexMap<Stance>), String>> = g
        .map(|i| prepare_cell(overlay, grid, checks, spec, i))
        .collect();
    let valid: Vec<&(Scenario, ApexMap<Stance>)> =
        prepared.iter().filter_map(|p| p.as_ref().ok()).collect();
    let Some(&(s0, m0)) = valid.first() else {
        return prepared
            .into_iter()
            .filter_map(|p| p.err().map(CellOutcome::Invalid))
            .collect();
    };
    let measure0 = spec.measure_for(&s0.body);
    let together = valid.iter().all(|(s, m)| {
        m.model() == m0.model()
            && s.start_apex() == s0.start_apex()
            && spec.measure_for(&s.body) == measure0
    });
    let outputs: Vec<_> = if together {
        let maps: Vec<ApexMap<Stance>> = valid.iter().map(|(_, m)| *m).collect();
        measure0.compute_many(&maps, s0.start_apex())
    } else {
        valid
            .iter()
            .map(|(s, m)| spec.measure_for(&s.body).compute(m, s.start_apex()))
            .collect()
    };
    let mut outputs = outputs.into_iter();
    prepared
        .into_iter()
        .map(|p| match p {
            Err(why) => CellOutcome::Invalid(why),
            Ok((s, _)) => {
                let output = outputs.next().expect("one output per valid cell");
                let measure = spec.measure_for(&s.body);
                CellOutcome::Done {
                    body: s.body,
                    stable: measure.stable(&output).unwrap_or(false),
                    output,
                }
            }
        })
        .collect()
}

/// The table of the cells `first..first + outcomes.len()`: one column per axis (named by its
/// key), the measure's columns, `in_stable_region` and `reason` (empty for a valid cell; an
/// invalid cell has only its axis values and its reason).
pub fn sweep_table(
    grid: &ParamGrid,
    spec: &SweepSpec,
    first: usize,
    outcomes: &[CellOutcome],
) -> Table {
    let columns = spec.measure.columns();
    let mut t = Table::new(
        grid.axes
            .iter()
            .map(|a| a.key.clone())
            .chain(columns.iter().map(|c| c.to_string()))
            .chain(["in_stable_region".to_string(), "reason".to_string()]),
    );
    let values: Vec<Vec<f64>> = grid.axes.iter().map(|a| a.range.values()).collect();
    for (n, out) in outcomes.iter().enumerate() {
        let mut row: Vec<Value> = grid
            .indices(first + n)
            .iter()
            .zip(grid.axes.iter().zip(&values))
            .map(|(&j, (a, v))| a.cell_value(v, j))
            .collect();
        match out {
            CellOutcome::Done {
                body,
                output,
                stable,
            } => {
                spec.measure_for(body).values(output, body, &mut row);
                row.push((*stable).into());
                row.push(Value::Empty);
            }
            CellOutcome::Invalid(why) => {
                row.extend(columns.iter().map(|_| Value::Empty));
                row.push(Value::Empty);
                row.push(why.clone().into());
            }
        }
        t.rows.push(row);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_parse_and_name_their_problems() {
        let a: ParamAxis = "leg.K=10:20:3".parse().unwrap();
        assert_eq!(a.text(), "leg.K=10:20:3");
        assert_eq!(a.value(15.0), toml::Value::Integer(15));
        let b: ParamAxis = "leg.K=10:20:4".parse().unwrap();
        assert!(matches!(b.value(20.0), toml::Value::Float(_)));
        let err = |t: &str| t.parse::<ParamAxis>().unwrap_err().to_string();
        assert!(err("leg.K").starts_with("--axis: expected KEY=A:B:N"));
        assert_eq!(
            err("leg.K=1:2"),
            "--axis leg.K=1:2: expected A:B:N with N >= 1, got '1:2'"
        );
        assert!(err("leg.Q=1:2:2").contains("leg.Q is not a key of scenario files"));
        assert!(err("leg=1:2:2").contains("it is a table"));
        assert!(err("simulation.dynamics=1:2:2").contains("not numbers"));
        let g = |axes: &[&str]| {
            ParamGrid::new(axes.iter().map(|t| t.parse().unwrap()).collect()).map(|_| ())
        };
        assert!(g(&["leg.K=1:2:2", "leg.K=1:3:2"])
            .unwrap_err()
            .to_string()
            .contains("two axes on one key"));
        assert!(g(&["leg.K=1:2:2", "leg.k_kn_per_m=1:3:2"])
            .unwrap_err()
            .to_string()
            .contains("exclude each other"));
        assert_eq!(g(&[]).unwrap_err(), AxisSpecError::Count(0));
        assert!(g(&["leg.K=1:2:2"; 5]).is_err());
        assert!(g(&[
            "leg.K=1:2:2000",
            "body.mass_kg=1:2:2000",
            "start.apex_speed_m_s=1:2:2000"
        ])
        .is_err());
    }

    #[test]
    fn cells_are_numbered_with_the_last_axis_fastest() {
        let g = ParamGrid::new(vec![
            "leg.K=1:2:2".parse().unwrap(),
            "body.mass_kg=10:30:3".parse().unwrap(),
            "leg.alpha_rad=0.1:0.2:2".parse().unwrap(),
        ])
        .unwrap();
        assert_eq!(g.cells(), 12);
        assert_eq!(g.indices(0), [0, 0, 0]);
        assert_eq!(g.indices(1), [0, 0, 1]);
        assert_eq!(g.indices(2), [0, 1, 0]);
        assert_eq!(g.indices(11), [1, 2, 1]);
        assert_eq!(g.point(7), vec![2.0, 10.0, 0.2]);
    }
}
