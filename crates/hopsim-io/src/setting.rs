//! A scenario resolved into the model: the numerical stance settings it asks for, its
//! stiffness (solving the boundary-value problem for `stiffness = "symmetric"` with the chosen
//! dynamics), its run, the apex map it defines and the axes of its stability grid.

use crate::scenario::{
    AngleAxis, LegControl, Scenario, StabilityGrid, StartState, Stiffness, StiffnessAxis,
};
use hopsim_analysis::apex::{ApexMap, Grid, Measure, SweepResult};
use hopsim_core::bvp::{self, BvpError};
use hopsim_core::leg::LegPolicy;
use hopsim_core::model::Apex;
use hopsim_core::model::{alpha0_deg_from_vertical, Body, Leg};
use hopsim_core::report::{RunSummary, SampleSi, SummaryContext};
use hopsim_core::sim::{self, Run, RunOptions, SampleSink};
use hopsim_core::stance::{Dynamics, NumericalStance, Stance, StanceSettings};
use hopsim_core::table::{Table, Value};
use hopsim_core::terrain::Terrain;
use std::path::PathBuf;

/// Why a scenario cannot be turned into a model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SettingError {
    /// `leg.stiffness = "symmetric"` and the boundary-value problem has no solution.
    #[error("{}: leg.stiffness = \"symmetric\": {source}", file.display())]
    Symmetric {
        /// The scenario file.
        file: PathBuf,
        /// Why the boundary-value problem failed.
        source: BvpError,
    },
    /// A closed-form stance with a leg force law other than the linear spring.
    #[error("{}: leg.law = \"{law}\" with dynamics \"{dynamics}\": the closed-form stances are derived for the linear leg only; use a dynamics that integrates the leg's force ({integrating})", file.display())]
    LawNeedsIntegration {
        /// The scenario file.
        file: PathBuf,
        /// The scenario's law.
        law: &'static str,
        /// The dynamics asked for.
        dynamics: &'static str,
        /// The dynamics that integrate, quoted.
        integrating: String,
    },
    /// A bipedal scenario where the one-leg model's setting is asked for.
    #[error("{}: simulation.model = \"bipedal\": this is the one-leg model's (its apex map, its runs); the bipedal model has its own runs and analyses on its Poincare sections (hopsim::bipedal)", file.display())]
    Bipedal {
        /// The scenario file.
        file: PathBuf,
    },
}

/// Refuses a bipedal scenario where the one-leg model is set up.
fn one_leg(s: &Scenario) -> Result<(), SettingError> {
    if s.model == hopsim_core::bipedal::ModelKind::Bipedal {
        return Err(SettingError::Bipedal {
            file: s.source.clone(),
        });
    }
    Ok(())
}

/// Whether the model of `dynamics` applies to the scenario's leg: a closed form only to the
/// linear spring.
pub fn check_law(s: &Scenario, dynamics: Dynamics) -> Result<(), SettingError> {
    if s.law.is_linear() || dynamics.integrates() {
        return Ok(());
    }
    Err(SettingError::LawNeedsIntegration {
        file: s.source.clone(),
        law: s.law.name(),
        dynamics: dynamics.name(),
        integrating: Dynamics::integrating_quoted(),
    })
}

/// The numerical stance settings a scenario asks for (tolerances, integrator, stance bound)
/// with its leg force law.
pub fn numerical_stance(s: &Scenario) -> NumericalStance {
    NumericalStance {
        tolerances: s.tolerances,
        backend: s.integrator,
        max_duration: s.max_stance_time,
        locate_max_compression: true,
        law: s.law,
    }
}

/// The settings of every stance model that a scenario asks for.
pub fn stance_settings(s: &Scenario) -> StanceSettings {
    StanceSettings {
        integration: numerical_stance(s),
    }
}

/// The stance model of `dynamics` with the scenario's settings.
pub fn stance(s: &Scenario, dynamics: Dynamics) -> Stance {
    Stance::with_settings(dynamics, &stance_settings(s))
}

/// The dimensionless stiffness of a scenario and where it came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResolvedStiffness {
    /// Dimensionless stiffness `K`.
    pub k: f64,
    /// `given`, or `symmetric (K* of the start state)`.
    pub source: &'static str,
}

