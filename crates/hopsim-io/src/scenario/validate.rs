//! The rules that tie several keys together: required keys, "exactly one of", start groups,
//! the apex above the touchdown height, the name as a folder name and the size of the stability
//! grid. Single values were checked by their types when the file was read.

use super::error::{Location, Problem, ScenarioError};
use super::file::{
    LegTable, ScenarioFile, StabilityTable, StartTable, TerrainTable, ViabilityTable,
};
use super::grid::{StabilityGrid, ViabilitySpec};
use super::keys;
use super::load::Locator;
use super::values::Positive;
use super::{
    LegControl, Scenario, StartState, Stiffness, DEFAULT_MAX_STANCE_TIME, DEFAULT_SAMPLE_RATE_HZ,
    DEFAULT_STABILITY_STEPS, DEFAULT_STEPS,
};
use hopsim_core::bipedal::ModelKind;
use hopsim_core::integrate::Tolerances;
use hopsim_core::leg::PolicyKind;
use hopsim_core::model::{alpha_from_horizontal_deg, Apex, Body, Touchdown, STANDARD_GRAVITY};
use hopsim_core::stance::force::{
    DampedError, DaslipError, LawError, LawKind, LawParameter, LawParameters, NominalGait,
    TableError,
};
use hopsim_core::stance::{Dynamics, LegLaw};
use hopsim_core::terrain::Terrain;
use hopsim_core::text::fmt_num;
use std::path::Path;

struct Checker<'a, 'b, 'i> {
    file: &'a Path,
    at: &'a Locator<'b, 'i>,
}

