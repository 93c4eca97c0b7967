//! The bipedal spring-mass model (Geyer, Seyfarth & Blickhan 2006): a point mass on two
//! massless legs of one force law, rest length `l0`, which explains walking, grounded running
//! and running as solutions of one model.
//!
//! The swing leg lands at the angle of attack when the body, moving down, reaches the landing
//! height `cos(alpha)` (`l0 sin(alpha0)`); a leg takes off when it regains its rest length
//! while lengthening. Phases: flight, single support, double support ([`BipedPhase`]). The
//! legs alternate: the leg that lands next is the one that did not land last.
//!
//! Its parts: `phases`, the equations of motion and the events of each phase; `walk`, the
//! steps between Poincare sections (the vertical leg orientation, VLO, and the apex), runs of
//! many steps and the return map on a section.
//!
//! Dimensionless as the one-leg model: lengths in `l0`, time in `sqrt(l0/g)`, forces in body
//! weights, `K = k l0 / (m g)`, the angle of attack from the vertical.

mod phases;
mod walk;

pub use walk::{
    BipedRun, BipedSample, BipedStep, Crossing, RunEnd, SectionMap, StepTrace, MAX_RUN_STEPS,
};

use crate::integrate::{Backend, Tolerances};
use crate::stance::LegLaw;
use serde::Serialize;

crate::choice! {
    /// Which model of the runner a scenario simulates.
    pub enum ModelKind: "model" {
        /// One leg: the spring-mass runner of the paper.
        Slip = "slip": "the spring-mass runner: a point mass on one massless leg (the paper's model)",
        /// Two legs: walking, grounded running and running.
        Bipedal = "bipedal": "a point mass on two massless legs: walking, grounded running and running (Geyer et al. 2006)",
    }
}

// (A choice! enum cannot derive Default.)
#[allow(clippy::derivable_impls)]
impl Default for ModelKind {
    #[inline]
    fn default() -> Self {
        ModelKind::Slip
    }
}

crate::choice! {
    /// The phase of the bipedal model.
    pub enum BipedPhase: "phase" {
        /// Both legs off the ground.
        Flight = "flight": "both legs off the ground",
        /// One leg on the ground.
        Single = "single_support": "one leg on the ground",
        /// Both legs on the ground.
        Double = "double_support": "both legs on the ground",
    }
}

crate::choice! {
    /// The gait of a step (or a periodic gait).
    pub enum Gait: "gait" {
        /// No flight, the body highest at mid-stance (the VLO): double-humped ground force.
        Walking = "walking": "no flight phase, the body highest at the vertical leg orientation (a double-humped ground force)",
        /// No flight, the body lowest at mid-stance: a single-humped force without flight.
        GroundedRunning = "grounded_running": "no flight phase, the body lowest at the vertical leg orientation (a single-humped ground force)",
        /// A flight phase, no double support.
        Running = "running": "a flight phase between the stances",
    }
}

crate::choice! {
    /// A Poincare section of the bipedal model.
    pub enum Section: "section" {
        /// The vertical leg orientation: the single-support leg vertical, the body above its
        /// foot (state: height and vertical speed; forward speed from the energy).
        Vlo = "vlo": "the vertical leg orientation: the single-support leg vertical, the body above its foot",
        /// The apex of a flight phase (state: height and forward speed).
        Apex = "apex": "the apex of a flight phase",
    }
}

impl Gait {
    /// The gait of a step that had `flight` and `double` time in the air and in double
    /// support, and (if it passed the VLO) the leg force there in body weights: running with a
    /// flight phase; without, walking when the body is highest at the VLO (the leg force below
    /// the weight) and grounded running when it is lowest there (or when the step had neither
    /// flight nor double support).
    pub fn classify(flight: f64, double: f64, vlo_force: Option<f64>) -> Gait {
        if flight > 0.0 {
            Gait::Running
        } else {
            match vlo_force {
                Some(f) if f > 1.0 => Gait::GroundedRunning,
                Some(_) => Gait::Walking,
                None if double > 0.0 => Gait::Walking,
                None => Gait::GroundedRunning,
            }
        }
    }
}

/// Settings of the bipedal model's integration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BipedSettings {
    /// Step-size control tolerances (default 1e-10, 1e-10).
    pub tolerances: Tolerances,
    /// Which driver and method take the adaptive steps (default: the native RKN12(10)).
    pub backend: Backend,
    /// Bound on the dimensionless duration of one support phase (default 10); beyond it:
    /// `no_lift_off`.
    pub max_phase_time: f64,
    /// The body falls when its height drops to this (default 0: the body at the ground).
    pub fall_height: f64,
    /// Locate each peak of the leg and ground forces inside the integrator's steps (default
    /// true); without, the peaks are the largest forces at the accepted steps, which is enough
    /// for the return map.
    pub exact_peaks: bool,
}

impl Default for BipedSettings {
    fn default() -> Self {
        BipedSettings {
            tolerances: Tolerances::default(),
            backend: Backend::default(),
            max_phase_time: 10.0,
            fall_height: 0.0,
            exact_peaks: true,
        }
    }
}

/// The bipedal model: both legs' law and stiffness, the angle of attack and the settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Biped {
    /// The legs' force law (an elastic one).
    pub law: LegLaw,
    /// Dimensionless stiffness `K` of each leg.
    pub k: f64,
    /// Angle of attack from the vertical, rad: the swing leg lands at `-alpha`, at the
    /// height `cos(alpha)`.
    pub alpha: f64,
    /// The integration settings.
    pub settings: BipedSettings,
}