/// The scenario's stiffness; `symmetric` solves the boundary-value problem for the start
/// state with the model of `dynamics` (each model has its own symmetric stiffness).
pub fn resolve_stiffness(
    s: &Scenario,
    dynamics: Dynamics,
) -> Result<ResolvedStiffness, SettingError> {
    check_law(s, dynamics)?;
    let given = |k| Ok(ResolvedStiffness { k, source: "given" });
    match s.stiffness {
        Stiffness::Physical { k_n_per_m } => given(s.body.dimensionless_stiffness(k_n_per_m)),
        Stiffness::Dimensionless(k) => given(k),
        Stiffness::Symmetric => {
            let sol = bvp::solve(&s.touchdown(), &stance(s, dynamics)).map_err(|source| {
                SettingError::Symmetric {
                    file: s.source.clone(),
                    source,
                }
            })?;
            Ok(ResolvedStiffness {
                k: sol.k_star,
                source: "symmetric (K* of the start state)",
            })
        }
    }
}

/// Everything a run of a scenario computes.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The scenario.
    pub scenario: Scenario,
    /// The run (dimensionless).
    pub run: Run,
    /// Its SI summary (`summary.json`; its `steps` are the rows of `steps.csv`).
    pub summary: RunSummary,
}

impl Outcome {
    /// The trajectory in SI units (the rows of `trajectory.csv`).
    pub fn trajectory_si(&self) -> Vec<SampleSi> {
        let body = &self.scenario.body;
        self.run
            .trajectory
            .iter()
            .map(|p| SampleSi::new(p, body))
            .collect()
    }
}

/// Simulates a scenario with its dynamics or `dynamics` (no I/O).
///
/// ```
/// use hopsim_io::scenario::Scenario;
/// let text = r#"
/// [body]
/// mass_kg = 80.0
/// leg_length_m = 1.0
/// [leg]
/// k_kn_per_m = 20.0
/// alpha0_deg = 68.0
/// [start]
/// apex_height_m = 1.0
/// apex_speed_m_s = 5.0
/// "#;
/// let s = Scenario::from_str(text, "seyfarth.toml".as_ref()).unwrap();
/// let out = hopsim_io::setting::simulate(s, None).unwrap();
/// assert_eq!(out.summary.outcome, "completed");
/// assert!((out.summary.steps.last().unwrap().apex_height_m - 0.9403).abs() < 1e-3);
/// ```
pub fn simulate(s: Scenario, dynamics: Option<Dynamics>) -> Result<Outcome, SettingError> {
    Ok(Simulation::new(s, dynamics)?.run())
}

/// A scenario's run resolved into the model (its stiffness, stance model, leg-placement policy,
/// terrain and sampling) but not yet run: [`Simulation::run`] holds the trajectory in memory (as
/// [`simulate`]), [`Simulation::run_into`] hands each sample to a [`SampleSink`] as it is
/// produced, e.g. to write it to a file in bounded memory.
#[derive(Debug, Clone)]
pub struct Simulation {
    scenario: Scenario,
    dynamics: Dynamics,
    stiffness_source: &'static str,
    model: Stance,
    leg: Leg,
    start: Apex,
    policy: LegPolicy,
    terrain: Terrain,
    opts: RunOptions,
}

impl Simulation {
    /// Resolves the scenario with its dynamics or `dynamics` (the symmetric stiffness is solved
    /// here, so that a setting without one fails before anything is run).
    pub fn new(s: Scenario, dynamics: Option<Dynamics>) -> Result<Simulation, SettingError> {
        one_leg(&s)?;
        let dynamics = dynamics.unwrap_or(s.dynamics);
        let ResolvedStiffness { k, source } = resolve_stiffness(&s, dynamics)?;
        let model = stance(&s, dynamics);
        let leg = Leg {
            k,
            alpha: s.alpha_rad,
        };
        let start = s.start_apex();
        let policy = s.leg_policy();
        // A touchdown start puts t = 0 at that touchdown (the first one of the policy).
        let start_time = match s.start {
            StartState::Apex { .. } | StartState::Vlo { .. } => 0.0,
            StartState::Touchdown { .. } => -ApexMap::with_model_as_given(model, leg, 0.0)
                .with_policy(policy)
                .place(&start)
                .map_or(0.0, |p| p.touchdown.vy),
        };
        let opts = RunOptions {
            steps: s.steps,
            sample_interval: s
                .trajectory
                .then(|| 1.0 / (s.sample_rate_hz * s.body.time_scale())),
            start_time,
        };
        let terrain = s.terrain_dimensionless();
        Ok(Simulation {
            scenario: s,
            dynamics,
            stiffness_source: source,
            model,
            leg,
            start,
            policy,
            terrain,
            opts,
        })
    }

    /// The scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The stance dynamics of the run.
    pub fn dynamics(&self) -> Dynamics {
        self.dynamics
    }

