//! The shape of a scenario file: one struct per TOML table, one field per key, each value
//! already checked by its type. What each key means, its unit, range and default are in
//! [`super::KEYS`]; the rules that tie several keys together are checked when the file becomes
//! a [`super::Scenario`] ([`ScenarioFile::into_scenario`]).
//!
//! Every field is optional in the type, required ones included, so that a missing key is
//! reported with what it should hold rather than as a bare deserialisation error.

use super::grid::{
    Alpha0DegRange, AlphaRadRange, Criterion, HeightMRange, KRange, KnPerMRange, SRange,
    SignedAlphaDegRange, SpeedMSRange,
};
use super::values::{
    AngleDeg, AngleRad, Finite, NonNegative, Positive, SampleRate, StabilitySteps, Steps,
    Symmetric, Tolerance,
};
use hopsim_analysis::apex::viability::FailureSet;
use hopsim_core::integrate::Backend;
use hopsim_core::leg::PolicyKind;
use hopsim_core::stance::Dynamics;
use hopsim_core::stance::LawKind;
use serde::Deserialize;

/// A whole scenario file.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// `name`.
    pub name: Option<String>,
    /// `description`.
    pub description: Option<String>,
    /// `[body]` (required).
    pub body: Option<BodyTable>,
    /// `[leg]` (required).
    pub leg: Option<LegTable>,
    /// `[start]` (required).
    pub start: Option<StartTable>,
    /// `[simulation]`.
    pub simulation: Option<SimulationTable>,
    /// `[output]`.
    pub output: Option<OutputTable>,
    /// `[stability]`.
    pub stability: Option<StabilityTable>,
    /// `[viability]`.
    pub viability: Option<ViabilityTable>,
    /// `[terrain]`.
    pub terrain: Option<TerrainTable>,
}

/// `[body]`: the runner.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyTable {
    /// `body.mass_kg` (required).
    pub mass_kg: Option<Positive>,
    /// `body.leg_length_m` (required).
    pub leg_length_m: Option<Positive>,
    /// `body.gravity_m_s2`.
    pub gravity_m_s2: Option<Positive>,
}

/// `[leg]`: exactly one stiffness key and exactly one angle-of-attack key.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LegTable {
    /// `leg.k_kn_per_m`.
    pub k_kn_per_m: Option<Positive>,
    /// `leg.K`.
    #[serde(rename = "K")]
    pub big_k: Option<Positive>,
    /// `leg.stiffness`.
    pub stiffness: Option<Symmetric>,
    /// `leg.alpha_rad`.
    pub alpha_rad: Option<AngleRad>,
    /// `leg.alpha_deg`.
    pub alpha_deg: Option<AngleDeg>,
    /// `leg.alpha0_deg`.
    pub alpha0_deg: Option<AngleDeg>,
    /// `leg.policy`.
    pub policy: Option<PolicyKind>,
    /// `leg.retraction_deg_s`.
    pub retraction_deg_s: Option<Finite>,
    /// `leg.target_apex_height_m`.
    pub target_apex_height_m: Option<Positive>,
    /// `leg.law`.
    pub law: Option<LawKind>,
    /// `leg.knee_rest_deg`.
    pub knee_rest_deg: Option<Finite>,
    /// `leg.force_table`: `[[compression_m, force_n], ...]`.
    pub force_table: Option<Vec<[Finite; 2]>>,
    /// `leg.actuator_fraction`.
    pub actuator_fraction: Option<Finite>,
    /// `leg.damping_s`.
    pub damping_s: Option<Positive>,
    /// `[leg.nominal]`.
    pub nominal: Option<NominalTable>,
    /// `leg.damping_n_s_per_m`.
    pub damping_n_s_per_m: Option<Finite>,
    /// `leg.thrust_m`.
    pub thrust_m: Option<Finite>,
}

