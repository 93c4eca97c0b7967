//! The Python extension module `hopsim._hopsim`: thin wrappers around the `hopsim` library
//! that check their arguments, release the interpreter lock for the work, and return numpy
//! arrays, dicts and lists. The public, documented Python API is `hopsim/__init__.py`, which
//! calls these functions.
//!
//! Every bad argument raises `ValueError` with the message the command line gives for the
//! same input (for scenario files, the `Display` of the library's error with its causes, as
//! `hopsim` prints it). A step that fails is data (a failure name), never an exception.

use hopsim::apex::{self, CriterionMeasure, FixedPointOptions, Grid, SweepOptions};
use hopsim::bipedal::analysis::{self, SearchOptions};
use hopsim::bipedal::{
    Biped, BipedError, BipedFixedPoint, BipedRun, BipedSample, BipedStep, ChartCell, Config,
    Crossing, Gait, RunEnd, Section, MAX_RUN_STEPS,
};
use hopsim::choice::Choice;
use hopsim::model::{alpha0_deg_from_vertical, Apex, Body, Failure, Leg, Touchdown};
use hopsim::scenario::{
    AngleAxis, Criterion, Scenario, StartState, StiffnessAxis, MAX_ENERGY, MAX_GRID_CELLS,
    MAX_STABILITY_STEPS, MAX_TRAJECTORY_SAMPLES,
};
use hopsim::setting::{self, Axes};
use hopsim::stance::force::{LawError, LawParameter, LawParameters};
use hopsim::stance::{Dynamics, LawKind, LegLaw, NumericalStance, Stance};
use hopsim::table::{record_values, Table, Value};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use pyo3::IntoPyObjectExt;
use serde::Serialize;
use std::error::Error;
use std::f64::consts::FRAC_PI_2;
use std::path::{Path, PathBuf};

/// A `ValueError` with `message`.
fn bad(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// The message of an error and its causes, as the command line prints it (`a: b: c`, a cause
/// whose text the message already holds not repeated).
fn message(e: &dyn Error) -> String {
    let mut m = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        let c = s.to_string();
        if !m.contains(&c) {
            m.push_str(": ");
            m.push_str(&c);
        }
        source = s.source();
    }
    m
}

/// A `ValueError` from a library error.
fn bad_error(e: &dyn Error) -> PyErr {
    bad(message(e))
}

/// A choice (dynamics, criterion) by name; the error names the argument.
fn choice<T: Choice + std::str::FromStr<Err = hopsim::choice::UnknownChoice>>(
    argument: &str,
    name: &str,
) -> PyResult<T> {
    name.parse::<T>()
        .map_err(|e| bad(format!("{argument}: {e}")))
}

/// The error of a table law without its points.
const TABLE_NEEDED: &str = "force_table: law = \"table\" needs the points \
    [(compression, force), ...] in leg lengths and body weights";

/// The leg force law `law`: `linear`, `segmented` with its rest knee angle in degrees (170
/// by default), or `table` with its points (compression in leg lengths, force in body
/// weights).
fn leg_law(
    law: &str,
    knee_rest_deg: Option<f64>,
    force_table: Option<Vec<(f64, f64)>>,
) -> PyResult<LegLaw> {
    let kind: LawKind = choice("law", law)?;
    let name = |p: LawParameter| match p {
        LawParameter::KneeRestDeg => "knee_rest_deg",
        LawParameter::ForceTable => "force_table",
        LawParameter::ActuatorFraction => "actuator_fraction",
        LawParameter::DampingTime => "damping_s",
        LawParameter::Nominal => "nominal",
        LawParameter::Damping => "damping_n_s_per_m",
        LawParameter::Thrust => "thrust_m",
    };
    let params = LawParameters {
        knee_rest_deg,
        force_table: force_table.as_deref(),
        ..LawParameters::default()
    };
    LegLaw::with_parameters(kind, &params).map_err(|e| match e {
        LawError::Stray { parameter, law } => bad(format!(
            "{}: applies only to law = \"{}\" (the law is \"{law}\")",
            name(parameter),
            parameter.law()
        )),
        LawError::Missing(LawParameter::ForceTable) => bad(TABLE_NEEDED),
        LawError::Missing(p) => bad(format!(
            "law = \"{kind}\" needs {}, which only a scenario gives: load one with \
             hopsim.load_scenario and run it",
            name(p)
        )),
        LawError::Knee(e) => bad(format!("knee_rest_deg: {e}")),
        LawError::Table(e) => bad(format!("force_table: {e}")),
        LawError::Daslip(e) => bad(format!("law = \"daslip\": {e}")),
        LawError::Damped(e) => bad(format!("law = \"damped\": {e}")),
    })
}

/// The stance model of `dynamics` with the default numerical settings and the leg force law
/// `law` ([`leg_law`]); a closed form applies to the linear leg only.
fn model(
    dynamics: &str,
    law: &str,
    knee_rest_deg: Option<f64>,
    force_table: Option<Vec<(f64, f64)>>,
) -> PyResult<Stance> {
    let d: Dynamics = choice("dynamics", dynamics)?;
    let law = leg_law(law, knee_rest_deg, force_table)?;
    if !law.is_linear() && !d.integrates() {
        return Err(bad(format!(
            "dynamics: the closed-form stance \"{d}\" is derived for the linear leg only, \
             and law = \"{}\": use dynamics = \"numerical\"",
            law.name()
        )));
    }
    Ok(Stance::new(
        d,
        NumericalStance {
            law,
            ..NumericalStance::default()
        },
    ))
}

