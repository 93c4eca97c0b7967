//! `hopsim fixed-points`: the fixed points of the apex return map `P_e` at a scenario's system
//! energy, stiffness and angle of attack, with their slopes and stability (the bipedal
//! model's gaits in `bipedal`).

mod bipedal;

use super::common::dynamics::DynamicsChoice;
use super::common::error::CommandError;
use super::common::reports::{FixedPointsReport, FullStateReport};
use super::common::scenario::load_scenario;
use hopsim::apex::basin::basins;
use hopsim::apex::full_state::{self, FullStateOptions};
use hopsim::apex::{BasinOptions, FixedPointOptions};
use hopsim::export::json_bytes;
use hopsim::setting::MapSetting;
use std::path::PathBuf;

/// The options of `hopsim fixed-points`.
#[derive(Debug, Clone)]
pub struct Options {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Override a scenario key: KEY=VALUE with a dotted key (`leg.k_kn_per_m=25`), VALUE
    /// read as TOML (else as a string); repeatable, applied in order after the file.
    pub set: Vec<String>,
    /// Stance dynamics or `all` for each in turn (JSON: a list), overriding the scenario's
    /// `simulation.dynamics`.
    pub dynamics: Option<DynamicsChoice>,
    /// Print JSON on stdout instead of the table.
    pub json: bool,
    /// Also the fixed points of the full-state map (height, speed) and their eigenvalues.
    pub full_state: bool,
}

/// What `fixed-points` says of a leg that loses and gains energy.
pub const LOSSY_NOTE: &str = "the leg loses and gains energy, so its apex state is (height, speed): the fixed points are those of the full-state map, judged by its eigenvalues; the fixed points of P_e at the start energy (fixed_points) only seed them";

/// Finds the fixed points of each dynamics and prints them.
pub fn execute(a: Options) -> Result<(), CommandError> {
    let s = load_scenario(&a.scenario, &a.set)?;
    if let Some(setup) = super::common::bipedal::setup(&s) {
        return bipedal::execute(&a, &s, setup?);
    }
    let all = matches!(a.dynamics, Some(DynamicsChoice::All));
    let mut reports = Vec::new();
    for d in DynamicsChoice::resolve_for(a.dynamics, &s)? {
        let m = MapSetting::of(&s, d).map_err(CommandError::input)?;
        let map = m.apex_map(&s);
        let r = map.fixed_points(&FixedPointOptions::default());
        let b = basins(&map, &r, &BasinOptions::default());
        let mut report = FixedPointsReport::new(&s, d, &m, &r).with_basins(&b, s.body.leg_length_m);
        // A leg that changes the energy: the full-state map is the map of its gait.
        let lossy = s.law.is_lossy();
        if a.full_state || lossy {
            let starts = if lossy {
                vec![s.start_apex()]
            } else {
                Vec::new()
            };
            let fs = full_state::search_from(&map, &starts, &FullStateOptions::default());
            report.full_state_fixed_points = Some(FullStateReport::list(&s, &fs));
        }
        if lossy {
            report.note = Some(LOSSY_NOTE);
        }
        reports.push(report);
    }
    if a.json {
        // One dynamics: its object; `--dynamics all`: a list of them, in the order of `all`.
        let bytes = if all {
            json_bytes(&reports)
        } else {
            json_bytes(&reports[0])
        }
        .map_err(CommandError::runtime)?;
        print!("{}", String::from_utf8_lossy(&bytes));
    } else {
        for (i, report) in reports.iter().enumerate() {
            if i > 0 {
                println!();
            }
            print!("{}", report.table());
        }
    }
    Ok(())
}
