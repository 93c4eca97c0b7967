//! Scenario files: a TOML description of a runner, a leg, a start state and the simulation
//! settings, parsed and validated into a typed [`Scenario`].
//!
//! # Format
//!
//! ```toml
//! name = "sprinter"                  # optional; default: the file stem
//! description = "Athlete 4PM ..."    # optional
//!
//! [body]
//! mass_kg = 76.0                     # mass m in kg, > 0
//! leg_length_m = 1.08                # leg rest length l0 in m, > 0
//! gravity_m_s2 = 9.81                # optional, default 9.81; > 0
//!
//! [leg]
//! # stiffness, exactly one of:
//! k_kn_per_m = 20.0                  # physical stiffness k in kN/m, > 0
//! K = 25.48                          # dimensionless K = k l0 / (m g), > 0
//! stiffness = "symmetric"            # solve the symmetric-stance stiffness K* for the start
//! # angle of attack, exactly one of:
//! alpha_rad = 0.32                   # from the VERTICAL, radians, in (0, pi/2)
//! alpha_deg = 18.3                   # from the VERTICAL, degrees, in (0, 90)
//! alpha0_deg = 68.0                  # from the HORIZONTAL, degrees, in (0, 90)
//!
//! [start]
//! # exactly one group of:
//! apex_height_m = 1.0                # apex height in m, above the touchdown height l0 cos(alpha)
//! apex_speed_m_s = 5.0               # apex forward speed in m/s, > 0
//! # or
//! touchdown_vx_m_s = 9.54            # forward speed at touchdown in m/s, > 0
//! touchdown_vy_m_s = 0.67            # downward speed at touchdown in m/s, > 0
//! # or
//! touchdown_vx_froude = 1.60         # forward speed at touchdown in sqrt(g l0), > 0
//! touchdown_vy_froude = 0.245        # downward speed at touchdown in sqrt(g l0), > 0
//!
//! [simulation]                       # optional
//! steps = 20                         # apex-to-apex steps, 1..=100000, default 20
//! dynamics = "numerical"             # numerical | approximate | geyer, default numerical
//! integrator = "native"              # native | ode_solvers, default native
//! rtol = 1e-10                       # relative tolerance, in (0, 1e-2), default 1e-10
//! atol = 1e-10                       # absolute tolerance, in (0, 1e-2), default 1e-10
//! max_stance_time = 10.0             # bound on one stance, dimensionless time, > 0, default 10
//!
//! [output]                           # optional
//! sample_rate_hz = 1000.0            # trajectory sampling rate in Hz, in (0, 1e6], default 1000
//! plots = true                       # write plots, default true
//!
//! [stability]                        # optional: default grid of the stability sweep
//! k_kn_per_m = "5:50:46"             # stiffness axis "A:B:N" in kN/m (or K = "A:B:N")
//! alpha0_deg = "50:80:31"            # angle axis "A:B:N", from the horizontal, degrees
//!                                    # (or alpha_rad = "A:B:N", from the vertical)
//! steps = 24                         # steps a run must survive, 1..=10000, default 24
//! criterion = "both"                 # steps | fixed-points | both, default both
//! ```
//!
//! Integers are accepted wherever a number is expected; `inf` and `nan` are rejected.
//! Every error names the file, the dotted key (`body.mass_kg`) and what was expected.

use crate::integrate::{Backend, Tolerances};
use crate::model::{alpha_from_horizontal_deg, Apex, Body, Touchdown, STANDARD_GRAVITY};
use crate::stance::Dynamics;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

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
/// Tolerances must be below this.
pub const MAX_TOLERANCE: f64 = 1e-2;

// ---------------------------------------------------------------------------------------------
// Public types
// ---------------------------------------------------------------------------------------------

/// How the leg stiffness is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stiffness {
    /// A physical stiffness `k`, in N/m (the file gives kN/m).
    Physical { k_n_per_m: f64 },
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

/// The state a scenario starts from, in physical units. Froude-number inputs are converted to
/// m/s with the scenario's body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartState {
    /// An apex (top of a flight phase): height above the ground in m and forward speed in m/s.
    Apex { height_m: f64, speed_m_s: f64 },
    /// A touchdown: forward speed and downward speed (positive when falling), in m/s.
    Touchdown { vx_m_s: f64, vy_m_s: f64 },
}

/// `count` evenly spaced values from `from` to `to`, both included; written `A:B:N`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Range {
    pub from: f64,
    pub to: f64,
    pub count: usize,
}

impl Range {
    /// The values: `[from]` when `count == 1`, otherwise `count` values whose first is exactly
    /// `from` and last exactly `to`.
    pub fn values(&self) -> Vec<f64> {
        match self.count {
            0 => Vec::new(),
            1 => vec![self.from],
            n => {
                let last = n - 1;
                (0..n)
                    .map(|i| {
                        if i == last {
                            self.to
                        } else {
                            self.from + (self.to - self.from) * (i as f64) / (last as f64)
                        }
                    })
                    .collect()
            }
        }
    }

    /// Number of values.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Whether there are no values (never true for a parsed range).
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.from, self.to, self.count)
    }
}

impl FromStr for Range {
    type Err = String;

    /// Parses `A:B:N`: finite numbers `A <= B`, an integer `1 <= N <= 2001`; `A == B` needs
    /// `N == 1` and `A < B` needs `N >= 2`. The error says what was expected and quotes the input.
    fn from_str(text: &str) -> Result<Self, String> {
        let fields: Vec<&str> = text.split(':').map(str::trim).collect();
        let [a, b, n] = fields[..] else {
            return Err(format!("expected A:B:N with N >= 1, got '{text}'"));
        };
        let number = |s: &str| {
            s.parse::<f64>().map_err(|_| {
                format!("expected A:B:N with numbers A and B, got '{text}' ('{s}' is not a number)")
            })
        };
        let from = number(a)?;
        let to = number(b)?;
        let count: usize = n.parse().map_err(|_| {
            format!("expected A:B:N with an integer N >= 1, got '{text}' ('{n}' is not an integer)")
        })?;
        if !from.is_finite() || !to.is_finite() {
            return Err(format!("expected A:B:N with finite A and B, got '{text}'"));
        }
        if count == 0 {
            return Err(format!("expected A:B:N with N >= 1, got '{text}'"));
        }
        if count > MAX_RANGE_COUNT {
            return Err(format!(
                "expected A:B:N with N <= {MAX_RANGE_COUNT}, got '{text}'"
            ));
        }
        if from > to {
            return Err(format!("expected A:B:N with A <= B, got '{text}'"));
        }
        if from == to && count != 1 {
            return Err(format!(
                "expected A:B:N with N = 1 when A == B, got '{text}'"
            ));
        }
        if from < to && count == 1 {
            return Err(format!(
                "expected A:B:N with N >= 2 when A < B (write A:A:1 for a single value), got '{text}'"
            ));
        }
        Ok(Range { from, to, count })
    }
}

/// Parses a range `A:B:N` given for `key` (a TOML key or a command-line flag); the error names
/// the key, e.g. `--k-kn: expected A:B:N with N >= 1, got '5:50'`.
pub fn parse_range(key: &str, text: &str) -> Result<Range, String> {
    text.parse::<Range>().map_err(|e| format!("{key}: {e}"))
}

/// The stiffness axis of a stability grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StiffnessAxis {
    /// Physical stiffness in kN/m.
    KknPerM(Range),
    /// Dimensionless stiffness `K = k l0 / (m g)`.
    K(Range),
}

impl StiffnessAxis {
    /// The range as given (in its own unit).
    pub fn range(&self) -> &Range {
        match self {
            StiffnessAxis::KknPerM(r) | StiffnessAxis::K(r) => r,
        }
    }

    /// The dimensionless stiffnesses `K` of the axis, for `body`, in axis order.
    pub fn dimensionless_values(&self, body: &Body) -> Vec<f64> {
        match self {
            StiffnessAxis::KknPerM(r) => r
                .values()
                .into_iter()
                .map(|k| body.dimensionless_stiffness(k * 1000.0))
                .collect(),
            StiffnessAxis::K(r) => r.values(),
        }
    }

    /// Checks that every stiffness is positive.
    pub fn validate(&self) -> Result<(), String> {
        let (r, unit) = match self {
            StiffnessAxis::KknPerM(r) => (r, " kN/m"),
            StiffnessAxis::K(r) => (r, ""),
        };
        if r.from > 0.0 {
            Ok(())
        } else {
            Err(format!(
                "expected stiffnesses > 0, got a range starting at {}{unit}",
                r.from
            ))
        }
    }
}

/// The angle-of-attack axis of a stability grid.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AngleAxis {
    /// `alpha0` from the horizontal, in degrees.
    Alpha0Deg(Range),
    /// `alpha` from the vertical, in radians.
    AlphaRad(Range),
}

impl AngleAxis {
    /// The range as given (in its own unit and reference).
    pub fn range(&self) -> &Range {
        match self {
            AngleAxis::Alpha0Deg(r) | AngleAxis::AlphaRad(r) => r,
        }
    }

