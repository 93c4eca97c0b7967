//! Scenario files: a TOML description of a runner, a leg, a start state and the simulation
//! settings, read into a typed, validated [`Scenario`].
//!
//! # Format
//!
//! ```toml
//! name = "seyfarth2002"      # optional; default: the file stem
//! description = "..."        # optional
//!
//! [body]
//! mass_kg = 80.0
//! leg_length_m = 1.0
//! gravity_m_s2 = 9.81        # optional
//!
//! [leg]                      # one stiffness key: k_kn_per_m, K or stiffness = "symmetric";
//! k_kn_per_m = 20.0          # one angle key: alpha_rad, alpha_deg (both from the VERTICAL)
//! alpha0_deg = 68.0          # or alpha0_deg (from the HORIZONTAL)
//! policy = "retraction"      # optional: "fixed" (default), "retraction" with
//! retraction_deg_s = 25.0    # retraction_deg_s, or "deadbeat" with target_apex_height_m
//!
//! [start]                    # one group: apex_height_m + apex_speed_m_s,
//! apex_height_m = 1.0        # touchdown_vx_m_s + touchdown_vy_m_s, or
//! apex_speed_m_s = 5.0       # touchdown_vx_froude + touchdown_vy_froude
//!
//! [simulation]               # optional, as are its keys
//! steps = 24
//!
//! [stability]                # optional: the default grid of `hopsim stability`
//! k_kn_per_m = "5:50:46"     # or K = "A:B:N"
//! alpha0_deg = "50:80:31"    # or alpha_rad = "A:B:N"
//!
//! [viability]                # optional: the default grid of `hopsim viability`
//! s = "0.1:0.995:180"        # normalised apex heights y / e
//! alpha_deg = "-10:70:161"   # angles of attack from the vertical, negative allowed
//! failure_set = "vibly"      # optional, or "hopsim"
//!
//! [terrain]                  # optional: ground height changes at touchdowns, m, either
//! profile = [0.0, -0.05]     # given or random = { std_m = 0.02, seed = 7 }
//! ```
//!
//! What every key means, its unit, admissible values and default are in one table, [`KEYS`]
//! (the README's key table is rendered from it). The file's shape is [`ScenarioFile`]: one
//! struct per table whose field types check each value while the file is deserialised
//! ([`Positive`], [`AngleRad`], [`Count`], ...), so that a value out of range is reported with
//! its line and column. The rules that tie several keys together ("exactly one of", the start
//! groups, the apex above the touchdown height, the size of the stability grid) are applied when
//! the file becomes a [`Scenario`].
//!
//! Integers are accepted wherever a number is expected; `inf` and `nan` are rejected. Unknown
//! keys are rejected. Every error names the file, the dotted key (`body.mass_kg`) and what was
//! expected, with the line and column where the file has the key:
//!
//! ```
//! use hopsim_io::scenario::{Problem, Scenario, ValueError};
//! use std::path::Path;
//!
//! let text = "[body]\nmass_kg = -1\nleg_length_m = 1\n\
//!             [leg]\nK = 25\nalpha_rad = 0.4\n\
//!             [start]\napex_height_m = 1.2\napex_speed_m_s = 5\n";
//! let e = Scenario::from_str(text, Path::new("run.toml")).unwrap_err();
//! assert_eq!(
//!     e.to_string(),
//!     "run.toml: body.mass_kg: expected a positive finite number of kilograms, got -1 \
//!      (line 2, column 11)"
//! );
//! assert!(matches!(
//!     e.problem(),
//!     Some(Problem::Value { error: ValueError::NotPositive { .. }, .. })
//! ));
//!
//! let s = Scenario::from_str(&text.replace("-1", "70"), Path::new("run.toml")).unwrap();
//! assert_eq!((s.name.as_str(), s.steps, s.alpha_rad), ("run", 20, 0.4));
//! ```

#![warn(missing_docs)]

mod error;
mod file;
mod grid;
pub mod keys;
pub(crate) mod load;
pub mod overrides;
mod validate;
mod values;

