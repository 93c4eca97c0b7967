//! The bipedal model's results in SI units for the commands (its setup from a scenario, the
//! rows of its steps, samples and fixed points) and the figures of a walking run.

use super::dynamics::DynamicsChoice;
use super::error::CommandError;
use anyhow::anyhow;
use hopsim::bipedal::{Biped, BipedFixedPoint, BipedSample, BipedStep, Config};
use hopsim::choice::Choice;
use hopsim::model::Body;
use hopsim::plot::{Figure, LineChart, Series};
use hopsim::scenario::Scenario;
use hopsim::stance::Dynamics;
use serde::Serialize;

/// The bipedal model of a scenario, its start and the start's energy (dimensionless).
#[derive(Debug, Clone, Copy)]
pub struct Setup {
    /// The model.
    pub biped: Biped,
    /// The start.
    pub start: Config,
    /// The start's energy.
    pub energy: f64,
}

/// The bipedal setup of `s`, if its model is the bipedal one.
pub fn setup(s: &Scenario) -> Option<Result<Setup, CommandError>> {
    s.biped().map(|b| {
        let biped =
            b.map_err(|e| CommandError::input(anyhow!("{}: leg: {e}", s.source.display())))?;
        let (start, energy) = s.biped_start(&biped);
        Ok(Setup {
            biped,
            start,
            energy,
        })
    })
}

/// Refuses the bipedal scenario `s` for a command of the one-leg model only, naming those
/// that take it.
pub fn one_leg_only(s: &Scenario, command: &str) -> Result<(), CommandError> {
    if s.model == hopsim::bipedal::ModelKind::Bipedal {
        return Err(CommandError::input(anyhow!(
            "{}: simulation.model = \"bipedal\": hopsim {command} is for the one-leg model; the bipedal model's gaits are analysed by run, fixed-points, stability, sweep, continuation and basin",
            s.source.display()
        )));
    }
    Ok(())
}

/// Refuses a `--dynamics` other than the numerical one (or `all`, which is that one for the
/// bipedal model).
pub fn check_dynamics(choice: Option<DynamicsChoice>) -> Result<(), CommandError> {
    match choice {
        None | Some(DynamicsChoice::All) | Some(DynamicsChoice::One(Dynamics::Numerical)) => Ok(()),
        Some(DynamicsChoice::One(d)) => Err(CommandError::input(anyhow!(
            "--dynamics {d}: the bipedal model is integrated: its only dynamics is numerical"
        ))),
    }
}

/// The setting of a bipedal scenario as a figure's subtitle.
pub fn subtitle(s: &Scenario, b: &Biped) -> String {
    format!(
        "{}: bipedal, k = {:.1} kN/m, alpha0 = {:.1} deg",
        s.name,
        s.body.physical_stiffness(b.k) / 1000.0,
        90.0 - b.alpha.to_degrees()
    )
}

/// One row of `steps.csv` of the bipedal model.
#[derive(Debug, Clone, Default, Serialize)]
pub struct StepRow {
    /// 1-based.
    pub step: usize,
    /// The step's gait.
    pub gait: &'static str,
    /// Time at the step's start.
    pub start_time_s: f64,
    /// Its duration.
    pub duration_s: f64,
    /// Time in single support.
    pub single_support_time_s: f64,
    /// Time in double support.
    pub double_support_time_s: f64,
    /// Time in flight.
    pub flight_time_s: f64,
    /// From the foot on the ground before the step's touchdown to the foot placed.
    pub step_length_m: Option<f64>,
    /// Forward distance over the step by its duration.
    pub mean_speed_m_s: f64,
    /// The largest force of either leg.
    pub peak_force_n: f64,
    /// The largest force of leg 1.
    pub peak_force_leg1_n: f64,
    /// The largest force of leg 2.
    pub peak_force_leg2_n: f64,
    /// The largest vertical ground force (both legs).
    pub peak_vertical_force_n: f64,
    /// The leg in single support at the step's VLO (1 or 2).
    pub vlo_leg: usize,
    /// Height at the VLO that ends the step.
    pub vlo_height_m: f64,
    /// Vertical speed there.
    pub vlo_vertical_speed_m_s: f64,
    /// Forward speed there.
    pub vlo_forward_speed_m_s: f64,
    /// The apex of the step's flight.
    pub apex_height_m: Option<f64>,
    /// The forward speed at that apex.
    pub apex_speed_m_s: Option<f64>,
    /// `|e_end - e_start| / e_start`.
    pub energy_drift: f64,
}