impl Checker<'_, '_, '_> {
    fn err(&self, key: &str, problem: Problem, at: Option<Location>) -> ScenarioError {
        ScenarioError::Invalid {
            file: self.file.to_path_buf(),
            key: key.to_string(),
            problem: Box::new(problem),
            at,
        }
    }

    /// The table enclosing a dotted key.
    fn table_of(key: &str) -> &str {
        key.rsplit_once('.').map_or("", |(t, _)| t)
    }

    fn required<T>(&self, key: &'static str, v: Option<T>) -> Result<T, ScenarioError> {
        v.ok_or_else(|| {
            self.err(
                key,
                Problem::Missing {
                    expected: keys::expected(key),
                },
                self.at.at(Self::table_of(key)),
            )
        })
    }

    /// The one given of `options` (dotted keys of `table` and their values); `None` when none
    /// is, an error when several are.
    fn at_most_one<T: Copy>(
        &self,
        table: &str,
        what: &'static str,
        options: &[(&'static str, Option<T>)],
    ) -> Result<Option<(&'static str, T)>, ScenarioError> {
        let given: Vec<(&'static str, T)> = options
            .iter()
            .filter_map(|&(k, v)| v.map(|v| (k, v)))
            .collect();
        match given[..] {
            [] => Ok(None),
            [one] => Ok(Some(one)),
            _ => {
                let given: Vec<&'static str> = given.iter().map(|(k, _)| *k).collect();
                Err(self.err(
                    table,
                    Problem::SeveralOf {
                        what,
                        options: options.iter().map(|(k, _)| *k).collect(),
                        given: given.clone(),
                    },
                    self.at.last_of(&given),
                ))
            }
        }
    }

    fn exactly_one<T: Copy>(
        &self,
        table: &str,
        what: &'static str,
        options: &[(&'static str, Option<T>)],
    ) -> Result<(&'static str, T), ScenarioError> {
        self.at_most_one(table, what, options)?.ok_or_else(|| {
            self.err(
                table,
                Problem::NoneOf {
                    what,
                    options: options.iter().map(|(k, _)| *k).collect(),
                },
                self.at.at(table),
            )
        })
    }
}

/// Applies the rules to `f`, read from `file`; `at` locates keys for the messages.
pub(super) fn scenario(
    f: ScenarioFile,
    file: &Path,
    at: &Locator<'_, '_>,
) -> Result<Scenario, ScenarioError> {
    let c = Checker { file, at };

    // [body]
    let b = c.required("body", f.body)?;
    let body = Body {
        mass_kg: c.required("body.mass_kg", b.mass_kg)?.get(),
        leg_length_m: c.required("body.leg_length_m", b.leg_length_m)?.get(),
        gravity_m_s2: b.gravity_m_s2.map_or(STANDARD_GRAVITY, Positive::get),
    };

    // [leg]
    let l = c.required("leg", f.leg)?;
    let stiffness = match c.exactly_one(
        "leg",
        "stiffness",
        &[
            ("leg.k_kn_per_m", l.k_kn_per_m.map(Some)),
            ("leg.K", l.big_k.map(Some)),
            ("leg.stiffness", l.stiffness.map(|_| None)),
        ],
    )? {
        ("leg.k_kn_per_m", Some(k)) => Stiffness::Physical {
            k_n_per_m: k.get() * 1000.0,
        },
        (_, Some(k)) => Stiffness::Dimensionless(k.get()),
        (_, None) => Stiffness::Symmetric,
    };
    let (_, alpha_rad) = c.exactly_one(
        "leg",
        "angle of attack",
        &[
            ("leg.alpha_rad", l.alpha_rad.map(|a| a.get())),
            ("leg.alpha_deg", l.alpha_deg.map(|a| a.get().to_radians())),
            (
                "leg.alpha0_deg",
                l.alpha0_deg.map(|a| alpha_from_horizontal_deg(a.get())),
            ),
        ],
    )?;

    let leg_control = leg_control(&c, &l)?;

    // [start]
    let s = c.required("start", f.start)?;
    let start = start_state(&c, &s, &body, alpha_rad)?;

    let law = leg_law(
        &c,
        &l,
        &LegContext {
            body: &body,
            stiffness: &stiffness,
            alpha_rad,
            start: &start,
        },
    )?;

    // [simulation]
    let sim = f.simulation.unwrap_or_default();
    let dynamics = sim.dynamics.unwrap_or_default();
    if !law.is_linear() && !dynamics.integrates() {
        return Err(c.err(
            "leg.law",
            law_needs_integration(law, dynamics),
            c.at.at("simulation.dynamics")
                .or_else(|| c.at.at("leg.law")),
        ));
    }
    let model = sim.model.unwrap_or_default();
    let tables = (f.terrain.is_some(), f.viability.is_some());
    model_rules(
        &c,
        model,
        tables,
        &start,
        &stiffness,
        law,
        dynamics,
        &leg_control,
    )?;
    let sample_rate_hz = f
        .output
        .and_then(|o| o.sample_rate_hz)
        .map_or(DEFAULT_SAMPLE_RATE_HZ, |r| r.get());
    representable(&c, &body, &stiffness, alpha_rad, &start, sample_rate_hz)?;
    let defaults = Tolerances::default();
    let tolerances = Tolerances {
        rtol: sim.rtol.map_or(defaults.rtol, |t| t.get()),
        atol: sim.atol.map_or(defaults.atol, |t| t.get()),
    };

    // [output]
    let out = f.output.unwrap_or_default();

    // [stability]
    let stability = f.stability.map(|t| stability_grid(&c, &t)).transpose()?;

    // [viability]
    let viability = f.viability.map(|t| viability_grid(&c, &t)).transpose()?;

    // [terrain]
    let terrain = f
        .terrain
        .map(|t| terrain(&c, &t))
        .transpose()?
        .unwrap_or_default();

    let name = match f.name {
        Some(n) => {
            if !is_folder_name(&n) {
                return Err(c.err("name", Problem::NotAFolderName { name: n }, at.at("name")));
            }
            n
        }
        None => {
            // The file stem is the folder name then: it must be as plain as a `name`
            // (`...toml` has the stem `..`, `..toml` the stem `.`).
            let stem = file
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scenario".to_string());
            if !is_folder_name(&stem) {
                return Err(c.err("name", Problem::StemNotAFolderName { stem }, None));
            }
            stem
        }
    };

    Ok(Scenario {
        name,
        description: f.description,
        source: file.to_path_buf(),
        body,
        stiffness,
        alpha_rad,
        start,
        steps: sim.steps.map_or(DEFAULT_STEPS, |n| n.get()),
        dynamics,
        integrator: sim.integrator.unwrap_or_default(),
        tolerances,
        max_stance_time: sim
            .max_stance_time
            .map_or(DEFAULT_MAX_STANCE_TIME, Positive::get),
        sample_rate_hz: out
            .sample_rate_hz
            .map_or(DEFAULT_SAMPLE_RATE_HZ, |r| r.get()),
        plots: out.plots.unwrap_or(true),
        trajectory: out.trajectory.unwrap_or(true),
        stability,
        viability,
        leg_control,
        terrain,
        law,
        model,
    })
}

/// The keys each model takes: a VLO start is the bipedal model's; the bipedal model takes an
/// elastic leg law at a given stiffness, the numerical dynamics, a fixed leg on flat ground,
/// and an apex or VLO start.
#[allow(clippy::too_many_arguments)]
fn model_rules(
    c: &Checker<'_, '_, '_>,
    model: ModelKind,
    (terrain, viability): (bool, bool),
    start: &StartState,
    stiffness: &Stiffness,
    law: LegLaw,
    dynamics: Dynamics,
    leg_control: &LegControl,
) -> Result<(), ScenarioError> {
    let refuse = |key: &'static str, message: String| {
        Err(c.err(
            key,
            Problem::Model { message },
            c.at.at(key).or_else(|| c.at.at("simulation.model")),
        ))
    };
    match model {
        ModelKind::Slip => {
            if matches!(start, StartState::Vlo { .. }) {
                return refuse(
                    "start.vlo_height_m",
                    "a start at the vertical leg orientation is the bipedal model's: set simulation.model = \"bipedal\", or start at an apex (start.apex_height_m, start.apex_speed_m_s)".to_string(),
                );
            }
        }
        ModelKind::Bipedal => {
            let why = " with simulation.model = \"bipedal\"";
            if matches!(start, StartState::Touchdown { .. }) {
                return refuse(
                    "start",
                    format!("the bipedal model starts at the vertical leg orientation (start.vlo_height_m, start.vlo_speed_m_s) or at an apex (start.apex_height_m, start.apex_speed_m_s), not at a touchdown{why}"),
                );
            }
            if law.is_lossy() {
                return refuse(
                    "leg.law",
                    format!("the bipedal model's legs are elastic: expected leg.law = \"linear\", \"segmented\" or \"table\", got \"{}\"{why}", law.name()),
                );
            }
            if matches!(stiffness, Stiffness::Symmetric) {
                return refuse(
                    "leg.stiffness",
                    format!("the symmetric stiffness is the one-leg stance's: give leg.k_kn_per_m or leg.K{why}"),
                );
            }
            if dynamics != Dynamics::Numerical {
                return refuse(
                    "simulation.dynamics",
                    format!("the bipedal model is integrated: expected simulation.dynamics = \"numerical\", got \"{dynamics}\"{why}"),
                );
            }
            if *leg_control != LegControl::Fixed {
                return refuse(
                    "leg.policy",
                    format!("the bipedal model's swing leg lands at the angle of attack: expected leg.policy = \"fixed\"{why}"),
                );
            }
            if terrain {
                return refuse(
                    "terrain",
                    format!(
                        "the bipedal model walks on flat ground: remove the [terrain] table{why}"
                    ),
                );
            }
            if viability {
                return refuse(
                    "viability",
                    format!("viability is computed for the one-leg model: remove the [viability] table{why}"),
                );
            }
        }
    }
    Ok(())
}

/// The problem of a closed-form `dynamics` asked for with the leg force law `law` (any but
/// the linear spring): both keys named, and the dynamics that do integrate the law.
fn law_needs_integration(law: LegLaw, dynamics: Dynamics) -> Problem {
    Problem::LawNeedsIntegration {
        law: law.name(),
        dynamics: dynamics.name(),
        integrating: Dynamics::integrating_quoted(),
    }
}

/// What a law's keys are read against: the body (for the units), the stiffness, the angle of
/// attack and the start state (the damper-actuator leg's nominal gait is by default the start
/// apex at the leg's stiffness and angle).
struct LegContext<'a> {
    body: &'a Body,
    stiffness: &'a Stiffness,
    alpha_rad: f64,
    start: &'a StartState,
}

/// The scenario key of a law's parameter.
fn law_key(p: LawParameter) -> &'static str {
    match p {
        LawParameter::KneeRestDeg => "leg.knee_rest_deg",
        LawParameter::ForceTable => "leg.force_table",
        LawParameter::ActuatorFraction => "leg.actuator_fraction",
        LawParameter::DampingTime => "leg.damping_s",
        LawParameter::Nominal => "leg.nominal",
        LawParameter::Damping => "leg.damping_n_s_per_m",
        LawParameter::Thrust => "leg.thrust_m",
    }
}

/// `leg.law` and the keys that go with it (each only with its law): `knee_rest_deg` (170
/// degrees by default) with `"segmented"`, `force_table` (required) with `"table"`,
/// `actuator_fraction` (0.1), `damping_s` (required) and `[leg.nominal]` (the start apex)
/// with `"daslip"`, `damping_n_s_per_m` (required) and `thrust_m` (0) with `"damped"`; in SI
/// units made dimensionless with the body.
fn leg_law(
    c: &Checker<'_, '_, '_>,
    l: &LegTable,
    ctx: &LegContext<'_>,
) -> Result<LegLaw, ScenarioError> {
    let body = ctx.body;
    let kind = l.law.unwrap_or_default();
    let weight = body.mass_kg * body.gravity_m_s2;
    let points: Option<Vec<(f64, f64)>> = l.force_table.as_ref().map(|rows| {
        rows.iter()
            .map(|[x, f]| (x.get() / body.leg_length_m, f.get() / weight))
            .collect()
    });
    let bad =
        |key: &'static str, message: String| c.err(key, Problem::Law { message }, c.at.at(key));
    let nominal = if kind == LawKind::Daslip {
        Some(nominal_gait(c, l, ctx)?)
    } else if l.nominal.is_some() {
        return Err(c.err(
            "leg.nominal",
            Problem::NotForLaw {
                applies: LawKind::Daslip.name(),
                law: kind.name(),
            },
            c.at.at("leg.nominal"),
        ));
    } else {
        None
    };
    let params = LawParameters {
        knee_rest_deg: l.knee_rest_deg.map(|d| d.get()),
        force_table: points.as_deref(),
        actuator_fraction: l.actuator_fraction.map(|f| f.get()),
        damping_time: l.damping_s.map(|d| d.get() / body.time_scale()),
        nominal,
        damping: l
            .damping_n_s_per_m
            .map(|d| d.get() / (body.mass_kg * (body.gravity_m_s2 / body.leg_length_m).sqrt())),
        thrust: l.thrust_m.map(|t| t.get() / body.leg_length_m),
    };
    if kind == LawKind::Damped && *ctx.stiffness == Stiffness::Symmetric {
        return Err(c.err(
            "leg.stiffness",
            Problem::Law {
                message: "leg.law = \"damped\" loses and gains energy and has no symmetric stance: give leg.k_kn_per_m or leg.K".to_string(),
            },
            c.at.at("leg.stiffness"),
        ));
    }
    LegLaw::with_parameters(kind, &params).map_err(|e| match e {
        LawError::Stray { parameter, law } => c.err(
            law_key(parameter),
            Problem::NotForLaw {
                applies: parameter.law().name(),
                law: law.name(),
            },
            c.at.at(law_key(parameter)),
        ),
        LawError::Missing(parameter) => c.err(
            law_key(parameter),
            Problem::MissingForLaw {
                expected: keys::expected(law_key(parameter)),
                law: kind.name(),
            },
            c.at.at("leg.law"),
        ),
        LawError::Knee(e) => bad("leg.knee_rest_deg", e.to_string()),
        LawError::Table(e) => bad("leg.force_table", table_message(&e, body)),
        LawError::Daslip(e) => match e {
            DaslipError::Fraction(_) => bad("leg.actuator_fraction", e.to_string()),
            DaslipError::Damping(_) => bad("leg.damping_s", e.to_string()),
            DaslipError::NominalBelowTouchdown(h, t) => bad(
                "leg.nominal.apex_height_m",
                format!(
                    "the nominal apex ({} m) must be above the touchdown height l0 cos(alpha) ({} m)",
                    fmt_num(h * body.leg_length_m),
                    fmt_num(t * body.leg_length_m)
                ),
            ),
            DaslipError::NominalStance(_) | DaslipError::NominalStiffness(_) => {
                bad("leg.nominal", e.to_string())
            }
        },
        LawError::Damped(e) => match e {
            DampedError::Damping(_) => bad("leg.damping_n_s_per_m", e.to_string()),
            DampedError::Thrust(t) => bad(
                "leg.thrust_m",
                format!(
                    "the thrust must be at least 0 and less than the leg length ({} m), got {} m",
                    fmt_num(body.leg_length_m),
                    fmt_num(t * body.leg_length_m)
                ),
            ),
        },
    })
}

/// The damper-actuator leg's nominal gait: `[leg.nominal]`'s apex (each key by default the
/// start apex's) at the leg's stiffness, which must be given (the nominal stance is computed
/// with it, before any analysis could solve for one).
fn nominal_gait(
    c: &Checker<'_, '_, '_>,
    l: &LegTable,
    ctx: &LegContext<'_>,
) -> Result<NominalGait, ScenarioError> {
    let body = ctx.body;
    let k = match *ctx.stiffness {
        Stiffness::Physical { k_n_per_m } => body.dimensionless_stiffness(k_n_per_m),
        Stiffness::Dimensionless(k) => k,
        Stiffness::Symmetric => {
            return Err(c.err(
                "leg.stiffness",
                Problem::Law {
                    message: "leg.law = \"daslip\" replays the nominal gait at the leg's stiffness: give leg.k_kn_per_m or leg.K (hopsim solve gives the symmetric stiffness of a touchdown)".to_string(),
                },
                c.at.at("leg.stiffness"),
            ))
        }
    };
    let start = match *ctx.start {
        StartState::Apex {
            height_m,
            speed_m_s,
        } => Apex {
            height: height_m / body.leg_length_m,
            speed: body.froude(speed_m_s),
        },
        StartState::Touchdown { vx_m_s, vy_m_s } => {
            Touchdown::new(body.froude(vx_m_s), body.froude(vy_m_s), ctx.alpha_rad).apex()
        }
        StartState::Vlo {
            height_m,
            speed_m_s,
        } => Apex {
            height: height_m / body.leg_length_m,
            speed: body.froude(speed_m_s),
        },
    };
    let n = l.nominal.unwrap_or_default();
    Ok(NominalGait {
        k,
        alpha: ctx.alpha_rad,
        apex: Apex {
            height: n
                .apex_height_m
                .map_or(start.height, |h| h.get() / body.leg_length_m),
            speed: n
                .apex_speed_m_s
                .map_or(start.speed, |v| body.froude(v.get())),
        },
    })
}

/// A table's error in the scenario's units (metres rather than leg lengths).
fn table_message(e: &TableError, body: &Body) -> String {
    match e {
        TableError::DoesNotStartAtZero(..) | TableError::Range(..) => {
            let (c, force) = match *e {
                TableError::DoesNotStartAtZero(c, f) => (c, f),
                TableError::Range(c) => (c, 0.0),
                _ => (0.0, 0.0),
            };
            let l0 = body.leg_length_m;
            let (c_m, f_n) = (c * l0, force * body.mass_kg * body.gravity_m_s2);
            match e {
                TableError::DoesNotStartAtZero(..) => format!(
                    "the first point must be [0, 0] (no force at zero compression), got [{}, {}]",
                    fmt_num(c_m),
                    fmt_num(f_n)
                ),
                _ => format!(
                    "the last compression must reach 10 % of the leg length ({} m, where the \
                     table's secant stiffness is taken) and stay below the leg length ({} m); \
                     got {} m",
                    fmt_num(0.1 * l0),
                    fmt_num(l0),
                    fmt_num(c_m)
                ),
            }
        }
        other => other.to_string(),
    }
}

/// `leg.policy` and the keys that go with it: `retraction_deg_s` with `"retraction"` only
/// (required there), `target_apex_height_m` with `"deadbeat"` only (required there).
fn leg_control(c: &Checker<'_, '_, '_>, l: &LegTable) -> Result<LegControl, ScenarioError> {
    let policy = l.policy.unwrap_or(PolicyKind::Fixed);
    let stray = |key: &'static str, applies: &'static str| {
        c.err(
            key,
            Problem::NotForPolicy {
                applies,
                policy: policy.name(),
            },
            c.at.at(key),
        )
    };
    if policy != PolicyKind::Retraction && l.retraction_deg_s.is_some() {
        return Err(stray("leg.retraction_deg_s", "retraction"));
    }
    if policy != PolicyKind::Deadbeat && l.target_apex_height_m.is_some() {
        return Err(stray("leg.target_apex_height_m", "deadbeat"));
    }
    let needed = |key: &'static str| {
        c.err(
            key,
            Problem::MissingForPolicy {
                expected: keys::expected(key),
                policy: policy.name(),
            },
            c.at.at("leg.policy"),
        )
    };
    Ok(match policy {
        PolicyKind::Fixed => LegControl::Fixed,
        PolicyKind::Retraction => LegControl::Retraction {
            retraction_deg_s: l
                .retraction_deg_s
                .ok_or_else(|| needed("leg.retraction_deg_s"))?
                .get(),
        },
        PolicyKind::Deadbeat => LegControl::Deadbeat {
            target_apex_height_m: l
                .target_apex_height_m
                .ok_or_else(|| needed("leg.target_apex_height_m"))?
                .get(),
        },
    })
}

