//! `hopsim viability` in two dimensions, for legs that lose and gain energy: the kernel over
//! apex heights x forward speeds by the angle of attack (`--heights`, `--speeds`), and a sweep
//! of it over a scenario key (`--sweep leg.damping_s=LIST`, vibly's damping study); CSV, the
//! measure over the (height, speed) plane and the mean measure against the swept key.

use super::Options;
use crate::commands::common::error::CommandError;
use crate::commands::common::output::Outputs;
use crate::commands::common::progress::Bar;
use crate::commands::common::scenario::load_scenario;
use crate::commands::common::work::check_work;
use anyhow::anyhow;
use hopsim::apex::viability::FailureSet;
use hopsim::apex::viability2d::{viability2, Grid2, Viability2};
use hopsim::apex::ApexMap;
use hopsim::export::{csv_table, fmt_num, json_bytes};
use hopsim::model::Apex;
use hopsim::plot::{self, Figure, HeatMap, LineChart, Marker, Scale, Series};
use hopsim::scenario::{parse_range, Range, Scenario};
use hopsim::setting::{self, MapSetting};
use hopsim::table::Table;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// The two-dimensional grid and sweep, from the flags and the scenario's `[viability]` table.
pub struct PlaneSpec {
    heights_m: Range,
    speeds_m_s: Range,
    alpha_deg: Range,
    failure_set: FailureSet,
    sweep: Option<Sweep>,
}

/// A sweep of the kernel over one scenario key.
struct Sweep {
    key: String,
    values: Vec<f64>,
}

/// Parses `KEY=LIST`, LIST numbers and ranges `A:B:N` separated by commas (`what` names the
/// flag or key in messages).
fn parse_sweep(what: &str, text: &str) -> Result<Sweep, CommandError> {
    let bad = |why: String| CommandError::input(anyhow!("{what}: {why}"));
    let (key, list) = text.split_once('=').ok_or_else(|| {
        bad(format!(
            "expected KEY=LIST with a dotted scenario key, e.g. leg.damping_s=0.01,0.05:0.15:3, got {text:?}"
        ))
    })?;
    let key = key.trim();
    if hopsim::scenario::keys::key(key).is_none() {
        return Err(bad(format!("{key:?} is not a scenario key")));
    }
    let mut values = Vec::new();
    for item in list.split(',').map(str::trim) {
        if item.contains(':') {
            let r = parse_range(what, item).map_err(|e| CommandError::input(anyhow!("{e}")))?;
            // The decimal values meant (0.1, not 0.09999999999999999), to 12 digits.
            values.extend(
                r.values()
                    .into_iter()
                    .map(|x| format!("{x:.11e}").parse::<f64>().unwrap_or(x)),
            );
        } else {
            let v: f64 = item
                .parse()
                .map_err(|_| bad(format!("{item:?} is not a number or a range A:B:N")))?;
            if !v.is_finite() {
                return Err(bad(format!("{item:?} is not a finite number")));
            }
            values.push(v);
        }
    }
    if values.is_empty() {
        return Err(bad("no values".into()));
    }
    Ok(Sweep {
        key: key.to_string(),
        values,
    })
}

