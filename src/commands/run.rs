//! `hopsim run`: a scenario's consecutive hops, as a table, CSV, JSON and plots.

use crate::cli::{CliError, DynamicsChoice, RunArgs};
use crate::commands::{prepare, write};
use anyhow::anyhow;
use hopsim::export::fmt_num;
use hopsim::export::{csv_records, json_bytes};
use hopsim::plot::{self, Figure, LineChart, Marker, Series};
use hopsim::report::{RunSummary, SampleSi};
use hopsim::scenario::Scenario;
use hopsim::scenario::MAX_TRAJECTORY_SAMPLES;
use hopsim::setting::{self, Outcome};
use hopsim::sim::Phase;
use hopsim::stance::Dynamics;
use std::path::PathBuf;

pub fn execute(a: &RunArgs) -> Result<(), CliError> {
    let mut scenario = crate::commands::load_scenario(&a.scenario, &a.set)?;
    if a.no_trajectory {
        scenario.trajectory = false;
    }
    let dir: PathBuf = a.out.join(&scenario.name);
    let all = matches!(a.dynamics, Some(DynamicsChoice::All));
    let dynamics = DynamicsChoice::resolve(a.dynamics, scenario.dynamics);
    // Everything is computed before anything is written, so that a bad setting of one
    // dynamics leaves no files of the others.
    let mut outs = Vec::new();
    for &d in &dynamics {
        check_trajectory_size(&scenario, d)?;
        outs.push(setting::simulate(scenario.clone(), Some(d)).map_err(CliError::input)?);
    }
    prepare(&dir)?;
    let plots = scenario.plots && !a.no_plots;
    // Every run's files carry its dynamics (`steps_geyer.csv`), so that a run of another
    // dynamics keeps the others'; the plain names (`steps.csv`) are the run asked for (with
    // `all`, the scenario's own dynamics), as links to its files.
    let plain = match a.dynamics {
        Some(DynamicsChoice::One(d)) => d,
        _ => scenario.dynamics,
    };
    for (&d, out) in dynamics.iter().zip(&outs) {
        let names = write_outputs(out, &dir, plots, &format!("_{d}"))?;
        if d == plain {
            for name in names {
                let plain_name = name.replacen(&format!("_{d}."), ".", 1);
                crate::commands::link(&dir, &name, &plain_name)?;
            }
        }
    }
    if a.json {
        let summaries: Vec<&RunSummary> = outs.iter().map(|o| &o.summary).collect();
        let bytes = if all {
            json_bytes(&summaries)
        } else {
            json_bytes(summaries[0])
        }
        .map_err(CliError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        for out in &outs {
            print!("{}", table(&out.summary));
        }
        println!("results in {}", dir.display());
    }
    Ok(())
}

/// Refuses a run whose trajectory would exceed [`MAX_TRAJECTORY_SAMPLES`]: a run without
/// sampling (cheap: a few microseconds a step) gives its duration first.
fn check_trajectory_size(s: &Scenario, d: Dynamics) -> Result<(), CliError> {
    if !s.trajectory {
        return Ok(());
    }
    let mut probe = s.clone();
    probe.trajectory = false;
    let out = setting::simulate(probe, Some(d)).map_err(CliError::input)?;
    let steps = &out.summary.steps;
    // The run ends at its last apex, or within the step after it when it fails: allow for one
    // step as long as the longest one (or, failing at once, the fall and the longest stance).
    let mut prev = 0.0_f64;
    let mut longest = 0.0_f64;
    for st in steps {
        longest = longest.max(st.apex_time_s - prev);
        prev = st.apex_time_s;
    }
    if steps.is_empty() {
        let b = &s.body;
        let ya = out.summary.start_apex_height_m;
        let drop = (ya - b.leg_length_m * s.alpha_rad.cos()).max(0.0);
        longest = (2.0 * drop / b.gravity_m_s2).sqrt() + s.max_stance_time * b.time_scale();
    }
    let duration_s = prev.max(0.0) + longest;
    let samples = duration_s * s.sample_rate_hz + 2.0 * steps.len() as f64 + 2.0;
    if !(samples <= MAX_TRAJECTORY_SAMPLES as f64) {
        return Err(CliError::input(anyhow!(
            "{}: output.sample_rate_hz: the trajectory of this run ({} s at {} Hz, {} dynamics) \
             would have about {} samples, more than the limit of {MAX_TRAJECTORY_SAMPLES}: lower \
             output.sample_rate_hz or simulation.steps, or write no trajectory \
             (output.trajectory = false or --no-trajectory)",
            s.source.display(),
            fmt_num(duration_s),
            fmt_num(s.sample_rate_hz),
            d,
            fmt_num(samples.round()),
        )));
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

/// Writes a run's files with `suffix` in their names; returns the names written.
fn write_outputs(
    out: &Outcome,
    dir: &std::path::Path,
    plots: bool,
    suffix: &str,
) -> Result<Vec<String>, CliError> {
    let s = &out.summary;
    let mut names = vec![format!("steps{suffix}.csv")];
    write(
        dir,
        &names[0],
        &csv_records(&s.steps).map_err(CliError::runtime)?,
    )?;
    let samples = out.trajectory_si();
    if out.scenario.trajectory {
        names.push(format!("trajectory{suffix}.csv"));
        write(
            dir,
            &names[names.len() - 1],
            &csv_records(&samples).map_err(CliError::runtime)?,
        )?;
    }
    names.push(format!("summary{suffix}.json"));
    write(
        dir,
        &names[names.len() - 1],
        &json_bytes(s).map_err(CliError::runtime)?,
    )?;
    if plots {
        for (name, fig) in figures(out, &samples) {
            if !out.scenario.trajectory && name != "apex" {
                continue;
            }
            let path = crate::commands::staged(dir).join(format!("{name}{suffix}"));
            for f in plot::save(&fig, &path).map_err(CliError::runtime)? {
                if let Some(n) = f.file_name() {
                    names.push(n.to_string_lossy().into_owned());
                }
            }
        }
    }
    Ok(names)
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
    let xs = samples.iter().map(|p| p.x_m);
    let x_range = (
        xs.clone().fold(f64::INFINITY, f64::min).min(0.0),
        xs.fold(f64::NEG_INFINITY, f64::max).max(0.0),
    );
    let feet: Vec<(f64, f64)> = s
        .steps
        .iter()
        .map(|st| (st.foot_x_m, st.ground_height_m))
        .collect();
    let ground = plot::ground_series(&feet, x_range);
    let trajectory = LineChart {
        title: "Centre-of-mass path".into(),
        subtitle: setting.clone(),
        x_label: "forward position x (m)".into(),
        y_label: "height y (m, above the start's ground)".into(),
        series: vec![ground, flight, stance],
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
    let mut apex_series = Series::line("apex height above its stance's ground", apex_pts);
    apex_series.marker = Marker::FilledCircle;
    let mut series = vec![apex_series];
    if s.steps.iter().any(|st| st.ground_height_m != 0.0) {
        let mut g = vec![(0.0, 0.0)];
        g.extend(
            s.steps
                .iter()
                .map(|st| (st.step as f64, st.ground_height_m)),
        );
        let mut ground =
            Series::line("ground height (above the start's)", g).with_color((110, 80, 50));
        ground.marker = Marker::HollowCircle;
        series.push(ground);
    }
    let apex = LineChart {
        title: "Apex height per step".into(),
        subtitle: setting,
        x_label: "step (0 = start)".into(),
        y_label: "apex height (m)".into(),
        series,
        ..Default::default()
    };
    vec![
        ("trajectory", Figure::Lines(trajectory)),
        ("forces", Figure::Lines(forces)),
        ("apex", Figure::Lines(apex)),
    ]
}