pub use error::{Location, Problem, ScenarioError};
pub use file::{
    BodyTable, LegTable, OutputTable, RandomTerrainTable, ScenarioFile, SimulationTable,
    StabilityTable, StartTable, TerrainTable, ViabilityTable,
};
pub use grid::{
    parse_range, Alpha0DegRange, AlphaRadRange, AngleAxis, AxisError, Criterion, GridError,
    HeightMRange, KRange, KnPerMRange, NamedRangeError, Range, RangeError, SRange,
    SignedAlphaDegRange, SpeedMSRange, StabilityGrid, StiffnessAxis, ViabilityAxis, ViabilitySpec,
};
pub use keys::{Key, KeyDefault, KEYS};
pub use overrides::{Overlay, Override, SetSyntaxError};
pub use values::{
    AngleDeg, AngleRad, Count, Finite, NonNegative, Positive, SampleRate, StabilitySteps, Steps,
    Symmetric, Tolerance, ValueError,
};

use hopsim_core::bipedal::{Biped, BipedError, BipedSettings, Config, ModelKind};
use hopsim_core::integrate::{Backend, Tolerances};
use hopsim_core::leg::LegPolicy;
use hopsim_core::model::{Apex, Body, Touchdown};
use hopsim_core::stance::{Dynamics, LegLaw};
use hopsim_core::terrain::Terrain;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Largest number of cells (`n_K * n_alpha`) a stability grid may have.
pub const MAX_GRID_CELLS: usize = 1_000_000;
/// Largest `N` of a range `A:B:N`.
pub const MAX_RANGE_COUNT: usize = 2001;
/// Largest number of steps of a simulation (`simulation.steps`).
pub const MAX_STEPS: usize = 100_000;
/// Largest number of steps of a stability run (`stability.steps`).
pub const MAX_STABILITY_STEPS: usize = 10_000;

/// Default number of steps of a simulation.
pub const DEFAULT_STEPS: usize = 20;
/// Default number of steps of a stability run.
pub const DEFAULT_STABILITY_STEPS: usize = 24;
/// Default bound on the dimensionless duration of one stance.
pub const DEFAULT_MAX_STANCE_TIME: f64 = 10.0;
/// Default trajectory sampling rate, in Hz.
pub const DEFAULT_SAMPLE_RATE_HZ: f64 = 1000.0;
/// Largest trajectory sampling rate, in Hz.
pub const MAX_SAMPLE_RATE_HZ: f64 = 1e6;
/// Largest number of trajectory samples of a run (`output.trajectory`).
pub const MAX_TRAJECTORY_SAMPLES: u64 = 2_000_000;
/// Largest dimensionless system energy of a start (units of `m g l0`): beyond it the touchdown
/// height `cos(alpha)` is lost in the rounding of the apex height.
pub const MAX_ENERGY: f64 = 1e12;
/// Tolerances must be below this.
pub const MAX_TOLERANCE: f64 = 1e-2;

/// How the leg stiffness is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stiffness {
    /// A physical stiffness `k`, in N/m (the file gives kN/m).
    Physical {
        /// The stiffness in N/m.
        k_n_per_m: f64,
    },
    /// A dimensionless stiffness `K = k l0 / (m g)`.
    Dimensionless(f64),
    /// The stiffness `K*` of the symmetric stance for the start state, to be solved for.
    Symmetric,
}

impl Stiffness {
    /// The dimensionless stiffness `K` for `body`, or `None` for [`Stiffness::Symmetric`]
    /// (which has to be solved for).
    pub fn dimensionless(&self, body: &Body) -> Option<f64> {
        match *self {
            Stiffness::Physical { k_n_per_m } => Some(body.dimensionless_stiffness(k_n_per_m)),
            Stiffness::Dimensionless(k) => Some(k),
            Stiffness::Symmetric => None,
        }
    }
}

/// The leg-placement policy of a scenario, in physical units (`leg.policy` and its keys).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "policy", rename_all = "snake_case")]
pub enum LegControl {
    /// `policy = "fixed"`: the leg waits at the angle of attack.
    #[default]
    Fixed,
    /// `policy = "retraction"`: the angle from the horizontal grows from the angle of attack at
    /// the apex at `retraction_deg_s`.
    Retraction {
        /// `omega_R`, deg/s (positive: retraction).
        retraction_deg_s: f64,
    },
    /// `policy = "deadbeat"`: per step, the angle that brings the next apex to the target.
    Deadbeat {
        /// The target apex height, m.
        target_apex_height_m: f64,
    },
}