impl StepRow {
    /// The row of step `st` of a body `b`.
    pub fn of(st: &BipedStep, b: &Body) -> StepRow {
        let (l, t, v, f) = (
            b.leg_length_m,
            b.time_scale(),
            b.speed_scale(),
            b.force_scale(),
        );
        StepRow {
            step: st.step,
            gait: st.gait.name(),
            start_time_s: st.t0 * t,
            duration_s: (st.t1 - st.t0) * t,
            single_support_time_s: st.single_support * t,
            double_support_time_s: st.double_support * t,
            flight_time_s: st.flight * t,
            step_length_m: st.step_length.map(|x| x * l),
            mean_speed_m_s: st.mean_speed() * v,
            peak_force_n: st.peak_force[0].max(st.peak_force[1]) * f,
            peak_force_leg1_n: st.peak_force[0] * f,
            peak_force_leg2_n: st.peak_force[1] * f,
            peak_vertical_force_n: st.peak_vertical_force * f,
            vlo_leg: st.end.leg + 1,
            vlo_height_m: st.end.height * l,
            vlo_vertical_speed_m_s: st.end.vy * v,
            vlo_forward_speed_m_s: st.end.vx * v,
            apex_height_m: st.apex.map(|a| a.height * l),
            apex_speed_m_s: st.apex.map(|a| a.vx * v),
            energy_drift: st.energy_drift,
        }
    }
}

/// One row of the bipedal model's `trajectory.csv`.
#[derive(Debug, Clone, Default, Serialize)]
pub struct SampleRow {
    /// Time.
    pub t_s: f64,
    /// Forward position.
    pub x_m: f64,
    /// Height.
    pub y_m: f64,
    /// Forward velocity.
    pub vx_m_s: f64,
    /// Vertical velocity.
    pub vy_m_s: f64,
    /// The phase.
    pub phase: &'static str,
    /// Leg 1's force (along the leg).
    pub leg1_force_n: f64,
    /// Leg 2's force.
    pub leg2_force_n: f64,
    /// Horizontal ground force on the body (positive forward).
    pub grf_x_n: f64,
    /// Vertical ground force on the body.
    pub grf_y_n: f64,
    /// Leg 1's foot, when on the ground.
    pub leg1_foot_x_m: Option<f64>,
    /// Leg 2's foot.
    pub leg2_foot_x_m: Option<f64>,
}

impl SampleRow {
    /// The row of sample `p` of a body `b`.
    pub fn of(p: &BipedSample, b: &Body) -> SampleRow {
        let (l, t, v, f) = (
            b.leg_length_m,
            b.time_scale(),
            b.speed_scale(),
            b.force_scale(),
        );
        SampleRow {
            t_s: p.t * t,
            x_m: p.s[0] * l,
            y_m: p.s[1] * l,
            vx_m_s: p.s[2] * v,
            vy_m_s: p.s[3] * v,
            phase: p.phase.name(),
            leg1_force_n: p.force[0] * f,
            leg2_force_n: p.force[1] * f,
            grf_x_n: p.ground[0] * f,
            grf_y_n: p.ground[1] * f,
            leg1_foot_x_m: p.feet[0].map(|x| x * l),
            leg2_foot_x_m: p.feet[1].map(|x| x * l),
        }
    }
}

