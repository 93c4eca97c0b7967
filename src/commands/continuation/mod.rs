//! `hopsim continuation`: the branches of fixed points of the apex map `P_e` followed in a
//! parameter (start apex speed, angle of attack, stiffness) with
//! [`hopsim::apex::continuation::continuation`], for one or all stance dynamics; writes one CSV
//! per dynamics and the bifurcation diagram, and prints the events.

use super::common::dynamics::DynamicsChoice;
use super::common::error::CommandError;
use super::common::figures::continuation::{
    chart, FigureSettings, CONTINUATION_COLUMNS, FIGURE_SETTINGS,
};
use super::common::output::Outputs;
use super::common::scenario::load_scenario;
use super::common::style::FigureOptions;
use super::common::work::check_work;
use anyhow::anyhow;
use hopsim::apex::continuation::{
    continuation, Continuation, ContinuationOptions, EventKind, Family, Param,
};
use hopsim::apex::par_map;
use hopsim::export::{csv_table, json_bytes};
use hopsim::plot::{self, Figure};
use hopsim::setting::MapSetting;
use hopsim::stance::Dynamics;
use hopsim::table::Table;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;

mod bipedal;
mod full_state;

/// The options of `hopsim continuation`.
#[derive(Debug, Clone)]
pub struct Options {
    /// Scenario file (TOML): the runner, the leg and the start apex the other parameters keep.
    pub scenario: PathBuf,
    /// Override a scenario key: KEY=VALUE with a dotted key (`leg.k_kn_per_m=25`), VALUE
    /// read as TOML (else as a string); repeatable, applied in order after the file.
    pub set: Vec<String>,
    /// The parameter to follow the fixed points in.
    pub param: Param,
    /// First value of the parameter (in its unit: m/s, deg, rad, kN/m or dimensionless).
    pub from: f64,
    /// Last value of the parameter (greater than --from).
    pub to: f64,
    /// Stance dynamics or `all` for one set of branches each; default: the scenario's
    /// `simulation.dynamics`.
    pub dynamics: Option<DynamicsChoice>,
    /// Output folder; results go to DIR/NAME/, NAME being the scenario's name.
    pub out: PathBuf,
    /// Largest number of evaluations of the apex map the branches may take (estimated: per
    /// dynamics, the fixed-point searches at the ends and the interior seeds, about 150
    /// evaluations each with the branches followed between them).
    pub max_work: f64,
    /// Print the branches and events as JSON on stdout.
    pub json: bool,
    /// Write no plots (CSV only).
    pub no_plots: bool,
    /// How the figures are sized and written.
    pub figure: FigureOptions,
}

#[derive(Serialize)]
struct PointReport {
    param: f64,
    apex_height_m: f64,
    /// `null` where the slope cannot be told (at the edge of the admissible range).
    slope: Option<f64>,
    stable: bool,
}

#[derive(Serialize)]
struct BranchReport {
    points: Vec<PointReport>,
    closed: bool,
}

#[derive(Serialize)]
struct EventReport {
    kind: EventKind,
    param: f64,
    apex_height_m: f64,
    slope: Option<f64>,
    branch: usize,
    /// For `apex-speed`: the system energy there (units of `m g l0`).
    #[serde(skip_serializing_if = "Option::is_none")]
    energy: Option<f64>,
    /// For `apex-speed`: the system energy there, in J.
    #[serde(skip_serializing_if = "Option::is_none")]
    energy_j: Option<f64>,
}

#[derive(Serialize)]
struct DynamicsReport {
    branches: Vec<BranchReport>,
    events: Vec<EventReport>,
    /// The lowest and highest parameter value with a stable fixed point.
    stable_param_range: Option<(f64, f64)>,
    evaluations: usize,
    csv: PathBuf,
}

#[derive(Serialize)]
struct Report {
    scenario: String,
    param: Param,
    param_label: &'static str,
    from: f64,
    to: f64,
    start_apex_height_m: f64,
    out_dir: PathBuf,
    dynamics: BTreeMap<&'static str, DynamicsReport>,
}

