//! `hopsim run`: a scenario's consecutive hops, as a table, CSV, JSON and plots.

use crate::cli::{CliError, DynamicsChoice, RunArgs};
use crate::commands::{prepare, write};
use anyhow::anyhow;
use hopsim::export::fmt_num;
use hopsim::export::CsvRecordWriter;
use hopsim::export::{csv_records, json_bytes};
use hopsim::model::Body;
use hopsim::plot::{self, Figure, LineChart, Marker, Series, Style};
use hopsim::report::RunSummary;
use hopsim::report::SampleSi;
use hopsim::scenario::MAX_TRAJECTORY_SAMPLES;
use hopsim::setting::{Outcome, Simulation};
use hopsim::sim::{Sample, SampleSink};
use std::path::{Path, PathBuf};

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
    // Every setting is resolved (the symmetric stiffness solved) before anything is written, so
    // that a bad setting of one dynamics leaves no files of the others; a run that fails later
    // (the trajectory over its limit) discards the staged files of all.
    let sims = dynamics
        .iter()
        .map(|&d| Simulation::new(scenario.clone(), Some(d)).map_err(CliError::input))
        .collect::<Result<Vec<_>, _>>()?;
    prepare(&dir)?;
    let plots = (scenario.plots && !a.no_plots).then_some((&style, window));
    // Every run's files carry its dynamics (`steps_geyer.csv`), so that a run of another
    // dynamics keeps the others'; the plain names (`steps.csv`) are the run asked for (with
    // `all`, the scenario's own dynamics), as links to its files.
    let plain = match a.dynamics {
        Some(DynamicsChoice::One(d)) => d,
        _ => scenario.dynamics,
    };
    let mut outs = Vec::new();
    for sim in sims {
        let d = sim.dynamics();
        let suffix = format!("_{d}");
        let (out, samples) = if scenario.trajectory {
            stream_trajectory(
                sim,
                &dir,
                &format!("trajectory{suffix}.csv"),
                plots.is_some(),
            )?
        } else {
            (sim.run(), Vec::new())
        };
        let names = write_outputs(&out, &samples, &dir, plots, &suffix)?;
        if d == plain {
            for name in names {
                let plain_name = name.replacen(&format!("_{d}."), ".", 1);
                crate::commands::link(&dir, &name, &plain_name)?;
            }
        }
        outs.push(out);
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

/// Most trajectory samples the run figures draw: beyond it they get every n-th sample (n a
/// power of two), so that the memory of a long run stays bounded; the CSV has them all.
pub(crate) const MAX_FIGURE_SAMPLES: usize = 250_000;

/// A bounded copy of a trajectory: every `stride`-th sample, the stride doubling whenever more
/// than [`MAX_FIGURE_SAMPLES`] are kept; the last sample is always kept. The same samples of
/// the same rows, whether taken while a run writes them or from its CSV (`hopsim plot`).
pub(crate) struct Decimated<T> {
    kept: Vec<T>,
    stride: u64,
    seen: u64,
    last: Option<T>,
}

impl<T> Decimated<T> {
    pub(crate) fn new() -> Self {
        Decimated {
            kept: Vec::new(),
            stride: 1,
            seen: 0,
            last: None,
        }
    }

    pub(crate) fn push(&mut self, p: T) {
        if self.seen.is_multiple_of(self.stride) {
            self.kept.push(p);
            self.last = None;
            if self.kept.len() > MAX_FIGURE_SAMPLES {
                let mut i = 0;
                self.kept.retain(|_| {
                    i += 1;
                    i % 2 == 1
                });
                self.stride *= 2;
            }
        } else {
            self.last = Some(p);
        }
        self.seen += 1;
    }

    pub(crate) fn finish(mut self) -> Vec<T> {
        self.kept.extend(self.last);
        self.kept
    }
}

/// Why a streamed trajectory stopped.
enum TrajectoryStop {
    /// The next sample would be one over [`MAX_TRAJECTORY_SAMPLES`]; its time, s.
    Limit { t_s: f64 },
    /// Writing the file failed.
    Write(hopsim::export::ExportError),
}

/// A run's trajectory going to its CSV file row by row as the run produces it (through the
/// CSV writer's buffer), with the sample limit and a bounded copy for the figures.
struct TrajectoryFile {
    csv: CsvRecordWriter<std::fs::File>,
    body: Body,
    written: u64,
    figure: Option<Decimated<SampleSi>>,
}

impl SampleSink for TrajectoryFile {
    type Error = TrajectoryStop;

    fn push(&mut self, sample: Sample) -> Result<(), TrajectoryStop> {
        let p = SampleSi::new(&sample, &self.body);
        if self.written >= MAX_TRAJECTORY_SAMPLES {
            return Err(TrajectoryStop::Limit { t_s: p.t_s });
        }
        self.csv.write(&p).map_err(TrajectoryStop::Write)?;
        self.written += 1;
        if let Some(f) = &mut self.figure {
            f.push(p);
        }
        Ok(())
    }

    fn room(&self) -> Option<u64> {
        Some(MAX_TRAJECTORY_SAMPLES.saturating_sub(self.written))
    }
}

/// Runs `sim`, writing its trajectory as `name` of the output folder `dir` (in its staging
/// folder) as it is produced; refuses a trajectory of more than [`MAX_TRAJECTORY_SAMPLES`]
/// samples once it gets there (the staged files are then discarded). Returns the outcome and,
/// for the figures (`figures`), the samples they draw.
fn stream_trajectory(
    sim: Simulation,
    dir: &Path,
    name: &str,
    figures: bool,
) -> Result<(Outcome, Vec<SampleSi>), CliError> {
    let s = sim.scenario().clone();
    let d = sim.dynamics();
    let shown = dir.join(name);
    let write_error = |e: &dyn std::fmt::Display| {
        CliError::runtime(anyhow!("{}: cannot write: {e}", shown.display()))
    };
    let file = std::fs::File::create_new(crate::commands::staged(dir).join(name))
        .map_err(|e| write_error(&e))?;
    let mut sink = TrajectoryFile {
        csv: CsvRecordWriter::new::<SampleSi>(file).map_err(|e| write_error(&e))?,
        body: s.body,
        written: 0,
        figure: figures.then(Decimated::new),
    };
    let out = sim.run_into(&mut sink).map_err(|stop| match stop {
        TrajectoryStop::Limit { t_s } => CliError::input(anyhow!(
            "{}: output.sample_rate_hz: the trajectory of this run ({} dynamics, at {} Hz) \
             reaches the limit of {MAX_TRAJECTORY_SAMPLES} samples at t = {} s, before the run \
             ends: lower output.sample_rate_hz or simulation.steps, or write no trajectory \
             (output.trajectory = false or --no-trajectory)",
            s.source.display(),
            d,
            fmt_num(s.sample_rate_hz),
            fmt_num(t_s),
        )),
        TrajectoryStop::Write(e) => write_error(&e),
    })?;
    let file = sink.csv.finish().map_err(|e| write_error(&e))?;
    file.sync_all().map_err(|e| write_error(&e))?;
    let samples = sink.figure.map(Decimated::finish).unwrap_or_default();
    Ok((out, samples))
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

/// Writes the run's other files (`steps`, `summary` and the figures of `samples`, its
/// trajectory as the figures draw it) beside its streamed trajectory; returns every file's name.
fn write_outputs(
    out: &Outcome,
    samples: &[SampleSi],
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
    if out.scenario.trajectory {
        names.push(format!("trajectory{suffix}.csv"));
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
        anyhow!(
            "--steps-window: expected A:B with whole step numbers 1 <= A <= B (e.g. 3:5), got '{}'",
            hopsim::export::cut_text(w)
        )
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

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t_s: f64) -> SampleSi {
        SampleSi {
            t_s,
            ..Default::default()
        }
    }

    #[test]
    fn the_figure_copy_is_bounded_evenly_spaced_and_ends_at_the_last_sample() {
        // Under the bound: every sample.
        let mut d = Decimated::new();
        (0..1000).for_each(|i| d.push(sample(i as f64)));
        let kept = d.finish();
        assert_eq!(kept.len(), 1000);
        assert!(kept.iter().enumerate().all(|(i, p)| p.t_s == i as f64));
        // Three and a half times over it: every 4th sample, and the last one.
        let n = 7 * MAX_FIGURE_SAMPLES / 2 + 3;
        let mut d = Decimated::new();
        (0..n).for_each(|i| d.push(sample(i as f64)));
        let kept = d.finish();
        assert!(kept.len() <= MAX_FIGURE_SAMPLES + 1, "{}", kept.len());
        assert!(kept.len() > MAX_FIGURE_SAMPLES / 2, "{}", kept.len());
        let (body, last) = kept.split_at(kept.len() - 1);
        assert!(body
            .iter()
            .enumerate()
            .all(|(i, p)| p.t_s == (4 * i) as f64));
        assert_eq!(last[0].t_s, (n - 1) as f64);
    }
}