/// A periodic gait in SI units (`fixed-points`' `full_state_fixed_points`).
#[derive(Debug, Clone, Serialize)]
pub struct FixedPointRow {
    /// `vlo` or `apex`.
    pub section: &'static str,
    /// Height on the section.
    pub height_m: f64,
    /// Vertical speed on the section (zero at an apex).
    pub vertical_speed_m_s: f64,
    /// Forward speed on the section.
    pub forward_speed_m_s: f64,
    /// The eigenvalues of the return map's Jacobian as `[re, im]`, largest modulus first.
    pub eigenvalues: [[f64; 2]; 2],
    /// Which eigenvalue is neutral (the apex map's energy direction), if one is.
    pub neutral_eigenvalue: Option<usize>,
    /// The largest modulus of the other eigenvalues.
    pub spectral_radius: f64,
    /// All of them inside the unit circle.
    pub stable: bool,
    /// The gait.
    pub gait: &'static str,
    /// Step length.
    pub step_length_m: f64,
    /// Mean forward speed.
    pub mean_speed_m_s: f64,
    /// Duration of a step.
    pub step_time_s: f64,
    /// Time in single support per step.
    pub single_support_time_s: f64,
    /// Time in double support per step.
    pub double_support_time_s: f64,
    /// Time in flight per step.
    pub flight_time_s: f64,
    /// The largest leg force.
    pub peak_force_n: f64,
    /// The gait's VLO height.
    pub vlo_height_m: f64,
    /// The gait's VLO vertical speed.
    pub vlo_vertical_speed_m_s: f64,
    /// `|N(x) - x|` (dimensionless).
    pub residual: f64,
}

impl FixedPointRow {
    /// The row of `p` for a body `b`.
    pub fn of(p: &BipedFixedPoint, b: &Body) -> FixedPointRow {
        let (l, t, v, f) = (
            b.leg_length_m,
            b.time_scale(),
            b.speed_scale(),
            b.force_scale(),
        );
        FixedPointRow {
            section: p.section.name(),
            height_m: p.height * l,
            vertical_speed_m_s: p.vertical_speed * v,
            forward_speed_m_s: p.forward_speed * v,
            eigenvalues: p.eigenvalues,
            neutral_eigenvalue: p.neutral,
            spectral_radius: p.spectral_radius,
            stable: p.stable,
            gait: p.gait.name(),
            step_length_m: p.step_length * l,
            mean_speed_m_s: p.mean_speed * v,
            step_time_s: p.step_time * t,
            single_support_time_s: p.single_support * t,
            double_support_time_s: p.double_support * t,
            flight_time_s: p.flight * t,
            peak_force_n: p.peak_force * f,
            vlo_height_m: p.vlo[0] * l,
            vlo_vertical_speed_m_s: p.vlo[1] * v,
            residual: p.residual,
        }
    }
}

/// The points of `ys` against `xs` where `keep` holds, the pen lifted between runs.
fn runs(xs: &[f64], ys: &[f64], keep: &[bool]) -> Vec<(f64, f64)> {
    let mut pts = Vec::new();
    for i in 0..xs.len() {
        if keep[i] {
            if i > 0 && !keep[i - 1] {
                pts.push((f64::NAN, f64::NAN));
                // Joined to the sample before, so that the phases meet.
                pts.push((xs[i - 1], ys[i - 1]));
            }
            pts.push((xs[i], ys[i]));
        }
    }
    pts
}