/// Checks that `v` is positive and finite.
fn positive(argument: &str, what: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(bad(format!(
            "{argument}: expected a positive finite {what}, got {v}"
        )))
    }
}

/// Checks that `v` is an angle of attack in (0, pi/2) rad from the vertical.
fn angle(argument: &str, v: f64) -> PyResult<f64> {
    if v > 0.0 && v < FRAC_PI_2 {
        Ok(v)
    } else {
        Err(bad(format!(
            "{argument}: expected an angle of attack in (0, pi/2) rad from the vertical, got {v}"
        )))
    }
}

/// The apex map of a dimensionless setting, its arguments checked.
fn apex_map_of(
    k: f64,
    alpha: f64,
    energy: f64,
    dynamics: &str,
    law: &str,
    knee_rest_deg: Option<f64>,
    force_table: Option<Vec<(f64, f64)>>,
) -> PyResult<apex::ApexMap<Stance>> {
    let k = positive("K", "dimensionless stiffness", k)?;
    let alpha = angle("alpha", alpha)?;
    if !energy.is_finite() {
        return Err(bad(format!(
            "energy: expected a finite dimensionless energy (units of m g l0), got {energy}"
        )));
    }
    Ok(apex::ApexMap::new(
        model(dynamics, law, knee_rest_deg, force_table)?,
        Leg { k, alpha },
        energy,
    ))
}

/// A JSON value as a Python object (objects become dicts, arrays lists, `null` None).
fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value as J;
    match v {
        J::Null => Ok(py.None().into_bound(py)),
        J::Bool(b) => b.into_bound_py_any(py),
        J::Number(n) => {
            if let Some(u) = n.as_u64() {
                u.into_bound_py_any(py)
            } else if let Some(i) = n.as_i64() {
                i.into_bound_py_any(py)
            } else {
                n.as_f64().unwrap_or(f64::NAN).into_bound_py_any(py)
            }
        }
        J::String(s) => s.into_bound_py_any(py),
        J::Array(a) => {
            let list = PyList::empty(py);
            for x in a {
                list.append(json_to_py(py, x)?)?;
            }
            Ok(list.into_any())
        }
        J::Object(o) => {
            let dict = PyDict::new(py);
            for (k, x) in o {
                dict.set_item(k, json_to_py(py, x)?)?;
            }
            Ok(dict.into_any())
        }
    }
}

/// A serialisable value as a Python object, through its JSON form (floats exact).
fn to_py<'py, T: Serialize>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
    let j = serde_json::to_value(v).map_err(|e| bad(e.to_string()))?;
    json_to_py(py, &j)
}

/// The columns of a table as a dict of numpy arrays (text columns as lists of str, which the
/// Python side turns into arrays). `kinds` is a row whose value types give each column's type
/// (that of `T::default()` for a table of records): floats and empties give float arrays with
/// NaN where a value is empty, integers integer arrays (float if one is empty), booleans bool
/// arrays.
fn columns<'py>(py: Python<'py>, t: &Table, kinds: &[Value]) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    for (i, name) in t.columns.iter().enumerate() {
        let col = t.rows.iter().map(|r| &r[i]);
        let kind = kinds.get(i).unwrap_or(&Value::Empty);
        let has_empty = t.rows.iter().any(|r| matches!(r[i], Value::Empty));
        let array = match kind {
            Value::Bool(_) => col
                .map(|v| matches!(v, Value::Bool(true)))
                .collect::<Vec<bool>>()
                .into_pyarray(py)
                .into_any(),
            Value::Text(_) => {
                let list = PyList::empty(py);
                for v in col {
                    list.append(v.to_field().as_ref())?;
                }
                list.into_any()
            }
            Value::Int(_) | Value::SignedInt(_) if !has_empty => col
                .map(|v| match v {
                    Value::Int(x) => *x as i64,
                    Value::SignedInt(x) => *x,
                    _ => 0,
                })
                .collect::<Vec<i64>>()
                .into_pyarray(py)
                .into_any(),
            _ => col
                .map(|v| v.as_f64().unwrap_or(f64::NAN))
                .collect::<Vec<f64>>()
                .into_pyarray(py)
                .into_any(),
        };
        dict.set_item(name.as_ref(), array)?;
    }
    Ok(dict)
}

/// The columns of a list of records (`steps.csv`, `trajectory.csv`).
fn record_columns<'py, T: Serialize + Default>(
    py: Python<'py>,
    rows: &[T],
) -> PyResult<Bound<'py, PyDict>> {
    let t = Table::from_records(rows).map_err(|e| bad(e.to_string()))?;
    let kinds =
        record_values(rows.first().unwrap_or(&T::default())).map_err(|e| bad(e.to_string()))?;
    columns(py, &t, &kinds)
}

/// A scenario from a file or from text (`source` names it in errors).
fn scenario(path: Option<PathBuf>, text: Option<&str>, source: &str) -> PyResult<Scenario> {
    match (path, text) {
        (Some(p), _) => Scenario::from_file(&p),
        (None, Some(t)) => Scenario::from_str(t, Path::new(source)),
        (None, None) => return Err(bad("scenario: expected a path, TOML text or a dict")),
    }
    .map_err(|e| bad_error(&e))
}

