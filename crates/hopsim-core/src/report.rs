//! SI reports of multi-step runs: the per-step records and the summary that `hopsim run`
//! prints and writes, converted from the dimensionless simulation with the body's scales.

/// Why the paper's approximate stance has no stable region, for charts, JSON and reports: a
/// short form for a figure's caption.
pub const APPROXIMATE_STABILITY_NOTE_SHORT: &str = "no stable gait: the linearised stance drops the centrifugal term L theta'^2 (Geyer's approximation keeps it)";

/// Why the paper's approximate stance has no stable region (the full note of the JSON, the
/// README and `REPORT.md`).
pub const APPROXIMATE_STABILITY_NOTE: &str = "The approximate stance (the paper's linearisation, (18) and (20)) drops the centrifugal term L theta'^2, so its lift-off angle loses the coupling between leg angle and compression that makes running self-stable: its apex map has no stable fixed point at any stiffness and angle of attack. This is a property of the approximation, not a defect of the chart. Geyer's approximation keeps the term and reproduces the numerical stable region (hopsim stability --dynamics geyer).";

use crate::integrate::Stats;
use crate::model::{alpha0_deg_from_vertical, Body};
use crate::sim::{Run, RunOutcome, Sample, StepRecord};
use serde::Serialize;

/// One apex-to-apex step in SI units; the fields are the columns of `steps.csv`, in order.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct StepSummary {
    /// 1-based step number.
    pub step: usize,
    /// Apex reached by the step: height above ground (m) and forward speed (m/s).
    pub apex_height_m: f64,
    /// Apex speed (m/s).
    pub apex_speed_m_s: f64,
    /// Ground contact time (s).
    pub contact_time_s: f64,
    /// Flight from lift-off to the next touchdown (s); null when the leg cannot be placed.
    pub aerial_time_s: Option<f64>,
    /// Foot-to-foot distance to the next touchdown (m); null as for the aerial time.
    pub step_length_m: Option<f64>,
    /// Touchdown time (s).
    pub touchdown_time_s: f64,
    /// Lift-off time (s).
    pub lift_off_time_s: f64,
    /// Apex time (s).
    pub apex_time_s: f64,
    /// Foot position of the stance (m).
    pub foot_x_m: f64,
    /// Touchdown velocity: forward and downward (m/s).
    pub touchdown_vx_m_s: f64,
    /// Touchdown downward velocity (m/s).
    pub touchdown_vy_m_s: f64,
    /// Leg angle at lift-off, from the vertical (rad; positive past the foot).
    pub lift_off_angle_rad: f64,
    /// Peak leg (ground reaction) force (N) and in body weights.
    pub peak_force_n: f64,
    /// Peak force (body weights).
    pub peak_force_bw: f64,
    /// Largest leg compression (m).
    pub max_compression_m: f64,
    /// Relative change of the mechanical energy over the stance.
    pub energy_drift: f64,
    /// Angle of attack at this step's touchdown, from the horizontal (deg).
    pub touchdown_alpha0_deg: f64,
    /// Angle of attack at this step's touchdown, from the vertical (rad).
    pub touchdown_alpha_rad: f64,
    /// Height of this stance's ground above the ground under the start apex (m); the step's
    /// apex height is measured from it.
    pub ground_height_m: f64,
    /// Deadbeat placement: whether the touchdown angle reached the target apex height (null
    /// for the other policies).
    pub target_reached: Option<bool>,
    /// A leg that loses or gains energy: the damper's work on the body over the stance (J,
    /// never positive); the column is absent for an elastic leg.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damper_work_j: Option<f64>,
    /// The actuator's work on the body over the stance (J); absent for an elastic leg.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actuator_work_j: Option<f64>,
    /// The body's apex energy after the step minus before (J), which the two works balance;
    /// absent for an elastic leg.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy_change_j: Option<f64>,
}