/// The figures of a bipedal run: the path by phase, both legs' forces with the vertical
/// ground force, and the vertical ground force of the last step (from touchdown to touchdown)
/// with each leg's share (the double hump of walking).
pub fn run_figures(
    rows: &[SampleRow],
    steps: &[StepRow],
    subtitle: &str,
) -> Vec<(&'static str, Figure)> {
    let t: Vec<f64> = rows.iter().map(|r| r.t_s).collect();
    let x: Vec<f64> = rows.iter().map(|r| r.x_m).collect();
    let y: Vec<f64> = rows.iter().map(|r| r.y_m).collect();
    let phase_of = |p: &str| -> Vec<bool> { rows.iter().map(|r| r.phase == p).collect() };
    let colours = [
        ("flight", "flight", (31, 119, 180)),
        ("single_support", "single support", (214, 39, 40)),
        ("double_support", "double support", (44, 160, 44)),
    ];
    let path_series: Vec<Series> = colours
        .iter()
        .map(|(p, label, c)| Series::line(*label, runs(&x, &y, &phase_of(p))).with_color(*c))
        .filter(|s| !s.points.is_empty())
        .collect();
    let trajectory = LineChart {
        title: "Centre-of-mass path".into(),
        subtitle: subtitle.to_string(),
        x_label: "forward position x (m)".into(),
        y_label: "height y (m)".into(),
        series: path_series,
        ..Default::default()
    };
    // The forces of the last few steps (all of a short run), so that each hump shows.
    let touchdowns = touchdown_times(rows);
    let from = touchdowns
        .len()
        .checked_sub(FORCE_STEPS + 1)
        .map_or(f64::NEG_INFINITY, |i| touchdowns[i]);
    let col = |f: &dyn Fn(&SampleRow) -> f64| -> Vec<(f64, f64)> {
        rows.iter()
            .filter(|r| r.t_s >= from)
            .map(|r| (r.t_s, f(r)))
            .collect()
    };
    let force_sub = if from.is_finite() {
        format!("{subtitle}; the last {FORCE_STEPS} steps")
    } else {
        subtitle.to_string()
    };
    let mut vertical =
        Series::line("vertical ground force", col(&|r| r.grf_y_n)).with_color((158, 202, 225));
    vertical.width = 5;
    let leg1 = Series::line("leg 1 force", col(&|r| r.leg1_force_n)).with_color((214, 39, 40));
    let leg2 = Series::dashed("leg 2 force", col(&|r| r.leg2_force_n)).with_color((8, 48, 107));
    let forces = LineChart {
        title: "Leg and ground forces".into(),
        subtitle: force_sub,
        x_label: "time t (s)".into(),
        y_label: "force (N)".into(),
        series: vec![vertical, leg1, leg2],
        ..Default::default()
    };
    let mut figs = vec![
        ("trajectory", Figure::Lines(trajectory)),
        ("forces", Figure::Lines(forces)),
    ];
    // The last two steps between touchdowns: the whole stance of one leg.
    let n = touchdowns.len();
    if n >= 3 {
        let (a, b) = (touchdowns[n - 3], touchdowns[n - 1]);
        let keep: Vec<bool> = t.iter().map(|&ti| ti >= a && ti <= b).collect();
        let pick = |f: &dyn Fn(&SampleRow) -> f64| -> Vec<(f64, f64)> {
            (0..rows.len())
                .filter(|&i| keep[i])
                .map(|i| ((t[i] - a) * 1000.0, f(&rows[i])))
                .collect()
        };
        let mut total =
            Series::line("vertical ground force", pick(&|r| r.grf_y_n)).with_color((0, 0, 0));
        total.width = 3;
        let share = |r: &SampleRow, i: usize| {
            let (foot, force) = if i == 0 {
                (r.leg1_foot_x_m, r.leg1_force_n)
            } else {
                (r.leg2_foot_x_m, r.leg2_force_n)
            };
            foot.map_or(0.0, |fx| {
                let (dx, dy) = (r.x_m - fx, r.y_m);
                force * dy / dx.hypot(dy)
            })
        };
        let one =
            Series::dashed("leg 1 (vertical)", pick(&|r| share(r, 0))).with_color((214, 39, 40));
        let two =
            Series::dashed("leg 2 (vertical)", pick(&|r| share(r, 1))).with_color((8, 48, 107));
        let gait = steps.last().map_or("", |s| s.gait);
        figs.push((
            "ground_force",
            Figure::Lines(LineChart {
                title: "Vertical ground force of a stance".into(),
                subtitle: format!("{subtitle}; the last two steps ({gait}), from a touchdown"),
                x_label: "time since touchdown (ms)".into(),
                y_label: "vertical force (N)".into(),
                series: vec![total, one, two],
                ..Default::default()
            }),
        ));
    }
    figs
}

/// Steps whose forces `forces.png` shows.
const FORCE_STEPS: usize = 4;

/// The times of the touchdowns seen in the samples (a foot appearing or moving).
fn touchdown_times(rows: &[SampleRow]) -> Vec<f64> {
    let landed = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (None, Some(_)) => true,
        (Some(p), Some(q)) => p != q,
        _ => false,
    };
    rows.windows(2)
        .filter(|w| {
            landed(w[0].leg1_foot_x_m, w[1].leg1_foot_x_m)
                || landed(w[0].leg2_foot_x_m, w[1].leg2_foot_x_m)
        })
        .map(|w| w[1].t_s)
        .collect()
}
