//! `hopsim continuation` of the bipedal model: the branches of its periodic gaits on the VLO
//! section followed in stiffness, angle of attack or energy, with the eigenvalues along them
//! and their fold, flip and Neimark-Sacker events; `continuation_bipedal.csv`, the diagram and
//! the events.

use super::Options;
use crate::commands::common::bipedal::{check_dynamics, subtitle, Setup};
use crate::commands::common::error::CommandError;
use crate::commands::common::output::Outputs;
use crate::commands::common::work::check_work;
use anyhow::anyhow;
use hopsim::apex::continuation::{EventKind, Param};
use hopsim::apex::continuation2d::{continue_fixed_point, Branch2, Map2, Options2};
use hopsim::bipedal::analysis::{fixed_points, SearchOptions};
use hopsim::bipedal::{Family, FamilyParam};
use hopsim::choice::Choice;
use hopsim::export::{csv_records, json_bytes};
use hopsim::model::Body;
use hopsim::plot::{self, Figure, LineChart, Marker, Series};
use hopsim::scenario::Scenario;
use serde::Serialize;

/// Map evaluations a branch takes, about.
const WORK_PER_BRANCH: f64 = 20_000.0;

/// The family with the parameter in the command's unit.
struct InUnits {
    family: Family,
    param: Param,
    body: Body,
}

impl InUnits {
    /// The dimensionless parameter of the family at `p` in the command's unit.
    fn dimensionless(&self, p: f64) -> f64 {
        match self.param {
            Param::KKn => self.body.dimensionless_stiffness(p * 1000.0),
            Param::BigK | Param::AlphaRad => p,
            Param::Alpha0Deg => (90.0 - p).to_radians(),
            Param::EnergyJ => p / self.body.energy_scale(),
            Param::ApexSpeed => f64::NAN,
        }
    }
}

impl Map2 for InUnits {
    fn eval(&self, x: [f64; 2], p: f64) -> Option<[f64; 2]> {
        self.family.eval(x, self.dimensionless(p))
    }
}

/// One point of `continuation_bipedal.csv`.
#[derive(Debug, Clone, Default, Serialize)]
struct Row {
    branch: usize,
    param: f64,
    vlo_height_m: f64,
    vlo_vertical_speed_m_s: f64,
    eigenvalue1_re: f64,
    eigenvalue1_im: f64,
    eigenvalue2_re: f64,
    eigenvalue2_im: f64,
    spectral_radius: f64,
    stable: bool,
}

#[derive(Debug, Serialize)]
struct EventRow {
    kind: EventKind,
    branch: usize,
    param: f64,
    vlo_height_m: f64,
    vlo_vertical_speed_m_s: f64,
    eigenvalues: [[f64; 2]; 2],
}

#[derive(Debug, Serialize)]
struct Report<'a> {
    scenario: &'a str,
    model: &'static str,
    param: Param,
    param_label: &'static str,
    from: f64,
    to: f64,
    start_gaits: Vec<&'static str>,
    branches: usize,
    events: Vec<EventRow>,
    evaluations: usize,
    csv: String,
}