/// The plane's grid if the flags or the scenario ask for one (`None`: the kernel at the
/// start energy).
pub fn plane_spec(a: &Options, s: &Scenario) -> Result<Option<PlaneSpec>, CommandError> {
    let file = s.source.display();
    let table = s.viability.as_ref();
    let flag_range = |flag: &str, t: &Option<String>| -> Result<Option<Range>, CommandError> {
        t.as_deref()
            .map(|t| parse_range(flag, t).map_err(|e| CommandError::input(anyhow!("{e}"))))
            .transpose()
    };
    let heights = flag_range("--heights", &a.heights)?.or(table.and_then(|t| t.heights_m));
    let speeds = flag_range("--speeds", &a.speeds)?.or(table.and_then(|t| t.speeds_m_s));
    let sweep_text = a
        .sweep
        .clone()
        .map(|t| ("--sweep".to_string(), t))
        .or_else(|| {
            table
                .and_then(|t| t.sweep.clone())
                .map(|t| (format!("{file}: viability.sweep"), t))
        });
    let (heights_m, speeds_m_s) = match (heights, speeds) {
        (Some(h), Some(v)) => (h, v),
        (None, None) => {
            if s.law.is_lossy() {
                return Err(CommandError::input(anyhow!(
                    "leg.law = \"{}\" loses and gains energy: its apex state is (height, speed), \
                     so its kernel is over both; give --heights A:B:N (m) and --speeds A:B:N \
                     (m/s), or viability.heights_m and viability.speeds_m_s in {file}",
                    s.law.name()
                )));
            }
            if a.sweep.is_some() {
                return Err(CommandError::input(anyhow!(
                    "--sweep: sweeps the two-dimensional kernel; give --heights A:B:N and --speeds A:B:N"
                )));
            }
            return Ok(None);
        }
        (Some(_), None) => {
            return Err(CommandError::input(anyhow!(
                "--heights: the two-dimensional kernel needs --speeds A:B:N (m/s) too"
            )))
        }
        (None, Some(_)) => {
            return Err(CommandError::input(anyhow!(
                "--speeds: the two-dimensional kernel needs --heights A:B:N (m) too"
            )))
        }
    };
    if !(heights_m.from > 0.0) {
        return Err(CommandError::input(anyhow!(
            "--heights: expected apex heights > 0 m, got a range starting at {} m",
            fmt_num(heights_m.from)
        )));
    }
    if !(speeds_m_s.from >= 0.0) {
        return Err(CommandError::input(anyhow!(
            "--speeds: expected forward apex speeds >= 0 m/s, got a range starting at {} m/s",
            fmt_num(speeds_m_s.from)
        )));
    }
    let alpha_deg = match (&a.alpha_deg, table.map(|t| t.alpha_deg)) {
        (Some(t), _) => {
            parse_range("--alpha-deg", t).map_err(|e| CommandError::input(anyhow!("{e}")))?
        }
        (None, Some(r)) => r,
        (None, None) => {
            return Err(CommandError::input(anyhow!(
                "no alpha_deg axis: give --alpha-deg A:B:N, or set viability.alpha_deg in {file}"
            )))
        }
    };
    if !(alpha_deg.from >= -90.0 && alpha_deg.to <= 90.0) {
        return Err(CommandError::input(anyhow!(
            "--alpha-deg: expected angles of attack from the vertical in [-90, 90] degrees, got {}..{}",
            fmt_num(alpha_deg.from),
            fmt_num(alpha_deg.to)
        )));
    }
    let failure_set = a
        .failure_set
        .or(table.map(|t| t.failure_set))
        .unwrap_or_default();
    // `--sweep none` computes the one kernel of a scenario whose table has a sweep.
    let sweep = sweep_text
        .filter(|(_, t)| t.trim() != "none")
        .map(|(what, t)| parse_sweep(&what, &t))
        .transpose()?;
    Ok(Some(PlaneSpec {
        heights_m,
        speeds_m_s,
        alpha_deg,
        failure_set,
        sweep,
    }))
}

#[derive(Serialize)]
struct PlaneSummary {
    scenario: String,
    dynamics: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    leg_law: Option<String>,
    #[serde(rename = "K")]
    k: f64,
    failure_set: &'static str,
    heights: usize,
    speeds: usize,
    angles: usize,
    pairs: usize,
    failed_pairs: usize,
    viable_pairs: usize,
    viable_states: usize,
    /// The mean measure over the viable states.
    mean_measure: f64,
    measure_max: f64,
    iterations: usize,
    failures: BTreeMap<&'static str, usize>,
    start_apex_height_m: f64,
    start_apex_speed_m_s: f64,
    start_measure: f64,
    /// The swept key's value, in a sweep.
    #[serde(skip_serializing_if = "Option::is_none")]
    value: Option<f64>,
}

#[derive(Serialize)]
struct SweepSummary {
    scenario: String,
    key: String,
    values: Vec<f64>,
    mean_measure: Vec<f64>,
    kernels: Vec<PlaneSummary>,
    csv: PathBuf,
    out_dir: PathBuf,
}

