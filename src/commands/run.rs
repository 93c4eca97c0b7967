//! `hopsim run`: a scenario's consecutive hops, as a table, CSV, JSON and plots.

use crate::cli::{CliError, RunArgs};
use crate::commands::{prepare, write};
use hopsim::export::{csv_records, json_bytes};
use hopsim::plot::{self, Figure, LineChart, Marker, Series};
use hopsim::report::{RunSummary, SampleSi};
use hopsim::setting::{self, Outcome};
use hopsim::sim::Phase;
use std::path::PathBuf;

pub fn execute(a: &RunArgs) -> Result<(), CliError> {
    let scenario = crate::commands::load_scenario(&a.scenario, &a.set)?;
    let dir: PathBuf = a.out.join(&scenario.name);
    prepare(&dir)?;
    let plots = scenario.plots && !a.no_plots;
    let out = setting::simulate(scenario, a.dynamics).map_err(CliError::input)?;
    write_outputs(&out, &dir, plots)?;
    if a.json {
        let bytes = json_bytes(&out.summary).map_err(CliError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        print!("{}", table(&out.summary));
        println!("results in {}", dir.display());
    }
    Ok(())
}

/// The per-step table printed by `hopsim run`.
pub fn table(s: &RunSummary) -> String {
    let mut t = String::new();
    t.push_str(&format!(
        "{}: {} dynamics, K = {:.4} (k = {:.3} kN/m, {}), alpha = {:.4} rad from vertical ({:.2} deg from horizontal)\n",
        s.scenario, s.dynamics, s.k, s.k_kn_per_m, s.stiffness_source, s.alpha_rad, s.alpha0_deg
    ));
    t.push_str(" step  apex height (m)  apex speed (m/s)  contact (s)  aerial (s)  step length (m)  outcome\n");
    let dash = |v: Option<f64>, w: usize, p: usize| match v {
        Some(v) => format!("{v:>w$.p$}"),
        None => format!("{:>w$}", "-"),
    };
    for st in &s.steps {
        t.push_str(&format!(
            "{:>5}  {:>15.6}  {:>16.6}  {:>11.5}  {}  {}  ok\n",
            st.step,
            st.apex_height_m,
            st.apex_speed_m_s,
            st.contact_time_s,
            dash(st.aerial_time_s, 10, 5),
            dash(st.step_length_m, 15, 5),
        ));
    }
    if let Some(step) = s.failed_step {
        t.push_str(&format!(
            "{step:>5}  {:>15}  {:>16}  {:>11}  {:>10}  {:>15}  {}\n",
            "-", "-", "-", "-", "-", s.outcome
        ));
    }
    t.push_str(&format!(
        "outcome: {} ({} of {} steps completed; largest apex energy drift {:.1e})\n",
        s.outcome, s.steps_completed, s.steps_requested, s.max_energy_drift
    ));
    t
}

fn write_outputs(out: &Outcome, dir: &std::path::Path, plots: bool) -> Result<(), CliError> {
    let s = &out.summary;
    write(
        dir,
        "steps.csv",
        &csv_records(&s.steps).map_err(CliError::runtime)?,
    )?;
    let samples = out.trajectory_si();
    write(
        dir,
        "trajectory.csv",
        &csv_records(&samples).map_err(CliError::runtime)?,
    )?;
    write(
        dir,
        "summary.json",
        &json_bytes(s).map_err(CliError::runtime)?,
    )?;
    if plots {
        for (name, fig) in figures(out, &samples) {
            plot::save(&fig, &dir.join(name)).map_err(CliError::runtime)?;
        }
    }
    Ok(())
}

/// Splits samples into pen-up separated polylines per phase (NaN points lift the pen).
fn phase_polyline(
    samples: &[SampleSi],
    phase: Phase,
    f: impl Fn(&SampleSi) -> (f64, f64),
) -> Vec<(f64, f64)> {
    let mut pts = Vec::new();
    let mut prev_in = false;
    for (i, p) in samples.iter().enumerate() {
        let inside = p.phase == phase.name();
        if inside {
            if !prev_in && i > 0 {
                pts.push((f64::NAN, f64::NAN));
                // Start at the last sample of the other phase so the path has no gap.
                pts.push(f(&samples[i - 1]));
            }
            pts.push(f(p));
        } else if prev_in {
            pts.push(f(p));
        }
        prev_in = inside;
    }
    pts
}

fn figures(out: &Outcome, samples: &[SampleSi]) -> Vec<(&'static str, Figure)> {
    let s = &out.summary;
    // Short titles; the setting goes into the subtitle.
    let setting = format!(
        "{}, {} dynamics, K = {:.2}, alpha0 = {:.1} deg from horizontal",
        s.scenario, s.dynamics, s.k, s.alpha0_deg
    );
    let xy = |p: &SampleSi| (p.x_m, p.y_m);
    let flight = Series::line("flight", phase_polyline(samples, Phase::Flight, xy))
        .with_color((31, 119, 180));
    let mut stance = Series::line("stance", phase_polyline(samples, Phase::Stance, xy))
        .with_color((214, 39, 40));
    stance.width = 3;
    let trajectory = LineChart {
        title: "Centre-of-mass path".into(),
        subtitle: setting.clone(),
        x_label: "forward position x (m)".into(),
        y_label: "height y (m)".into(),
        series: vec![flight, stance],
        ..Default::default()
    };
    let forces = LineChart {
        title: "Ground reaction force".into(),
        subtitle: setting.clone(),
        x_label: "time t (s)".into(),
        y_label: "ground reaction force (N)".into(),
        series: vec![
            Series::line(
                "leg force",
                samples.iter().map(|p| (p.t_s, p.leg_force_n)).collect(),
            ),
            Series::line(
                "vertical",
                samples.iter().map(|p| (p.t_s, p.grf_y_n)).collect(),
            ),
            Series::dashed(
                "horizontal (positive forward)",
                samples.iter().map(|p| (p.t_s, p.grf_x_n)).collect(),
            ),
        ],
        ..Default::default()
    };
    let mut apex_pts = vec![(0.0, s.start_apex_height_m)];
    apex_pts.extend(s.steps.iter().map(|st| (st.step as f64, st.apex_height_m)));
    let mut apex_series = Series::line("apex height", apex_pts);
    apex_series.marker = Marker::FilledCircle;
    let apex = LineChart {
        title: "Apex height per step".into(),
        subtitle: setting,
        x_label: "step (0 = start)".into(),
        y_label: "apex height (m)".into(),
        series: vec![apex_series],
        ..Default::default()
    };
    vec![
        ("trajectory", Figure::Lines(trajectory)),
        ("forces", Figure::Lines(forces)),
        ("apex", Figure::Lines(apex)),
    ]
}