/// `[leg.nominal]`: the nominal gait of the damper-actuator leg (each key defaults to the
/// start apex's).
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NominalTable {
    /// `leg.nominal.apex_height_m`.
    pub apex_height_m: Option<Positive>,
    /// `leg.nominal.apex_speed_m_s`.
    pub apex_speed_m_s: Option<Positive>,
}

/// `[start]`: exactly one group of two keys.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartTable {
    /// `start.apex_height_m` (its bound, the touchdown height, depends on `[body]` and `[leg]`).
    pub apex_height_m: Option<f64>,
    /// `start.apex_speed_m_s`.
    pub apex_speed_m_s: Option<Positive>,
    /// `start.touchdown_vx_m_s`.
    pub touchdown_vx_m_s: Option<Positive>,
    /// `start.touchdown_vy_m_s`.
    pub touchdown_vy_m_s: Option<Positive>,
    /// `start.touchdown_vx_froude`.
    pub touchdown_vx_froude: Option<Positive>,
    /// `start.touchdown_vy_froude`.
    pub touchdown_vy_froude: Option<Positive>,
    /// `start.vlo_height_m` (the bipedal model).
    pub vlo_height_m: Option<Positive>,
    /// `start.vlo_speed_m_s` (the bipedal model).
    pub vlo_speed_m_s: Option<Positive>,
}

/// `[simulation]`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationTable {
    /// `simulation.steps`.
    pub steps: Option<Steps>,
    /// `simulation.model`.
    pub model: Option<hopsim_core::bipedal::ModelKind>,
    /// `simulation.dynamics`.
    pub dynamics: Option<Dynamics>,
    /// `simulation.integrator`.
    pub integrator: Option<Backend>,
    /// `simulation.rtol`.
    pub rtol: Option<Tolerance>,
    /// `simulation.atol`.
    pub atol: Option<Tolerance>,
    /// `simulation.max_stance_time`.
    pub max_stance_time: Option<Positive>,
}

/// `[output]`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputTable {
    /// `output.sample_rate_hz`.
    pub sample_rate_hz: Option<SampleRate>,
    /// `output.plots`.
    pub plots: Option<bool>,
    /// `output.trajectory`.
    pub trajectory: Option<bool>,
}

/// `[stability]`: exactly one stiffness axis and exactly one angle axis.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StabilityTable {
    /// `stability.k_kn_per_m`.
    pub k_kn_per_m: Option<KnPerMRange>,
    /// `stability.K`.
    #[serde(rename = "K")]
    pub big_k: Option<KRange>,
    /// `stability.alpha0_deg`.
    pub alpha0_deg: Option<Alpha0DegRange>,
    /// `stability.alpha_rad`.
    pub alpha_rad: Option<AlphaRadRange>,
    /// `stability.steps`.
    pub steps: Option<StabilitySteps>,
    /// `stability.criterion`.
    pub criterion: Option<Criterion>,
}

/// `[viability]`: the grid of `hopsim viability`, both axes required.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ViabilityTable {
    /// `viability.s`.
    pub s: Option<SRange>,
    /// `viability.alpha_deg`.
    pub alpha_deg: Option<SignedAlphaDegRange>,
    /// `viability.failure_set`.
    pub failure_set: Option<FailureSet>,
    /// `viability.heights_m`.
    pub heights_m: Option<HeightMRange>,
    /// `viability.speeds_m_s`.
    pub speeds_m_s: Option<SpeedMSRange>,
    /// `viability.sweep`.
    pub sweep: Option<String>,
}

/// `[terrain]`: exactly one of a profile and a random sequence.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainTable {
    /// `terrain.profile`.
    pub profile: Option<Vec<Finite>>,
    /// `terrain.random`.
    pub random: Option<RandomTerrainTable>,
}

/// `terrain.random = { std_m, seed }`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomTerrainTable {
    /// `terrain.random.std_m`.
    pub std_m: Option<NonNegative>,
    /// `terrain.random.seed`.
    pub seed: Option<u64>,
}