impl LegControl {
    /// The dimensionless policy for `body`.
    pub fn policy(&self, body: &Body) -> LegPolicy {
        match *self {
            LegControl::Fixed => LegPolicy::Fixed,
            LegControl::Retraction { retraction_deg_s } => LegPolicy::Retraction {
                rate: retraction_deg_s.to_radians() * body.time_scale(),
            },
            LegControl::Deadbeat {
                target_apex_height_m,
            } => LegPolicy::Deadbeat {
                target: target_apex_height_m / body.leg_length_m,
            },
        }
    }
}

/// The state a scenario starts from, in physical units. Froude-number inputs are converted to
/// m/s with the scenario's body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartState {
    /// An apex (top of a flight phase): height above the ground in m and forward speed in m/s.
    Apex {
        /// Height above the ground, in m.
        height_m: f64,
        /// Forward speed, in m/s.
        speed_m_s: f64,
    },
    /// A touchdown: forward speed and downward speed (positive when falling), in m/s.
    Touchdown {
        /// Forward speed, in m/s.
        vx_m_s: f64,
        /// Downward speed, in m/s (positive when falling).
        vy_m_s: f64,
    },
    /// The bipedal model's vertical leg orientation: the single-support leg vertical, the body
    /// at `height_m` above its foot moving forward at `speed_m_s`, vertical speed zero.
    Vlo {
        /// Height above the ground, in m (at most the leg length).
        height_m: f64,
        /// Forward speed, in m/s.
        speed_m_s: f64,
    },
}

/// A validated scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// Name (the `name` key, or the file stem).
    pub name: String,
    /// Free text (the `description` key).
    pub description: Option<String>,
    /// The file it was read from.
    pub source: PathBuf,
    /// The runner's body.
    pub body: Body,
    /// How the leg stiffness is chosen.
    pub stiffness: Stiffness,
    /// Angle of attack from the VERTICAL, in radians, in (0, pi/2).
    pub alpha_rad: f64,
    /// The start state.
    pub start: StartState,
    /// Number of apex-to-apex steps.
    pub steps: usize,
    /// The stance dynamics.
    pub dynamics: Dynamics,
    /// The integration driver of the numerical stance.
    pub integrator: Backend,
    /// The tolerances of the numerical stance.
    pub tolerances: Tolerances,
    /// Bound on the dimensionless duration of one stance.
    pub max_stance_time: f64,
    /// Trajectory sampling rate, in Hz.
    pub sample_rate_hz: f64,
    /// Whether to write plots.
    pub plots: bool,
    /// Whether to sample and write the trajectory (`output.trajectory`); a run without it
    /// records none.
    pub trajectory: bool,
    /// The default stability grid, if the file has a `[stability]` table.
    pub stability: Option<StabilityGrid>,
    /// The default viability grid, if the file has a `[viability]` table.
    pub viability: Option<ViabilitySpec>,
    /// The leg-placement policy (`leg.policy`).
    pub leg_control: LegControl,
    /// The ground of runs (`[terrain]`), heights in m.
    pub terrain: Terrain,
    /// The leg's force law with its parameters (`leg.law` and its keys), dimensionless.
    #[serde(default, skip_serializing_if = "LegLaw::is_linear")]
    pub law: LegLaw,
    /// The model (`simulation.model`): the one-leg runner or the bipedal model.
    #[serde(default, skip_serializing_if = "is_slip")]
    pub model: ModelKind,
}

fn is_slip(m: &ModelKind) -> bool {
    *m == ModelKind::Slip
}

impl Scenario {
    /// Reads and validates a scenario file (a regular file of at most
    /// [`crate::export::MAX_INPUT_BYTES`]).
    pub fn from_file(path: &Path) -> Result<Scenario, ScenarioError> {
        let text = crate::export::read_input(path).map_err(|source| ScenarioError::Read {
            file: path.to_path_buf(),
            source,
        })?;
        Scenario::from_str(&text, path)
    }

    /// Reads a scenario file, applies `sets` (dotted-key overrides, `--set KEY=VALUE`; see
    /// [`overrides`]) and validates the result as a file.
    pub fn from_file_with(path: &Path, sets: &[Override]) -> Result<Scenario, ScenarioError> {
        if sets.is_empty() {
            return Scenario::from_file(path);
        }
        Overlay::from_file(path, sets)?.scenario()
    }