/// One kernel in the plane of the scenario `s`.
fn kernel(
    a: &Options,
    s: &Scenario,
    spec: &PlaneSpec,
) -> Result<(Viability2, PlaneSummary, MapSetting), CommandError> {
    let d = s.dynamics;
    let body = &s.body;
    let m = MapSetting::of(s, d).map_err(CommandError::input)?;
    let grid = Grid2 {
        heights: spec
            .heights_m
            .values()
            .iter()
            .map(|h| h / body.leg_length_m)
            .collect(),
        speeds: spec
            .speeds_m_s
            .values()
            .iter()
            .map(|v| body.froude(*v))
            .collect(),
        alpha: spec
            .alpha_deg
            .values()
            .iter()
            .map(|x| x.to_radians())
            .collect(),
    };
    let map = ApexMap::new(setting::stance(s, d), m.leg(), m.energy);
    let bar = Bar::new(a.report, grid.pairs(), d);
    let v = viability2(&map, &grid, spec.failure_set, &bar);
    let start = s.start_apex();
    let row = v.row(&map, &start);
    let start_measure = row.iter().filter(|(_, ok)| *ok).count() as f64 / row.len().max(1) as f64;
    let k = &v.kernel;
    let mut failures = BTreeMap::new();
    for t in &v.transitions {
        if let Some(f) = t.failure {
            *failures.entry(f.name()).or_insert(0) += 1;
        }
    }
    let summary = PlaneSummary {
        scenario: s.name.clone(),
        dynamics: d.name(),
        leg_law: s.law.describe_for(body),
        k: m.k,
        failure_set: spec.failure_set.name(),
        heights: grid.heights.len(),
        speeds: grid.speeds.len(),
        angles: grid.alpha.len(),
        pairs: grid.pairs(),
        failed_pairs: v.transitions.iter().filter(|t| t.failure.is_some()).count(),
        viable_pairs: k.viable_pairs.iter().filter(|&&p| p).count(),
        viable_states: k.viable_states.iter().filter(|&&p| p).count(),
        mean_measure: v.mean_measure(),
        measure_max: k.measure.iter().copied().fold(0.0, f64::max),
        iterations: k.iterations,
        failures,
        start_apex_height_m: start.height * body.leg_length_m,
        start_apex_speed_m_s: start.speed * body.speed_scale(),
        start_measure,
        value: None,
    };
    Ok((v, summary, m))
}

