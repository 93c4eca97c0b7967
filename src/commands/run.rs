//! `hopsim run`: a scenario's consecutive hops, as a table, CSV, JSON and plots.

use crate::cli::{CliError, DynamicsChoice, RunArgs};
use crate::commands::{prepare, write};
use anyhow::anyhow;
use hopsim::export::fmt_num;
use hopsim::export::{csv_records, json_bytes};
use hopsim::plot::{self, Figure, LineChart, Marker, Series, Style};
use hopsim::report::RunSummary;
use hopsim::scenario::Scenario;
use hopsim::scenario::MAX_TRAJECTORY_SAMPLES;
use hopsim::setting::{self, Outcome};
use hopsim::stance::Dynamics;
use std::path::PathBuf;

pub fn execute(a: &RunArgs) -> Result<(), CliError> {
    let style = a.figure.style()?;
    let window = a
        .steps_window
        .as_deref()
        .map(|w| parse_window(w).map_err(CliError::input))
        .transpose()?;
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
    let plots = (scenario.plots && !a.no_plots).then_some((&style, window));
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

fn write_outputs(
    out: &Outcome,
    dir: &std::path::Path,
    plots: Option<(&Style, Option<(usize, usize)>)>,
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
    if let Some((style, window)) = plots {
        let meta = RunMeta {
            setting: setting(&s.scenario, &s.dynamics.to_string(), s.k, s.alpha0_deg),
            start_apex_height_m: s.start_apex_height_m,
        };
        let data = RunData {
            t: samples.iter().map(|p| p.t_s).collect(),
            x: samples.iter().map(|p| p.x_m).collect(),
            y: samples.iter().map(|p| p.y_m).collect(),
            stance: samples.iter().map(|p| p.phase == "stance").collect(),
            leg_force: samples.iter().map(|p| p.leg_force_n).collect(),
            grf_x: samples.iter().map(|p| p.grf_x_n).collect(),
            grf_y: samples.iter().map(|p| p.grf_y_n).collect(),
        };
        let steps: Vec<StepPoint> = s
            .steps
            .iter()
            .map(|st| StepPoint {
                step: st.step,
                apex_height_m: st.apex_height_m,
                apex_time_s: Some(st.apex_time_s),
                foot_x_m: st.foot_x_m,
                ground_height_m: st.ground_height_m,
            })
            .collect();
        let t = time_window(window, &steps).map_err(CliError::input)?;
        let mut figs = if out.scenario.trajectory {
            path_figures(&meta, &data, &steps, t)
        } else {
            Vec::new()
        };
        figs.push(("apex", apex_figure(&meta, &steps)));
        for (name, fig) in figs {
            let path = crate::commands::staged(dir).join(format!("{name}{suffix}"));
            for f in plot::save_styled(&fig, &path, style).map_err(CliError::runtime)? {
                if let Some(n) = f.file_name() {
                    names.push(n.to_string_lossy().into_owned());
                }
            }
        }
    }
    Ok(names)
}

/// The setting line of the run figures.
pub(crate) fn setting(scenario: &str, dynamics: &str, k: f64, alpha0_deg: f64) -> String {
    format!(
        "{scenario}, {dynamics} dynamics, K = {k:.2}, alpha0 = {alpha0_deg:.1} deg from horizontal"
    )
}

/// What the run figures show beside the data: the setting and the start apex.
pub(crate) struct RunMeta {
    pub setting: String,
    pub start_apex_height_m: f64,
}

/// The columns of `trajectory.csv` that the figures draw.
#[derive(Default)]
pub(crate) struct RunData {
    pub t: Vec<f64>,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub stance: Vec<bool>,
    pub leg_force: Vec<f64>,
    pub grf_x: Vec<f64>,
    pub grf_y: Vec<f64>,
}

/// A row of `steps.csv` as the figures use it.
pub(crate) struct StepPoint {
    pub step: usize,
    pub apex_height_m: f64,
    pub apex_time_s: Option<f64>,
    /// The foot's position at this step's touchdown, m.
    pub foot_x_m: f64,
    /// The ground height of this step's stance above the start's ground, m.
    pub ground_height_m: f64,
}

/// Parses `--steps-window A:B` (steps counted from 1, A <= B).
pub(crate) fn parse_window(w: &str) -> anyhow::Result<(usize, usize)> {
    let bad = || {
        anyhow!("--steps-window: expected A:B with whole step numbers 1 <= A <= B (e.g. 3:5), got '{w}'")
    };
    let (a, b) = w.split_once(':').ok_or_else(bad)?;
    let a: usize = a.trim().parse().map_err(|_| bad())?;
    let b: usize = b.trim().parse().map_err(|_| bad())?;
    if a == 0 || b < a {
        return Err(bad());
    }
    Ok((a, b))
}

/// The time span of steps A..=B: from the apex before step A (the start for A = 1) to the apex
/// after step B (the end of the run if it has none). `None` for no window.
pub(crate) fn time_window(
    window: Option<(usize, usize)>,
    steps: &[StepPoint],
) -> anyhow::Result<Option<(f64, f64)>> {
    let Some((a, b)) = window else {
        return Ok(None);
    };
    if a > steps.len() {
        return Err(anyhow!(
            "--steps-window {a}:{b}: the run has {} steps",
            steps.len()
        ));
    }
    let apex = |n: usize| {
        steps
            .iter()
            .find(|s| s.step == n)
            .and_then(|s| s.apex_time_s)
    };
    let t0 = if a <= 1 {
        0.0
    } else {
        apex(a - 1).unwrap_or(0.0)
    };
    let t1 = apex(b).unwrap_or(f64::INFINITY);
    Ok(Some((t0, t1)))
}

/// The samples of one phase as pen-up separated polylines (NaN points lift the pen), each
/// piece starting at the last sample of the other phase so that the path has no gap.
fn phase_polyline(
    d: &RunData,
    keep: &[bool],
    stance: bool,
    xs: &[f64],
    ys: &[f64],
) -> Vec<(f64, f64)> {
    let mut pts = Vec::new();
    let mut prev_in = false;
    for i in 0..xs.len() {
        if !keep[i] {
            if prev_in {
                pts.push((f64::NAN, f64::NAN));
            }
            prev_in = false;
            continue;
        }
        let inside = d.stance[i] == stance;
        if inside {
            if !prev_in && i > 0 && keep[i - 1] {
                pts.push((f64::NAN, f64::NAN));
                pts.push((xs[i - 1], ys[i - 1]));
            }
            pts.push((xs[i], ys[i]));
        } else if prev_in {
            pts.push((xs[i], ys[i]));
        }
        prev_in = inside;
    }
    pts
}

/// `trajectory` and `forces` of a run, over the time window `t` (all of it for `None`).
pub(crate) fn path_figures(
    meta: &RunMeta,
    d: &RunData,
    steps: &[StepPoint],
    t: Option<(f64, f64)>,
) -> Vec<(&'static str, Figure)> {
    let keep: Vec<bool> =
        d.t.iter()
            .map(|&ti| t.is_none_or(|(a, b)| ti >= a - 1e-12 && ti <= b + 1e-12))
            .collect();
    let subtitle = match t {
        Some((a, b)) if b.is_finite() => format!("{}; t = {a:.3} to {b:.3} s", meta.setting),
        Some((a, _)) => format!("{}; from t = {a:.3} s", meta.setting),
        None => meta.setting.clone(),
    };
    let flight = Series::line("flight", phase_polyline(d, &keep, false, &d.x, &d.y))
        .with_color((31, 119, 180));
    let stance = Series::line("stance", phase_polyline(d, &keep, true, &d.x, &d.y))
        .with_color((214, 39, 40));
    // The ground under the path: each stance's level, reaching halfway to its neighbours' feet.
    let xs = (0..d.x.len()).filter(|&i| keep[i]).map(|i| d.x[i]);
    let x_range = (
        xs.clone().fold(f64::INFINITY, f64::min).min(0.0),
        xs.fold(f64::NEG_INFINITY, f64::max).max(0.0),
    );
    let feet: Vec<(f64, f64)> = steps
        .iter()
        .map(|st| (st.foot_x_m, st.ground_height_m))
        .collect();
    let ground = plot::ground_series(&feet, x_range);
    let trajectory = LineChart {
        title: "Centre-of-mass path".into(),
        subtitle: subtitle.clone(),
        x_label: "forward position x (m)".into(),
        y_label: "height y (m, above the start's ground)".into(),
        series: vec![ground, flight, stance],
        ..Default::default()
    };
    let pick = |v: &[f64]| -> Vec<(f64, f64)> {
        (0..d.t.len())
            .filter(|&i| keep[i])
            .map(|i| (d.t[i], v[i]))
            .collect()
    };
    // The vertical force wide and light underneath, the leg force (nearly equal to it) as a
    // narrower dark dashed line on top, so that both show.
    let mut vertical = Series::line("vertical", pick(&d.grf_y)).with_color((158, 202, 225));
    vertical.width = 5;
    let mut leg =
        Series::dashed("leg force (along the leg)", pick(&d.leg_force)).with_color((8, 48, 107));
    leg.width = 2;
    let mut horizontal =
        Series::line("horizontal (positive forward)", pick(&d.grf_x)).with_color((230, 85, 13));
    horizontal.width = 2;
    let forces = LineChart {
        title: "Ground reaction force".into(),
        subtitle,
        x_label: "time t (s)".into(),
        y_label: "force (N)".into(),
        series: vec![vertical, horizontal, leg],
        ..Default::default()
    };
    vec![
        ("trajectory", Figure::Lines(trajectory)),
        ("forces", Figure::Lines(forces)),
    ]
}

/// `apex`: the apex height of every step, the start apex as step 0.
pub(crate) fn apex_figure(meta: &RunMeta, steps: &[StepPoint]) -> Figure {
    let mut apex_pts = vec![(0.0, meta.start_apex_height_m)];
    apex_pts.extend(steps.iter().map(|st| (st.step as f64, st.apex_height_m)));
    let uneven = steps.iter().any(|st| st.ground_height_m != 0.0);
    let label = if uneven {
        "apex height above its stance's ground"
    } else {
        "apex height"
    };
    let mut apex_series = Series::line(label, apex_pts);
    apex_series.marker = Marker::FilledCircle;
    apex_series.width = 1;
    let mut series = vec![apex_series];
    if uneven {
        let mut g = vec![(0.0, 0.0)];
        g.extend(steps.iter().map(|st| (st.step as f64, st.ground_height_m)));
        let mut ground =
            Series::line("ground height (above the start's)", g).with_color((110, 80, 50));
        ground.marker = Marker::HollowCircle;
        ground.width = 1;
        series.push(ground);
    }
    Figure::Lines(LineChart {
        title: "Apex height per step".into(),
        subtitle: meta.setting.clone(),
        x_label: "step (0 = start)".into(),
        y_label: "apex height (m)".into(),
        series,
        // a periodic gait: +-1 mm at least around its constant apex
        min_y_half_span: Some(1e-3),
        ..Default::default()
    })
}
