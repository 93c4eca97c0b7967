//! Stance models: each turns a touchdown state into a lift-off state or a named failure.
//! `numerical` integrates the full equations (11); `approximate` is the paper's linearised
//! closed form (17)-(20); `geyer` is Geyer, Seyfarth & Blickhan's (2005) closed form.

pub mod numerical;

pub use numerical::NumericalStance;

use crate::integrate::Stats;
use crate::model::{State, Touchdown};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Why a step ended without reaching the next apex. A fall is a result, not an error.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Failure {
    /// The apex is at or below touchdown height (`Y_a <= cos(alpha)`): the leg cannot be placed.
    Stumble,
    /// The body reaches the ground in stance (`Y <= 0`, the leg rotated past horizontal).
    Fall,
    /// The leg never returns to its rest length within the stance time bound.
    NoLiftOff,
    /// Lift-off with `Y' <= 0`: there is no flight phase.
    NoFlight,
    /// Lift-off with `X' <= 0`: the runner bounces backwards.
    BounceBackwards,
    /// The integrator could not continue (step-size underflow).
    IntegrationFailed,
}

impl Failure {
    /// The snake_case name used in tables, CSV and JSON.
    pub fn name(&self) -> &'static str {
        match self {
            Failure::Stumble => "stumble",
            Failure::Fall => "fall",
            Failure::NoLiftOff => "no_lift_off",
            Failure::NoFlight => "no_flight",
            Failure::BounceBackwards => "bounce_backwards",
            Failure::IntegrationFailed => "integration_failed",
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The end of a successful stance, in dimensionless units, foot at the origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiftOff {
    /// Contact time `T_c` (dimensionless).
    pub duration: f64,
    /// State at lift-off (`L = 1`).
    pub state: State,
    /// Largest leg compression `1 - L_min` during the stance.
    pub max_compression: f64,
    /// Relative change of the mechanical energy over the stance, `(e_lo - e_td) / e_td`.
    pub energy_drift: f64,
    /// Integration work (zero for closed forms).
    pub stats: Stats,
}

/// A stance model: the contact phase at dimensionless stiffness `K`.
pub trait StanceModel: Send + Sync {
    /// Short name (`numerical`, `approximate`, `geyer`).
    fn name(&self) -> &'static str;

    /// The lift-off that follows `td`, or the failure that prevents it.
    fn stance(&self, k: f64, td: &Touchdown) -> Result<LiftOff, Failure>;

    /// States at the given times since touchdown (each within `[0, duration]` of a successful
    /// stance), for trajectories and plots.
    fn sample(&self, k: f64, td: &Touchdown, times: &[f64]) -> Vec<State>;
}

/// Lift-off checks shared by every model: forward and upward motion are needed for a flight.
pub fn check_lift_off(state: &State) -> Result<(), Failure> {
    if state.vx <= 0.0 {
        Err(Failure::BounceBackwards)
    } else if state.vy <= 0.0 {
        Err(Failure::NoFlight)
    } else {
        Ok(())
    }
}

/// The choice of stance dynamics, as named on the command line and in scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Dynamics {
    /// The full nonlinear equations (11), integrated numerically.
    #[default]
    Numerical,
    /// The paper's linearised closed-form stance (17)-(20).
    Approximate,
    /// Geyer, Seyfarth & Blickhan (2005).
    Geyer,
}

impl Dynamics {
    pub const ALL: [Dynamics; 3] = [Dynamics::Numerical, Dynamics::Approximate, Dynamics::Geyer];

    pub fn name(&self) -> &'static str {
        match self {
            Dynamics::Numerical => "numerical",
            Dynamics::Approximate => "approximate",
            Dynamics::Geyer => "geyer",
        }
    }

    /// One line saying what the model is and when to use it.
    pub fn describe(&self) -> &'static str {
        match self {
            Dynamics::Numerical => "full nonlinear stance equations (11), adaptive 8th-order integration",
            Dynamics::Approximate => "linearised closed-form stance (17)-(20) of the paper; small angles and compressions",
            Dynamics::Geyer => "Geyer, Seyfarth & Blickhan (2005) closed form; small compression, conserved angular momentum",
        }
    }
}

impl fmt::Display for Dynamics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Dynamics {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "numerical" => Ok(Dynamics::Numerical),
            "approximate" => Ok(Dynamics::Approximate),
            "geyer" => Ok(Dynamics::Geyer),
            other => Err(format!(
                "unknown dynamics '{other}': expected numerical, approximate or geyer"
            )),
        }
    }
}