impl StepSummary {
    /// The step record `s` in SI units.
    pub fn new(s: &StepRecord, body: &Body) -> Self {
        let (l, t, v) = (body.leg_length_m, body.time_scale(), body.speed_scale());
        Self {
            step: s.index,
            apex_height_m: s.apex_height * l,
            apex_speed_m_s: s.apex_speed * v,
            contact_time_s: s.contact_time * t,
            aerial_time_s: s.aerial_time.map(|a| a * t),
            step_length_m: s.step_length.map(|d| d * l),
            touchdown_time_s: s.touchdown_time * t,
            lift_off_time_s: s.lift_off_time * t,
            apex_time_s: s.apex_time * t,
            foot_x_m: s.foot_x * l,
            touchdown_vx_m_s: s.touchdown_vx * v,
            touchdown_vy_m_s: s.touchdown_vy * v,
            lift_off_angle_rad: s.lift_off_angle,
            peak_force_n: s.peak_force * body.force_scale(),
            peak_force_bw: s.peak_force,
            max_compression_m: s.max_compression * l,
            energy_drift: s.energy_drift,
            touchdown_alpha0_deg: alpha0_deg_from_vertical(s.touchdown_alpha),
            touchdown_alpha_rad: s.touchdown_alpha,
            ground_height_m: s.ground_height * l,
            target_reached: s.target_reached,
            damper_work_j: s.work.map(|w| w.damper * body.energy_scale()),
            actuator_work_j: s.work.map(|w| w.actuator * body.energy_scale()),
            energy_change_j: s.work.map(|_| s.energy_change * body.energy_scale()),
        }
    }
}

/// What was run and how it ended, in SI units (the `summary.json` of `hopsim run`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSummary {
    /// Scenario.
    pub scenario: String,
    /// Dynamics.
    pub dynamics: String,
    /// Integrator.
    pub integrator: String,
    /// Mass (kg).
    pub mass_kg: f64,
    /// Leg length (m).
    pub leg_length_m: f64,
    /// Gravity (m/s^2).
    pub gravity_m_s2: f64,
    /// Dimensionless stiffness `K = k l0 / (m g)`.
    #[serde(rename = "K")]
    pub k: f64,
    /// Physical stiffness (kN/m).
    pub k_kn_per_m: f64,
    /// Whether K was given or solved as the symmetric `K*` of the start state.
    pub stiffness_source: String,
    /// Angle of attack from the vertical (rad) and from the horizontal (deg).
    pub alpha_rad: f64,
    /// Angle of attack from the horizontal (deg).
    pub alpha0_deg: f64,
    /// Start apex height (m).
    pub start_apex_height_m: f64,
    /// Start apex speed (m/s).
    pub start_apex_speed_m_s: f64,
    /// Mechanical energy of the start apex (J).
    pub system_energy_j: f64,
    /// `"completed"` or the failure's name.
    pub outcome: String,
    /// The step that failed (1-based), if any.
    pub failed_step: Option<usize>,
    /// Steps requested.
    pub steps_requested: usize,
    /// Steps completed.
    pub steps_completed: usize,
    /// Largest relative change of the apex energy from the start over the run.
    pub max_energy_drift: f64,
    /// Integration work over all stances.
    pub integration: Stats,
    /// One record per completed step (the rows of `steps.csv`).
    pub steps: Vec<StepSummary>,
    /// The leg-placement policy: `fixed`, `retraction` or `deadbeat`.
    pub leg_policy: String,
    /// Retraction policy: the rate `omega_R` (deg/s); null for the other policies.
    pub retraction_deg_s: Option<f64>,
    /// Deadbeat policy: the target apex height (m); null for the other policies.
    pub target_apex_height_m: Option<f64>,
    /// The leg force law, when it is not the linear spring (`segmented (knee at rest 170
    /// deg)`, ...).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub leg_law: Option<String>,
    /// A leg that loses or gains energy: the damper's work over the completed steps (J);
    /// absent for an elastic leg.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damper_work_j: Option<f64>,
    /// The actuator's work over the completed steps (J); absent for an elastic leg.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actuator_work_j: Option<f64>,
    /// The apex energy after the last completed step minus the start's (J); absent for an
    /// elastic leg.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy_change_j: Option<f64>,
}

