//! `hopsim run` of the bipedal model: its steps from VLO to VLO (`steps.csv`), the summary,
//! the trajectory with both legs' forces and the figures of the path, the forces and the
//! vertical ground force of a stance.

use super::Options;
use crate::commands::common::bipedal::{
    check_dynamics, run_figures, subtitle, SampleRow, Setup, StepRow,
};
use crate::commands::common::error::CommandError;
use crate::commands::common::output::Outputs;
use anyhow::anyhow;
use hopsim::bipedal::RunEnd;
use hopsim::choice::Choice;
use hopsim::export::{csv_records, fmt_num, json_bytes};
use hopsim::plot;
use hopsim::scenario::{Scenario, MAX_TRAJECTORY_SAMPLES};
use serde::Serialize;
use std::collections::BTreeMap;

/// The summary of a bipedal run (`summary.json`).
#[derive(Debug, Serialize)]
struct Summary<'a> {
    scenario: &'a str,
    model: &'static str,
    leg_law: &'static str,
    k_kn_per_m: f64,
    #[serde(rename = "K")]
    k: f64,
    alpha0_deg: f64,
    energy_j: f64,
    start_section: &'static str,
    start_height_m: f64,
    start_speed_m_s: f64,
    steps_requested: usize,
    steps_completed: usize,
    outcome: &'static str,
    failed_step: Option<usize>,
    gaits: BTreeMap<&'static str, usize>,
    max_energy_drift: f64,
    steps: &'a [StepRow],
}

/// Runs the bipedal scenario `s` and writes its files.
pub fn execute(
    a: &Options,
    s: &Scenario,
    setup: Setup,
    outputs: &mut Outputs,
) -> Result<(), CommandError> {
    let style = a.figure.style()?;
    check_dynamics(a.dynamics)?;
    if a.steps_window.is_some() {
        return Err(CommandError::input(anyhow!(
            "--steps-window is for the one-leg model's figures; the bipedal model's figures show the whole run and its last two steps"
        )));
    }
    let Setup {
        biped,
        start,
        energy,
    } = setup;
    let body = s.body;
    let trajectory = s.trajectory && !a.no_trajectory;
    let interval = trajectory.then(|| 1.0 / (s.sample_rate_hz * body.time_scale()));
    let run = biped.run(start, s.steps, interval, MAX_TRAJECTORY_SAMPLES as usize);
    if let Some(tr) = &run.trace {
        if tr.dropped > 0 {
            return Err(CommandError::input(anyhow!(
                "{}: output.sample_rate_hz: the trajectory of this run (at {} Hz) has more than the limit of {MAX_TRAJECTORY_SAMPLES} samples: lower output.sample_rate_hz or simulation.steps, or write no trajectory (output.trajectory = false or --no-trajectory)",
                s.source.display(),
                fmt_num(s.sample_rate_hz)
            )));
        }
    }
    let rows: Vec<StepRow> = run.steps.iter().map(|st| StepRow::of(st, &body)).collect();
    let samples: Vec<SampleRow> = run
        .trace
        .as_ref()
        .map(|tr| tr.samples.iter().map(|p| SampleRow::of(p, &body)).collect())
        .unwrap_or_default();
    let (outcome, failed_step) = match run.end {
        RunEnd::Completed => ("completed", None),
        RunEnd::Failed { step, failure } => (failure.name(), Some(step)),
    };
    let mut gaits = BTreeMap::new();
    for r in &rows {
        *gaits.entry(r.gait).or_insert(0) += 1;
    }
    let (start_section, start_height, start_speed) = match start.phase() {
        hopsim::bipedal::BipedPhase::Flight => ("apex", start.s[1], start.s[2]),
        _ => ("vlo", start.s[1], start.s[2]),
    };
    let summary = Summary {
        scenario: &s.name,
        model: "bipedal",
        leg_law: biped.law.name(),
        k_kn_per_m: body.physical_stiffness(biped.k) / 1000.0,
        k: biped.k,
        alpha0_deg: 90.0 - biped.alpha.to_degrees(),
        energy_j: energy * body.energy_scale(),
        start_section,
        start_height_m: start_height * body.leg_length_m,
        start_speed_m_s: start_speed * body.speed_scale(),
        steps_requested: s.steps,
        steps_completed: rows.len(),
        outcome,
        failed_step,
        gaits,
        max_energy_drift: run.max_energy_drift,
        steps: &rows,
    };
    let dir = a.out.join(&s.name);
    outputs.prepare(&dir)?;
    outputs.write(
        &dir,
        "steps.csv",
        &csv_records(&rows).map_err(CommandError::runtime)?,
    )?;
    if trajectory {
        outputs.write(
            &dir,
            "trajectory.csv",
            &csv_records(&samples).map_err(CommandError::runtime)?,
        )?;
    }
    outputs.write(
        &dir,
        "summary.json",
        &json_bytes(&summary).map_err(CommandError::runtime)?,
    )?;
    if s.plots && !a.no_plots && trajectory && !samples.is_empty() {
        let sub = subtitle(s, &biped);
        for (name, fig) in run_figures(&samples, &rows, &sub) {
            let path = outputs.staged(&dir).join(name);
            plot::save_styled(&fig, &path, &style).map_err(CommandError::runtime)?;
        }
    }
    if a.json {
        let bytes = json_bytes(&summary).map_err(CommandError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        print!("{}", table(&summary));
        println!("results in {}", dir.display());
    }
    Ok(())
}

/// The per-step table printed by `hopsim run` of the bipedal model.
fn table(s: &Summary<'_>) -> String {
    let mut t = format!(
        "{}: bipedal model, {} legs, k = {:.3} kN/m (K = {:.4}), alpha0 = {:.2} deg from horizontal, energy {:.2} J\n",
        s.scenario, s.leg_law, s.k_kn_per_m, s.k, s.alpha0_deg, s.energy_j
    );
    t.push_str(" step  gait              single (s)  double (s)  flight (s)  step length (m)  speed (m/s)  VLO height (m)\n");
    for r in s.steps {
        let len = r
            .step_length_m
            .map_or_else(|| format!("{:>15}", "-"), |v| format!("{v:>15.5}"));
        t.push_str(&format!(
            "{:>5}  {:<16}  {:>10.5}  {:>10.5}  {:>10.5}  {len}  {:>11.5}  {:>14.6}\n",
            r.step,
            r.gait,
            r.single_support_time_s,
            r.double_support_time_s,
            r.flight_time_s,
            r.mean_speed_m_s,
            r.vlo_height_m
        ));
    }
    if let Some(step) = s.failed_step {
        t.push_str(&format!("{step:>5}  {}\n", s.outcome));
    }
    t.push_str(&format!(
        "outcome: {} ({} of {} steps completed; largest energy drift {:.1e})\n",
        s.outcome, s.steps_completed, s.steps_requested, s.max_energy_drift
    ));
    t
}