    /// The angles of attack from the vertical, in radians, in axis order (an ascending
    /// `alpha0_deg` axis gives descending `alpha`).
    pub fn alpha_values(&self) -> Vec<f64> {
        match self {
            AngleAxis::Alpha0Deg(r) => r
                .values()
                .into_iter()
                .map(alpha_from_horizontal_deg)
                .collect(),
            AngleAxis::AlphaRad(r) => r.values(),
        }
    }

    /// Checks that every angle lies strictly between 0 and 90 degrees.
    pub fn validate(&self) -> Result<(), String> {
        let r = self.range();
        match self {
            AngleAxis::Alpha0Deg(_) if !(r.from > 0.0 && r.to < 90.0) => Err(format!(
                "expected angles from the horizontal in (0, 90) degrees, got {}..{}",
                r.from, r.to
            )),
            AngleAxis::AlphaRad(_) if !(r.from > 0.0 && r.to < FRAC_PI_2) => Err(format!(
                "expected angles from the vertical in (0, pi/2) radians, got {}..{}",
                r.from, r.to
            )),
            _ => Ok(()),
        }
    }
}

/// What a stability sweep computes and which runs count as stable (shared with the sweep).
pub use crate::apex::Criterion;

/// The grid and settings of a stability sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StabilityGrid {
    pub stiffness: StiffnessAxis,
    pub angle: AngleAxis,
    /// Steps a run must survive to count as stable.
    pub steps: usize,
    pub criterion: Criterion,
}

impl StabilityGrid {
    /// A validated grid: positive stiffnesses, angles in (0, 90) degrees, `1 <= steps <= 10000`
    /// and at most [`MAX_GRID_CELLS`] cells.
    pub fn new(
        stiffness: StiffnessAxis,
        angle: AngleAxis,
        steps: usize,
        criterion: Criterion,
    ) -> Result<Self, String> {
        stiffness.validate()?;
        angle.validate()?;
        if !(1..=MAX_STABILITY_STEPS).contains(&steps) {
            return Err(format!(
                "expected a number of steps in 1..={MAX_STABILITY_STEPS}, got {steps}"
            ));
        }
        let grid = StabilityGrid {
            stiffness,
            angle,
            steps,
            criterion,
        };
        let (nk, na) = (stiffness.range().count, angle.range().count);
        if grid.cells() > MAX_GRID_CELLS {
            return Err(format!(
                "expected a grid of at most {MAX_GRID_CELLS} cells, got {nk} x {na} = {}",
                grid.cells()
            ));
        }
        Ok(grid)
    }

    /// Number of cells, `n_K * n_alpha` (saturating).
    pub fn cells(&self) -> usize {
        self.stiffness
            .range()
            .count
            .saturating_mul(self.angle.range().count)
    }
}

/// A validated scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// Name (the `name` key, or the file stem).
    pub name: String,
    pub description: Option<String>,
    /// The file it was read from.
    pub source: PathBuf,
    pub body: Body,
    pub stiffness: Stiffness,
    /// Angle of attack from the VERTICAL, in radians, in (0, pi/2).
    pub alpha_rad: f64,
    pub start: StartState,
    /// Number of apex-to-apex steps.
    pub steps: usize,
    pub dynamics: Dynamics,
    pub integrator: Backend,
    pub tolerances: Tolerances,
    /// Bound on the dimensionless duration of one stance.
    pub max_stance_time: f64,
    /// Trajectory sampling rate, in Hz.
    pub sample_rate_hz: f64,
    /// Whether to write plots.
    pub plots: bool,
    /// The default stability grid, if the file has a `[stability]` table.
    pub stability: Option<StabilityGrid>,
}

impl Scenario {
    /// Reads and validates a scenario file.
    pub fn from_file(path: &Path) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
            file: path.to_path_buf(),
            source,
        })?;
        Scenario::from_str(&text, path)
    }

    /// Parses and validates scenario text; `source` names it in errors and gives the default
    /// name (its file stem).
    pub fn from_str(text: &str, source: &Path) -> Result<Scenario, ScenarioError> {
        let raw = parse_raw(text, source)?;
        validate(raw, source)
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
            } => {
                let ya = height_m / b.leg_length_m;
                let vy = (2.0 * (ya - self.alpha_rad.cos())).max(0.0).sqrt();
                Touchdown::new(b.froude(speed_m_s), vy, self.alpha_rad)
            }
        }
    }

    /// The dimensionless apex the start falls from (or is).
    pub fn start_apex(&self) -> Apex {
        match self.start {
            StartState::Apex {
                height_m,
                speed_m_s,
            } => Apex {
                height: height_m / self.body.leg_length_m,
                speed: self.body.froude(speed_m_s),
            },
            StartState::Touchdown { .. } => self.touchdown().apex(),
        }
    }

    /// The dimensionless stiffness `K`, or `None` when it is to be solved for (symmetric).
    pub fn dimensionless_stiffness(&self) -> Option<f64> {
        self.stiffness.dimensionless(&self.body)
    }
}

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

/// A line and column (both from 1) in a scenario file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Location {
    pub line: usize,
    pub column: usize,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}, column {}", self.line, self.column)
    }
}

fn location_suffix(at: &Option<Location>) -> String {
    at.map(|l| format!(" ({l})")).unwrap_or_default()
}

/// Why a scenario could not be loaded. Every message starts with the file.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{}: cannot read the scenario file: {source}", file.display())]
    Read {
        file: PathBuf,
        source: std::io::Error,
    },
    /// The text is not valid TOML; `message` is toml's report with line and column.
    #[error("{}: invalid TOML: {message}", file.display())]
    Syntax { file: PathBuf, message: String },
    /// A key is unknown, missing, of the wrong type or out of range.
    #[error("{}: {key}: {message}{}", file.display(), location_suffix(at))]
    Invalid {
        file: PathBuf,
        /// Dotted key, e.g. `body.mass_kg` (a table name such as `leg` when the problem
        /// concerns several of its keys).
        key: String,
        /// What was expected and what was found.
        message: String,
        /// Where in the file, when known.
        at: Option<Location>,
    },
}

impl ScenarioError {
    /// The dotted key the error is about, if any.
    pub fn key(&self) -> Option<&str> {
        match self {
            ScenarioError::Invalid { key, .. } => Some(key),
            _ => None,
        }
    }
}

/// What each key must hold, in words; shared by the type checks and the value checks.
fn expected(key: &str) -> Option<&'static str> {
    Some(match key {
        "name" => "a string (the scenario name)",
        "description" => "a string",
        "body" => "a table [body] with mass_kg and leg_length_m",
        "body.mass_kg" => "a positive finite number of kilograms",
        "body.leg_length_m" => "a positive finite leg rest length in metres",
        "body.gravity_m_s2" => "a positive finite gravitational acceleration in m/s^2",
        "leg" => "a table [leg] with one stiffness key and one angle key",
        "leg.k_kn_per_m" => "a positive finite stiffness in kN/m",
        "leg.K" => "a positive finite dimensionless stiffness K = k l0/(m g)",
        "leg.stiffness" => "the string \"symmetric\" (or a number as leg.k_kn_per_m or leg.K)",
        "leg.alpha_rad" => "an angle of attack from the vertical in radians, in (0, pi/2)",
        "leg.alpha_deg" => "an angle of attack from the vertical in degrees, in (0, 90)",
        "leg.alpha0_deg" => "an angle of attack from the horizontal in degrees, in (0, 90)",
        "start" => "a table [start] with one start group",
        "start.apex_height_m" => {
            "an apex height in metres above the touchdown height l0 cos(alpha)"
        }
        "start.apex_speed_m_s" => "a positive finite forward apex speed in m/s",
        "start.touchdown_vx_m_s" => "a positive finite forward touchdown speed in m/s",
        "start.touchdown_vy_m_s" => "a positive finite downward touchdown speed in m/s",
        "start.touchdown_vx_froude" => {
            "a positive finite forward touchdown speed in units of sqrt(g l0)"
        }
        "start.touchdown_vy_froude" => {
            "a positive finite downward touchdown speed in units of sqrt(g l0)"
        }
        "simulation" => "a table [simulation]",
        "simulation.steps" => "an integer number of steps in 1..=100000",
        "simulation.dynamics" => "one of \"numerical\", \"approximate\", \"geyer\"",
        "simulation.integrator" => "one of \"native\", \"ode_solvers\"",
        "simulation.rtol" => "a relative tolerance > 0 and < 1e-2",
        "simulation.atol" => "an absolute tolerance > 0 and < 1e-2",
        "simulation.max_stance_time" => "a positive finite dimensionless time",
        "output" => "a table [output]",
        "output.sample_rate_hz" => "a sampling rate in Hz, > 0 and <= 1e6",
        "output.plots" => "true or false",
        "stability" => "a table [stability] with one stiffness axis and one angle axis",
        "stability.k_kn_per_m" => "a range \"A:B:N\" of stiffnesses in kN/m",
        "stability.K" => "a range \"A:B:N\" of dimensionless stiffnesses",
        "stability.alpha0_deg" => "a range \"A:B:N\" of angles from the horizontal in degrees",
        "stability.alpha_rad" => "a range \"A:B:N\" of angles from the vertical in radians",
        "stability.steps" => "an integer number of steps in 1..=10000",
        "stability.criterion" => "one of \"steps\", \"fixed-points\", \"both\"",
        _ => return None,
    })
}

// ---------------------------------------------------------------------------------------------
// Raw (unvalidated) file structure
// ---------------------------------------------------------------------------------------------