/// The parameter interval, checked against the parameter's domain; errors name the flag.
fn check_range(a: &Options) -> Result<(), CommandError> {
    let (lo, hi) = a.param.domain();
    let unit = a.param.label();
    for (flag, v) in [("--from", a.from), ("--to", a.to)] {
        if !v.is_finite() || v <= lo || v >= hi {
            let domain = if hi.is_finite() {
                format!("in ({lo}, {hi})")
            } else {
                format!("above {lo}")
            };
            return Err(CommandError::input(anyhow!(
                "{flag}: expected a value of the {} {domain} ({unit}), got {v}",
                a.param
            )));
        }
    }
    if a.from >= a.to {
        return Err(CommandError::input(anyhow!(
            "--to: expected a value above --from ({}), got {}",
            a.from,
            a.to
        )));
    }
    Ok(())
}

/// Evaluations of the apex map per seed of a continuation, about: its fixed-point search and its
/// share of following the branches (measured: 880 to 1100 evaluations per dynamics over the
/// shipped Seyfarth setting for every parameter, with 7 seeds).
const EVALUATIONS_PER_SEED: usize = 150;

/// Follows the branches, writes the CSVs and the diagram, prints the summary or the JSON.
pub fn execute(o: Options) -> Result<(), CommandError> {
    let mut outputs = Outputs::new();
    let result = execute_with(&o, &mut outputs);
    outputs.finish(result)
}