    /// Runs the scenario, holding its trajectory in the outcome.
    pub fn run(self) -> Outcome {
        let mut trajectory = Vec::new();
        match self.run_into(&mut trajectory) {
            Ok(mut out) => {
                out.run.trajectory = trajectory;
                out
            }
            Err(never) => match never {},
        }
    }

    /// Runs the scenario, handing every trajectory sample (dimensionless; see
    /// [`SampleSi::new`] for SI units) to `sink` as it is produced; the outcome's trajectory is
    /// empty. The sink's error, if it refuses a sample, ends the run.
    pub fn run_into<S: SampleSink>(self, sink: &mut S) -> Result<Outcome, S::Error> {
        let Simulation {
            scenario: s,
            dynamics,
            stiffness_source,
            model,
            leg,
            start,
            policy,
            terrain,
            opts,
        } = self;
        let run = sim::simulate_into(&model, leg, policy, &terrain, start, &opts, sink)?;
        let (retraction_deg_s, target_apex_height_m) = match s.leg_control {
            LegControl::Fixed => (None, None),
            LegControl::Retraction { retraction_deg_s } => (Some(retraction_deg_s), None),
            LegControl::Deadbeat {
                target_apex_height_m,
            } => (None, Some(target_apex_height_m)),
        };
        let summary = RunSummary::new(
            &run,
            &SummaryContext {
                scenario: &s.name,
                dynamics: dynamics.name(),
                integrator: if dynamics.integrates() {
                    s.integrator.name()
                } else {
                    "closed form"
                },
                stiffness_source,
                steps_requested: s.steps,
                body: &s.body,
                leg_policy: policy.kind().name(),
                retraction_deg_s,
                target_apex_height_m,
                leg_law: s.law.describe_for(&s.body),
            },
        );
        Ok(Outcome {
            scenario: s,
            run,
            summary,
        })
    }
}

/// The apex map a scenario defines for one dynamics: its stiffness, angle and the system
/// energy of its start apex (dimensionless).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapSetting {
    /// The stance dynamics.
    pub dynamics: Dynamics,
    /// Dimensionless stiffness `K`.
    pub k: f64,
    /// Where `k` came from (see [`ResolvedStiffness::source`]).
    pub stiffness_source: &'static str,
    /// Angle of attack from the vertical, rad.
    pub alpha: f64,
    /// System energy `e` of the start apex.
    pub energy: f64,
    /// The leg-placement policy.
    pub policy: LegPolicy,
}

impl MapSetting {
    /// Resolves the stiffness as a run does (including `symmetric`).
    pub fn of(s: &Scenario, dynamics: Dynamics) -> Result<MapSetting, SettingError> {
        one_leg(s)?;
        let r = resolve_stiffness(s, dynamics)?;
        Ok(MapSetting {
            dynamics,
            k: r.k,
            stiffness_source: r.source,
            alpha: s.alpha_rad,
            energy: s.start_apex().energy(),
            policy: s.leg_policy(),
        })
    }

    /// The leg.
    pub fn leg(&self) -> Leg {
        Leg {
            k: self.k,
            alpha: self.alpha,
        }
    }

    /// The apex map, with the scenario's numerical settings and leg-placement policy.
    pub fn apex_map(&self, s: &Scenario) -> ApexMap<Stance> {
        ApexMap::new(stance(s, self.dynamics), self.leg(), self.energy).with_policy(self.policy)
    }
}

/// The axes of a stability grid in the units the grid was given in, with their conversions
/// (stiffness in kN/m and dimensionless, angle from the horizontal in degrees and from the
/// vertical in radians).
#[derive(Debug, Clone, PartialEq)]
pub struct Axes {
    /// Stiffness values in their own unit (kN/m or K).
    pub k_axis: Vec<f64>,
    /// Dimensionless stiffnesses `K`.
    pub k_values: Vec<f64>,
    /// Stiffnesses in kN/m.
    pub k_kn: Vec<f64>,
    /// Angle values in their own unit (alpha0 deg or alpha rad).
    pub a_axis: Vec<f64>,
    /// Angles from the vertical, rad.
    pub alpha_values: Vec<f64>,
    /// Angles from the horizontal, deg.
    pub alpha0_deg: Vec<f64>,
    /// Whether the stiffness and the angle axes were given in physical units.
    pub physical: (bool, bool),
    /// A retraction-rate axis in place of the stiffness axis: the rates `omega_R` in deg/s
    /// (then `k_axis` holds them, and `k_values` the one stiffness in every column).
    pub retraction_deg_s: Option<Vec<f64>>,
}

