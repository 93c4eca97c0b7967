//! Stance models: each turns a touchdown state into a lift-off state or a named failure.
//! `numerical` integrates the full equations (11); `approximate` is the paper's linearised
//! closed form (17)-(20); `geyer` is Geyer, Seyfarth & Blickhan's (2005) closed form.

pub mod approximate;
pub mod geyer;
pub mod numerical;

pub use approximate::ApproximateStance;
pub use geyer::GeyerStance;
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

    /// The stance and its states at `times(duration)` since touchdown, in one go (a model that
    /// integrates can sample the same integration instead of repeating it).
    fn stance_sampled(
        &self,
        k: f64,
        td: &Touchdown,
        times: &dyn Fn(f64) -> Vec<f64>,
    ) -> Result<(LiftOff, Vec<State>), Failure> {
        let lo = self.stance(k, td)?;
        let t = times(lo.duration);
        Ok((lo, self.sample(k, td, &t)))
    }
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

/// The lift-off of a closed-form model: the shared lift-off checks, and the energy change
/// from touchdown (closed forms need not conserve it).
pub(crate) fn closed_form_lift_off(
    k: f64,
    td: &Touchdown,
    duration: f64,
    state: State,
    max_compression: f64,
) -> Result<LiftOff, Failure> {
    check_lift_off(&state)?;
    let e0 = td.state().energy(k);
    Ok(LiftOff {
        duration,
        state,
        max_compression,
        energy_drift: (state.energy(k) - e0) / e0,
        stats: Stats::default(),
    })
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

/// Any of the stance models, dispatched statically (no boxing): what the rest of the crate
/// holds when the dynamics is chosen at run time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stance {
    Numerical(NumericalStance),
    Approximate(ApproximateStance),
    Geyer(GeyerStance),
}

impl Stance {
    /// The model for `dynamics`; `numerical` holds the settings used when it is numerical.
    pub fn new(dynamics: Dynamics, numerical: NumericalStance) -> Stance {
        match dynamics {
            Dynamics::Numerical => Stance::Numerical(numerical),
            Dynamics::Approximate => Stance::Approximate(ApproximateStance),
            Dynamics::Geyer => Stance::Geyer(GeyerStance),
        }
    }

    /// Which dynamics this is.
    pub fn dynamics(&self) -> Dynamics {
        match self {
            Stance::Numerical(_) => Dynamics::Numerical,
            Stance::Approximate(_) => Dynamics::Approximate,
            Stance::Geyer(_) => Dynamics::Geyer,
        }
    }
}

impl From<NumericalStance> for Stance {
    fn from(s: NumericalStance) -> Self {
        Stance::Numerical(s)
    }
}

impl StanceModel for Stance {
    fn name(&self) -> &'static str {
        match self {
            Stance::Numerical(s) => s.name(),
            Stance::Approximate(s) => s.name(),
            Stance::Geyer(s) => s.name(),
        }
    }

    #[inline]
    fn stance(&self, k: f64, td: &Touchdown) -> Result<LiftOff, Failure> {
        match self {
            Stance::Numerical(s) => s.stance(k, td),
            Stance::Approximate(s) => s.stance(k, td),
            Stance::Geyer(s) => s.stance(k, td),
        }
    }

    fn sample(&self, k: f64, td: &Touchdown, times: &[f64]) -> Vec<State> {
        match self {
            Stance::Numerical(s) => s.sample(k, td, times),
            Stance::Approximate(s) => s.sample(k, td, times),
            Stance::Geyer(s) => s.sample(k, td, times),
        }
    }

    fn stance_sampled(
        &self,
        k: f64,
        td: &Touchdown,
        times: &dyn Fn(f64) -> Vec<f64>,
    ) -> Result<(LiftOff, Vec<State>), Failure> {
        match self {
            Stance::Numerical(s) => s.stance_sampled(k, td, times),
            Stance::Approximate(s) => s.stance_sampled(k, td, times),
            Stance::Geyer(s) => s.stance_sampled(k, td, times),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stance_enum_dispatches_to_each_model() {
        let td = Touchdown::new(1.60, 0.245, 0.50);
        for d in Dynamics::ALL {
            let s = Stance::new(d, NumericalStance::default());
            assert_eq!(s.name(), d.name());
            assert_eq!(s.dynamics(), d);
            let direct = match d {
                Dynamics::Numerical => NumericalStance::default().stance(15.493, &td),
                Dynamics::Approximate => ApproximateStance.stance(15.493, &td),
                Dynamics::Geyer => GeyerStance.stance(15.493, &td),
            };
            assert_eq!(s.stance(15.493, &td), direct);
        }
    }
}