/// The kernel in the plane, or the sweep of it; writes the files and prints the summary.
pub fn execute_plane(
    a: &Options,
    s: &Scenario,
    spec: &PlaneSpec,
    outputs: &mut Outputs,
) -> Result<(), CommandError> {
    let style = a.figure.style()?;
    let pairs =
        spec.heights_m.count as f64 * spec.speeds_m_s.count as f64 * spec.alpha_deg.count as f64;
    let kernels = spec.sweep.as_ref().map_or(1, |w| w.values.len());
    check_work(
        "this viability kernel",
        &format!(
            "{} heights x {} speeds x {} angles, one step each, + {} for the start state, {} time(s)",
            spec.heights_m.count, spec.speeds_m_s.count, spec.alpha_deg.count, spec.alpha_deg.count, kernels
        ),
        (pairs + spec.alpha_deg.count as f64) * kernels as f64,
        a.max_work,
    )?;
    let dir = a.out.join(&s.name);
    outputs.prepare(&dir)?;
    let plots = s.plots && !a.no_plots;
    let Some(sweep) = &spec.sweep else {
        let (v, summary, m) = kernel(a, s, spec)?;
        outputs.write(
            &dir,
            "viability.csv",
            &csv_table(&pair_table(&v, s)).map_err(CommandError::runtime)?,
        )?;
        outputs.write(
            &dir,
            "measure.csv",
            &csv_table(&measure_table(&[(None, &v)], s, None)).map_err(CommandError::runtime)?,
        )?;
        if plots {
            let fig = plane_figure(&v, s, &m, &summary);
            plot::save_styled(
                &Figure::Heat(fig),
                &outputs.staged(&dir).join("viability"),
                &style,
            )
            .map_err(CommandError::runtime)?;
        }
        if a.json {
            let bytes = json_bytes(&summary).map_err(CommandError::runtime)?;
            print!("{}", String::from_utf8_lossy(&bytes));
        } else {
            print_plane(&summary);
            println!("results in {}", dir.display());
        }
        return Ok(());
    };
    // The sweep: one kernel per value, each its scenario with the value set.
    let mut results = Vec::with_capacity(sweep.values.len());
    let mut summaries = Vec::with_capacity(sweep.values.len());
    for &x in &sweep.values {
        let mut sets = a.set.clone();
        sets.push(format!("{}={}", sweep.key, toml_number(x)));
        let cell = load_scenario(&a.scenario, &sets)?;
        let (v, mut summary, _) = kernel(a, &cell, spec)?;
        summary.value = Some(x);
        if !a.json {
            println!(
                "  {} = {}: mean measure {:.4} over {} viable states, {} viable pairs",
                sweep.key,
                fmt_num(x),
                summary.mean_measure,
                summary.viable_states,
                summary.viable_pairs
            );
        }
        // Only the measure is kept of each kernel (the transitions are dropped).
        results.push((x, v.kernel.measure.clone(), v.kernel.viable_states.clone()));
        summaries.push(summary);
    }
    let mut t = Table::new([
        sweep.key.clone(),
        "mean_measure".into(),
        "viable_states".into(),
        "viable_pairs".into(),
        "failed_pairs".into(),
        "states".into(),
        "pairs".into(),
    ]);
    for x in &summaries {
        t.rows.push(vec![
            x.value.unwrap_or(f64::NAN).into(),
            x.mean_measure.into(),
            x.viable_states.into(),
            x.viable_pairs.into(),
            x.failed_pairs.into(),
            (x.heights * x.speeds).into(),
            x.pairs.into(),
        ]);
    }
    outputs.write(
        &dir,
        "sweep.csv",
        &csv_table(&t).map_err(CommandError::runtime)?,
    )?;
    let mut long = Table::new([
        sweep.key.clone(),
        "height_m".into(),
        "speed_m_s".into(),
        "measure".into(),
        "viable".into(),
    ]);
    let heights = spec.heights_m.values();
    let speeds = spec.speeds_m_s.values();
    for (x, measure, viable) in &results {
        for (i, (q, ok)) in measure.iter().zip(viable).enumerate() {
            long.rows.push(vec![
                (*x).into(),
                heights[i / speeds.len()].into(),
                speeds[i % speeds.len()].into(),
                (*q).into(),
                (*ok).into(),
            ]);
        }
    }
    outputs.write(
        &dir,
        "sweep_measure.csv",
        &csv_table(&long).map_err(CommandError::runtime)?,
    )?;
    if plots {
        let fig = sweep_figure(s, &sweep.key, &summaries);
        plot::save_styled(
            &Figure::Lines(fig),
            &outputs.staged(&dir).join("sweep"),
            &style,
        )
        .map_err(CommandError::runtime)?;
    }
    let summary = SweepSummary {
        scenario: s.name.clone(),
        key: sweep.key.clone(),
        values: sweep.values.clone(),
        mean_measure: summaries.iter().map(|x| x.mean_measure).collect(),
        kernels: summaries,
        csv: dir.join("sweep.csv"),
        out_dir: dir.clone(),
    };
    if a.json {
        let bytes = json_bytes(&summary).map_err(CommandError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        println!("results in {}", dir.display());
    }
    Ok(())
}

/// A number as TOML reads it back (a float keeps its point).
fn toml_number(x: f64) -> String {
    let t = format!("{x:?}");
    if t.contains('.') || t.contains('e') || t.contains("inf") || t.contains("NaN") {
        t
    } else {
        format!("{t}.0")
    }
}

fn print_plane(x: &PlaneSummary) {
    let leg = x
        .leg_law
        .as_deref()
        .map_or(String::new(), |l| format!(" of the {l} leg"));
    println!(
        "{}: {} dynamics{leg}, K = {:.4}, {} failure set: {} heights x {} speeds x {} angles = {} pairs",
        x.scenario, x.dynamics, x.k, x.failure_set, x.heights, x.speeds, x.angles, x.pairs
    );
    println!(
        "  {} failed, {} viable pairs; {} viable states, mean measure {:.4}, largest {:.4} ({} pruning passes)",
        x.failed_pairs, x.viable_pairs, x.viable_states, x.mean_measure, x.measure_max, x.iterations
    );
    println!(
        "  start apex {} m at {} m/s: measure {:.4}",
        fmt_num(x.start_apex_height_m),
        fmt_num(x.start_apex_speed_m_s),
        x.start_measure
    );
}

/// One row per pair, state-major (heights slowest, then speeds, then angles).
fn pair_table(v: &Viability2, s: &Scenario) -> Table {
    let (l0, vs) = (s.body.leg_length_m, s.body.speed_scale());
    let mut t = Table::new([
        "height_m",
        "speed_m_s",
        "alpha_deg",
        "failed",
        "next_height_m",
        "next_speed_m_s",
        "viable",
    ]);
    let na = v.grid.alpha.len();
    for (i, tr) in v.transitions.iter().enumerate() {
        let apex = v.grid.apex(i / na);
        t.rows.push(vec![
            (apex.height * l0).into(),
            (apex.speed * vs).into(),
            v.grid.alpha[i % na].to_degrees().into(),
            tr.failure.is_some().into(),
            tr.next.map(|n| n.height * l0).into(),
            tr.next.map(|n| n.speed * vs).into(),
            v.kernel.viable_pairs[i].into(),
        ]);
    }
    t
}

/// One row per state: its measure and whether it is viable.
fn measure_table(kernels: &[(Option<f64>, &Viability2)], s: &Scenario, key: Option<&str>) -> Table {
    let (l0, vs) = (s.body.leg_length_m, s.body.speed_scale());
    let mut cols: Vec<String> = ["height_m", "speed_m_s", "measure", "viable"]
        .map(String::from)
        .to_vec();
    if let Some(k) = key {
        cols.insert(0, k.to_string());
    }
    let mut t = Table::new(cols);
    for (x, v) in kernels {
        for (i, (&q, &ok)) in v
            .kernel
            .measure
            .iter()
            .zip(&v.kernel.viable_states)
            .enumerate()
        {
            let apex: Apex = v.grid.apex(i);
            let mut row = vec![
                (apex.height * l0).into(),
                (apex.speed * vs).into(),
                q.into(),
                ok.into(),
            ];
            if let Some(x) = x {
                row.insert(0, (*x).into());
            }
            t.rows.push(row);
        }
    }
    t
}

/// The measure over the (speed, height) plane, with the start apex.
fn plane_figure(v: &Viability2, s: &Scenario, m: &MapSetting, x: &PlaneSummary) -> HeatMap {
    let (l0, vs) = (s.body.leg_length_m, s.body.speed_scale());
    let heights: Vec<f64> = v.grid.heights.iter().map(|h| h * l0).collect();
    let speeds: Vec<f64> = v.grid.speeds.iter().map(|u| u * vs).collect();
    let start = (x.start_apex_speed_m_s, x.start_apex_height_m);
    let leg = x
        .leg_law
        .as_deref()
        .map_or(String::new(), |l| format!(", {l}"));
    HeatMap {
        missing_label: "not viable".into(),
        title: format!("Viability measure ({} failures)", v.failure_set),
        subtitle: format!(
            "{}{leg}, K = {:.2}, angles {}..{} deg; mean measure {:.3}",
            s.name,
            m.k,
            fmt_num(v.grid.alpha[0].to_degrees()),
            fmt_num(v.grid.alpha[v.grid.alpha.len() - 1].to_degrees()),
            x.mean_measure
        ),
        x_label: "apex forward speed (m/s)".into(),
        y_label: "apex height (m)".into(),
        x_values: speeds,
        y_values: heights,
        // values[iy * nx + ix]: rows by height, columns by speed; the state index is the same.
        values: v
            .kernel
            .measure
            .iter()
            .enumerate()
            .map(|(i, &q)| (v.kernel.viable_states[i] && q > 0.0).then_some(q))
            .collect(),
        colorbar_label: "measure (viable fraction of the angles)".into(),
        value_range: Some((0.0, 1.0)),
        overlay: vec![
            Series::markers("start apex", vec![start], Marker::Cross).with_color((255, 0, 0))
        ],
    }
}

/// The mean measure against the swept key (vibly's damping study: its claim is that the
/// benefit of damping plateaus after a small damping).
fn sweep_figure(s: &Scenario, key: &str, kernels: &[PlaneSummary]) -> LineChart {
    let points: Vec<(f64, f64)> = kernels
        .iter()
        .map(|x| (x.value.unwrap_or(f64::NAN), x.mean_measure))
        .collect();
    let log = points.iter().all(|p| p.0 > 0.0)
        && points.len() > 2
        && points.iter().map(|p| p.0).fold(f64::INFINITY, f64::min) * 20.0
            < points.iter().map(|p| p.0).fold(0.0, f64::max);
    let first = kernels.first();
    let grid = first.map_or(String::new(), |x| {
        format!(
            ", {} law, K = {:.2}, {} x {} states x {} angles",
            s.law.name(),
            x.k,
            x.heights,
            x.speeds,
            x.angles
        )
    });
    let top = points.iter().map(|p| p.1).fold(0.0, f64::max);
    LineChart {
        title: format!("Mean viability measure against {key}"),
        subtitle: format!(
            "{}{grid}; the measure of a state is its fraction of viable angles",
            s.name
        ),
        x_label: key.to_string(),
        y_label: "mean measure of the viable states".into(),
        x_scale: if log { Scale::Log } else { Scale::Linear },
        y_scale: Scale::Linear,
        series: vec![
            Series::markers("mean measure", points.clone(), Marker::FilledCircle)
                .with_color((0, 90, 160)),
            Series::line("", points).with_color((0, 90, 160)),
        ],
        vlines: Vec::new(),
        x_range: None,
        y_range: Some((0.0, (1.25 * top).clamp(0.05, 1.0))),
        equal_aspect: false,
        square: false,
        min_y_half_span: None,
    }
}