/// `[terrain]`: exactly one of `profile` and `random` (with both its keys).
fn terrain(c: &Checker<'_, '_, '_>, t: &TerrainTable) -> Result<Terrain, ScenarioError> {
    match c.exactly_one(
        "terrain",
        "terrain",
        &[
            ("terrain.profile", t.profile.as_ref().map(|_| 0)),
            ("terrain.random", t.random.map(|_| 1)),
        ],
    )? {
        (_, 0) => Ok(Terrain::Profile(
            t.profile.iter().flatten().map(|d| d.get()).collect(),
        )),
        _ => {
            let r = t.random.unwrap_or_default();
            Ok(Terrain::Random {
                std: c.required("terrain.random.std_m", r.std_m)?.get(),
                seed: c.required("terrain.random.seed", r.seed)?,
            })
        }
    }
}

/// Rejects in-range values whose products overflow or leave the numbers the integration can
/// resolve: the time and speed scales of the body, the stiffness `K`, the dimensionless start
/// state and its energy, the dimensionless sampling interval.
fn representable(
    c: &Checker<'_, '_, '_>,
    body: &Body,
    stiffness: &Stiffness,
    alpha_rad: f64,
    start: &StartState,
    sample_rate_hz: f64,
) -> Result<(), ScenarioError> {
    let check = |key: &'static str, what: &'static str, v: f64, max: f64| {
        if v.is_finite() && v > 0.0 && v <= max {
            Ok(())
        } else {
            Err(c.err(
                key,
                Problem::NotRepresentable {
                    what,
                    value: v,
                    max,
                },
                c.at.at(key),
            ))
        }
    };
    check(
        "body",
        "the time scale sqrt(l0 / g) in s",
        body.time_scale(),
        f64::MAX,
    )?;
    check(
        "body",
        "the speed scale sqrt(g l0) in m/s",
        body.speed_scale(),
        f64::MAX,
    )?;
    match *stiffness {
        Stiffness::Physical { k_n_per_m } => check(
            "leg.k_kn_per_m",
            "the dimensionless stiffness K = k l0 / (m g)",
            body.dimensionless_stiffness(k_n_per_m),
            f64::MAX,
        )?,
        Stiffness::Dimensionless(_) | Stiffness::Symmetric => {}
    }
    let (keys, vx, vy, energy) = match *start {
        StartState::Apex {
            height_m,
            speed_m_s,
        } => {
            let ya = height_m / body.leg_length_m;
            let vx = body.froude(speed_m_s);
            let vy = (2.0 * (ya - alpha_rad.cos())).max(0.0).sqrt();
            ("start.apex_height_m", vx, vy, ya + 0.5 * vx * vx)
        }
        StartState::Touchdown { vx_m_s, vy_m_s } => {
            let (vx, vy) = (body.froude(vx_m_s), body.froude(vy_m_s));
            (
                "start.touchdown_vx_m_s",
                vx,
                vy,
                alpha_rad.cos() + 0.5 * (vx * vx + vy * vy),
            )
        }
        StartState::Vlo {
            height_m,
            speed_m_s,
        } => {
            let vx = body.froude(speed_m_s);
            (
                "start.vlo_speed_m_s",
                vx,
                vx,
                height_m / body.leg_length_m + 0.5 * vx * vx,
            )
        }
    };
    check(
        keys,
        "the dimensionless forward touchdown speed V_X",
        vx,
        f64::MAX,
    )?;
    check(
        keys,
        "the dimensionless downward touchdown speed V_Y",
        vy,
        f64::MAX,
    )?;
    check(
        keys,
        "the dimensionless system energy (units of m g l0)",
        energy,
        super::MAX_ENERGY,
    )?;
    check(
        "output.sample_rate_hz",
        "the dimensionless sampling interval 1 / (rate sqrt(l0 / g))",
        1.0 / (sample_rate_hz * body.time_scale()),
        f64::MAX,
    )
}