/// Inputs of a summary that the run itself does not carry.
///
/// [`LegLaw::describe`]: crate::stance::LegLaw::describe
pub struct SummaryContext<'a> {
    /// Name of the scenario.
    pub scenario: &'a str,
    /// Name of the stance dynamics.
    pub dynamics: &'a str,
    /// Name of the integrator, or `closed form`.
    pub integrator: &'a str,
    /// Where the stiffness came from.
    pub stiffness_source: &'a str,
    /// Steps the run was asked for.
    pub steps_requested: usize,
    /// The runner, for the SI scales.
    pub body: &'a Body,
    /// The leg-placement policy's name.
    pub leg_policy: &'a str,
    /// Retraction rate (deg/s), with the retraction policy.
    pub retraction_deg_s: Option<f64>,
    /// Target apex height (m), with the deadbeat policy.
    pub target_apex_height_m: Option<f64>,
    /// The leg force law, when it is not the linear spring ([`LegLaw::describe`]).
    pub leg_law: Option<String>,
}

impl RunSummary {
    /// The summary of `run`.
    pub fn new(run: &Run, ctx: &SummaryContext<'_>) -> Self {
        let body = ctx.body;
        let (outcome, failed_step) = match run.outcome {
            RunOutcome::Completed => ("completed".to_string(), None),
            RunOutcome::Failed { failure, step } => (failure.name().to_string(), Some(step)),
        };
        // The works of a lossy leg, summed over the completed steps.
        let lossy = run.steps.iter().any(|s| s.work.is_some());
        let sum = |part: &dyn Fn(&crate::stance::EnergyFlow) -> f64| -> f64 {
            run.steps
                .iter()
                .filter_map(|s| s.work.as_ref())
                .map(part)
                .sum()
        };
        Self {
            scenario: ctx.scenario.to_string(),
            dynamics: ctx.dynamics.to_string(),
            integrator: ctx.integrator.to_string(),
            mass_kg: body.mass_kg,
            leg_length_m: body.leg_length_m,
            gravity_m_s2: body.gravity_m_s2,
            k: run.leg.k,
            k_kn_per_m: body.physical_stiffness(run.leg.k) / 1000.0,
            stiffness_source: ctx.stiffness_source.to_string(),
            alpha_rad: run.leg.alpha,
            alpha0_deg: alpha0_deg_from_vertical(run.leg.alpha),
            start_apex_height_m: run.start.height * body.leg_length_m,
            start_apex_speed_m_s: run.start.speed * body.speed_scale(),
            system_energy_j: run.start.energy() * body.energy_scale(),
            outcome,
            failed_step,
            steps_requested: ctx.steps_requested,
            steps_completed: run.steps.len(),
            max_energy_drift: run.max_energy_drift(),
            integration: run.stats,
            steps: run
                .steps
                .iter()
                .map(|s| StepSummary::new(s, body))
                .collect(),
            leg_policy: ctx.leg_policy.to_string(),
            retraction_deg_s: ctx.retraction_deg_s,
            target_apex_height_m: ctx.target_apex_height_m,
            leg_law: ctx.leg_law.clone(),
            damper_work_j: lossy.then(|| sum(&|w| w.damper) * body.energy_scale()),
            actuator_work_j: lossy.then(|| sum(&|w| w.actuator) * body.energy_scale()),
            energy_change_j: lossy.then(|| {
                run.steps.iter().map(|s| s.energy_change).sum::<f64>() * body.energy_scale()
            }),
        }
    }
}

/// A trajectory sample in SI units; the fields are the columns of `trajectory.csv`, in order.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct SampleSi {
    /// Time (s).
    pub t_s: f64,
    /// Forward position (m).
    pub x_m: f64,
    /// Height (m).
    pub y_m: f64,
    /// Forward velocity (m/s).
    pub vx_m_s: f64,
    /// Vertical velocity, positive upward (m/s).
    pub vy_m_s: f64,
    /// Leg length (m; the rest length in flight).
    pub leg_length_m: f64,
    /// Leg force (N).
    pub leg_force_n: f64,
    /// `flight` or `stance`.
    pub phase: &'static str,
    /// Ground reaction force on the body: horizontal (positive forward) (N).
    pub grf_x_n: f64,
    /// Ground reaction force on the body: vertical (N).
    pub grf_y_n: f64,
    /// Knee angle of a segmented leg (degrees; the rest angle in flight); no column for a leg
    /// without a joint.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub knee_angle_deg: Option<f64>,
}

