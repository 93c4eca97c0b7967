//! `hopsim fixed-points` of the bipedal model: its periodic gaits at the scenario's energy,
//! walking and grounded running at the VLO, running at the apex, with the eigenvalues of the
//! return map on that section.

use super::Options;
use crate::commands::common::bipedal::{check_dynamics, FixedPointRow, Setup};
use crate::commands::common::error::CommandError;
use hopsim::bipedal::analysis::{fixed_points, SearchOptions};
use hopsim::export::json_bytes;
use hopsim::scenario::Scenario;
use serde::Serialize;

/// What `fixed-points` reports of the bipedal model.
#[derive(Debug, Serialize)]
pub struct Report {
    /// The scenario's name.
    pub scenario: String,
    /// `bipedal`.
    pub model: &'static str,
    /// The legs' law.
    pub leg_law: &'static str,
    /// Stiffness of each leg.
    pub k_kn_per_m: f64,
    /// Dimensionless stiffness.
    #[serde(rename = "K")]
    pub k: f64,
    /// Angle of attack from the horizontal.
    pub alpha0_deg: f64,
    /// The system energy.
    pub energy_j: f64,
    /// The periodic gaits.
    pub full_state_fixed_points: Vec<FixedPointRow>,
    /// How they are judged.
    pub note: &'static str,
}

/// What the report says of its sections and eigenvalues.
pub const NOTE: &str = "walking and grounded running are given at the vertical leg orientation (state: height and vertical speed at the energy), running at the apex (state: height and forward speed, whose energy eigenvalue 1 is neutral); a gait is stable when every other eigenvalue lies inside the unit circle";

/// The report of the bipedal scenario `s`.
pub fn report(s: &Scenario, setup: &Setup) -> Report {
    let b = &setup.biped;
    let body = &s.body;
    let points = fixed_points(b, setup.energy, &SearchOptions::default());
    Report {
        scenario: s.name.clone(),
        model: "bipedal",
        leg_law: b.law.name(),
        k_kn_per_m: body.physical_stiffness(b.k) / 1000.0,
        k: b.k,
        alpha0_deg: 90.0 - b.alpha.to_degrees(),
        energy_j: setup.energy * body.energy_scale(),
        full_state_fixed_points: points.iter().map(|p| FixedPointRow::of(p, body)).collect(),
        note: NOTE,
    }
}

/// Prints the periodic gaits of the bipedal scenario `s`.
pub fn execute(a: &Options, s: &Scenario, setup: Setup) -> Result<(), CommandError> {
    check_dynamics(a.dynamics)?;
    let r = report(s, &setup);
    if a.json {
        let bytes = json_bytes(&r).map_err(CommandError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
        return Ok(());
    }
    println!(
        "{}: bipedal model, {} legs, k = {:.3} kN/m, alpha0 = {:.2} deg, energy {:.2} J",
        r.scenario, r.leg_law, r.k_kn_per_m, r.alpha0_deg, r.energy_j
    );
    if r.full_state_fixed_points.is_empty() {
        println!("no periodic gait found at this energy");
    }
    for p in &r.full_state_fixed_points {
        let eig: Vec<String> = p
            .eigenvalues
            .iter()
            .map(|[re, im]| {
                if *im == 0.0 {
                    format!("{re:.5}")
                } else {
                    format!("{re:.5}{im:+.5}i")
                }
            })
            .collect();
        println!(
            "  {:<16} at {:<4}: height {:.6} m, vertical speed {:.2e} m/s, forward speed {:.4} m/s; step {:.4} m at {:.4} m/s; eigenvalues {}: {}",
            p.gait,
            p.section,
            p.height_m,
            p.vertical_speed_m_s,
            p.forward_speed_m_s,
            p.step_length_m,
            p.mean_speed_m_s,
            eig.join(", "),
            if p.stable { "stable" } else { "unstable" }
        );
    }
    Ok(())
}