/// Why parameters make no bipedal model.
#[derive(Debug, Clone, PartialEq)]
pub enum BipedError {
    /// A lossy law (the bipedal model's legs are elastic).
    LossyLaw(&'static str),
    /// The stiffness is not a positive finite number.
    Stiffness(f64),
    /// The angle is not in `(0, pi/2)`.
    Angle(f64),
}

impl std::fmt::Display for BipedError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use crate::text::fmt_num;
        match self {
            BipedError::LossyLaw(name) => write!(
                f,
                "the bipedal model takes an elastic leg law (linear, segmented or table), not '{name}'"
            ),
            BipedError::Stiffness(k) => write!(
                f,
                "the stiffness must be a positive finite number, got K = {}",
                fmt_num(*k)
            ),
            BipedError::Angle(a) => write!(
                f,
                "the angle of attack must lie between 0 and 90 deg, got {} rad from the vertical",
                fmt_num(*a)
            ),
        }
    }
}

impl std::error::Error for BipedError {}

impl Biped {
    /// The model with legs of `law` at stiffness `k` and angle of attack `alpha` (from the
    /// vertical), default settings.
    pub fn new(law: LegLaw, k: f64, alpha: f64) -> Result<Biped, BipedError> {
        if law.is_lossy() {
            return Err(BipedError::LossyLaw(law.name()));
        }
        if !(k > 0.0 && k.is_finite()) {
            return Err(BipedError::Stiffness(k));
        }
        if !(alpha > 0.0 && alpha < std::f64::consts::FRAC_PI_2) {
            return Err(BipedError::Angle(alpha));
        }
        Ok(Biped {
            law,
            k,
            alpha,
            settings: BipedSettings::default(),
        })
    }

    /// The same model with other settings.
    pub fn with_settings(self, settings: BipedSettings) -> Biped {
        Biped { settings, ..self }
    }

    /// The landing height `cos(alpha)`.
    #[inline]
    pub fn landing_height(&self) -> f64 {
        self.alpha.cos()
    }

    /// The leg force (body weights) at leg length `l` (zero beyond the rest length).
    #[inline]
    pub fn leg_force(&self, l: f64) -> f64 {
        if l >= 1.0 {
            0.0
        } else {
            self.law.force(self.k, 1.0 - l)
        }
    }

    /// The elastic energy of a leg at length `l`.
    #[inline]
    pub fn leg_energy(&self, l: f64) -> f64 {
        if l >= 1.0 {
            0.0
        } else {
            self.law.potential(self.k, 1.0 - l)
        }
    }

    /// The forward speed at the VLO at `height` with vertical speed `vy` on the energy level
    /// `energy`, if the level reaches it (the single-support leg is compressed to `height`).
    pub fn vlo_speed(&self, energy: f64, height: f64, vy: f64) -> Option<f64> {
        if !(height > 0.0 && height <= 1.0) {
            return None;
        }
        let v2 = 2.0 * (energy - height - self.leg_energy(height)) - vy * vy;
        (v2 > 0.0).then(|| v2.sqrt())
    }

    /// The energy of a VLO at `height` with forward speed `vx` and vertical speed `vy`.
    pub fn vlo_energy(&self, height: f64, vx: f64, vy: f64) -> f64 {
        height + 0.5 * (vx * vx + vy * vy) + self.leg_energy(height)
    }

    /// The mechanical energy of a configuration: height, kinetic and both legs' elastic energy.
    pub fn energy(&self, c: &Config) -> f64 {
        let s = &c.s;
        let mut e = s[1] + 0.5 * (s[2] * s[2] + s[3] * s[3]);
        for foot in c.feet.iter().flatten() {
            e += self.leg_energy((s[0] - foot).hypot(s[1]));
        }
        e
    }
}

/// A configuration of the model: time, the body's state `(x, y, x', y')`, each leg's foot
/// (its forward position on the ground, `None` when the leg swings) and the leg that lands
/// next.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Config {
    /// Time.
    pub t: f64,
    /// `(x, y, x', y')`.
    pub s: [f64; 4],
    /// The feet of legs 0 and 1 on the ground.
    pub feet: [Option<f64>; 2],
    /// The leg that lands next.
    pub next: usize,
    /// The foot placed last (for step lengths).
    pub last_foot: Option<f64>,
}

impl Config {
    /// The phase.
    pub fn phase(&self) -> BipedPhase {
        match self.feet.iter().flatten().count() {
            0 => BipedPhase::Flight,
            1 => BipedPhase::Single,
            _ => BipedPhase::Double,
        }
    }

    /// At the VLO on leg 0 (its foot at `x = 0`) at `height` with forward speed `vx` and
    /// vertical speed `vy`, leg 1 swinging.
    pub fn at_vlo(height: f64, vx: f64, vy: f64) -> Config {
        Config {
            t: 0.0,
            s: [0.0, height, vx, vy],
            feet: [Some(0.0), None],
            next: 1,
            last_foot: Some(0.0),
        }
    }

    /// At an apex at `height` with forward speed `vx` (at `x = 0`), both legs swinging, leg 0
    /// to land first.
    pub fn at_apex(height: f64, vx: f64) -> Config {
        Config {
            t: 0.0,
            s: [0.0, height, vx, 0.0],
            feet: [None, None],
            next: 0,
            last_foot: None,
        }
    }
}

#[cfg(test)]
mod tests;