/// The boundary-value problem (15) for a touchdown: `K*`, `T*` and the paper's
/// approximations, as `hopsim solve --json` reports them.
#[pyfunction]
#[pyo3(signature = (vx, vy, alpha, dynamics = "numerical", law = "linear", knee_rest_deg = None, force_table = None))]
#[allow(clippy::too_many_arguments)]
fn solve<'py>(
    py: Python<'py>,
    vx: f64,
    vy: f64,
    alpha: f64,
    dynamics: &str,
    law: &str,
    knee_rest_deg: Option<f64>,
    force_table: Option<Vec<(f64, f64)>>,
) -> PyResult<Bound<'py, PyAny>> {
    for (name, v) in [("vx", vx), ("vy", vy), ("alpha", alpha)] {
        if !v.is_finite() {
            return Err(bad(format!("{name}: expected a finite number, got {v}")));
        }
    }
    if vx <= 0.0 {
        return Err(bad(format!(
            "vx: expected a positive forward Froude number V_X, got {vx}"
        )));
    }
    if vy <= 0.0 {
        return Err(bad(format!(
            "vy: expected a positive downward Froude number V_Y, got {vy}"
        )));
    }
    angle("alpha", alpha)?;
    let stance = model(dynamics, law, knee_rest_deg, force_table)?;
    let td = Touchdown::new(vx, vy, alpha);
    let mut r = py
        .detach(|| hopsim::bvp::report(&td, &stance))
        .map_err(|e| bad_error(&e))?;
    if law != "linear" {
        // The paper's closed forms are those of the linear leg.
        r.k_tilde = None;
        r.k_tilde_star = f64::NAN;
        r.t_c_tilde = None;
    }
    to_py(py, &r)
}

/// `P_e(y)` at each apex height of `y` (NaN where undefined) and the failure of each point
/// (an index into `FAILURES` plus one; 0 where defined), in parallel without the GIL.
#[pyfunction]
#[pyo3(signature = (y, k, alpha, energy, dynamics = "numerical", law = "linear", knee_rest_deg = None, force_table = None))]
#[allow(clippy::too_many_arguments)]
fn apex_map<'py>(
    py: Python<'py>,
    y: PyReadonlyArray1<'py, f64>,
    k: f64,
    alpha: f64,
    energy: f64,
    dynamics: &str,
    law: &str,
    knee_rest_deg: Option<f64>,
    force_table: Option<Vec<(f64, f64)>>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let map = apex_map_of(k, alpha, energy, dynamics, law, knee_rest_deg, force_table)?;
    let ys = y.as_array().to_vec();
    if let Some(i) = ys.iter().position(|v| !v.is_finite()) {
        return Err(bad(format!(
            "y: expected finite apex heights (units of l0), got {} at index {i}",
            ys[i]
        )));
    }
    let out = py.detach(|| apex::par_map(&ys, |&y| map.next_height(y), &()));
    let values: Vec<f64> = out
        .iter()
        .map(|r| *r.as_ref().unwrap_or(&f64::NAN))
        .collect();
    let codes: Vec<u8> = out.iter().map(|r| failure_code(r.as_ref().err())).collect();
    Ok((
        values.into_pyarray(py).into_any(),
        codes.into_pyarray(py).into_any(),
    ))
}

/// 0 for no failure, else one plus the failure's index in `Failure::ALL`.
fn failure_code(f: Option<&Failure>) -> u8 {
    f.and_then(|f| Failure::ALL.iter().position(|x| x == f))
        .map_or(0, |i| i as u8 + 1)
}

/// The fixed points of `P_e` (default search settings), as a list of dicts.
#[pyfunction]
#[pyo3(signature = (k, alpha, energy, dynamics = "numerical", law = "linear", knee_rest_deg = None, force_table = None))]
#[allow(clippy::too_many_arguments)]
fn fixed_points<'py>(
    py: Python<'py>,
    k: f64,
    alpha: f64,
    energy: f64,
    dynamics: &str,
    law: &str,
    knee_rest_deg: Option<f64>,
    force_table: Option<Vec<(f64, f64)>>,
) -> PyResult<Bound<'py, PyList>> {
    let map = apex_map_of(k, alpha, energy, dynamics, law, knee_rest_deg, force_table)?;
    let r = py.detach(|| map.fixed_points(&FixedPointOptions::default()));
    let list = PyList::empty(py);
    for p in &r.fixed_points {
        let d = PyDict::new(py);
        d.set_item("apex_height", p.apex_height)?;
        d.set_item("slope", p.slope)?;
        d.set_item("slope_error", p.slope_error)?;
        d.set_item("stable", p.stable)?;
        d.set_item("loss_of_stability", p.loss_of_stability())?;
        d.set_item("residual", p.residual)?;
        list.append(d)?;
    }
    Ok(list)
}