/// The file as written; every key optional so that missing keys are reported by validation.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    /// Scenario name. Default: the file stem.
    name: Option<String>,
    /// Free text describing the scenario. Default: none.
    description: Option<String>,
    /// The runner's body (required).
    body: Option<RawBody>,
    /// The leg: stiffness and angle of attack (required).
    leg: Option<RawLeg>,
    /// The start state (required).
    start: Option<RawStart>,
    /// Simulation settings (optional).
    simulation: Option<RawSimulation>,
    /// Output settings (optional).
    output: Option<RawOutput>,
    /// Default stability grid (optional).
    stability: Option<RawStability>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBody {
    /// Mass `m`, kg, > 0. Required.
    mass_kg: Option<f64>,
    /// Leg rest length `l0`, m, > 0. Required.
    leg_length_m: Option<f64>,
    /// Gravitational acceleration `g`, m/s^2, > 0. Default 9.81.
    gravity_m_s2: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLeg {
    /// Physical stiffness `k`, kN/m, > 0. One of `k_kn_per_m`, `K`, `stiffness` is required.
    k_kn_per_m: Option<f64>,
    /// Dimensionless stiffness `K = k l0 / (m g)`, > 0.
    #[serde(rename = "K")]
    big_k: Option<f64>,
    /// `"symmetric"`: solve for the stiffness `K*` of the symmetric stance.
    stiffness: Option<String>,
    /// Angle of attack from the vertical, rad, in (0, pi/2). One of `alpha_rad`,
    /// `alpha_deg`, `alpha0_deg` is required.
    alpha_rad: Option<f64>,
    /// Angle of attack from the vertical, degrees, in (0, 90).
    alpha_deg: Option<f64>,
    /// Angle of attack from the horizontal, degrees, in (0, 90); `alpha = 90 - alpha0`.
    alpha0_deg: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStart {
    /// Apex height above the ground, m; must exceed `l0 cos(alpha)`. With `apex_speed_m_s`.
    apex_height_m: Option<f64>,
    /// Forward speed at the apex, m/s, > 0. With `apex_height_m`.
    apex_speed_m_s: Option<f64>,
    /// Forward speed at touchdown, m/s, > 0. With `touchdown_vy_m_s`.
    touchdown_vx_m_s: Option<f64>,
    /// Downward speed at touchdown, m/s, > 0. With `touchdown_vx_m_s`.
    touchdown_vy_m_s: Option<f64>,
    /// Forward speed at touchdown, units of `sqrt(g l0)`, > 0. With `touchdown_vy_froude`.
    touchdown_vx_froude: Option<f64>,
    /// Downward speed at touchdown, units of `sqrt(g l0)`, > 0. With `touchdown_vx_froude`.
    touchdown_vy_froude: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSimulation {
    /// Number of apex-to-apex steps, 1..=100000. Default 20.
    steps: Option<usize>,
    /// Stance dynamics: numerical | approximate | geyer. Default numerical.
    dynamics: Option<Dynamics>,
    /// Integration driver: native | ode_solvers. Default native.
    integrator: Option<Backend>,
    /// Relative tolerance, in (0, 1e-2). Default 1e-10.
    rtol: Option<f64>,
    /// Absolute tolerance, in (0, 1e-2). Default 1e-10.
    atol: Option<f64>,
    /// Bound on the duration of one stance, dimensionless time, > 0. Default 10.
    max_stance_time: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOutput {
    /// Trajectory sampling rate, Hz, in (0, 1e6]. Default 1000.
    sample_rate_hz: Option<f64>,
    /// Whether to write plots. Default true.
    plots: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStability {
    /// Stiffness axis in kN/m, "A:B:N". One of `k_kn_per_m`, `K` is required.
    k_kn_per_m: Option<String>,
    /// Dimensionless stiffness axis, "A:B:N".
    #[serde(rename = "K")]
    big_k: Option<String>,
    /// Angle axis from the horizontal in degrees, "A:B:N". One of `alpha0_deg`, `alpha_rad`
    /// is required.
    alpha0_deg: Option<String>,
    /// Angle axis from the vertical in radians, "A:B:N".
    alpha_rad: Option<String>,
    /// Steps a run must survive, 1..=10000. Default 24.
    steps: Option<usize>,
    /// steps | fixed-points | both. Default both.
    criterion: Option<Criterion>,
}

// ---------------------------------------------------------------------------------------------
// Parsing
// ---------------------------------------------------------------------------------------------

fn location(text: &str, offset: usize) -> Location {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    Location {
        line,
        column: before[line_start..].chars().count() + 1,
    }
}

/// The dotted key whose name or value span is the smallest one containing `span`.
fn key_at(table: &toml::de::DeTable, span: &std::ops::Range<usize>) -> Option<String> {
    fn walk(
        table: &toml::de::DeTable,
        span: &std::ops::Range<usize>,
        prefix: &str,
        best: &mut Option<(usize, String)>,
    ) {
        for (k, v) in table.iter() {
            let path = if prefix.is_empty() {
                k.get_ref().to_string()
            } else {
                format!("{prefix}.{}", k.get_ref())
            };
            for s in [k.span(), v.span()] {
                if s.start <= span.start && span.end <= s.end {
                    let width = s.end - s.start;
                    if best.as_ref().is_none_or(|(w, _)| width < *w) {
                        *best = Some((width, path.clone()));
                    }
                }
            }
            if let toml::de::DeValue::Table(t) = v.get_ref() {
                walk(t, span, &path, best);
            }
        }
    }
    let mut best = None;
    walk(table, span, "", &mut best);
    best.map(|(_, p)| p)
}

fn parse_raw(text: &str, file: &Path) -> Result<RawScenario, ScenarioError> {
    let doc = toml::de::DeTable::parse(text).map_err(|e| ScenarioError::Syntax {
        file: file.to_path_buf(),
        message: e.to_string().trim_end().to_string(),
    })?;
    toml::from_str::<RawScenario>(text).map_err(|e| {
        let message = e.message().to_string();
        let Some(span) = e.span() else {
            return ScenarioError::Invalid {
                file: file.to_path_buf(),
                key: "(document)".into(),
                message,
                at: None,
            };
        };
        let at = Some(location(text, span.start));
        let key = key_at(doc.get_ref(), &span).unwrap_or_else(|| "(document)".into());
        let message = if let Some(rest) = message.strip_prefix("unknown field ") {
            // "unknown field `foo`, expected one of `a`, `b`"
            match rest.split_once(", ") {
                Some((_, expect)) => format!("unknown key, {expect}"),
                None => format!("unknown key ({message})"),
            }
        } else if let Some(exp) = expected(&key) {
            let got = text.get(span.clone()).unwrap_or("").trim();
            let got = if got.chars().count() > 60 {
                format!("{}...", got.chars().take(60).collect::<String>())
            } else {
                got.to_string()
            };
            format!("expected {exp}, got {got}")
        } else {
            message
        };
        ScenarioError::Invalid {
            file: file.to_path_buf(),
            key,
            message,
            at,
        }
    })
}

// ---------------------------------------------------------------------------------------------
// Validation
// ---------------------------------------------------------------------------------------------

struct Checker<'a> {
    file: &'a Path,
}

impl Checker<'_> {
    fn err(&self, key: &str, message: impl Into<String>) -> ScenarioError {
        ScenarioError::Invalid {
            file: self.file.to_path_buf(),
            key: key.to_string(),
            message: message.into(),
            at: None,
        }
    }

    fn expectation(key: &str) -> &'static str {
        expected(key).unwrap_or("a valid value")
    }

    fn missing(&self, key: &str) -> ScenarioError {
        self.err(key, format!("missing; expected {}", Self::expectation(key)))
    }

    fn bad(&self, key: &str, got: impl fmt::Display) -> ScenarioError {
        self.err(
            key,
            format!("expected {}, got {got}", Self::expectation(key)),
        )
    }

    fn required<T>(&self, key: &str, v: Option<T>) -> Result<T, ScenarioError> {
        v.ok_or_else(|| self.missing(key))
    }

    /// A finite number > 0.
    fn positive(&self, key: &str, v: f64) -> Result<f64, ScenarioError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.bad(key, v))
        }
    }

    /// A number in the open interval (lo, hi).
    fn open(&self, key: &str, v: f64, lo: f64, hi: f64) -> Result<f64, ScenarioError> {
        if v > lo && v < hi {
            Ok(v)
        } else {
            Err(self.bad(key, v))
        }
    }

    /// At most one of the named keys may be given; `None` when none is.
    fn one_of<'k, T: Copy>(
        &self,
        table: &str,
        what: &str,
        options: &[(&'k str, Option<T>)],
    ) -> Result<Option<(&'k str, T)>, ScenarioError> {
        let given: Vec<(&str, T)> = options
            .iter()
            .filter_map(|(k, v)| v.map(|v| (*k, v)))
            .collect();
        let names = |keys: &[&str]| {
            keys.iter()
                .map(|k| format!("{table}.{k}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let all: Vec<&str> = options.iter().map(|(k, _)| *k).collect();
        match given.len() {
            0 => Ok(None),
            1 => Ok(Some(given[0])),
            _ => {
                let keys: Vec<&str> = given.iter().map(|(k, _)| *k).collect();
                Err(self.err(
                    table,
                    format!(
                        "expected exactly one {what} key (one of {}), got {}",
                        names(&all),
                        names(&keys)
                    ),
                ))
            }
        }
    }

    fn exactly_one<'k, T: Copy>(
        &self,
        table: &str,
        what: &str,
        options: &[(&'k str, Option<T>)],
    ) -> Result<(&'k str, T), ScenarioError> {
        self.one_of(table, what, options)?.ok_or_else(|| {
            let all: Vec<String> = options
                .iter()
                .map(|(k, _)| format!("{table}.{k}"))
                .collect();
            self.err(
                table,
                format!("missing {what}; expected exactly one of {}", all.join(", ")),
            )
        })
    }
}

fn validate(raw: RawScenario, file: &Path) -> Result<Scenario, ScenarioError> {
    let c = Checker { file };

    // [body]
    let rb = c.required("body", raw.body)?;
    let mass_kg = c.positive("body.mass_kg", c.required("body.mass_kg", rb.mass_kg)?)?;
    let leg_length_m = c.positive(
        "body.leg_length_m",
        c.required("body.leg_length_m", rb.leg_length_m)?,
    )?;
    let gravity_m_s2 = c.positive(
        "body.gravity_m_s2",
        rb.gravity_m_s2.unwrap_or(STANDARD_GRAVITY),
    )?;
    let body = Body {
        mass_kg,
        leg_length_m,
        gravity_m_s2,
    };

    // [leg]
    let rl = c.required("leg", raw.leg)?;
    let symmetric = rl.stiffness.as_deref();
    let stiffness = match c.exactly_one(
        "leg",
        "stiffness",
        &[
            ("k_kn_per_m", rl.k_kn_per_m.map(Some)),
            ("K", rl.big_k.map(Some)),
            ("stiffness", symmetric.map(|_| None)),
        ],
    )? {
        ("k_kn_per_m", Some(k)) => Stiffness::Physical {
            k_n_per_m: c.positive("leg.k_kn_per_m", k)? * 1000.0,
        },
        ("K", Some(k)) => Stiffness::Dimensionless(c.positive("leg.K", k)?),
        _ => match symmetric {
            Some("symmetric") => Stiffness::Symmetric,
            other => return Err(c.bad("leg.stiffness", format!("{:?}", other.unwrap_or("")))),
        },
    };
    let alpha_rad = match c.exactly_one(
        "leg",
        "angle of attack",
        &[
            ("alpha_rad", rl.alpha_rad),
            ("alpha_deg", rl.alpha_deg),
            ("alpha0_deg", rl.alpha0_deg),
        ],
    )? {
        ("alpha_rad", a) => c.open("leg.alpha_rad", a, 0.0, FRAC_PI_2)?,
        ("alpha_deg", a) => c.open("leg.alpha_deg", a, 0.0, 90.0)?.to_radians(),
        (_, a) => alpha_from_horizontal_deg(c.open("leg.alpha0_deg", a, 0.0, 90.0)?),
    };

    // [start]
    let rs = c.required("start", raw.start)?;
    let start = validate_start(&c, &rs, &body, alpha_rad)?;

    // [simulation]
    let sim = raw.simulation.unwrap_or(RawSimulation {
        steps: None,
        dynamics: None,
        integrator: None,
        rtol: None,
        atol: None,
        max_stance_time: None,
    });
    let steps = sim.steps.unwrap_or(DEFAULT_STEPS);
    if !(1..=MAX_STEPS).contains(&steps) {
        return Err(c.bad("simulation.steps", steps));
    }
    let defaults = Tolerances::default();
    let tolerances = Tolerances {
        rtol: c.open(
            "simulation.rtol",
            sim.rtol.unwrap_or(defaults.rtol),
            0.0,
            MAX_TOLERANCE,
        )?,
        atol: c.open(
            "simulation.atol",
            sim.atol.unwrap_or(defaults.atol),
            0.0,
            MAX_TOLERANCE,
        )?,
    };
    let max_stance_time = c.positive(
        "simulation.max_stance_time",
        sim.max_stance_time.unwrap_or(DEFAULT_MAX_STANCE_TIME),
    )?;

    // [output]
    let (rate, plots) = raw
        .output
        .map_or((None, None), |o| (o.sample_rate_hz, o.plots));
    let sample_rate_hz = rate.unwrap_or(DEFAULT_SAMPLE_RATE_HZ);
    if !(sample_rate_hz > 0.0 && sample_rate_hz <= MAX_SAMPLE_RATE_HZ) {
        return Err(c.bad("output.sample_rate_hz", sample_rate_hz));
    }

    // [stability]
    let stability = raw
        .stability
        .map(|s| validate_stability(&c, s))
        .transpose()?;

    let name = match raw.name {
        Some(n) => {
            // The name becomes a folder under the output directory: one plain path component.
            let plain = !n.is_empty()
                && n != "."
                && n != ".."
                && !n
                    .chars()
                    .any(|ch| ch == '/' || ch == '\\' || ch.is_control());
            if !plain {
                return Err(c.err(
                    "name",
                    format!(
                        "expected a name usable as a folder name (no '/', '\\', '.' or '..'), got {n:?}"
                    ),
                ));
            }
            n
        }
        None => file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scenario".to_string()),
    };

    Ok(Scenario {
        name,
        description: raw.description,
        source: file.to_path_buf(),
        body,
        stiffness,
        alpha_rad,
        start,
        steps,
        dynamics: sim.dynamics.unwrap_or_default(),
        integrator: sim.integrator.unwrap_or_default(),
        tolerances,
        max_stance_time,
        sample_rate_hz,
        plots: plots.unwrap_or(true),
        stability,
    })
}

/// A start group: its name and its two keys with their values.
type StartGroup<'a> = (&'a str, [(&'a str, Option<f64>); 2]);

fn validate_start(
    c: &Checker<'_>,
    rs: &RawStart,
    body: &Body,
    alpha_rad: f64,
) -> Result<StartState, ScenarioError> {
    let groups: [StartGroup; 3] = [
        (
            "apex",
            [
                ("apex_height_m", rs.apex_height_m),
                ("apex_speed_m_s", rs.apex_speed_m_s),
            ],
        ),
        (
            "touchdown",
            [
                ("touchdown_vx_m_s", rs.touchdown_vx_m_s),
                ("touchdown_vy_m_s", rs.touchdown_vy_m_s),
            ],
        ),
        (
            "dimensionless touchdown",
            [
                ("touchdown_vx_froude", rs.touchdown_vx_froude),
                ("touchdown_vy_froude", rs.touchdown_vy_froude),
            ],
        ),
    ];
    let choices = "start.apex_height_m + start.apex_speed_m_s, \
                   start.touchdown_vx_m_s + start.touchdown_vy_m_s, or \
                   start.touchdown_vx_froude + start.touchdown_vy_froude";
    let present: Vec<&str> = groups
        .iter()
        .flat_map(|(_, keys)| keys.iter().filter(|(_, v)| v.is_some()).map(|(k, _)| *k))
        .collect();
    let used: Vec<usize> = (0..groups.len())
        .filter(|&i| groups[i].1.iter().any(|(_, v)| v.is_some()))
        .collect();
    let group = match used[..] {
        [] => {
            return Err(c.err(
                "start",
                format!("missing start state; expected exactly one group of {choices}"),
            ))
        }
        [g] => g,
        _ => {
            let keys: Vec<String> = present.iter().map(|k| format!("start.{k}")).collect();
            return Err(c.err(
                "start",
                format!(
                    "expected exactly one start group ({choices}), got keys of several groups: {}",
                    keys.join(", ")
                ),
            ));
        }
    };
    let (name, keys) = &groups[group];
    for (i, (k, v)) in keys.iter().enumerate() {
        if v.is_none() {
            let other = keys[1 - i].0;
            return Err(c.err(
                &format!("start.{k}"),
                format!(
                    "missing; expected {} (the {name} start needs both start.{other} and start.{k})",
                    Checker::expectation(&format!("start.{k}"))
                ),
            ));
        }
    }
    let (a, b) = (keys[0].1.unwrap_or(f64::NAN), keys[1].1.unwrap_or(f64::NAN));
    let ka = format!("start.{}", keys[0].0);
    let kb = format!("start.{}", keys[1].0);
    Ok(match group {
        0 => {
            let td_height = body.leg_length_m * alpha_rad.cos();
            if !(a.is_finite() && a > td_height) {
                return Err(c.err(
                    &ka,
                    format!(
                        "expected an apex height in metres above the touchdown height \
                         l0 cos(alpha) = {td_height} m, got {a} m"
                    ),
                ));
            }
            StartState::Apex {
                height_m: a,
                speed_m_s: c.positive(&kb, b)?,
            }
        }
        1 => StartState::Touchdown {
            vx_m_s: c.positive(&ka, a)?,
            vy_m_s: c.positive(&kb, b)?,
        },
        _ => StartState::Touchdown {
            vx_m_s: c.positive(&ka, a)? * body.speed_scale(),
            vy_m_s: c.positive(&kb, b)? * body.speed_scale(),
        },
    })
}

fn validate_stability(c: &Checker<'_>, s: RawStability) -> Result<StabilityGrid, ScenarioError> {
    let range = |key: &str, text: &str| {
        text.parse::<Range>()
            .map_err(|e| c.err(key, format!("{e} ({})", Checker::expectation(key))))
    };
    let stiffness = match c.exactly_one(
        "stability",
        "stiffness axis",
        &[
            ("k_kn_per_m", s.k_kn_per_m.as_deref()),
            ("K", s.big_k.as_deref()),
        ],
    )? {
        ("k_kn_per_m", t) => StiffnessAxis::KknPerM(range("stability.k_kn_per_m", t)?),
        (_, t) => StiffnessAxis::K(range("stability.K", t)?),
    };
    let stiffness_key = match stiffness {
        StiffnessAxis::KknPerM(_) => "stability.k_kn_per_m",
        StiffnessAxis::K(_) => "stability.K",
    };
    stiffness.validate().map_err(|e| c.err(stiffness_key, e))?;
    let angle = match c.exactly_one(
        "stability",
        "angle axis",
        &[
            ("alpha0_deg", s.alpha0_deg.as_deref()),
            ("alpha_rad", s.alpha_rad.as_deref()),
        ],
    )? {
        ("alpha0_deg", t) => AngleAxis::Alpha0Deg(range("stability.alpha0_deg", t)?),
        (_, t) => AngleAxis::AlphaRad(range("stability.alpha_rad", t)?),
    };
    let angle_key = match angle {
        AngleAxis::Alpha0Deg(_) => "stability.alpha0_deg",
        AngleAxis::AlphaRad(_) => "stability.alpha_rad",
    };
    angle.validate().map_err(|e| c.err(angle_key, e))?;
    let steps = s.steps.unwrap_or(DEFAULT_STABILITY_STEPS);
    if !(1..=MAX_STABILITY_STEPS).contains(&steps) {
        return Err(c.bad("stability.steps", steps));
    }
    StabilityGrid::new(
        stiffness,
        angle,
        steps,
        s.criterion.unwrap_or(Criterion::Both),
    )
    .map_err(|e| c.err("stability", e))
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = "scenarios/x.toml";

    const BODY: &str = "[body]\nmass_kg = 80.0\nleg_length_m = 1.0\n";
    const LEG: &str = "[leg]\nk_kn_per_m = 20.0\nalpha0_deg = 68.0\n";
    const START: &str = "[start]\napex_height_m = 1.0\napex_speed_m_s = 5.0\n";

    fn doc(body: &str, leg: &str, start: &str, extra: &str) -> String {
        format!("{body}\n{leg}\n{start}\n{extra}")
    }

    fn parse(text: &str) -> Result<Scenario, ScenarioError> {
        Scenario::from_str(text, Path::new(FILE))
    }

    /// The error message of `text`, checked to name the file and `key` and to contain every
    /// one of `needles`.
    fn assert_error(text: &str, key: &str, needles: &[&str]) -> String {
        let msg = match parse(text) {
            Ok(s) => panic!("expected an error about {key}, got {s:?}"),
            Err(e) => e.to_string(),
        };
        assert!(msg.starts_with(FILE), "no file in: {msg}");
        assert!(msg.contains(key), "no key {key} in: {msg}");
        for n in needles {
            assert!(msg.contains(n), "no '{n}' in: {msg}");
        }
        msg
    }

    fn scenario_dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios")
    }

    fn load(name: &str) -> Scenario {
        Scenario::from_file(&scenario_dir().join(name)).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn minimal_file_gets_defaults() {
        let s = parse(&doc(BODY, LEG, START, "")).unwrap();
        assert_eq!(s.name, "x");
        assert_eq!(s.description, None);
        assert_eq!(s.source, Path::new(FILE));
        assert_eq!(s.body.gravity_m_s2, 9.81);
        assert_eq!(
            s.stiffness,
            Stiffness::Physical {
                k_n_per_m: 20_000.0
            }
        );
        assert_eq!(s.steps, 20);
        assert_eq!(s.dynamics, Dynamics::Numerical);
        assert_eq!(s.integrator, Backend::Native);
        assert_eq!(s.tolerances, Tolerances::default());
        assert_eq!(s.max_stance_time, 10.0);
        assert_eq!(s.sample_rate_hz, 1000.0);
        assert!(s.plots);
        assert_eq!(s.stability, None);
    }

    #[test]
    fn every_setting_is_read() {
        let extra = "[simulation]\nsteps = 7\ndynamics = \"geyer\"\nintegrator = \"ode_solvers\"\n\
                     rtol = 1e-8\natol = 1e-9\nmax_stance_time = 3\n\
                     [output]\nsample_rate_hz = 250\nplots = false\n";
        let text = format!(
            "name = \"n\"\ndescription = \"d\"\n{}",
            doc(BODY, LEG, START, extra)
        );
        let s = parse(&text).unwrap();
        assert_eq!(s.name, "n");
        assert_eq!(s.description.as_deref(), Some("d"));
        assert_eq!(s.steps, 7);
        assert_eq!(s.dynamics, Dynamics::Geyer);
        assert_eq!(s.integrator, Backend::OdeSolvers);
        assert_eq!(s.tolerances.rtol, 1e-8);
        assert_eq!(s.tolerances.atol, 1e-9);
        assert_eq!(s.max_stance_time, 3.0);
        assert_eq!(s.sample_rate_hz, 250.0);
        assert!(!s.plots);
    }

    #[test]
    fn stiffness_and_angle_variants() {
        let leg = "[leg]\nK = 25.5\nalpha_rad = 0.4\n";
        let s = parse(&doc(BODY, leg, START, "")).unwrap();
        assert_eq!(s.stiffness, Stiffness::Dimensionless(25.5));
        assert_eq!(s.dimensionless_stiffness(), Some(25.5));
        assert_eq!(s.alpha_rad, 0.4);

        let leg = "[leg]\nstiffness = \"symmetric\"\nalpha_deg = 30\n";
        let s = parse(&doc(BODY, leg, START, "")).unwrap();
        assert_eq!(s.stiffness, Stiffness::Symmetric);
        assert_eq!(s.dimensionless_stiffness(), None);
        assert!((s.alpha_rad - 30f64.to_radians()).abs() < 1e-15);

        let s = parse(&doc(BODY, LEG, START, "")).unwrap();
        assert_eq!(s.alpha_rad, alpha_from_horizontal_deg(68.0));
        let k = s.dimensionless_stiffness().unwrap();
        assert!((k - 20_000.0 / (80.0 * 9.81)).abs() < 1e-12);
    }

    #[test]
    fn froude_start_is_converted_with_the_body() {
        let body = "[body]\nmass_kg = 70\nleg_length_m = 0.9\ngravity_m_s2 = 9.8\n";
        let start = "[start]\ntouchdown_vx_froude = 1.6\ntouchdown_vy_froude = 0.245\n";
        let s = parse(&doc(body, LEG, start, "")).unwrap();
        let scale = (9.8f64 * 0.9).sqrt();
        let StartState::Touchdown { vx_m_s, vy_m_s } = s.start else {
            panic!("{:?}", s.start)
        };
        assert!((vx_m_s - 1.6 * scale).abs() < 1e-12);
        assert!((vy_m_s - 0.245 * scale).abs() < 1e-12);
        let td = s.touchdown();
        assert!((td.vx - 1.6).abs() < 1e-14);
        assert!((td.vy - 0.245).abs() < 1e-14);
        let apex = s.start_apex();
        assert!((apex.height - (s.alpha_rad.cos() + 0.5 * 0.245 * 0.245)).abs() < 1e-14);
        assert!((apex.speed - 1.6).abs() < 1e-14);
    }

    #[test]
    fn every_shipped_scenario_parses() {
        let mut names: Vec<String> = std::fs::read_dir(scenario_dir())
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            // The athletes' data for `hopsim paper` lives beside the scenarios.
            .filter(|p| p.file_name().is_some_and(|n| n != "athletes.toml"))
            .map(|p| {
                let s = Scenario::from_file(&p).unwrap_or_else(|e| panic!("{e}"));
                assert_eq!(s.source, p);
                s.name
            })
            .collect();
        names.sort();
        assert_eq!(
            names,
            ["long_distance", "mcmahon_cheng", "seyfarth2002", "sprinter"]
        );
    }

    #[test]
    fn sprinter_values() {
        let s = load("sprinter.toml");
        assert_eq!(s.body, Body::new(76.0, 1.08));
        assert_eq!(s.stiffness, Stiffness::Symmetric);
        assert_eq!(s.alpha_rad, 0.32);
        assert_eq!(
            s.start,
            StartState::Touchdown {
                vx_m_s: 9.54,
                vy_m_s: 0.67
            }
        );
        assert_eq!(s.steps, 20);
        let td = s.touchdown();
        let scale = (9.81f64 * 1.08).sqrt();
        assert!((td.vx - 9.54 / scale).abs() < 1e-14);
        assert!((td.vy - 0.67 / scale).abs() < 1e-14);
    }

    #[test]
    fn long_distance_values() {
        let s = load("long_distance.toml");
        assert_eq!(s.body, Body::new(48.0, 0.96));
        assert_eq!(s.stiffness, Stiffness::Symmetric);
        assert_eq!(s.alpha_rad, 0.24);
        assert_eq!(
            s.start,
            StartState::Touchdown {
                vx_m_s: 4.23,
                vy_m_s: 0.85
            }
        );
        assert_eq!(s.steps, 20);
    }

    #[test]
    fn mcmahon_cheng_values() {
        let s = load("mcmahon_cheng.toml");
        assert_eq!(s.body, Body::new(72.0, 1.0));
        assert_eq!(s.stiffness, Stiffness::Symmetric);
        assert_eq!(s.alpha_rad, 0.5);
        assert_eq!(s.steps, 20);
        let td = s.touchdown();
        assert!((td.vx - 1.60).abs() < 1e-14);
        assert!((td.vy - 0.245).abs() < 1e-14);
        assert_eq!(td.alpha, 0.5);
    }

    #[test]
    fn seyfarth_values_and_touchdown() {
        let s = load("seyfarth2002.toml");
        assert_eq!(s.body, Body::new(80.0, 1.0));
        assert_eq!(
            s.stiffness,
            Stiffness::Physical {
                k_n_per_m: 20_000.0
            }
        );
        assert!((s.dimensionless_stiffness().unwrap() - 25.484).abs() < 1e-3);
        assert_eq!(s.alpha_rad, 22f64.to_radians());
        assert_eq!(
            s.start,
            StartState::Apex {
                height_m: 1.0,
                speed_m_s: 5.0
            }
        );
        assert_eq!(s.steps, 24);

        let td = s.touchdown();
        let a = 22f64.to_radians();
        assert!((td.vx - 5.0 / 9.81f64.sqrt()).abs() < 1e-12);
        assert!((td.vy - (2.0 * (1.0 - a.cos())).sqrt()).abs() < 1e-12);
        assert!((td.alpha - a).abs() < 1e-15);
        let apex = s.start_apex();
        assert_eq!(apex.height, 1.0);
        assert!((apex.speed - 5.0 / 9.81f64.sqrt()).abs() < 1e-15);
        // Falling from the apex reaches exactly this touchdown.
        assert!((td.apex().height - 1.0).abs() < 1e-14);

        let g = s.stability.expect("stability table");
        assert_eq!(
            g.stiffness,
            StiffnessAxis::KknPerM(Range {
                from: 5.0,
                to: 50.0,
                count: 46
            })
        );
        assert_eq!(
            g.angle,
            AngleAxis::Alpha0Deg(Range {
                from: 50.0,
                to: 80.0,
                count: 31
            })
        );
        assert_eq!(g.steps, 24);
        assert_eq!(g.criterion, Criterion::Both);
        assert_eq!(g.cells(), 46 * 31);
        let ks = g.stiffness.dimensionless_values(&s.body);
        assert_eq!(ks.len(), 46);
        assert!((ks[15] - s.dimensionless_stiffness().unwrap()).abs() < 1e-12);
        let alphas = g.angle.alpha_values();
        assert_eq!(alphas[0], 40f64.to_radians());
        assert_eq!(alphas[30], 10f64.to_radians());
    }

    // ---- ranges ----

    #[test]
    fn ranges_have_exact_endpoints() {
        let r: Range = "5:50:46".parse().unwrap();
        let v = r.values();
        assert_eq!(v.len(), 46);
        assert_eq!(v[0], 5.0);
        assert_eq!(v[45], 50.0);
        assert!(v.iter().enumerate().all(|(i, x)| *x == 5.0 + i as f64));

        let r: Range = "0.1:0.7:7".parse().unwrap();
        let v = r.values();
        assert_eq!(v[0], 0.1);
        assert_eq!(v[6], 0.7);
        assert!(v.windows(2).all(|w| w[1] > w[0]));
        assert!((v[3] - 0.4).abs() < 1e-15);

        let r: Range = " 3 : 3 : 1 ".parse().unwrap();
        assert_eq!(r.values(), vec![3.0]);
        assert_eq!(r.to_string(), "3:3:1");
        let r: Range = "-1:1:2001".parse().unwrap();
        assert_eq!(r.values().len(), 2001);
        assert_eq!(r.values()[1000], 0.0);
    }

    #[test]
    fn bad_ranges_say_what_was_expected() {
        let cases = [
            ("5:50", "expected A:B:N with N >= 1, got '5:50'"),
            ("5:50:4:1", "got '5:50:4:1'"),
            ("", "expected A:B:N"),
            ("x:50:3", "'x' is not a number"),
            ("5:50:2.5", "'2.5' is not an integer"),
            ("5:50:-1", "'-1' is not an integer"),
            ("5:50:0", "N >= 1"),
            ("5:50:2002", "N <= 2001"),
            ("50:5:10", "A <= B"),
            ("inf:5:3", "finite A and B"),
            ("1:nan:3", "finite A and B"),
            ("5:5:3", "N = 1 when A == B"),
            ("5:50:1", "N >= 2 when A < B"),
        ];
        for (text, needle) in cases {
            let e = text.parse::<Range>().unwrap_err();
            assert!(e.contains(needle), "{text}: {e}");
            let e = parse_range("--k-kn", text).unwrap_err();
            assert!(e.starts_with("--k-kn: expected A:B:N"), "{text}: {e}");
        }
        assert_eq!(
            parse_range("--k-kn", "5:50").unwrap_err(),
            "--k-kn: expected A:B:N with N >= 1, got '5:50'"
        );
    }

    #[test]
    fn criterion_names_round_trip() {
        for &c in Criterion::ALL {
            assert_eq!(c.name().parse::<Criterion>(), Ok(c));
            let v: toml::Value = toml::Value::try_from(c).unwrap();
            assert_eq!(v.as_str(), Some(c.name()));
        }
        let e = "fixed_points".parse::<Criterion>().unwrap_err();
        assert!(
            e.to_string()
                .contains("expected steps, fixed-points or both"),
            "{e}"
        );
    }

    #[test]
    fn grid_constructor_checks_everything() {
        let r = |a, b, n| Range {
            from: a,
            to: b,
            count: n,
        };
        let ok = StabilityGrid::new(
            StiffnessAxis::K(r(5.0, 50.0, 10)),
            AngleAxis::AlphaRad(r(0.1, 0.6, 10)),
            24,
            Criterion::Steps,
        )
        .unwrap();
        assert_eq!(ok.cells(), 100);
        let big = StabilityGrid::new(
            StiffnessAxis::K(r(5.0, 50.0, 2001)),
            AngleAxis::AlphaRad(r(0.1, 0.6, 1000)),
            24,
            Criterion::Steps,
        )
        .unwrap_err();
        assert!(
            big.contains("at most 1000000 cells, got 2001 x 1000"),
            "{big}"
        );
        let e = StabilityGrid::new(
            StiffnessAxis::KknPerM(r(0.0, 50.0, 10)),
            AngleAxis::AlphaRad(r(0.1, 0.6, 10)),
            24,
            Criterion::Steps,
        )
        .unwrap_err();
        assert!(e.contains("stiffnesses > 0"), "{e}");
        let e = StabilityGrid::new(
            StiffnessAxis::K(r(5.0, 50.0, 10)),
            AngleAxis::AlphaRad(r(0.1, 1.6, 10)),
            24,
            Criterion::Steps,
        )
        .unwrap_err();
        assert!(e.contains("(0, pi/2)"), "{e}");
        let e = StabilityGrid::new(
            StiffnessAxis::K(r(5.0, 50.0, 10)),
            AngleAxis::Alpha0Deg(r(50.0, 80.0, 10)),
            0,
            Criterion::Steps,
        )
        .unwrap_err();
        assert!(e.contains("1..=10000"), "{e}");
    }

    // ---- errors ----

    #[test]
    fn unreadable_file() {
        let path = Path::new("/nonexistent/dir/missing.toml");
        let e = Scenario::from_file(path).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.starts_with("/nonexistent/dir/missing.toml: cannot read"),
            "{msg}"
        );
        assert!(msg.contains("No such file"), "{msg}");
        assert!(matches!(e, ScenarioError::Read { .. }));
    }

    #[test]
    fn syntax_error_keeps_line_and_column() {
        let text = format!("{BODY}[leg\nK = 3\n");
        let e = parse(&text).unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, ScenarioError::Syntax { .. }), "{msg}");
        assert!(msg.starts_with(FILE), "{msg}");
        assert!(msg.contains("line 4, column 5"), "{msg}");
        let e = parse("mass_kg = = 3\n").unwrap_err().to_string();
        assert!(e.contains("line 1"), "{e}");
    }

    #[test]
    fn unknown_keys_are_named_with_their_table() {
        let msg = assert_error(
            &doc(
                BODY,
                "[leg]\nK = 3\nalpha_rad = 0.3\nalpha = 0.3\n",
                START,
                "",
            ),
            "leg.alpha:",
            &[
                "unknown key",
                "expected one of",
                "`alpha_rad`",
                "line 8, column 1",
            ],
        );
        assert!(!msg.contains("unknown field"), "{msg}");
        assert_error(
            &doc(BODY, LEG, START, "[simulaton]\nsteps = 3\n"),
            "simulaton:",
            &["unknown key", "`simulation`"],
        );
        assert_error(
            &format!("colour = \"red\"\n{}", doc(BODY, LEG, START, "")),
            "colour:",
            &["unknown key", "line 1, column 1"],
        );
        assert_error(
            &doc(
                BODY,
                LEG,
                START,
                "[stability]\nK = \"1:2:2\"\nalpha_rad = \"0.1:0.2:2\"\nn = 3\n",
            ),
            "stability.n:",
            &["unknown key", "`criterion`"],
        );
        // Inline tables too.
        assert_error(
            &format!(
                "output = {{ plots = true, png = 1 }}\n{}",
                doc(BODY, LEG, START, "")
            ),
            "output.png:",
            &["unknown key"],
        );
    }

    #[test]
    fn missing_required_keys() {
        assert_error(
            &doc("", LEG, START, ""),
            "body:",
            &["missing", "expected a table [body]"],
        );
        assert_error(
            &doc(BODY, "", START, ""),
            "leg:",
            &["missing", "expected a table [leg]"],
        );
        assert_error(
            &doc(BODY, LEG, "", ""),
            "start:",
            &["missing", "expected a table [start]"],
        );
        assert_error(
            &doc("[body]\nleg_length_m = 1.0\n", LEG, START, ""),
            "body.mass_kg:",
            &["missing", "expected a positive finite number of kilograms"],
        );
        assert_error(
            &doc("[body]\nmass_kg = 1.0\n", LEG, START, ""),
            "body.leg_length_m:",
            &[
                "missing",
                "expected a positive finite leg rest length in metres",
            ],
        );
    }

    #[test]
    fn wrong_types_name_key_and_expectation() {
        assert_error(
            &doc(
                "[body]\nmass_kg = \"heavy\"\nleg_length_m = 1.0\n",
                LEG,
                START,
                "",
            ),
            "body.mass_kg:",
            &[
                "expected a positive finite number of kilograms",
                "got \"heavy\"",
                "line 2, column 11",
            ],
        );
        assert_error(
            &doc(BODY, LEG, START, "[simulation]\nsteps = 2.5\n"),
            "simulation.steps:",
            &[
                "expected an integer number of steps in 1..=100000",
                "got 2.5",
            ],
        );
        assert_error(
            &doc(BODY, LEG, START, "[simulation]\nsteps = -3\n"),
            "simulation.steps:",
            &["expected an integer number of steps", "got -3"],
        );
        assert_error(
            &doc(BODY, LEG, START, "[simulation]\ndynamics = \"euler\"\n"),
            "simulation.dynamics:",
            &[
                "expected one of \"numerical\", \"approximate\", \"geyer\"",
                "got \"euler\"",
            ],
        );
        assert_error(
            &doc(BODY, LEG, START, "[simulation]\nintegrator = \"rk4\"\n"),
            "simulation.integrator:",
            &["\"native\", \"ode_solvers\"", "got \"rk4\""],
        );
        assert_error(
            &doc(BODY, LEG, START, "[output]\nplots = \"yes\"\n"),
            "output.plots:",
            &["expected true or false"],
        );
        assert_error(
            &format!("name = 3\n{}", doc(BODY, LEG, START, "")),
            "name:",
            &["expected a string"],
        );
        assert_error(
            &format!("body = 3\n{LEG}\n{START}"),
            "body:",
            &["expected a table [body]"],
        );
        assert_error(
            &doc(BODY, "[leg]\nstiffness = 20\nalpha_rad = 0.3\n", START, ""),
            "leg.stiffness:",
            &["expected the string \"symmetric\""],
        );
        assert_error(
            &doc(
                BODY,
                LEG,
                START,
                "[stability]\nK = 5\nalpha_rad = \"0.1:0.2:2\"\n",
            ),
            "stability.K:",
            &["expected a range \"A:B:N\""],
        );
        assert_error(
            &doc(
                BODY,
                LEG,
                START,
                "[stability]\nK = \"1:2:2\"\nalpha_rad = \"0.1:0.2:2\"\ncriterion = \"all\"\n",
            ),
            "stability.criterion:",
            &["\"steps\", \"fixed-points\", \"both\"", "got \"all\""],
        );
    }

    #[test]
    fn body_values_must_be_positive_and_finite() {
        let cases = [
            ("mass_kg = -3\nleg_length_m = 1.0\n", "body.mass_kg: expected a positive finite number of kilograms, got -3"),
            ("mass_kg = 0\nleg_length_m = 1.0\n", "body.mass_kg: expected a positive finite number of kilograms, got 0"),
            ("mass_kg = inf\nleg_length_m = 1.0\n", "body.mass_kg: expected a positive finite number of kilograms, got inf"),
            ("mass_kg = nan\nleg_length_m = 1.0\n", "body.mass_kg: expected a positive finite number of kilograms, got NaN"),
            ("mass_kg = 70\nleg_length_m = -1.0\n", "body.leg_length_m: expected a positive finite leg rest length in metres, got -1"),
            ("mass_kg = 70\nleg_length_m = nan\n", "body.leg_length_m: expected a positive finite leg rest length"),
            ("mass_kg = 70\nleg_length_m = 1\ngravity_m_s2 = 0\n", "body.gravity_m_s2: expected a positive finite gravitational acceleration in m/s^2, got 0"),
            ("mass_kg = 70\nleg_length_m = 1\ngravity_m_s2 = -inf\n", "body.gravity_m_s2: expected a positive finite gravitational acceleration"),
        ];
        for (body, needle) in cases {
            let msg = assert_error(
                &doc(&format!("[body]\n{body}"), LEG, START, ""),
                "body.",
                &[needle],
            );
            assert!(msg.starts_with(&format!("{FILE}: body.")), "{msg}");
        }
    }

    #[test]
    fn stiffness_must_be_positive_finite_and_single() {
        for (leg, key, needle) in [
            (
                "k_kn_per_m = 0",
                "leg.k_kn_per_m:",
                "expected a positive finite stiffness in kN/m, got 0",
            ),
            ("k_kn_per_m = -5", "leg.k_kn_per_m:", "got -5"),
            ("k_kn_per_m = inf", "leg.k_kn_per_m:", "got inf"),
            (
                "K = nan",
                "leg.K:",
                "expected a positive finite dimensionless stiffness",
            ),
            ("K = -1", "leg.K:", "got -1"),
            (
                "stiffness = \"stiff\"",
                "leg.stiffness:",
                "expected the string \"symmetric\"",
            ),
        ] {
            assert_error(
                &doc(BODY, &format!("[leg]\n{leg}\nalpha_rad = 0.3\n"), START, ""),
                key,
                &[needle],
            );
        }
        assert_error(
            &doc(
                BODY,
                "[leg]\nk_kn_per_m = 20\nK = 25\nalpha_rad = 0.3\n",
                START,
                "",
            ),
            "leg:",
            &[
                "expected exactly one stiffness key",
                "got leg.k_kn_per_m, leg.K",
            ],
        );
        assert_error(
            &doc(
                BODY,
                "[leg]\nK = 25\nstiffness = \"symmetric\"\nalpha_rad = 0.3\n",
                START,
                "",
            ),
            "leg:",
            &["exactly one stiffness key", "got leg.K, leg.stiffness"],
        );
        assert_error(
            &doc(BODY, "[leg]\nalpha_rad = 0.3\n", START, ""),
            "leg:",
            &[
                "missing stiffness",
                "expected exactly one of leg.k_kn_per_m, leg.K, leg.stiffness",
            ],
        );
    }

    #[test]
    fn angles_must_be_in_range_and_single() {
        for (leg, key, needle) in [
            (
                "alpha_rad = 0",
                "leg.alpha_rad:",
                "expected an angle of attack from the vertical in radians, in (0, pi/2), got 0",
            ),
            ("alpha_rad = 1.6", "leg.alpha_rad:", "got 1.6"),
            ("alpha_rad = nan", "leg.alpha_rad:", "got NaN"),
            (
                "alpha_deg = 90",
                "leg.alpha_deg:",
                "from the vertical in degrees, in (0, 90), got 90",
            ),
            ("alpha_deg = -10", "leg.alpha_deg:", "got -10"),
            (
                "alpha0_deg = 0",
                "leg.alpha0_deg:",
                "from the horizontal in degrees, in (0, 90), got 0",
            ),
            ("alpha0_deg = 95", "leg.alpha0_deg:", "got 95"),
            ("alpha0_deg = inf", "leg.alpha0_deg:", "got inf"),
        ] {
            assert_error(
                &doc(BODY, &format!("[leg]\nK = 20\n{leg}\n"), START, ""),
                key,
                &[needle],
            );
        }
        assert_error(
            &doc(
                BODY,
                "[leg]\nK = 20\nalpha_rad = 0.3\nalpha0_deg = 70\n",
                START,
                "",
            ),
            "leg:",
            &[
                "exactly one angle of attack key",
                "got leg.alpha_rad, leg.alpha0_deg",
            ],
        );
        assert_error(
            &doc(BODY, "[leg]\nK = 20\n", START, ""),
            "leg:",
            &[
                "missing angle of attack",
                "leg.alpha_rad, leg.alpha_deg, leg.alpha0_deg",
            ],
        );
    }

    #[test]
    fn start_groups_must_be_complete_and_unmixed() {
        assert_error(
            &doc(BODY, LEG, "[start]\napex_height_m = 1.0\n", ""),
            "start.apex_speed_m_s:",
            &[
                "missing",
                "forward apex speed in m/s",
                "needs both start.apex_height_m and start.apex_speed_m_s",
            ],
        );
        assert_error(
            &doc(BODY, LEG, "[start]\ntouchdown_vy_m_s = 1.0\n", ""),
            "start.touchdown_vx_m_s:",
            &["missing", "forward touchdown speed in m/s"],
        );
        assert_error(
            &doc(BODY, LEG, "[start]\ntouchdown_vx_froude = 1.0\n", ""),
            "start.touchdown_vy_froude:",
            &["missing", "sqrt(g l0)"],
        );
        assert_error(
            &doc(
                BODY,
                LEG,
                "[start]\napex_height_m = 1.0\napex_speed_m_s = 5\ntouchdown_vx_m_s = 3\n",
                "",
            ),
            "start:",
            &[
                "exactly one start group",
                "start.apex_height_m, start.apex_speed_m_s, start.touchdown_vx_m_s",
            ],
        );
        assert_error(
            &doc(
                BODY,
                LEG,
                "[start]\ntouchdown_vx_m_s = 3\ntouchdown_vy_froude = 0.2\n",
                "",
            ),
            "start:",
            &[
                "several groups",
                "start.touchdown_vx_m_s, start.touchdown_vy_froude",
            ],
        );
        assert_error(
            &doc(BODY, LEG, "[start]\n", ""),
            "start:",
            &[
                "missing start state",
                "exactly one group of start.apex_height_m + start.apex_speed_m_s",
            ],
        );
    }

    #[test]
    fn apex_must_be_above_touchdown_height() {
        // l0 = 1 m, alpha = 22 deg: touchdown height cos(22 deg) = 0.927... m.
        let td = 22f64.to_radians().cos();
        for h in ["0.9", "0.5", "-1", "nan"] {
            let start = format!("[start]\napex_height_m = {h}\napex_speed_m_s = 5\n");
            assert_error(
                &doc(BODY, LEG, &start, ""),
                "start.apex_height_m:",
                &[
                    "above the touchdown height l0 cos(alpha)",
                    &format!("= {td} m"),
                    &format!("got {} m", h.parse::<f64>().unwrap()),
                ],
            );
        }
        // Exactly at the touchdown height is rejected too.
        let start = format!("[start]\napex_height_m = {td:?}\napex_speed_m_s = 5\n");
        assert_error(
            &doc(BODY, LEG, &start, ""),
            "start.apex_height_m:",
            &["got"],
        );
        // The leg length scales the touchdown height.
        let body = "[body]\nmass_kg = 80\nleg_length_m = 2.0\n";
        assert_error(
            &doc(body, LEG, START, ""),
            "start.apex_height_m:",
            &[&format!("= {} m", 2.0 * td), "got 1 m"],
        );
    }

    #[test]
    fn speeds_must_be_positive() {
        for (start, key) in [
            (
                "apex_height_m = 1.0\napex_speed_m_s = 0",
                "start.apex_speed_m_s:",
            ),
            (
                "apex_height_m = 1.0\napex_speed_m_s = -5",
                "start.apex_speed_m_s:",
            ),
            (
                "touchdown_vx_m_s = -1\ntouchdown_vy_m_s = 1",
                "start.touchdown_vx_m_s:",
            ),
            (
                "touchdown_vx_m_s = 1\ntouchdown_vy_m_s = 0",
                "start.touchdown_vy_m_s:",
            ),
            (
                "touchdown_vx_m_s = 1\ntouchdown_vy_m_s = inf",
                "start.touchdown_vy_m_s:",
            ),
            (
                "touchdown_vx_froude = 0\ntouchdown_vy_froude = 1",
                "start.touchdown_vx_froude:",
            ),
            (
                "touchdown_vx_froude = 1\ntouchdown_vy_froude = -0.2",
                "start.touchdown_vy_froude:",
            ),
        ] {
            assert_error(
                &doc(BODY, LEG, &format!("[start]\n{start}\n"), ""),
                key,
                &["expected a positive finite", "speed"],
            );
        }
    }

    #[test]
    fn simulation_and_output_limits() {
        for (extra, key, needle) in [
            (
                "[simulation]\nsteps = 0",
                "simulation.steps:",
                "in 1..=100000, got 0",
            ),
            (
                "[simulation]\nsteps = 100001",
                "simulation.steps:",
                "got 100001",
            ),
            (
                "[simulation]\nrtol = 0",
                "simulation.rtol:",
                "> 0 and < 1e-2, got 0",
            ),
            ("[simulation]\nrtol = 0.01", "simulation.rtol:", "got 0.01"),
            ("[simulation]\natol = nan", "simulation.atol:", "got NaN"),
            (
                "[simulation]\nmax_stance_time = -1",
                "simulation.max_stance_time:",
                "positive finite",
            ),
            (
                "[simulation]\nmax_stance_time = inf",
                "simulation.max_stance_time:",
                "got inf",
            ),
            (
                "[output]\nsample_rate_hz = 0",
                "output.sample_rate_hz:",
                "> 0 and <= 1e6, got 0",
            ),
            (
                "[output]\nsample_rate_hz = 2e6",
                "output.sample_rate_hz:",
                "got 2000000",
            ),
            (
                "[output]\nsample_rate_hz = nan",
                "output.sample_rate_hz:",
                "got NaN",
            ),
        ] {
            assert_error(&doc(BODY, LEG, START, extra), key, &[needle]);
        }
        let s = parse(&doc(BODY, LEG, START, "[simulation]\nsteps = 100000\n")).unwrap();
        assert_eq!(s.steps, 100_000);
        let s = parse(&doc(BODY, LEG, START, "[output]\nsample_rate_hz = 1e6\n")).unwrap();
        assert_eq!(s.sample_rate_hz, 1e6);
    }

    #[test]
    fn stability_table_errors() {
        let table = |body: &str| doc(BODY, LEG, START, &format!("[stability]\n{body}\n"));
        for (body, key, needles) in [
            (
                "k_kn_per_m = \"5:50\"\nalpha0_deg = \"50:80:31\"",
                "stability.k_kn_per_m:",
                &[
                    "expected A:B:N with N >= 1, got '5:50'",
                    "stiffnesses in kN/m",
                ][..],
            ),
            (
                "k_kn_per_m = \"50:5:10\"\nalpha0_deg = \"50:80:31\"",
                "stability.k_kn_per_m:",
                &["A <= B"][..],
            ),
            (
                "K = \"0:50:10\"\nalpha_rad = \"0.1:0.5:5\"",
                "stability.K:",
                &["expected stiffnesses > 0"][..],
            ),
            (
                "K = \"5:50:10\"\nalpha_rad = \"0.1:1.7:5\"",
                "stability.alpha_rad:",
                &["(0, pi/2) radians"][..],
            ),
            (
                "K = \"5:50:10\"\nalpha0_deg = \"50:90:5\"",
                "stability.alpha0_deg:",
                &["(0, 90) degrees"][..],
            ),
            (
                "K = \"5:50:10\"\nalpha0_deg = \"50:80:nan\"",
                "stability.alpha0_deg:",
                &["'nan' is not an integer"][..],
            ),
            (
                "K = \"5:50:10\"\nk_kn_per_m = \"5:50:10\"\nalpha0_deg = \"50:80:5\"",
                "stability:",
                &[
                    "exactly one stiffness axis key",
                    "stability.k_kn_per_m, stability.K",
                ][..],
            ),
            (
                "alpha0_deg = \"50:80:5\"",
                "stability:",
                &[
                    "missing stiffness axis",
                    "stability.k_kn_per_m, stability.K",
                ][..],
            ),
            (
                "K = \"5:50:10\"",
                "stability:",
                &[
                    "missing angle axis",
                    "stability.alpha0_deg, stability.alpha_rad",
                ][..],
            ),
            (
                "K = \"5:50:10\"\nalpha0_deg = \"50:80:5\"\nalpha_rad = \"0.1:0.5:5\"",
                "stability:",
                &["exactly one angle axis key"][..],
            ),
            (
                "K = \"5:50:10\"\nalpha0_deg = \"50:80:5\"\nsteps = 0",
                "stability.steps:",
                &["in 1..=10000, got 0"][..],
            ),
            (
                "K = \"5:50:10\"\nalpha0_deg = \"50:80:5\"\nsteps = 10001",
                "stability.steps:",
                &["got 10001"][..],
            ),
            (
                "K = \"5:50:2001\"\nalpha0_deg = \"50:80:501\"",
                "stability:",
                &["expected a grid of at most 1000000 cells, got 2001 x 501 = 1002501"][..],
            ),
        ] {
            assert_error(&table(body), key, needles);
        }
        let s = parse(&table(
            "K = \"5:50:2000\"\nalpha_rad = \"0.1:0.5:500\"\ncriterion = \"fixed-points\"",
        ))
        .unwrap();
        let g = s.stability.unwrap();
        assert_eq!(g.cells(), MAX_GRID_CELLS);
        assert_eq!(g.criterion, Criterion::FixedPoints);
        assert_eq!(g.steps, 24);
    }

    #[test]
    fn name_defaults_to_file_stem() {
        let s =
            Scenario::from_str(&doc(BODY, LEG, START, ""), Path::new("a/b/my_run.toml")).unwrap();
        assert_eq!(s.name, "my_run");
    }
}
