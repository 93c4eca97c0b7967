//! Stance models: each turns a touchdown state into a lift-off state or a named failure.
//! `numerical` integrates the full equations (11) of a leg force law ([`force`]; the linear
//! spring by default); `approximate` is the paper's linearised closed form (17)-(20); `geyer`
//! is Geyer, Seyfarth & Blickhan's (2005) closed form; `asymptotic` a second-order expansion.
//!
//! A new model is one file implementing [`StanceModel`] (plus `Default`) and one line in the
//! registry below, with its kind (integrated or closed form) and role (the reference, an
//! approximation of it, or a variant model): the choice of dynamics, the command line,
//! sweeps, the apex map and the boundary-value problem then know it, and nothing outside the
//! model's file asks which model it is by name. Its settings reach it through one
//! [`StanceSettings`] value ([`StanceModel::configured`]).

pub mod approximate;
pub mod asymptotic;
pub mod force;
pub mod geyer;
pub mod numerical;

pub use approximate::ApproximateStance;
pub use asymptotic::AsymptoticStance;
pub use force::{
    DampedLeg, DaslipLeg, LawKind, LegForce, LegLaw, LinearSpring, LossyLeg, NominalGait,
    SegmentedLeg, TableLeg,
};
pub use geyer::GeyerStance;
pub use numerical::{IntegratedStance, NumericalStance};

pub use crate::model::Failure;

use crate::integrate::Stats;
use crate::model::{State, Touchdown};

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
    /// The work of the leg's damper and actuator, for a leg that loses or gains energy
    /// ([`force::LossyLeg`]); `None` for an elastic leg.
    pub work: Option<EnergyFlow>,
}

/// Where a lossy leg's energy goes over a stance (dimensionless, in `m g l0`): the damper's
/// work (never positive) and the actuator's; their sum is the body's energy change from
/// touchdown to lift-off. Also the peak leg force, which for such a leg need not be at the
/// largest compression.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct EnergyFlow {
    /// Work done on the body by the damper.
    pub damper: f64,
    /// Work done on the body by the actuator.
    pub actuator: f64,
    /// The largest leg force over the stance (body weights), at the accepted steps.
    pub peak_force: f64,
}

impl EnergyFlow {
    /// The net work on the body, `damper + actuator`.
    #[inline]
    pub fn total(&self) -> f64 {
        self.damper + self.actuator
    }
}

/// A stance model: the contact phase at dimensionless stiffness `K`.
///
/// A model computes the stance until the leg regains its rest length
/// ([`StanceModel::rest_length_return`]); the lift-off checks, sampling and map settings have
/// defaults. Adding a model is one file with this trait and a line in [`Dynamics`] and
/// [`Stance`]: the apex map, fixed points, sweeps and the boundary-value problem
/// ([`crate::bvp::solve`]) then work with it.
pub trait StanceModel: Send + Sync {
    /// Short name (`numerical`, `approximate`, `geyer`).
    fn name(&self) -> &'static str;

    /// The stance from `td` until the leg regains its rest length, without the lift-off
    /// checks of [`check_lift_off`] (the boundary-value problem needs the angle there whatever
    /// the velocity), or the failure that prevents it.
    fn rest_length_return(&self, k: f64, td: &Touchdown) -> Result<LiftOff, Failure>;

    /// The lift-off that follows `td`, or the failure that prevents it.
    #[inline]
    fn stance(&self, k: f64, td: &Touchdown) -> Result<LiftOff, Failure> {
        let lo = self.rest_length_return(k, td)?;
        check_lift_off(&lo.state)?;
        Ok(lo)
    }

    /// [`stance`](Self::stance) from each of `items` (stiffness, touchdown), in their order.
    /// A model may compute them together (the numerical one integrates them side by side);
    /// each result is the same as [`stance`](Self::stance)'s.
    #[inline]
    fn stances(&self, items: &[(f64, Touchdown)]) -> Vec<Result<LiftOff, Failure>> {
        items.iter().map(|(k, td)| self.stance(*k, td)).collect()
    }

    /// States at the given times since touchdown (each within `[0, duration]` of a successful
    /// stance), for trajectories and plots.
    fn sample(&self, k: f64, td: &Touchdown, times: &[f64]) -> Vec<State>;

    /// The stance and its states at `times(duration)` since touchdown, in one go (a model that
    /// integrates can sample the same integration instead of repeating it).
    #[inline]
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