/// A stability sweep of the grid `alpha` (rows) x `K` (columns) from a start apex, as 2-D
/// arrays; the GIL is released for the sweep.
#[pyfunction]
#[pyo3(signature = (k, alpha, start_height, start_speed, steps = 24, criterion = "steps", dynamics = "numerical", law = "linear", knee_rest_deg = None, force_table = None))]
#[allow(clippy::too_many_arguments)]
fn stability<'py>(
    py: Python<'py>,
    k: PyReadonlyArray1<'py, f64>,
    alpha: PyReadonlyArray1<'py, f64>,
    start_height: f64,
    start_speed: f64,
    steps: i64,
    criterion: &str,
    dynamics: &str,
    law: &str,
    knee_rest_deg: Option<f64>,
    force_table: Option<Vec<(f64, f64)>>,
) -> PyResult<Bound<'py, PyDict>> {
    let ks = k.as_array().to_vec();
    let alphas = alpha.as_array().to_vec();
    for (i, &v) in ks.iter().enumerate() {
        positive(&format!("K[{i}]"), "dimensionless stiffness", v)?;
    }
    for (i, &v) in alphas.iter().enumerate() {
        angle(&format!("alpha[{i}]"), v)?;
    }
    if ks.len().saturating_mul(alphas.len()) > MAX_GRID_CELLS {
        return Err(bad(format!(
            "K x alpha: expected at most {MAX_GRID_CELLS} cells, got {} x {} = {}",
            ks.len(),
            alphas.len(),
            ks.len() * alphas.len()
        )));
    }
    let height = positive("start_height", "dimensionless apex height", start_height)?;
    let speed = positive("start_speed", "dimensionless forward speed", start_speed)?;
    if !(1..=MAX_STABILITY_STEPS as i64).contains(&steps) {
        return Err(bad(format!(
            "steps: expected an integer in 1..={MAX_STABILITY_STEPS}, got {steps}"
        )));
    }
    let criterion: Criterion = choice("criterion", criterion)?;
    let stance = model(dynamics, law, knee_rest_deg, force_table)?;
    let measure = CriterionMeasure::new(criterion, steps as usize);
    let grid = Grid::new(ks, alphas);
    let start = Apex { height, speed };
    let r = py.detach(|| apex::sweep(stance, &grid, &SweepOptions::new(start), &measure, &()));

    let shape = (grid.alpha_values.len(), grid.k_values.len());
    let dict = PyDict::new(py);
    // A row-major grid of cell values as a 2-D numpy array.
    macro_rules! array2 {
        ($ty:ty, $values:expr) => {
            Array2::<$ty>::from_shape_vec(shape, $values)
                .map_err(|e| bad(e.to_string()))?
                .into_pyarray(py)
        };
    }
    // Every column of the measure's table, read by name (a measure's new columns arrive
    // without an edit here). The table is written for a leg of 1 m at standard gravity (the
    // measures' default runner): lengths in m equal the dimensionless ones, and a `_m` column
    // whose dimensionless twin exists is left out.
    let table = r.table(&measure, &Body::new(1.0, 1.0));
    for (i, name) in table.columns.iter().enumerate().skip(2) {
        let column: Vec<&Value> = table.rows.iter().map(|row| &row[i]).collect();
        if column.iter().all(|v| **v == Value::Empty) {
            continue;
        }
        if let Some(twin) = name.strip_suffix("_m") {
            if table.columns.iter().any(|c| c == twin) {
                continue;
            }
        }
        let all = |f: fn(&Value) -> bool| column.iter().all(|v| f(v));
        if name == "failure" {
            // Codes (0: none), named again by the Python package.
            let codes = column.iter().map(|v| match v {
                Value::Text(t) => failure_code(t.parse::<Failure>().ok().as_ref()),
                _ => 0,
            });
            dict.set_item("failure_code", array2!(u8, codes.collect()))?;
        } else if all(|v| matches!(v, Value::Bool(_))) {
            let values = column.iter().map(|v| matches!(v, Value::Bool(true)));
            dict.set_item(name.as_ref(), array2!(bool, values.collect()))?;
        } else if all(|v| matches!(v, Value::Int(_) | Value::SignedInt(_))) {
            let values = column.iter().map(|v| v.as_f64().unwrap_or(0.0) as i64);
            dict.set_item(name.as_ref(), array2!(i64, values.collect()))?;
        } else if all(|v| v.as_f64().is_some() || *v == Value::Empty) {
            let values = column.iter().map(|v| v.as_f64().unwrap_or(f64::NAN));
            dict.set_item(name.as_ref(), array2!(f64, values.collect()))?;
        } else {
            let values: Vec<String> = column.iter().map(|v| v.to_field().into_owned()).collect();
            dict.set_item(name.as_ref(), values)?;
        }
    }
    dict.set_item("stable_mask", array2!(bool, r.stable_mask(&measure)))?;
    dict.set_item("criterion", criterion.name())?;
    dict.set_item("rule", measure.rule())?;
    dict.set_item("energy", r.energy)?;
    Ok(dict)
}

/// The legs of the bipedal model: an elastic force law ([`leg_law`]). A lossy law (`daslip`,
/// `damped`) is refused with the model's own message, before its missing parameters are.
fn biped_law(
    law: &str,
    knee_rest_deg: Option<f64>,
    force_table: Option<Vec<(f64, f64)>>,
) -> PyResult<LegLaw> {
    let kind: LawKind = choice("law", law)?;
    if matches!(kind, LawKind::Daslip | LawKind::Damped) {
        return Err(bad(format!("law: {}", BipedError::LossyLaw(kind.name()))));
    }
    leg_law(law, knee_rest_deg, force_table)
}

/// The bipedal model with legs of `law` at stiffness `k` and angle of attack `alpha` (from
/// the vertical), default settings; `k_name` and `alpha_name` name the arguments in errors.
fn biped_of(law: LegLaw, k: f64, alpha: f64, k_name: &str, alpha_name: &str) -> PyResult<Biped> {
    let k = positive(k_name, "dimensionless stiffness", k)?;
    let alpha = angle(alpha_name, alpha)?;
    Biped::new(law, k, alpha).map_err(|e| bad(format!("{k_name}, {alpha_name}: {e}")))
}

/// Checks that `energy` is a positive dimensionless energy of at most [`MAX_ENERGY`].
fn biped_energy(argument: &str, energy: f64) -> PyResult<f64> {
    if energy.is_finite() && energy > 0.0 && energy <= MAX_ENERGY {
        Ok(energy)
    } else {
        Err(bad(format!(
            "{argument}: expected a positive finite dimensionless energy (units of m g l0) of \
             at most {MAX_ENERGY:e}, got {energy}"
        )))
    }
}

