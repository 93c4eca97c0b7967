//! `hopsim run`: a scenario's consecutive hops, as a table, CSV, JSON and plots (the
//! bipedal model's steps in `bipedal`).

mod bipedal;

use super::common::dynamics::DynamicsChoice;
use super::common::error::CommandError;
use super::common::figures::run::{
    apex_figure, parse_window, path_figures, setting, time_window, Decimated, RunData, RunMeta,
    StepPoint,
};
use super::common::output::Outputs;
use super::common::reports::with_leg;
use super::common::scenario::load_scenario;
use super::common::style::FigureOptions;
use anyhow::anyhow;
use hopsim::export::fmt_num;
use hopsim::export::CsvRecordWriter;
use hopsim::export::{csv_records, json_bytes};
use hopsim::model::Body;
use hopsim::plot::{self, Style};
use hopsim::report::RunSummary;
use hopsim::report::SampleSi;
use hopsim::scenario::MAX_TRAJECTORY_SAMPLES;
use hopsim::setting::{Outcome, Simulation};
use hopsim::sim::{Sample, SampleSink};
use std::path::{Path, PathBuf};

/// The options of `hopsim run`.
#[derive(Debug, Clone)]
pub struct Options {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Override a scenario key: KEY=VALUE with a dotted key (`leg.k_kn_per_m=25`), VALUE
    /// read as TOML (else as a string); repeatable, applied in order after the file.
    pub set: Vec<String>,
    /// Output folder; results go to DIR/NAME/, NAME being the scenario's name.
    pub out: PathBuf,
    /// Print the summary as JSON on stdout instead of the table (a list with `--dynamics all`).
    pub json: bool,
    /// Stance dynamics or `all` for each in turn, overriding the scenario's
    /// `simulation.dynamics`; the files of another dynamics than the scenario's carry its name
    /// (`steps_geyer.csv`, `summary_geyer.json`, ...).
    pub dynamics: Option<DynamicsChoice>,
    /// Write no plots.
    pub no_plots: bool,
    /// Write no trajectory (`trajectory.csv` and its figures), as `output.trajectory = false`.
    pub no_trajectory: bool,
    /// Steps shown in trajectory.png and forces.png: A:B, from the apex before step A to the
    /// apex after step B (default: all).
    pub steps_window: Option<String>,
    /// How the figures are sized and written.
    pub figure: FigureOptions,
}

/// Runs the scenario's dynamics, writes their files and prints their tables or summaries.
pub fn execute(o: Options) -> Result<(), CommandError> {
    let mut outputs = Outputs::new();
    let result = execute_with(&o, &mut outputs);
    outputs.finish(result)
}

fn execute_with(a: &Options, outputs: &mut Outputs) -> Result<(), CommandError> {
    let style = a.figure.style()?;
    let window = a
        .steps_window
        .as_deref()
        .map(|w| parse_window(w).map_err(CommandError::input))
        .transpose()?;
    let mut scenario = load_scenario(&a.scenario, &a.set)?;
    if let Some(setup) = super::common::bipedal::setup(&scenario) {
        return bipedal::execute(a, &scenario, setup?, outputs);
    }
    if a.no_trajectory {
        scenario.trajectory = false;
    }
    let dir: PathBuf = a.out.join(&scenario.name);
    let all = matches!(a.dynamics, Some(DynamicsChoice::All));
    let dynamics = DynamicsChoice::resolve_for(a.dynamics, &scenario)?;
    // Every setting is resolved (the symmetric stiffness solved) before anything is written, so
    // that a bad setting of one dynamics leaves no files of the others; a run that fails later
    // (the trajectory over its limit) discards the staged files of all.
    let sims = dynamics
        .iter()
        .map(|&d| Simulation::new(scenario.clone(), Some(d)).map_err(CommandError::input))
        .collect::<Result<Vec<_>, _>>()?;
    outputs.prepare(&dir)?;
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
                outputs,
                sim,
                &dir,
                &format!("trajectory{suffix}.csv"),
                plots.is_some(),
            )?
        } else {
            (sim.run(), Vec::new())
        };
        let names = write_outputs(outputs, &out, &samples, &dir, plots, &suffix)?;
        if d == plain {
            for name in names {
                let plain_name = name.replacen(&format!("_{d}."), ".", 1);
                outputs.link(&dir, &name, &plain_name)?;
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
        .map_err(CommandError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        for out in &outs {
            print!("{}", table(&out.summary));
        }
        println!("results in {}", dir.display());
    }
    Ok(())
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
    outputs: &Outputs,
    sim: Simulation,
    dir: &Path,
    name: &str,
    figures: bool,
) -> Result<(Outcome, Vec<SampleSi>), CommandError> {
    let s = sim.scenario().clone();
    let d = sim.dynamics();
    let shown = dir.join(name);
    let write_error = |e: &dyn std::fmt::Display| {
        CommandError::runtime(anyhow!("{}: cannot write: {e}", shown.display()))
    };
    let file =
        std::fs::File::create_new(outputs.staged(dir).join(name)).map_err(|e| write_error(&e))?;
    let mut sink = TrajectoryFile {
        csv: CsvRecordWriter::like(file, &SampleSi::columns_for(&s.law))
            .map_err(|e| write_error(&e))?,
        body: s.body,
        written: 0,
        figure: figures.then(Decimated::new),
    };
    let out = sim.run_into(&mut sink).map_err(|stop| match stop {
        TrajectoryStop::Limit { t_s } => CommandError::input(anyhow!(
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
        "{}: {}, K = {:.4} (k = {:.3} kN/m, {}), alpha = {:.4} rad from vertical ({:.2} deg from horizontal)\n",
        s.scenario,
        with_leg(s.dynamics.as_str(), s.leg_law.as_deref()),
        s.k,
        s.k_kn_per_m,
        s.stiffness_source,
        s.alpha_rad,
        s.alpha0_deg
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
    outputs: &Outputs,
    out: &Outcome,
    samples: &[SampleSi],
    dir: &std::path::Path,
    plots: Option<(&Style, Option<(usize, usize)>)>,
    suffix: &str,
) -> Result<Vec<String>, CommandError> {
    let s = &out.summary;
    let mut names = vec![format!("steps{suffix}.csv")];
    outputs.write(
        dir,
        &names[0],
        &csv_records(&s.steps).map_err(CommandError::runtime)?,
    )?;
    if out.scenario.trajectory {
        names.push(format!("trajectory{suffix}.csv"));
    }
    names.push(format!("summary{suffix}.json"));
    outputs.write(
        dir,
        &names[names.len() - 1],
        &json_bytes(s).map_err(CommandError::runtime)?,
    )?;
    if let Some((style, window)) = plots {
        let meta = RunMeta {
            setting: setting(
                &s.scenario,
                &s.dynamics.to_string(),
                s.leg_law.as_deref(),
                s.k,
                s.alpha0_deg,
            ),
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
        let t = time_window(window, &steps).map_err(CommandError::input)?;
        let mut figs = if out.scenario.trajectory {
            path_figures(&meta, &data, &steps, t)
        } else {
            Vec::new()
        };
        figs.push(("apex", apex_figure(&meta, &steps)));
        for (name, fig) in figs {
            let path = outputs.staged(dir).join(format!("{name}{suffix}"));
            for f in plot::save_styled(&fig, &path, style).map_err(CommandError::runtime)? {
                if let Some(n) = f.file_name() {
                    names.push(n.to_string_lossy().into_owned());
                }
            }
        }
    }
    Ok(names)
}