    /// [`stance_sampled`](Self::stance_sampled) with the leg force at each state (body
    /// weights), for trajectories: by default [`leg_force`](Self::leg_force) at its
    /// compression; a lossy leg's force depends on more than its length.
    #[inline]
    fn stance_traced(
        &self,
        k: f64,
        td: &Touchdown,
        times: &dyn Fn(f64) -> Vec<f64>,
    ) -> Result<(LiftOff, force::Trace), Failure> {
        let (lo, states) = self.stance_sampled(k, td, times)?;
        let trace = states
            .into_iter()
            .map(|s| {
                let f = self.leg_force(k, 1.0 - s.leg_length());
                (s, f)
            })
            .collect();
        Ok((lo, trace))
    }

    /// The leg force at dimensionless stiffness `k` and compression `c = 1 - L` (for
    /// trajectories and peak forces): the linear spring `k c` unless the model's leg has
    /// another law.
    #[inline]
    fn leg_force(&self, k: f64, compression: f64) -> f64 {
        LinearSpring.force(k, compression)
    }

    /// The angle of the leg's joint at compression `c` (radians), for a leg that has one (the
    /// segmented leg's knee); `None` for a leg without a joint.
    #[inline]
    fn joint_angle(&self, compression: f64) -> Option<f64> {
        let _ = compression;
        None
    }

    /// Whether the model's leg loses and gains energy (a damper, an actuator), so that its
    /// apex map is the full-state map (default false).
    #[inline]
    fn lossy(&self) -> bool {
        false
    }

    /// What a reader of a stability chart of this model must know (a long form for JSON and
    /// reports, a short one for a figure's caption), if anything: the approximate stance says
    /// why it has no stable region.
    #[inline]
    fn stability_note(&self) -> Option<(&'static str, &'static str)> {
        None
    }

    /// The configuration for apex maps, where only the lift-off state matters (a model may
    /// skip work such as locating the largest compression precisely). The apex map applies it.
    #[inline]
    fn for_maps(self) -> Self
    where
        Self: Sized,
    {
        self
    }

    /// The model with the settings `settings` (the integration settings, for a model that
    /// integrates); a closed form without parameters ignores them.
    #[inline]
    fn configured(settings: &StanceSettings) -> Self
    where
        Self: Sized + Default,
    {
        let _ = settings;
        Self::default()
    }
}

/// Everything a stance model may be configured with, in one value: the integration settings
/// (tolerances, driver and method, stance time bound) and the leg force law, those of
/// [`NumericalStance`], for the models that integrate (the closed forms are the linear leg's
/// and ignore the law; the scenario layer refuses another law with them). A model's
/// parameters join it here, so that they reach every model through [`Stance::with_settings`]
/// without a change of signature.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StanceSettings {
    /// How an integrated stance integrates, and the leg force law it integrates.
    pub integration: NumericalStance,
}

impl From<NumericalStance> for StanceSettings {
    #[inline]
    fn from(integration: NumericalStance) -> Self {
        StanceSettings { integration }
    }
}

crate::choice! {
    /// What a stance model is to the others: the reference that the approximations are
    /// compared with, an approximation of it, or a model of another leg.
    pub enum Role: "role" {
        /// The reference dynamics (the full equations); approximations are judged against it.
        Reference = "reference": "the full equations, the reference of the approximations",
        /// An approximation of the reference dynamics (a closed form).
        Approximation = "approximation": "an approximation of the reference dynamics",
        /// Another model in its own right (another leg), not an approximation of the reference.
        Variant = "variant": "a model of another leg, compared with nothing",
    }
}

/// Lift-off checks shared by every model: forward and upward motion are needed for a flight.
#[inline]
pub fn check_lift_off(state: &State) -> Result<(), Failure> {
    if state.vx <= 0.0 {
        Err(Failure::BounceBackwards)
    } else if state.vy <= 0.0 {
        Err(Failure::NoFlight)
    } else {
        Ok(())
    }
}

/// The rest-length return of a closed-form model, with the energy change from touchdown
/// (closed forms need not conserve it).
#[inline]
pub(crate) fn closed_form_lift_off(
    k: f64,
    td: &Touchdown,
    duration: f64,
    state: State,
    max_compression: f64,
) -> Result<LiftOff, Failure> {
    let e0 = td.state().energy(k);
    Ok(LiftOff {
        duration,
        state,
        max_compression,
        energy_drift: (state.energy(k) - e0) / e0,
        stats: Stats::default(),
        work: None,
    })
}