/// A fixed point of the bipedal model as a dict (its section's state, the Jacobian and its
/// eigenvalues, the gait and the step's times).
fn biped_fixed_point<'py>(py: Python<'py>, p: &BipedFixedPoint) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("section", p.section.name())?;
    d.set_item("height", p.height)?;
    d.set_item("vertical_speed", p.vertical_speed)?;
    d.set_item("forward_speed", p.forward_speed)?;
    d.set_item("vlo", p.vlo.to_vec())?;
    d.set_item(
        "jacobian",
        p.jacobian.iter().map(|r| r.to_vec()).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "eigenvalues",
        p.eigenvalues.iter().map(|e| e.to_vec()).collect::<Vec<_>>(),
    )?;
    d.set_item("neutral", p.neutral)?;
    d.set_item("spectral_radius", p.spectral_radius)?;
    d.set_item("stable", p.stable)?;
    d.set_item("gait", p.gait.name())?;
    d.set_item("step_length", p.step_length)?;
    d.set_item("step_time", p.step_time)?;
    d.set_item("mean_speed", p.mean_speed)?;
    d.set_item("single_support", p.single_support)?;
    d.set_item("double_support", p.double_support)?;
    d.set_item("flight", p.flight)?;
    d.set_item("peak_force", p.peak_force)?;
    d.set_item("residual", p.residual)?;
    Ok(d)
}

/// The periodic gaits of the bipedal model at `energy` (the library's default search), as a
/// list of dicts; the GIL is released for the search.
#[pyfunction]
#[pyo3(signature = (k, alpha, energy, law = "linear", knee_rest_deg = None, force_table = None))]
fn bipedal_fixed_points<'py>(
    py: Python<'py>,
    k: f64,
    alpha: f64,
    energy: f64,
    law: &str,
    knee_rest_deg: Option<f64>,
    force_table: Option<Vec<(f64, f64)>>,
) -> PyResult<Bound<'py, PyList>> {
    let law = biped_law(law, knee_rest_deg, force_table)?;
    let biped = biped_of(law, k, alpha, "K", "alpha")?;
    let energy = biped_energy("energy", energy)?;
    let points = py.detach(|| analysis::fixed_points(&biped, energy, &SearchOptions::default()));
    let list = PyList::empty(py);
    for p in &points {
        list.append(biped_fixed_point(py, p)?)?;
    }
    Ok(list)
}

/// Why a bipedal run is refused once started.
enum BipedRunError {
    /// Its trajectory would exceed [`MAX_TRAJECTORY_SAMPLES`]: the samples it needs (at
    /// least) and the time the run reaches.
    Samples { needed: f64, t_end: f64 },
}

/// A column of floats, one per step.
fn step_column<'py>(
    py: Python<'py>,
    steps: &[BipedStep],
    f: impl Fn(&BipedStep) -> f64,
) -> Bound<'py, PyAny> {
    steps
        .iter()
        .map(f)
        .collect::<Vec<f64>>()
        .into_pyarray(py)
        .into_any()
}

/// A column of floats, one per sample.
fn sample_column<'py>(
    py: Python<'py>,
    samples: &[BipedSample],
    f: impl Fn(&BipedSample) -> f64,
) -> Bound<'py, PyAny> {
    samples
        .iter()
        .map(f)
        .collect::<Vec<f64>>()
        .into_pyarray(py)
        .into_any()
}

