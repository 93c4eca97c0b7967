//! Leg force laws: the radial force of a leg as a function of its length, apart from how a
//! stance is solved. A law is a value with parameters ([`LegLaw`]); the integrated stance
//! ([`super::IntegratedStance`]) integrates any law, while the closed-form models are derived
//! for the linear spring ([`LinearSpring`]) alone.
//!
//! Everything is dimensionless: lengths in leg lengths `l0`, forces in body weights `m g`, the
//! stiffness `K = k l0 / (m g)`. A law is given the stiffness `K` and the compression
//! `c = 1 - L`; for every law `K` is the secant stiffness at 10 % compression,
//! `F(c = 0.1) = 0.1 K` (for the linear spring, its slope).
//!
//! A leg that loses or gains energy (a damper, an actuator: [`lossy`]) has states of its
//! own and integrates its stance itself ([`LossyLeg`]); it is a law like the others.
//!
//! A new law is one file implementing [`LegForce`] (and [`LossyLeg`] for a lossy one) and one
//! line in the registry below (its keys are read by the scenario layer).

pub mod damped;
pub mod daslip;
pub mod linear;
pub mod lossy;
pub mod segmented;
pub mod table;

pub use damped::{DampedError, DampedLeg};
pub use daslip::{DaslipError, DaslipLeg, NominalGait};
pub use linear::LinearSpring;
pub use lossy::{LossyLeg, LossySettings, Trace};
pub use segmented::{KneeAngleError, SegmentedLeg};
pub use table::{TableError, TableLeg};

#[cfg(test)]
pub(crate) use linear::test_laws;

use crate::model::Failure;
use std::fmt::Debug;

/// A leg's force law `F(c)`: positive pushes the body away from the foot.
pub trait LegForce: Copy + Debug + PartialEq + Send + Sync {
    /// Short name of the law, as scenarios and outputs name it.
    fn name(&self) -> &'static str;

    /// Leg force `F` at stiffness `k` and compression `c = 1 - L` (zero for `c <= 0`: the leg
    /// only pushes).
    fn force(&self, k: f64, c: f64) -> f64;

    /// `dF/dc`, the leg's local stiffness, at compression `c`.
    fn stiffness(&self, k: f64, c: f64) -> f64;

    /// Elastic energy stored at compression `c`: `U(c) = integral of F from 0 to c`, so that
    /// `F = dU/dc` and energy is checked for every law.
    fn potential(&self, k: f64, c: f64) -> f64;

    /// The leg's stiffest slope `dF/dc` over a stance (default `k`, the linear spring's), which
    /// sets the time scale of the first integration step.
    #[inline(always)]
    fn stiffness_scale(&self, k: f64) -> f64 {
        k
    }

    /// Compressions `[0, c_max)` where the law is valid; a stance that compresses the leg
    /// beyond `c_max` is outside the model. `None`: valid up to full compression.
    #[inline]
    fn max_compression(&self) -> Option<f64> {
        None
    }

    /// The failure of a stance at the squared leg length `l2` (seen at each accepted step),
    /// if the law is not valid there: a segmented leg's folded knee, a compression beyond a
    /// measured table. The default (a law valid at every length) is `None`.
    #[inline(always)]
    fn limit(&self, l2: f64) -> Option<Failure> {
        let _ = l2;
        None
    }

    /// The angle of the leg's joint at compression `c`, in radians, for a leg that has one
    /// (the segmented leg's knee), for trajectories.
    #[inline]
    fn joint_angle(&self, c: f64) -> Option<f64> {
        let _ = c;
        None
    }

    /// The leg force at leg length `l`, as the integrator sees it: [`force`](Self::force) by
    /// default; a law may continue it smoothly beyond the rest length (where the stance has
    /// ended, but the trial stages of a step may look).
    #[inline(always)]
    fn force_at_length(&self, k: f64, l: f64) -> f64 {
        self.force(k, 1.0 - l)
    }

    /// The leg force and `dF/dL` at leg length `l`, continued as
    /// [`force_at_length`](Self::force_at_length) is (default: from `force` and `stiffness`).
    #[inline(always)]
    fn force_and_slope_at_length(&self, k: f64, l: f64) -> (f64, f64) {
        (self.force(k, 1.0 - l), -self.stiffness(k, 1.0 - l))
    }

    /// The stance acceleration from the leg in Cartesian components, `(F(1 - L) / L) (X, Y)`,
    /// at the body position `(x, y)` relative to the foot.
    #[inline(always)]
    fn pull(&self, k: f64, x: f64, y: f64) -> (f64, f64) {
        let l = (x * x + y * y).sqrt();
        let s = self.force_at_length(k, l) / l;
        (s * x, s * y)
    }