/// Whether `n` is one plain path component, usable as a folder under the output directory:
/// not empty, `.` or `..`, without `/`, `\\` or control characters.
pub(super) fn is_folder_name(n: &str) -> bool {
    !n.is_empty()
        && n != "."
        && n != ".."
        && !n
            .chars()
            .any(|ch| ch == '/' || ch == '\\' || ch.is_control())
}

/// A start group: its name and its two keys with their values.
struct StartGroup {
    name: &'static str,
    keys: [(&'static str, Option<f64>); 2],
}

fn start_state(
    c: &Checker<'_, '_, '_>,
    s: &StartTable,
    body: &Body,
    alpha_rad: f64,
) -> Result<StartState, ScenarioError> {
    let get = |v: Option<Positive>| v.map(Positive::get);
    let groups = [
        StartGroup {
            name: "apex",
            keys: [
                ("start.apex_height_m", s.apex_height_m),
                ("start.apex_speed_m_s", get(s.apex_speed_m_s)),
            ],
        },
        StartGroup {
            name: "touchdown",
            keys: [
                ("start.touchdown_vx_m_s", get(s.touchdown_vx_m_s)),
                ("start.touchdown_vy_m_s", get(s.touchdown_vy_m_s)),
            ],
        },
        StartGroup {
            name: "dimensionless touchdown",
            keys: [
                ("start.touchdown_vx_froude", get(s.touchdown_vx_froude)),
                ("start.touchdown_vy_froude", get(s.touchdown_vy_froude)),
            ],
        },
        StartGroup {
            name: "vertical leg orientation",
            keys: [
                ("start.vlo_height_m", get(s.vlo_height_m)),
                ("start.vlo_speed_m_s", get(s.vlo_speed_m_s)),
            ],
        },
    ];
    let present: Vec<&'static str> = groups
        .iter()
        .flat_map(|g| g.keys.iter().filter(|(_, v)| v.is_some()).map(|(k, _)| *k))
        .collect();
    let used: Vec<usize> = (0..groups.len())
        .filter(|&i| groups[i].keys.iter().any(|(_, v)| v.is_some()))
        .collect();
    let index = match used[..] {
        [] => return Err(c.err("start", Problem::NoStartGroup, c.at.at("start"))),
        [g] => g,
        _ => {
            return Err(c.err(
                "start",
                Problem::SeveralStartGroups {
                    given: present.clone(),
                },
                c.at.last_of(&present),
            ))
        }
    };
    let group = &groups[index];
    let [(ka, a), (kb, b)] = group.keys;
    let (a, b) = match (a, b) {
        (Some(a), Some(b)) => (a, b),
        (given, _) => {
            let (key, other) = if given.is_some() { (kb, ka) } else { (ka, kb) };
            return Err(c.err(
                key,
                Problem::MissingPartner {
                    expected: keys::expected(key),
                    group: group.name,
                    given: other,
                    key,
                },
                c.at.at("start"),
            ));
        }
    };
    Ok(match index {
        0 => {
            let td_height = body.leg_length_m * alpha_rad.cos();
            if !(a.is_finite() && a > td_height) {
                return Err(c.err(
                    ka,
                    Problem::ApexNotAboveTouchdown {
                        touchdown_height_m: td_height,
                        got_m: a,
                    },
                    c.at.at(ka),
                ));
            }
            StartState::Apex {
                height_m: a,
                speed_m_s: b,
            }
        }
        1 => StartState::Touchdown {
            vx_m_s: a,
            vy_m_s: b,
        },
        3 => {
            if !(a <= body.leg_length_m) {
                return Err(c.err(
                    ka,
                    Problem::Model {
                        message: format!(
                            "the body at the vertical leg orientation stands on a leg no longer than its rest length: expected a height of at most body.leg_length_m = {} m, got {} m",
                            fmt_num(body.leg_length_m),
                            fmt_num(a)
                        ),
                    },
                    c.at.at(ka),
                ));
            }
            StartState::Vlo {
                height_m: a,
                speed_m_s: b,
            }
        }
        _ => StartState::Touchdown {
            vx_m_s: a * body.speed_scale(),
            vy_m_s: b * body.speed_scale(),
        },
    })
}

fn stability_grid(
    c: &Checker<'_, '_, '_>,
    t: &StabilityTable,
) -> Result<StabilityGrid, ScenarioError> {
    let (_, stiffness) = c.exactly_one(
        "stability",
        "stiffness axis",
        &[
            ("stability.k_kn_per_m", t.k_kn_per_m.map(|r| r.axis())),
            ("stability.K", t.big_k.map(|r| r.axis())),
        ],
    )?;
    let (_, angle) = c.exactly_one(
        "stability",
        "angle axis",
        &[
            ("stability.alpha0_deg", t.alpha0_deg.map(|r| r.axis())),
            ("stability.alpha_rad", t.alpha_rad.map(|r| r.axis())),
        ],
    )?;
    let steps = t.steps.map_or(DEFAULT_STABILITY_STEPS, |n| n.get());
    StabilityGrid::new(stiffness, angle, steps, t.criterion.unwrap_or_default())
        .map_err(|e| c.err("stability", Problem::Grid(e), c.at.at("stability")))
}

fn viability_grid(
    c: &Checker<'_, '_, '_>,
    t: &ViabilityTable,
) -> Result<ViabilitySpec, ScenarioError> {
    let alpha = c.required("viability.alpha_deg", t.alpha_deg)?.range();
    let set = t.failure_set.unwrap_or_default();
    // The two-dimensional kernel: both of heights and speeds, or neither.
    let plane = match (t.heights_m, t.speeds_m_s) {
        (Some(h), Some(v)) => Some((h.range(), v.range())),
        (None, None) => None,
        (Some(_), None) => return Err(c.required("viability.speeds_m_s", None::<()>).unwrap_err()),
        (None, Some(_)) => return Err(c.required("viability.heights_m", None::<()>).unwrap_err()),
    };
    let mut spec = match (t.s, plane) {
        (Some(s), _) => ViabilitySpec::new(s.range(), alpha, set)
            .map_err(|e| c.err("viability", Problem::Grid(e), c.at.at("viability")))?,
        (None, Some(_)) => ViabilitySpec {
            s: None,
            alpha_deg: alpha,
            failure_set: set,
            heights_m: None,
            speeds_m_s: None,
            sweep: None,
        },
        (None, None) => return Err(c.required("viability.s", None::<()>).unwrap_err()),
    };
    if let Some((h, v)) = plane {
        spec.heights_m = Some(h);
        spec.speeds_m_s = Some(v);
    }
    spec.sweep = t.sweep.clone();
    Ok(spec)
}