/// Follows the bipedal scenario's gaits and writes the files.
pub fn execute(
    a: &Options,
    s: &Scenario,
    setup: Setup,
    outputs: &mut Outputs,
) -> Result<(), CommandError> {
    check_dynamics(a.dynamics)?;
    let style = a.figure.style()?;
    let body = s.body;
    let b = setup.biped;
    let (fparam, own) = match a.param {
        Param::KKn => (
            FamilyParam::Stiffness,
            body.physical_stiffness(b.k) / 1000.0,
        ),
        Param::BigK => (FamilyParam::Stiffness, b.k),
        Param::Alpha0Deg => (FamilyParam::Alpha, 90.0 - b.alpha.to_degrees()),
        Param::AlphaRad => (FamilyParam::Alpha, b.alpha),
        Param::EnergyJ => (FamilyParam::Energy, setup.energy * body.energy_scale()),
        Param::ApexSpeed => {
            return Err(CommandError::input(anyhow!(
            "--param apex-speed: the bipedal model's energy is followed with --param energy-j (J)"
        )))
        }
    };
    let map = InUnits {
        family: Family {
            base: b,
            energy: setup.energy,
            param: fparam,
        },
        param: a.param,
        body,
    };
    let p0 = if own >= a.from && own <= a.to {
        own
    } else {
        a.from
    };
    let mut at = b;
    let mut energy = setup.energy;
    match fparam {
        FamilyParam::Stiffness => at.k = map.dimensionless(p0),
        FamilyParam::Alpha => at.alpha = map.dimensionless(p0),
        FamilyParam::Energy => energy = map.dimensionless(p0),
    }
    let starts = fixed_points(&at, energy, &SearchOptions::default());
    if starts.is_empty() {
        return Err(CommandError::input(anyhow!(
            "{}: no periodic gait at {} = {p0} to start the branches from",
            s.source.display(),
            a.param
        )));
    }
    check_work(
        "this continuation",
        &format!(
            "{} branches x about {WORK_PER_BRANCH} map evaluations",
            starts.len()
        ),
        starts.len() as f64 * WORK_PER_BRANCH,
        a.max_work,
    )?;
    let opts = Options2::default();
    let branches: Vec<Branch2> = starts
        .iter()
        .filter_map(|p| continue_fixed_point(&map, p.vlo, p0, (a.from, a.to), &opts))
        .collect();
    let (l, v) = (body.leg_length_m, body.speed_scale());
    let mut rows = Vec::new();
    let mut events = Vec::new();
    for (i, br) in branches.iter().enumerate() {
        for p in &br.points {
            let r = p.eigenvalues[0][0].hypot(p.eigenvalues[0][1]);
            rows.push(Row {
                branch: i + 1,
                param: p.param,
                vlo_height_m: p.x[0] * l,
                vlo_vertical_speed_m_s: p.x[1] * v,
                eigenvalue1_re: p.eigenvalues[0][0],
                eigenvalue1_im: p.eigenvalues[0][1],
                eigenvalue2_re: p.eigenvalues[1][0],
                eigenvalue2_im: p.eigenvalues[1][1],
                spectral_radius: r,
                stable: p.stable,
            });
        }
        for e in &br.events {
            events.push(EventRow {
                kind: e.kind,
                branch: i + 1,
                param: e.point.param,
                vlo_height_m: e.point.x[0] * l,
                vlo_vertical_speed_m_s: e.point.x[1] * v,
                eigenvalues: e.point.eigenvalues,
            });
        }
    }
    let dir = a.out.join(&s.name);
    outputs.prepare(&dir)?;
    let name = "continuation_bipedal.csv";
    outputs.write(
        &dir,
        name,
        &csv_records(&rows).map_err(CommandError::runtime)?,
    )?;
    if s.plots && !a.no_plots {
        let fig = diagram(&rows, &events, a.param, &subtitle(s, &b));
        plot::save_styled(
            &fig,
            &outputs.staged(&dir).join("continuation_bipedal"),
            &style,
        )
        .map_err(CommandError::runtime)?;
    }
    let report = Report {
        scenario: &s.name,
        model: "bipedal",
        param: a.param,
        param_label: a.param.label(),
        from: a.from,
        to: a.to,
        start_gaits: starts.iter().map(|p| p.gait.name()).collect(),
        branches: branches.len(),
        events,
        evaluations: branches.iter().map(|b| b.evaluations).sum(),
        csv: dir.join(name).display().to_string(),
    };
    if a.json {
        let bytes = json_bytes(&report).map_err(CommandError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        println!(
            "{}: bipedal model, {} branch(es) in {} from {} to {}",
            s.name, report.branches, a.param, a.from, a.to
        );
        for e in &report.events {
            println!(
                "  {:<15} branch {} at {} = {:.6}: VLO height {:.6} m",
                e.kind.name(),
                e.branch,
                a.param,
                e.param,
                e.vlo_height_m
            );
        }
        println!("results in {}", dir.display());
    }
    Ok(())
}

/// The bifurcation diagram: VLO height against the parameter, stable points solid, the events
/// marked.
fn diagram(rows: &[Row], events: &[EventRow], param: Param, sub: &str) -> Figure {
    let mut stable = Vec::new();
    let mut unstable = Vec::new();
    let mut last: Option<(usize, bool)> = None;
    for r in rows {
        if last.is_some_and(|(b, st)| b != r.branch || st != r.stable) {
            // Lift the pen and join the two runs at their common point.
            let (target, other) = if r.stable {
                (&mut stable, &mut unstable)
            } else {
                (&mut unstable, &mut stable)
            };
            other.push((f64::NAN, f64::NAN));
            target.push((f64::NAN, f64::NAN));
            if last.is_some_and(|(b, _)| b == r.branch) {
                if let Some(prev) = rows.iter().take_while(|x| !std::ptr::eq(*x, r)).last() {
                    target.push((prev.param, prev.vlo_height_m));
                }
            }
        }
        if r.stable {
            stable.push((r.param, r.vlo_height_m));
        } else {
            unstable.push((r.param, r.vlo_height_m));
        }
        last = Some((r.branch, r.stable));
    }
    let mut series = vec![
        Series::dashed("unstable", unstable).with_color((127, 127, 127)),
        Series::line("stable", stable).with_color((214, 39, 40)),
    ];
    for kind in [EventKind::Fold, EventKind::Flip, EventKind::NeimarkSacker] {
        let pts: Vec<(f64, f64)> = events
            .iter()
            .filter(|e| e.kind == kind)
            .map(|e| (e.param, e.vlo_height_m))
            .collect();
        if !pts.is_empty() {
            series.push(Series::markers(kind.name(), pts, Marker::FilledCircle));
        }
    }
    series.retain(|s| !s.points.is_empty());
    Figure::Lines(LineChart {
        title: "Periodic gaits of the bipedal model".into(),
        subtitle: sub.to_string(),
        x_label: param.label().into(),
        y_label: "height at the vertical leg orientation (m)".into(),
        series,
        ..Default::default()
    })
}