/// `steps` steps of the bipedal model (each to the next VLO) from a VLO or an apex, with the
/// trajectory sampled every `sample_interval` (at most [`MAX_TRAJECTORY_SAMPLES`] samples, as
/// `hopsim run`); the GIL is released for the run.
#[pyfunction]
#[pyo3(signature = (k, alpha, steps, start, height, speed, vertical_speed = 0.0, sample_interval = None, law = "linear", knee_rest_deg = None, force_table = None))]
#[allow(clippy::too_many_arguments)]
fn bipedal_simulate<'py>(
    py: Python<'py>,
    k: f64,
    alpha: f64,
    steps: i64,
    start: &str,
    height: f64,
    speed: f64,
    vertical_speed: f64,
    sample_interval: Option<f64>,
    law: &str,
    knee_rest_deg: Option<f64>,
    force_table: Option<Vec<(f64, f64)>>,
) -> PyResult<Bound<'py, PyDict>> {
    let law = biped_law(law, knee_rest_deg, force_table)?;
    let biped = biped_of(law, k, alpha, "K", "alpha")?;
    if !(1..=MAX_RUN_STEPS as i64).contains(&steps) {
        return Err(bad(format!(
            "steps: expected an integer in 1..={MAX_RUN_STEPS}, got {steps}"
        )));
    }
    let steps = steps as usize;
    let section: Section = choice("start", start)?;
    let height = positive("height", "dimensionless height (units of l0)", height)?;
    let speed = positive(
        "speed",
        "dimensionless forward speed (Froude number)",
        speed,
    )?;
    if !vertical_speed.is_finite() {
        return Err(bad(format!(
            "vertical_speed: expected a finite dimensionless vertical speed, got {vertical_speed}"
        )));
    }
    let config = match section {
        Section::Vlo => {
            if height > 1.0 {
                return Err(bad(format!(
                    "height: at the vertical leg orientation the stance leg is vertical and at \
                     most its rest length: expected a height in (0, 1] (units of l0), got {height}"
                )));
            }
            Config::at_vlo(height, speed, vertical_speed)
        }
        Section::Apex => {
            if vertical_speed != 0.0 {
                return Err(bad(format!(
                    "vertical_speed: an apex has no vertical speed: expected 0 with \
                     start = \"apex\", got {vertical_speed}"
                )));
            }
            Config::at_apex(height, speed)
        }
    };
    let energy = biped_energy("height, speed, vertical_speed", biped.energy(&config))?;
    let interval = sample_interval
        .map(|dt| {
            positive(
                "sample_interval",
                "dimensionless sampling interval (units of sqrt(l0/g))",
                dt,
            )
        })
        .transpose()?;
    let limit = MAX_TRAJECTORY_SAMPLES as usize;
    let out = py.detach(|| -> Result<BipedRun, BipedRunError> {
        if let Some(dt) = interval {
            // The run's duration first (a run without samples is cheap next to its samples),
            // so that a trajectory over the limit is refused before it is computed.
            let mut c = config;
            for _ in 0..steps {
                if biped.step_to(&mut c, Section::Vlo, None).is_err() {
                    break;
                }
            }
            let needed = ((c.t - config.t) / dt).floor() + 2.0;
            if needed.is_nan() || needed > limit as f64 {
                return Err(BipedRunError::Samples { needed, t_end: c.t });
            }
        }
        let run = biped.run(config, steps, interval, limit);
        match &run.trace {
            Some(tr) if tr.dropped > 0 => Err(BipedRunError::Samples {
                needed: (tr.samples.len() + tr.dropped) as f64,
                t_end: run.steps.last().map_or(config.t, |s| s.t1),
            }),
            _ => Ok(run),
        }
    });
    let run = out.map_err(|e| match e {
        BipedRunError::Samples { needed, t_end } => bad(format!(
            "sample_interval: the trajectory of this run ({steps} steps to t = {t_end:.6}, \
             sampled every {}) needs {needed:.0} samples, over the limit of \
             {MAX_TRAJECTORY_SAMPLES} (that of hopsim run): raise sample_interval, lower steps, \
             or sample no trajectory (sample_interval = None)",
            interval.unwrap_or(f64::NAN)
        )),
    })?;

    let dict = PyDict::new(py);
    let s = &run.steps;
    let table = PyDict::new(py);
    table.set_item(
        "step",
        s.iter()
            .map(|x| x.step as i64)
            .collect::<Vec<i64>>()
            .into_pyarray(py),
    )?;
    table.set_item(
        "gait",
        s.iter().map(|x| x.gait.name()).collect::<Vec<&str>>(),
    )?;
    table.set_item("t_start", step_column(py, s, |x| x.t0))?;
    table.set_item("t_end", step_column(py, s, |x| x.t1))?;
    table.set_item("single_support", step_column(py, s, |x| x.single_support))?;
    table.set_item("double_support", step_column(py, s, |x| x.double_support))?;
    table.set_item("flight", step_column(py, s, |x| x.flight))?;
    table.set_item(
        "touchdowns",
        s.iter()
            .map(|x| x.touchdowns as i64)
            .collect::<Vec<i64>>()
            .into_pyarray(py),
    )?;
    table.set_item(
        "step_length",
        step_column(py, s, |x| x.step_length.unwrap_or(f64::NAN)),
    )?;
    table.set_item("distance", step_column(py, s, |x| x.distance))?;
    table.set_item("mean_speed", step_column(py, s, |x| x.mean_speed()))?;
    table.set_item("peak_force_0", step_column(py, s, |x| x.peak_force[0]))?;
    table.set_item("peak_force_1", step_column(py, s, |x| x.peak_force[1]))?;
    table.set_item(
        "peak_vertical_force",
        step_column(py, s, |x| x.peak_vertical_force),
    )?;
    let vlo = |f: fn(&Crossing) -> f64| move |x: &BipedStep| x.vlo.as_ref().map_or(f64::NAN, f);
    table.set_item("vlo_height", step_column(py, s, vlo(|c| c.height)))?;
    table.set_item("vlo_vertical_speed", step_column(py, s, vlo(|c| c.vy)))?;
    table.set_item("vlo_forward_speed", step_column(py, s, vlo(|c| c.vx)))?;
    table.set_item("vlo_force", step_column(py, s, vlo(|c| c.force)))?;
    let apex = |f: fn(&Crossing) -> f64| move |x: &BipedStep| x.apex.as_ref().map_or(f64::NAN, f);
    table.set_item("apex_height", step_column(py, s, apex(|c| c.height)))?;
    table.set_item("apex_forward_speed", step_column(py, s, apex(|c| c.vx)))?;
    table.set_item("energy_drift", step_column(py, s, |x| x.energy_drift))?;
    dict.set_item("steps", table)?;
    let (outcome, failed_step) = match run.end {
        RunEnd::Completed => ("completed", None),
        RunEnd::Failed { step, failure } => (failure.name(), Some(step)),
    };
    dict.set_item("outcome", outcome)?;
    dict.set_item("failed_step", failed_step)?;
    dict.set_item("steps_completed", run.steps.len())?;
    dict.set_item("energy", energy)?;
    dict.set_item("max_energy_drift", run.max_energy_drift)?;
    if let Some(tr) = &run.trace {
        let v = &tr.samples;
        let t = PyDict::new(py);
        t.set_item("t", sample_column(py, v, |x| x.t))?;
        t.set_item("x", sample_column(py, v, |x| x.s[0]))?;
        t.set_item("y", sample_column(py, v, |x| x.s[1]))?;
        t.set_item("vx", sample_column(py, v, |x| x.s[2]))?;
        t.set_item("vy", sample_column(py, v, |x| x.s[3]))?;
        t.set_item(
            "phase",
            v.iter().map(|x| x.phase.name()).collect::<Vec<&str>>(),
        )?;
        t.set_item("force_0", sample_column(py, v, |x| x.force[0]))?;
        t.set_item("force_1", sample_column(py, v, |x| x.force[1]))?;
        t.set_item("grf_x", sample_column(py, v, |x| x.ground[0]))?;
        t.set_item("grf_y", sample_column(py, v, |x| x.ground[1]))?;
        t.set_item(
            "foot_0",
            sample_column(py, v, |x| x.feet[0].unwrap_or(f64::NAN)),
        )?;
        t.set_item(
            "foot_1",
            sample_column(py, v, |x| x.feet[1].unwrap_or(f64::NAN)),
        )?;
        dict.set_item("trajectory", t)?;
    }
    Ok(dict)
}