impl SampleSi {
    /// A sample with the columns of a trajectory of a leg with the law `law` (the knee angle
    /// for a leg with a joint).
    pub fn columns_for(law: &crate::stance::LegLaw) -> SampleSi {
        SampleSi {
            knee_angle_deg: law.joint_angle(0.0),
            ..SampleSi::default()
        }
    }

    /// The sample `s` in SI units.
    pub fn new(s: &Sample, body: &Body) -> Self {
        let (l, v) = (body.leg_length_m, body.speed_scale());
        Self {
            t_s: s.t * body.time_scale(),
            x_m: s.x * l,
            y_m: s.y * l,
            vx_m_s: s.vx * v,
            vy_m_s: s.vy * v,
            leg_length_m: s.leg_length * l,
            leg_force_n: s.leg_force * body.force_scale(),
            phase: s.phase.name(),
            grf_x_n: s.force_x * body.force_scale(),
            grf_y_n: s.force_y * body.force_scale(),
            knee_angle_deg: s.joint_angle.map(f64::to_degrees),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::{record_columns, record_values, Value};

    /// The column contract of `steps.csv` and `trajectory.csv`: the records' fields, in order.
    #[test]
    fn csv_columns_are_the_record_fields() {
        let body = Body::new(80.0, 1.0);
        let rec = StepRecord {
            index: 1,
            touchdown_time: 0.1,
            lift_off_time: 0.2,
            apex_time: 0.3,
            foot_x: 0.4,
            touchdown_vx: 1.0,
            touchdown_vy: 0.2,
            contact_time: 0.1,
            aerial_time: None,
            step_length: Some(1.5),
            apex_height: 1.0,
            apex_speed: 1.0,
            lift_off_angle: 0.3,
            lift_off_vx: 1.0,
            lift_off_vy: 0.2,
            max_compression: 0.1,
            peak_force: 2.5,
            energy_drift: 1e-12,
            touchdown_alpha: 0.4,
            ground_height: -0.05,
            target_reached: None,
            work: None,
            energy_change: 0.0,
        };
        let step = StepSummary::new(&rec, &body);
        assert_eq!(
            record_columns(&step).unwrap(),
            [
                "step",
                "apex_height_m",
                "apex_speed_m_s",
                "contact_time_s",
                "aerial_time_s",
                "step_length_m",
                "touchdown_time_s",
                "lift_off_time_s",
                "apex_time_s",
                "foot_x_m",
                "touchdown_vx_m_s",
                "touchdown_vy_m_s",
                "lift_off_angle_rad",
                "peak_force_n",
                "peak_force_bw",
                "max_compression_m",
                "energy_drift",
                "touchdown_alpha0_deg",
                "touchdown_alpha_rad",
                "ground_height_m",
                "target_reached",
            ]
        );
        assert!((step.touchdown_alpha0_deg - (90.0 - 0.4f64.to_degrees())).abs() < 1e-12);
        let row = record_values(&step).unwrap();
        assert_eq!(
            row[4],
            Value::Empty,
            "aerial_time_s of None is an empty field"
        );
        let sample = SampleSi::new(
            &Sample {
                t: 0.0,
                x: 0.0,
                y: 1.0,
                vx: 1.0,
                vy: 0.0,
                leg_length: 1.0,
                leg_force: 0.0,
                force_x: 0.0,
                force_y: 0.0,
                phase: crate::sim::Phase::Flight,
                joint_angle: None,
            },
            &body,
        );
        assert_eq!(
            record_columns(&sample).unwrap(),
            [
                "t_s",
                "x_m",
                "y_m",
                "vx_m_s",
                "vy_m_s",
                "leg_length_m",
                "leg_force_n",
                "phase",
                "grf_x_n",
                "grf_y_n",
            ]
        );
        assert_eq!(
            record_values(&sample).unwrap()[7],
            Value::Text("flight".into())
        );
    }
}