impl Axes {
    /// The axes of `g` for the runner `body`.
    pub fn new(g: &StabilityGrid, body: &Body) -> Axes {
        let k_axis = g.stiffness.range().values();
        let k_values = g.stiffness.dimensionless_values(body);
        let k_kn = match g.stiffness {
            StiffnessAxis::KknPerM(_) => k_axis.clone(),
            StiffnessAxis::K(_) => k_values
                .iter()
                .map(|&k| body.physical_stiffness(k) / 1000.0)
                .collect(),
        };
        let a_axis = g.angle.range().values();
        let alpha_values = g.angle.alpha_values();
        let alpha0_deg = match g.angle {
            AngleAxis::Alpha0Deg(_) => a_axis.clone(),
            AngleAxis::AlphaRad(_) => alpha_values
                .iter()
                .map(|&a| alpha0_deg_from_vertical(a))
                .collect(),
        };
        Axes {
            k_axis,
            k_values,
            k_kn,
            a_axis,
            alpha_values,
            alpha0_deg,
            physical: (
                matches!(g.stiffness, StiffnessAxis::KknPerM(_)),
                matches!(g.angle, AngleAxis::Alpha0Deg(_)),
            ),
            retraction_deg_s: None,
        }
    }

    /// The same angle axis with the retraction rates `rates_deg_s` (deg/s) in place of the
    /// stiffness axis, at the one dimensionless stiffness `k`.
    pub fn with_retraction(&self, rates_deg_s: Vec<f64>, k: f64, body: &Body) -> Axes {
        let n = rates_deg_s.len();
        Axes {
            k_axis: rates_deg_s.clone(),
            k_values: vec![k; n],
            k_kn: vec![body.physical_stiffness(k) / 1000.0; n],
            retraction_deg_s: Some(rates_deg_s),
            ..self.clone()
        }
    }

    /// The leg-placement policy of each column: the retraction at each rate of a retraction
    /// axis, else `policy` in every column.
    pub fn column_policies(&self, policy: LegPolicy, body: &Body) -> Vec<LegPolicy> {
        match &self.retraction_deg_s {
            Some(rates) => rates
                .iter()
                .map(|r| LegPolicy::Retraction {
                    rate: r.to_radians() * body.time_scale(),
                })
                .collect(),
            None => vec![policy; self.k_values.len()],
        }
    }

    /// The dimensionless sweep grid.
    pub fn grid(&self) -> Grid {
        Grid::new(self.k_values.clone(), self.alpha_values.clone())
    }

    /// The stiffness axis label.
    pub fn x_label(&self) -> &'static str {
        if self.retraction_deg_s.is_some() {
            "swing-leg retraction rate omega_R (deg/s)"
        } else if self.physical.0 {
            "leg stiffness k (kN/m)"
        } else {
            "dimensionless stiffness K = k l0 / (m g)"
        }
    }

    /// The angle axis label.
    pub fn y_label(&self) -> &'static str {
        if self.retraction_deg_s.is_some() {
            if self.physical.1 {
                "angle of attack at the apex alpha_R (deg, from horizontal)"
            } else {
                "angle of attack at the apex (rad, from vertical)"
            }
        } else if self.physical.1 {
            "angle of attack alpha0 (deg, from horizontal)"
        } else {
            "angle of attack alpha (rad, from vertical)"
        }
    }

    /// The table of a sweep of this grid: `k_kn_per_m`, `K`, `alpha0_deg`, `alpha_rad`, the
    /// measure's columns, and `in_stable_region` (the measure's rule); with a retraction axis
    /// also `retraction_deg_s`, last.
    pub fn sweep_table<X: Measure>(
        &self,
        r: &SweepResult<X::Output>,
        measure: &X,
        body: &Body,
    ) -> Table {
        let nk = self.k_values.len();
        let mut t = Table::new(
            ["k_kn_per_m", "K", "alpha0_deg", "alpha_rad"]
                .into_iter()
                .chain(measure.columns())
                .chain(["in_stable_region"])
                .chain(self.retraction_deg_s.as_ref().map(|_| "retraction_deg_s")),
        );
        for (i, cell) in r.cells.iter().enumerate() {
            let (ia, ik) = (i / nk, i % nk);
            let mut row: Vec<Value> = vec![
                self.k_kn[ik].into(),
                self.k_values[ik].into(),
                self.alpha0_deg[ia].into(),
                self.alpha_values[ia].into(),
            ];
            measure.values(&cell.output, body, &mut row);
            row.push(measure.stable(&cell.output).unwrap_or(false).into());
            if let Some(rates) = &self.retraction_deg_s {
                row.push(rates[ik].into());
            }
            t.rows.push(row);
        }
        t
    }
}