/// 0 for no gait, else one plus the gait's index in `Gait::ALL`.
fn gait_code(g: Option<Gait>) -> u8 {
    g.and_then(|g| Gait::ALL.iter().position(|x| *x == g))
        .map_or(0, |i| i as u8 + 1)
}

/// A chart of the bipedal model over the grid `alpha` (rows) x `K` (columns) at `energy`: per
/// cell, whether a stable periodic gait exists, the gait of the best one (a code: 0 none, else
/// one plus its index in `GAITS`), its spectral radius, mean speed and step length (NaN
/// where none) and the number of gaits found; the GIL is released for the chart.
#[pyfunction]
#[pyo3(signature = (k, alpha, energy, law = "linear", knee_rest_deg = None, force_table = None))]
#[allow(clippy::too_many_arguments)]
fn bipedal_stability<'py>(
    py: Python<'py>,
    k: PyReadonlyArray1<'py, f64>,
    alpha: PyReadonlyArray1<'py, f64>,
    energy: f64,
    law: &str,
    knee_rest_deg: Option<f64>,
    force_table: Option<Vec<(f64, f64)>>,
) -> PyResult<Bound<'py, PyDict>> {
    let ks = k.as_array().to_vec();
    let alphas = alpha.as_array().to_vec();
    let law = biped_law(law, knee_rest_deg, force_table)?;
    for (i, &v) in ks.iter().enumerate() {
        positive(&format!("K[{i}]"), "dimensionless stiffness", v)?;
    }
    for (i, &v) in alphas.iter().enumerate() {
        angle(&format!("alpha[{i}]"), v)?;
    }
    if ks.len().saturating_mul(alphas.len()) > MAX_GRID_CELLS {
        return Err(bad(format!(
            "K x alpha: expected at most {MAX_GRID_CELLS} cells, got {} x {} = {}",
            ks.len(),
            alphas.len(),
            ks.len() * alphas.len()
        )));
    }
    let energy = biped_energy("energy", energy)?;
    let mut cells = Vec::with_capacity(ks.len() * alphas.len());
    for (i, &a) in alphas.iter().enumerate() {
        for (j, &kv) in ks.iter().enumerate() {
            let b = biped_of(law, kv, a, &format!("K[{j}]"), &format!("alpha[{i}]"))?;
            cells.push((b, energy));
        }
    }
    let r: Vec<ChartCell> = py.detach(|| analysis::chart(&cells, &SearchOptions::default(), &()));
    let shape = (alphas.len(), ks.len());
    macro_rules! array2 {
        ($ty:ty, $f:expr) => {
            Array2::<$ty>::from_shape_vec(shape, r.iter().map($f).collect())
                .map_err(|e| bad(e.to_string()))?
                .into_pyarray(py)
        };
    }
    let dict = PyDict::new(py);
    dict.set_item("stable", array2!(bool, |c: &ChartCell| c.stable))?;
    dict.set_item("gait_code", array2!(u8, |c: &ChartCell| gait_code(c.gait)))?;
    dict.set_item(
        "spectral_radius",
        array2!(f64, |c: &ChartCell| c.spectral_radius.unwrap_or(f64::NAN)),
    )?;
    dict.set_item(
        "mean_speed",
        array2!(f64, |c: &ChartCell| c.mean_speed.unwrap_or(f64::NAN)),
    )?;
    dict.set_item(
        "step_length",
        array2!(f64, |c: &ChartCell| c.step_length.unwrap_or(f64::NAN)),
    )?;
    dict.set_item(
        "fixed_points",
        array2!(i64, |c: &ChartCell| c.fixed_points as i64),
    )?;
    dict.set_item("energy", energy)?;
    Ok(dict)
}

/// Runs a scenario (a file, or TOML text named `source`) with its dynamics or `dynamics`:
/// `summary` (`summary.json`), `steps` and `trajectory` (the columns of the CSV files).
#[pyfunction]
#[pyo3(signature = (path = None, text = None, source = "scenario.toml", dynamics = None))]
fn simulate<'py>(
    py: Python<'py>,
    path: Option<PathBuf>,
    text: Option<&str>,
    source: &str,
    dynamics: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = scenario(path, text, source)?;
    let d = dynamics
        .map(|d| choice::<Dynamics>("dynamics", d))
        .transpose()?;
    let out = py
        .detach(|| setting::simulate(s, d))
        .map_err(|e| bad_error(&e))?;
    let dict = PyDict::new(py);
    dict.set_item("summary", to_py(py, &out.summary)?)?;
    dict.set_item("steps", record_columns(py, &out.summary.steps)?)?;
    dict.set_item("trajectory", record_columns(py, &out.trajectory_si())?)?;
    Ok(dict)
}