fn execute_with(a: &Options, outputs: &mut Outputs) -> Result<(), CommandError> {
    let style = a.figure.style()?;
    let s = load_scenario(&a.scenario, &a.set)?;
    check_range(a)?;
    if let Some(setup) = super::common::bipedal::setup(&s) {
        return bipedal::execute(a, &s, setup?, outputs);
    }
    if s.law.is_lossy() {
        return full_state::execute_full_state(a, &s, outputs);
    }
    let dynamics = DynamicsChoice::resolve_for(a.dynamics, &s)?;
    let settings = dynamics
        .iter()
        .map(|&d| MapSetting::of(&s, d).map(|m| (d, m)))
        .collect::<Result<Vec<_>, _>>()
        .map_err(CommandError::input)?;
    let opts = ContinuationOptions::default();
    let seeds = opts.interior_seeds + 2;
    check_work(
        "this continuation",
        &format!(
            "{} dynamics x {seeds} fixed-point searches x about {EVALUATIONS_PER_SEED}, with the \
             branches between them",
            dynamics.len()
        ),
        (dynamics.len() * seeds * EVALUATIONS_PER_SEED) as f64,
        a.max_work,
    )?;
    let dir = a.out.join(&s.name);
    outputs.prepare(&dir)?;
    let start_height = s.start_apex().height;
    let results: Vec<(Dynamics, Continuation)> = par_map(
        &settings,
        |(d, m)| {
            let family = Family::new(m.apex_map(&s), a.param, &s.body, start_height);
            (*d, continuation(&family, (a.from, a.to), &opts))
        },
        &(),
    );

    let l0 = s.body.leg_length_m;
    let mut report = Report {
        scenario: s.name.clone(),
        param: a.param,
        param_label: a.param.label(),
        from: a.from,
        to: a.to,
        start_apex_height_m: start_height * l0,
        out_dir: dir.clone(),
        dynamics: BTreeMap::new(),
    };
    for (d, c) in &results {
        let name = format!("continuation_{d}.csv");
        outputs.write(
            &dir,
            &name,
            &csv_table(&table(c, l0)).map_err(CommandError::runtime)?,
        )?;
        let family = Family::new(
            settings
                .iter()
                .find(|x| x.0 == *d)
                .map(|x| x.1)
                .unwrap()
                .apex_map(&s),
            a.param,
            &s.body,
            start_height,
        );
        let finite = |v: f64| v.is_finite().then_some(v);
        let x = DynamicsReport {
            branches: c
                .branches
                .iter()
                .map(|b| BranchReport {
                    points: b
                        .points
                        .iter()
                        .map(|p| PointReport {
                            param: p.param,
                            apex_height_m: p.apex_height * l0,
                            slope: finite(p.slope),
                            stable: p.stable,
                        })
                        .collect(),
                    closed: b.closed,
                })
                .collect(),
            events: c
                .events
                .iter()
                .map(|e| {
                    let energy = matches!(a.param, Param::ApexSpeed | Param::EnergyJ)
                        .then(|| family.energy_at(e.param));
                    EventReport {
                        kind: e.kind,
                        param: e.param,
                        apex_height_m: e.apex_height * l0,
                        slope: finite(e.slope),
                        branch: e.branch,
                        energy,
                        energy_j: energy.map(|x| x * s.body.energy_scale()),
                    }
                })
                .collect(),
            stable_param_range: c.stable_param_range(),
            evaluations: c.evaluations,
            csv: dir.join(name),
        };
        report.dynamics.insert(d.name(), x);
    }
    let figure_settings = FigureSettings {
        scenario: s.name.clone(),
        param: a.param,
        from: a.from,
        to: a.to,
        start_apex_height: start_height,
        leg_length_m: l0,
        dynamics: results.iter().map(|r| r.0).collect(),
    };
    outputs.write(
        &dir,
        FIGURE_SETTINGS,
        &json_bytes(&figure_settings).map_err(CommandError::runtime)?,
    )?;
    if s.plots && !a.no_plots {
        let fig = chart(&figure_settings, &results);
        plot::save_styled(
            &Figure::Lines(fig),
            &outputs.staged(&dir).join("continuation"),
            &style,
        )
        .map_err(CommandError::runtime)?;
    }
    if a.json {
        let bytes = json_bytes(&report).map_err(CommandError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        print!("{}", summary(&report));
    }
    Ok(())
}

/// The rows of `continuation_<dynamics>.csv`: every point of every branch, in order.
fn table(c: &Continuation, l0: f64) -> Table {
    let mut t = Table::new(CONTINUATION_COLUMNS);
    for (i, b) in c.branches.iter().enumerate() {
        for p in &b.points {
            t.rows.push(vec![
                i.into(),
                p.param.into(),
                (p.apex_height * l0).into(),
                p.apex_height.into(),
                p.slope.into(),
                p.stable.into(),
                p.event.map(|e| e.name()).into(),
            ]);
        }
    }
    t
}

/// The printed summary: per dynamics its branches, stable range and events.
fn summary(r: &Report) -> String {
    let mut out = format!(
        "{}: fixed points of P_e followed in {} from {} to {} ({})\n",
        r.scenario, r.param, r.from, r.to, r.param_label
    );
    for (d, x) in &r.dynamics {
        let points: usize = x.branches.iter().map(|b| b.points.len()).sum();
        out.push_str(&format!(
            "  {d}: {} branch{} ({points} points, {} evaluations of P_e); stable for {}\n",
            x.branches.len(),
            if x.branches.len() == 1 { "" } else { "es" },
            x.evaluations,
            match x.stable_param_range {
                Some((lo, hi)) => format!("{} = {lo:.6} to {hi:.6}", r.param),
                None => "no value".to_string(),
            }
        ));
        for e in &x.events {
            let energy = e
                .energy_j
                .map(|j| format!(", energy {j:.1} J"))
                .unwrap_or_default();
            out.push_str(&format!(
                "    {:<8} at {} = {:.6}, apex height {:.6} m{energy}\n",
                e.kind.name(),
                r.param,
                e.param,
                e.apex_height_m
            ));
        }
    }
    out.push_str(&format!("results in {}\n", r.out_dir.display()));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use hopsim::table::Value;

    #[test]
    fn table_rows_follow_the_branches() {
        use hopsim::apex::continuation::{Branch, BranchPoint};
        let p = |param: f64, y: f64, slope: f64, event| BranchPoint {
            param,
            apex_height: y,
            slope,
            stable: slope.abs() < 1.0,
            event,
        };
        let c = Continuation {
            param_range: (0.0, 1.0),
            branches: vec![Branch {
                points: vec![
                    p(0.0, 1.0, 0.5, None),
                    p(0.5, 1.1, 1.0, Some(EventKind::Fold)),
                    p(0.2, 1.2, f64::NAN, None),
                ],
                closed: false,
            }],
            events: Vec::new(),
            evaluations: 0,
        };
        let t = table(&c, 2.0);
        assert_eq!(t.columns, CONTINUATION_COLUMNS);
        assert_eq!(t.rows.len(), 3);
        assert_eq!(t.rows[1][2], Value::Float(2.2));
        assert_eq!(t.rows[1][6], Value::from("fold"));
        assert_eq!(t.rows[2][4].to_field(), "");
    }
}