    /// The time derivative of [`pull`](Self::pull) along the motion `(x, y, vx, vy)`:
    /// `d/dt [(F/L) X] = (F/L) X' + d(F/L)/dL L' X`, with `L' = (X X' + Y Y') / L`.
    #[inline(always)]
    fn pull_rate(&self, k: f64, s: &[f64; 4]) -> [f64; 2] {
        let l2 = s[0] * s[0] + s[1] * s[1];
        let l = l2.sqrt();
        let (f, slope) = self.force_and_slope_at_length(k, l);
        // d(F/L)/dL = (dF/dL L - F) / L^2.
        let d = (slope * l - f) / l2;
        let ld = (s[0] * s[2] + s[1] * s[3]) / l;
        let q = f / l;
        [q * s[2] + d * ld * s[0], q * s[3] + d * ld * s[1]]
    }

    /// Mechanical energy of the state `(x, y, vx, vy)` in stance: height, kinetic and stored
    /// elastic energy.
    #[inline]
    fn energy(&self, k: f64, s: &crate::model::State) -> f64 {
        s.flight_energy() + self.potential(k, 1.0 - s.leg_length())
    }
}

/// Declares the leg force laws: the [`LawKind`] choice (name and description of each, as
/// `leg.law` names them) and the [`LegLaw`] value that holds any of them with its parameters.
macro_rules! leg_laws {
    ($( $(#[$doc:meta])* $variant:ident($ty:ty) [$visit:ident] = $name:literal : $describe:literal ),+ $(,)?) => {
        crate::choice! {
            /// The kind of leg force law, as `leg.law` names it.
            pub enum LawKind: "leg law" {
                $( $(#[$doc])* $variant = $name : $describe ),+
            }
        }

        /// A leg force law with its parameters: any of the registry's laws.
        #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(rename_all = "snake_case")]
        pub enum LegLaw {
            $( $(#[$doc])* $variant($ty) ),+
        }

        impl LegLaw {
            /// Which law this is.
            #[inline]
            pub fn kind(&self) -> LawKind {
                match self {
                    $( LegLaw::$variant(_) => LawKind::$variant ),+
                }
            }

            /// Calls `visitor` with the law itself (statically typed), so that an
            /// integration is compiled for each law and chosen once per stance: an elastic
            /// law through [`LawVisitor::visit`], a lossy one through
            /// [`LawVisitor::visit_lossy`].
            #[inline]
            pub fn visit<V: LawVisitor>(&self, visitor: V) -> V::Output {
                match *self {
                    $( LegLaw::$variant(law) => visitor.$visit(law) ),+
                }
            }

            /// Whether the law loses or gains energy (has states of its own).
            #[inline]
            pub fn is_lossy(&self) -> bool {
                match self {
                    $( LegLaw::$variant(_) => stringify!($visit) == "visit_lossy" ),+
                }
            }
        }

        $(
            impl From<$ty> for LegLaw {
                #[inline]
                fn from(law: $ty) -> Self {
                    LegLaw::$variant(law)
                }
            }
        )+
    };
}

// The registry: one line per law (and its `pub mod` above): its type, whether it is elastic
// (`visit`) or loses and gains energy (`visit_lossy`), its name and description.
leg_laws! {
    /// The linear spring, the paper's leg.
    Linear(LinearSpring) [visit] = "linear": "linear spring F = k (l0 - L), the paper's leg",
    /// Two equal segments and a knee torsion spring.
    Segmented(SegmentedLeg) [visit] = "segmented": "two equal segments and a knee torsion spring (Rummel & Seyfarth 2008)",
    /// A measured force-length curve.
    Table(TableLeg) [visit] = "table": "a measured force-length curve, monotone cubic interpolation",
    /// A spring in series with a damped actuator that replays the nominal gait's force.
    Daslip(DaslipLeg) [visit_lossy] = "daslip": "spring in series with an actuator and its parallel damper, the actuator replaying the nominal gait's force (vibly's daslip)",
    /// A spring and a damper in parallel, with a thrust in extension.
    Damped(DampedLeg) [visit_lossy] = "damped": "spring and damper in parallel, the rest length growing by a thrust in extension",
}

/// What is done with a law once its type is known ([`LegLaw::visit`]).
pub trait LawVisitor: Sized {
    /// The result.
    type Output;
    /// Does it with the law `law`.
    fn visit<F: LegForce>(self, law: F) -> Self::Output;
    /// Does it with the lossy law `law` (by default as with any law, through its elastic
    /// part; a visitor that integrates a stance integrates the lossy leg's own).
    #[inline]
    fn visit_lossy<F: LossyLeg>(self, law: F) -> Self::Output {
        self.visit(law)
    }
}

impl Default for LawKind {
    /// The linear spring.
    #[inline]
    fn default() -> Self {
        LawKind::Linear
    }
}

impl Default for LegLaw {
    /// The linear spring.
    #[inline]
    fn default() -> Self {
        LegLaw::Linear(LinearSpring)
    }
}

/// A parameter of one of the laws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LawParameter {
    /// The segmented leg's rest knee angle, degrees.
    KneeRestDeg,
    /// The table law's points.
    ForceTable,
    /// The damper-actuator leg's actuator fraction of the leg.
    ActuatorFraction,
    /// The damper-actuator leg's damping time `D`.
    DampingTime,
    /// The damper-actuator leg's nominal gait.
    Nominal,
    /// The damped leg's damper coefficient.
    Damping,
    /// The damped leg's thrust.
    Thrust,
}

impl LawParameter {
    /// The law the parameter belongs to.
    pub fn law(self) -> LawKind {
        match self {
            LawParameter::KneeRestDeg => LawKind::Segmented,
            LawParameter::ForceTable => LawKind::Table,
            LawParameter::ActuatorFraction | LawParameter::DampingTime | LawParameter::Nominal => {
                LawKind::Daslip
            }
            LawParameter::Damping | LawParameter::Thrust => LawKind::Damped,
        }
    }
}

/// The parameters a law may be given (each edge gives what it has: scenario keys, command-line
/// flags, Python arguments), dimensionless; a parameter of another law than the one chosen is
/// an error ([`LegLaw::with_parameters`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LawParameters<'a> {
    /// The segmented leg's rest knee angle, degrees (170 by default).
    pub knee_rest_deg: Option<f64>,
    /// The table law's points, compression in leg lengths and force in body weights
    /// (required).
    pub force_table: Option<&'a [(f64, f64)]>,
    /// The damper-actuator leg's actuator fraction of the leg (0.1 by default).
    pub actuator_fraction: Option<f64>,
    /// The damper-actuator leg's damping time `D = c / k` in units of `sqrt(l0 / g)`
    /// (required).
    pub damping_time: Option<f64>,
    /// The damper-actuator leg's nominal gait (required).
    pub nominal: Option<NominalGait>,
    /// The damped leg's damper coefficient in units of `m sqrt(g / l0)` (required).
    pub damping: Option<f64>,
    /// The damped leg's thrust in leg lengths (0 by default).
    pub thrust: Option<f64>,
}

impl LawParameters<'_> {
    /// The parameters given, each with the law it belongs to.
    fn given(&self) -> [(LawParameter, bool); 7] {
        [
            (LawParameter::KneeRestDeg, self.knee_rest_deg.is_some()),
            (LawParameter::ForceTable, self.force_table.is_some()),
            (
                LawParameter::ActuatorFraction,
                self.actuator_fraction.is_some(),
            ),
            (LawParameter::DampingTime, self.damping_time.is_some()),
            (LawParameter::Nominal, self.nominal.is_some()),
            (LawParameter::Damping, self.damping.is_some()),
            (LawParameter::Thrust, self.thrust.is_some()),
        ]
    }
}

/// The actuator's fraction of the damper-actuator leg when none is given.
pub const DEFAULT_ACTUATOR_FRACTION: f64 = 0.1;

/// Why parameters do not make a law ([`LegLaw::with_parameters`]); each edge (scenario keys,
/// command-line flags, Python arguments) says it with its own names.
#[derive(Debug, Clone, PartialEq)]
pub enum LawError {
    /// A parameter of another law than `law`.
    Stray {
        /// The parameter given.
        parameter: LawParameter,
        /// The law chosen.
        law: LawKind,
    },
    /// The law needs the parameter.
    Missing(LawParameter),
    /// Not a rest knee angle of a segmented leg.
    Knee(KneeAngleError),
    /// Not a force table.
    Table(TableError),
    /// Not a damper-actuator leg.
    Daslip(DaslipError),
    /// Not a damped leg.
    Damped(DampedError),
}

impl LegLaw {
    /// The law `kind` with its parameters `p` (see [`LawParameters`] for the defaults and
    /// the required ones); a parameter of another law is an error.
    pub fn with_parameters(kind: LawKind, p: &LawParameters<'_>) -> Result<LegLaw, LawError> {
        if let Some((parameter, _)) = p
            .given()
            .into_iter()
            .find(|(q, given)| *given && q.law() != kind)
        {
            return Err(LawError::Stray {
                parameter,
                law: kind,
            });
        }
        let need = |v: Option<f64>, q| v.ok_or(LawError::Missing(q));
        Ok(match kind {
            LawKind::Linear => LegLaw::Linear(LinearSpring),
            LawKind::Segmented => SegmentedLeg::from_degrees(
                p.knee_rest_deg.unwrap_or(segmented::DEFAULT_KNEE_REST_DEG),
            )
            .map_err(LawError::Knee)?
            .into(),
            LawKind::Table => {
                let points = p
                    .force_table
                    .ok_or(LawError::Missing(LawParameter::ForceTable))?;
                TableLeg::new(points).map_err(LawError::Table)?.into()
            }
            LawKind::Daslip => DaslipLeg::new(
                p.actuator_fraction.unwrap_or(DEFAULT_ACTUATOR_FRACTION),
                need(p.damping_time, LawParameter::DampingTime)?,
                p.nominal.ok_or(LawError::Missing(LawParameter::Nominal))?,
            )
            .map_err(LawError::Daslip)?
            .into(),
            LawKind::Damped => DampedLeg::new(
                need(p.damping, LawParameter::Damping)?,
                p.thrust.unwrap_or(0.0),
            )
            .map_err(LawError::Damped)?
            .into(),
        })
    }

    /// Whether this is the linear spring (the law of the closed-form stances).
    #[inline]
    pub fn is_linear(&self) -> bool {
        matches!(self, LegLaw::Linear(_))
    }

    /// The law's name.
    #[inline]
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }

    /// The law with its parameters in words, for reports; `None` for the linear spring (the
    /// reports of the paper's leg stay as they were).
    pub fn describe(&self) -> Option<String> {
        match self {
            LegLaw::Linear(_) => None,
            LegLaw::Segmented(s) => Some(format!(
                "segmented (knee at rest {} deg)",
                crate::text::fmt_num(s.knee_rest().to_degrees())
            )),
            LegLaw::Table(t) => Some(format!(
                "table ({} points to {} % compression)",
                t.points().len(),
                crate::text::fmt_num(100.0 * t.points().last().map_or(0.0, |p| p.0))
            )),
            LegLaw::Daslip(d) => Some(format!(
                "daslip (actuator {} % of the leg, damping D = {} sqrt(l0/g))",
                crate::text::fmt_num(100.0 * d.fraction()),
                crate::text::fmt_num(d.damping())
            )),
            LegLaw::Damped(d) => Some(format!(
                "damped (damping {} m sqrt(g/l0), thrust {} l0)",
                crate::text::fmt_num(d.damping),
                crate::text::fmt_num(d.thrust)
            )),
        }
    }

    /// [`describe`](Self::describe) with the parameters in SI units of `body`.
    pub fn describe_for(&self, body: &crate::model::Body) -> Option<String> {
        use crate::text::fmt_num;
        match self {
            LegLaw::Daslip(d) => Some(format!(
                "daslip (actuator {} % of the leg, damping D = {} s)",
                fmt_num(100.0 * d.fraction()),
                fmt_num(d.damping() * body.time_scale())
            )),
            LegLaw::Damped(d) => Some(format!(
                "damped (damping {} N s/m, thrust {} m)",
                fmt_num(d.damping * body.mass_kg * (body.gravity_m_s2 / body.leg_length_m).sqrt()),
                fmt_num(d.thrust * body.leg_length_m)
            )),
            _ => self.describe(),
        }
    }

    /// The leg force at stiffness `k` and compression `c` ([`LegForce::force`]).
    #[inline]
    pub fn force(&self, k: f64, c: f64) -> f64 {
        self.visit(Force(k, c))
    }

    /// The stored elastic energy ([`LegForce::potential`]).
    #[inline]
    pub fn potential(&self, k: f64, c: f64) -> f64 {
        self.visit(Potential(k, c))
    }

    /// The joint angle at compression `c`, in radians, if the leg has a joint
    /// ([`LegForce::joint_angle`]).
    #[inline]
    pub fn joint_angle(&self, c: f64) -> Option<f64> {
        self.visit(JointAngle(c))
    }
}

struct Force(f64, f64);
impl LawVisitor for Force {
    type Output = f64;
    #[inline]
    fn visit<F: LegForce>(self, law: F) -> f64 {
        law.force(self.0, self.1)
    }
}

struct Potential(f64, f64);
impl LawVisitor for Potential {
    type Output = f64;
    #[inline]
    fn visit<F: LegForce>(self, law: F) -> f64 {
        law.potential(self.0, self.1)
    }
}

struct JointAngle(f64);
impl LawVisitor for JointAngle {
    type Output = Option<f64>;
    #[inline]
    fn visit<F: LegForce>(self, law: F) -> Option<f64> {
        law.joint_angle(self.0)
    }
}