/// Validates a scenario (a file, or TOML text named `source`) and returns its resolved
/// setting (stiffness solved with its dynamics or `dynamics`).
#[pyfunction]
#[pyo3(signature = (path = None, text = None, source = "scenario.toml", dynamics = None))]
fn load_scenario<'py>(
    py: Python<'py>,
    path: Option<PathBuf>,
    text: Option<&str>,
    source: &str,
    dynamics: Option<&str>,
) -> PyResult<Bound<'py, PyAny>> {
    let s = scenario(path, text, source)?;
    let d = match dynamics {
        Some(d) => choice::<Dynamics>("dynamics", d)?,
        None => s.dynamics,
    };
    let stiffness = py
        .detach(|| setting::resolve_stiffness(&s, d))
        .map_err(|e| bad_error(&e))?;
    let b = s.body;
    let start = s.start_apex();
    let td = s.touchdown();
    let start_given = match s.start {
        StartState::Apex {
            height_m,
            speed_m_s,
        } => serde_json::json!({"apex_height_m": height_m, "apex_speed_m_s": speed_m_s}),
        StartState::Touchdown { vx_m_s, vy_m_s } => {
            serde_json::json!({"touchdown_vx_m_s": vx_m_s, "touchdown_vy_m_s": vy_m_s})
        }
        StartState::Vlo {
            height_m,
            speed_m_s,
        } => serde_json::json!({"vlo_height_m": height_m, "vlo_speed_m_s": speed_m_s}),
    };
    let stability = s.stability.as_ref().map(|g| {
        let axes = Axes::new(g, &b);
        serde_json::json!({
            "K": axes.k_values,
            "k_kn_per_m": axes.k_kn,
            "alpha_rad": axes.alpha_values,
            "alpha0_deg": axes.alpha0_deg,
            "stiffness_axis": match g.stiffness {
                StiffnessAxis::KknPerM(_) => "k_kn_per_m",
                StiffnessAxis::K(_) => "K",
            },
            "angle_axis": match g.angle {
                AngleAxis::Alpha0Deg(_) => "alpha0_deg",
                AngleAxis::AlphaRad(_) => "alpha_rad",
            },
            "steps": g.steps,
            "criterion": g.criterion.name(),
        })
    });
    let v = serde_json::json!({
        "name": s.name,
        "description": s.description,
        "source": s.source.display().to_string(),
        "body": b,
        "K": stiffness.k,
        "k_kn_per_m": b.physical_stiffness(stiffness.k) / 1000.0,
        "stiffness_source": stiffness.source,
        "alpha_rad": s.alpha_rad,
        "alpha0_deg": alpha0_deg_from_vertical(s.alpha_rad),
        "start": start_given,
        "start_apex_height": start.height,
        "start_apex_speed": start.speed,
        "start_apex_height_m": start.height * b.leg_length_m,
        "start_apex_speed_m_s": start.speed * b.speed_scale(),
        "touchdown_vx": td.vx,
        "touchdown_vy": td.vy,
        "energy": start.energy(),
        "energy_j": start.energy() * b.energy_scale(),
        "steps": s.steps,
        "dynamics": d.name(),
        "integrator": s.integrator.name(),
        "rtol": s.tolerances.rtol,
        "atol": s.tolerances.atol,
        "max_stance_time": s.max_stance_time,
        "sample_rate_hz": s.sample_rate_hz,
        "plots": s.plots,
        "stability": stability,
        "law": s.law.name(),
        "knee_rest_deg": match s.law {
            LegLaw::Segmented(l) => Some(l.knee_rest().to_degrees()),
            _ => None,
        },
    });
    json_to_py(py, &v)
}

/// The units of a body (`model::Body`): length `l0` (m), time `sqrt(l0/g)` (s), speed
/// `sqrt(g l0)` (m/s), force `m g` (N), energy `m g l0` (J).
#[pyfunction]
#[pyo3(signature = (mass_kg, leg_length_m, gravity_m_s2 = hopsim::model::STANDARD_GRAVITY))]
fn body_scales<'py>(
    py: Python<'py>,
    mass_kg: f64,
    leg_length_m: f64,
    gravity_m_s2: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let body = Body {
        mass_kg: positive("mass_kg", "number of kilograms", mass_kg)?,
        leg_length_m: positive("leg_length_m", "number of metres", leg_length_m)?,
        gravity_m_s2: positive("gravity_m_s2", "number of m/s^2", gravity_m_s2)?,
    };
    let d = PyDict::new(py);
    d.set_item("length_m", body.leg_length_m)?;
    d.set_item("time_s", body.time_scale())?;
    d.set_item("speed_m_s", body.speed_scale())?;
    d.set_item("force_n", body.force_scale())?;
    d.set_item("energy_j", body.energy_scale())?;
    Ok(d)
}

/// The compiled part of the `hopsim` package.
#[pymodule]
fn _hopsim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    m.add_function(wrap_pyfunction!(apex_map, m)?)?;
    m.add_function(wrap_pyfunction!(fixed_points, m)?)?;
    m.add_function(wrap_pyfunction!(stability, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(load_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(body_scales, m)?)?;
    m.add_function(wrap_pyfunction!(bipedal_fixed_points, m)?)?;
    m.add_function(wrap_pyfunction!(bipedal_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(bipedal_stability, m)?)?;
    m.add("DYNAMICS", <Dynamics as Choice>::NAMES.to_vec())?;
    m.add("CRITERIA", <Criterion as Choice>::NAMES.to_vec())?;
    m.add("FAILURES", <Failure as Choice>::NAMES.to_vec())?;
    m.add("LAWS", <LawKind as Choice>::NAMES.to_vec())?;
    m.add("GAITS", <Gait as Choice>::NAMES.to_vec())?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