    /// Parses and validates scenario text; `source` names it in errors and gives the default
    /// name (its file stem).
    pub fn from_str(text: &str, source: &Path) -> Result<Scenario, ScenarioError> {
        load::scenario(text, source)
    }

    /// The touchdown state (dimensionless `V_X`, `V_Y` and `alpha`) this start leads to. For an
    /// apex start, `V_Y = sqrt(2 (Y_a - cos alpha))` with `Y_a = height / l0`, and
    /// `V_X = speed / sqrt(g l0)`.
    pub fn touchdown(&self) -> Touchdown {
        let b = &self.body;
        match self.start {
            StartState::Touchdown { vx_m_s, vy_m_s } => {
                Touchdown::new(b.froude(vx_m_s), b.froude(vy_m_s), self.alpha_rad)
            }
            StartState::Apex {
                height_m,
                speed_m_s,
            }
            | StartState::Vlo {
                height_m,
                speed_m_s,
            } => {
                let ya = height_m / b.leg_length_m;
                let vy = (2.0 * (ya - self.alpha_rad.cos())).max(0.0).sqrt();
                Touchdown::new(b.froude(speed_m_s), vy, self.alpha_rad)
            }
        }
    }

    /// The dimensionless apex the start falls from (or is); a VLO start (the bipedal model's)
    /// gives its height and forward speed.
    pub fn start_apex(&self) -> Apex {
        match self.start {
            StartState::Apex {
                height_m,
                speed_m_s,
            }
            | StartState::Vlo {
                height_m,
                speed_m_s,
            } => Apex {
                height: height_m / self.body.leg_length_m,
                speed: self.body.froude(speed_m_s),
            },
            StartState::Touchdown { .. } => self.touchdown().apex(),
        }
    }

    /// The dimensionless leg-placement policy.
    pub fn leg_policy(&self) -> LegPolicy {
        self.leg_control.policy(&self.body)
    }

    /// The dimensionless terrain (heights in units of `l0`).
    pub fn terrain_dimensionless(&self) -> Terrain {
        self.terrain.scaled(1.0 / self.body.leg_length_m)
    }

    /// The bipedal model of the scenario (`simulation.model = "bipedal"`): its legs, the
    /// scenario's tolerances and stance time bound; `None` for the one-leg model.
    pub fn biped(&self) -> Option<Result<Biped, BipedError>> {
        (self.model == ModelKind::Bipedal).then(|| {
            let k = self.dimensionless_stiffness().unwrap_or(f64::NAN);
            Biped::new(self.law, k, self.alpha_rad).map(|b| {
                b.with_settings(BipedSettings {
                    tolerances: self.tolerances,
                    backend: self.integrator,
                    max_phase_time: self.max_stance_time,
                    ..BipedSettings::default()
                })
            })
        })
    }

    /// The bipedal model's start configuration (dimensionless) and its energy: a VLO on
    /// leg 0 or an apex.
    pub fn biped_start(&self, b: &Biped) -> (Config, f64) {
        let body = &self.body;
        match self.start {
            StartState::Vlo {
                height_m,
                speed_m_s,
            } => {
                let (y, vx) = (height_m / body.leg_length_m, body.froude(speed_m_s));
                (Config::at_vlo(y, vx, 0.0), b.vlo_energy(y, vx, 0.0))
            }
            _ => {
                let a = self.start_apex();
                (Config::at_apex(a.height, a.speed), a.energy())
            }
        }
    }

    /// The dimensionless stiffness `K`, or `None` when it is to be solved for (symmetric).
    pub fn dimensionless_stiffness(&self) -> Option<f64> {
        self.stiffness.dimensionless(&self.body)
    }
}

impl ScenarioFile {
    /// Applies the rules that tie keys together and returns the scenario; `source` names it in
    /// errors (which carry no line and column: the file was not read from text) and gives the
    /// default name.
    pub fn into_scenario(self, source: &Path) -> Result<Scenario, ScenarioError> {
        validate::scenario(self, source, &load::Locator::none())
    }
}

#[cfg(test)]
mod tests;