/// Declares the stance models: the [`Dynamics`] choice (name and description of each) and the
/// [`Stance`] enum that holds any of them and dispatches statically.
macro_rules! stance_models {
    ($( $(#[$doc:meta])* $variant:ident($ty:ty) = $name:literal [$integrates:literal, $role:ident] : $describe:literal ),+ $(,)?) => {
        crate::choice! {
            /// The choice of stance dynamics, as named on the command line and in scenarios.
            pub enum Dynamics: "dynamics" {
                $( $(#[$doc])* $variant = $name : $describe ),+
            }
        }

        /// Any of the stance models, dispatched statically (no boxing): what the rest of the
        /// crate holds when the dynamics is chosen at run time.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub enum Stance {
            $( $(#[$doc])* $variant($ty) ),+
        }

        impl Dynamics {
            /// Whether the model integrates its stance (and so has integration settings and
            /// statistics), rather than being a closed form.
            #[inline]
            pub fn integrates(self) -> bool {
                match self {
                    $( Dynamics::$variant => $integrates ),+
                }
            }

            /// The model's role among the others.
            #[inline]
            pub fn role(self) -> Role {
                match self {
                    $( Dynamics::$variant => Role::$role ),+
                }
            }

            /// What a reader of the model's stability chart must know, in full (JSON,
            /// reports), if anything ([`StanceModel::stability_note`]).
            #[inline]
            pub fn stability_note(self) -> Option<&'static str> {
                match self {
                    $( Dynamics::$variant => <$ty>::default().stability_note().map(|n| n.0) ),+
                }
            }

            /// The same in short, for a figure's caption.
            #[inline]
            pub fn stability_note_short(self) -> Option<&'static str> {
                match self {
                    $( Dynamics::$variant => <$ty>::default().stability_note().map(|n| n.1) ),+
                }
            }
        }

        impl Stance {
            /// The model for `dynamics` with the settings `settings`
            /// ([`StanceModel::configured`]).
            #[inline]
            pub fn with_settings(dynamics: Dynamics, settings: &StanceSettings) -> Stance {
                match dynamics {
                    $( Dynamics::$variant => Stance::$variant(<$ty>::configured(settings)) ),+
                }
            }

            /// Which dynamics this is.
            #[inline]
            pub fn dynamics(&self) -> Dynamics {
                match self {
                    $( Stance::$variant(_) => Dynamics::$variant ),+
                }
            }
        }

        $(
            impl From<$ty> for Stance {
                #[inline]
                fn from(s: $ty) -> Self {
                    Stance::$variant(s)
                }
            }
        )+

        // The stance methods are not `#[inline]`: the integration behind them is compiled
        // once, here, for every crate that holds a `Stance`.
        impl StanceModel for Stance {
            #[inline]
            fn name(&self) -> &'static str {
                match self {
                    $( Stance::$variant(s) => s.name() ),+
                }
            }

            #[inline]
            fn leg_force(&self, k: f64, compression: f64) -> f64 {
                match self {
                    $( Stance::$variant(s) => s.leg_force(k, compression) ),+
                }
            }

            #[inline]
            fn joint_angle(&self, compression: f64) -> Option<f64> {
                match self {
                    $( Stance::$variant(s) => s.joint_angle(compression) ),+
                }
            }

            fn rest_length_return(&self, k: f64, td: &Touchdown) -> Result<LiftOff, Failure> {
                match self {
                    $( Stance::$variant(s) => s.rest_length_return(k, td) ),+
                }
            }

            fn stance(&self, k: f64, td: &Touchdown) -> Result<LiftOff, Failure> {
                match self {
                    $( Stance::$variant(s) => s.stance(k, td) ),+
                }
            }

            fn stances(&self, items: &[(f64, Touchdown)]) -> Vec<Result<LiftOff, Failure>> {
                match self {
                    $( Stance::$variant(s) => s.stances(items) ),+
                }
            }

            fn sample(&self, k: f64, td: &Touchdown, times: &[f64]) -> Vec<State> {
                match self {
                    $( Stance::$variant(s) => s.sample(k, td, times) ),+
                }
            }

            fn stance_sampled(
                &self,
                k: f64,
                td: &Touchdown,
                times: &dyn Fn(f64) -> Vec<f64>,
            ) -> Result<(LiftOff, Vec<State>), Failure> {
                match self {
                    $( Stance::$variant(s) => s.stance_sampled(k, td, times) ),+
                }
            }

            fn stance_traced(
                &self,
                k: f64,
                td: &Touchdown,
                times: &dyn Fn(f64) -> Vec<f64>,
            ) -> Result<(LiftOff, force::Trace), Failure> {
                match self {
                    $( Stance::$variant(s) => s.stance_traced(k, td, times) ),+
                }
            }

            #[inline]
            fn lossy(&self) -> bool {
                match self {
                    $( Stance::$variant(s) => s.lossy() ),+
                }
            }

            #[inline]
            fn stability_note(&self) -> Option<(&'static str, &'static str)> {
                match self {
                    $( Stance::$variant(s) => s.stability_note() ),+
                }
            }

            #[inline]
            fn for_maps(self) -> Self {
                match self {
                    $( Stance::$variant(s) => Stance::$variant(s.for_maps()) ),+
                }
            }
        }
    };
}

// The registry: one line per model (and its `pub mod` above): its type, name, whether it
// integrates, its role, and a one-line description.
stance_models! {
    /// The full nonlinear equations (11), integrated numerically.
    Numerical(NumericalStance) = "numerical" [true, Reference]: "full nonlinear stance equations (11), adaptive 8th-order integration",
    /// The paper's linearised closed-form stance (17)-(20).
    Approximate(ApproximateStance) = "approximate" [false, Approximation]: "linearised closed-form stance (17)-(20) of the paper; small angles and compressions",
    /// Geyer, Seyfarth & Blickhan (2005).
    Geyer(GeyerStance) = "geyer" [false, Approximation]: "Geyer, Seyfarth & Blickhan (2005) closed form; small compression, conserved angular momentum",
    /// The stance expanded to second order in `eps = 1/sqrt(K)`, in closed form.
    Asymptotic(AsymptoticStance) = "asymptotic" [false, Approximation]: "second-order expansion in eps = 1/sqrt(K), closed form; energy conserved, alpha of order eps",
}

impl Stance {
    /// The model for `dynamics`; a model that integrates takes the integration settings
    /// `numerical` (the other settings at their defaults).
    #[inline]
    pub fn new(dynamics: Dynamics, numerical: NumericalStance) -> Stance {
        Stance::with_settings(dynamics, &StanceSettings::from(numerical))
    }
}

impl Dynamics {
    /// The reference dynamics (the registry's model of role [`Role::Reference`]), against which
    /// the approximations are judged.
    #[inline]
    pub fn reference() -> Dynamics {
        Dynamics::ALL
            .iter()
            .copied()
            .find(|d| d.role() == Role::Reference)
            .expect("the registry has a reference model")
    }

    /// The dynamics that integrate their stance (and so take any leg force law), quoted and
    /// joined by "or", for messages: `"numerical"`.
    pub fn integrating_quoted() -> String {
        let names: Vec<String> = Dynamics::ALL
            .iter()
            .filter(|d| d.integrates())
            .map(|d| format!("\"{d}\""))
            .collect();
        names.join(" or ")
    }

    /// Whether this is an approximation of the reference dynamics.
    #[inline]
    pub fn is_approximation(self) -> bool {
        self.role() == Role::Approximation
    }
}

impl Default for Dynamics {
    /// The reference dynamics.
    #[inline]
    fn default() -> Self {
        Dynamics::reference()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stance_enum_dispatches_to_each_model() {
        let td = Touchdown::new(1.60, 0.245, 0.50);
        for &d in Dynamics::ALL {
            let s = Stance::new(d, NumericalStance::default());
            assert_eq!(s.name(), d.name());
            assert_eq!(s.dynamics(), d);
            let direct = match d {
                Dynamics::Numerical => NumericalStance::default().stance(15.493, &td),
                Dynamics::Approximate => ApproximateStance.stance(15.493, &td),
                Dynamics::Geyer => GeyerStance.stance(15.493, &td),
                Dynamics::Asymptotic => AsymptoticStance.stance(15.493, &td),
            };
            assert_eq!(s.stance(15.493, &td), direct);
        }
    }

    #[test]
    fn the_registry_says_each_models_kind_and_role() {
        assert_eq!(Dynamics::reference(), Dynamics::Numerical);
        assert_eq!(Dynamics::default(), Dynamics::Numerical);
        let integrated: Vec<_> = Dynamics::ALL.iter().filter(|d| d.integrates()).collect();
        assert_eq!(integrated, [&Dynamics::Numerical]);
        for d in [Dynamics::Approximate, Dynamics::Geyer, Dynamics::Asymptotic] {
            assert!(d.is_approximation(), "{d}");
        }
        assert!(!Dynamics::Numerical.is_approximation());
        // The settings reach the integrated model, and only it.
        let settings = StanceSettings {
            integration: NumericalStance {
                max_duration: 3.0,
                ..Default::default()
            },
        };
        match Stance::with_settings(Dynamics::Numerical, &settings) {
            Stance::Numerical(s) => assert_eq!(s.max_duration, 3.0),
            other => panic!("{other:?}"),
        }
    }
}
