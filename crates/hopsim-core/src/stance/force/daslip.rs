//! The damper-actuator leg (vibly's `daslip`; Heim, Millard, Le Mouel & Badri-Sproewitz 2020):
//! a linear spring of rest length `(1 - f) l0` in series with an actuator of rest length
//! `f l0`, a damper parallel to the actuator. The actuator's length `la` obeys
//! `la' = -(F_s - F_a) / c`, `c = D K`, with `F_s = K ((1 - f) - (L - la))` the spring force
//! and `F_a(t)` the actuator's open-loop force: the spring force of the plain spring-mass
//! stance of the nominal gait, replayed against the time since touchdown and zero after it.
//!
//! On the nominal gait the spring force equals the actuator's, the damper does not move and
//! the stance is the plain one; as `D` grows the damper stops moving at all and the leg is the
//! plain spring; as `D` falls to zero the spring force follows the actuator's.
//! Dimensionless: `D` in units of `sqrt(l0/g)`, forces in body weights.

use super::lossy::{body, fallen, lossy_lift_off, trace_steps, LossyLeg, LossySettings, Trace};
use super::{LegForce, LinearSpring};
use crate::integrate::{integrate_dop853_to_event, Control, Ending, Event, Rhs, StepView};
use crate::model::{Apex, Failure, Touchdown};
use crate::stance::{EnergyFlow, IntegratedStance, LiftOff, StanceModel};
use std::sync::Mutex;

/// The nominal gait whose stance the actuator replays: the plain spring-mass stance at
/// stiffness `k` and angle of attack `alpha` from the apex `apex` (dimensionless).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NominalGait {
    /// Dimensionless stiffness of the nominal gait.
    pub k: f64,
    /// Its angle of attack from the vertical, rad.
    pub alpha: f64,
    /// Its apex (height in leg lengths, speed in `sqrt(g l0)`).
    pub apex: Apex,
}

/// The damper-actuator leg.
#[derive(Debug, Clone, Copy)]
pub struct DaslipLeg {
    fraction: f64,
    damping: f64,
    profile: &'static Profile,
}

/// Why parameters do not make a damper-actuator leg.
#[derive(Debug, Clone, PartialEq)]
pub enum DaslipError {
    /// The actuator's fraction of the leg is not in (0, 1).
    Fraction(f64),
    /// The damping time `D` is not a positive number.
    Damping(f64),
    /// The nominal apex is not above the nominal touchdown height.
    NominalBelowTouchdown(f64, f64),
    /// The nominal gait's stance fails.
    NominalStance(Failure),
    /// The nominal stiffness is not a positive number.
    NominalStiffness(f64),
}

impl std::fmt::Display for DaslipError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use crate::text::fmt_num;
        match self {
            DaslipError::Fraction(x) => write!(
                f,
                "the actuator's fraction of the leg must be between 0 and 1 (exclusive), got {}",
                fmt_num(*x)
            ),
            DaslipError::Damping(d) => write!(
                f,
                "the damping time D = c / k must be a positive number, got {}",
                fmt_num(*d)
            ),
            DaslipError::NominalBelowTouchdown(h, t) => write!(
                f,
                "the nominal apex ({} leg lengths) must be above the touchdown height l0 cos(alpha) ({} leg lengths)",
                fmt_num(*h),
                fmt_num(*t)
            ),
            DaslipError::NominalStance(e) => write!(
                f,
                "the nominal gait's stance (the plain spring-mass stance the actuator replays) fails: {e} ({})",
                e.describe()
            ),
            DaslipError::NominalStiffness(k) => write!(
                f,
                "the nominal gait needs a positive stiffness, got {}",
                fmt_num(*k)
            ),
        }
    }
}

impl std::error::Error for DaslipError {}

/// Samples of the nominal stance's spring force against the time since touchdown, for cubic
/// Hermite interpolation: forces and their rates at `n + 1` equally spaced times over the
/// nominal contact time.
#[derive(Debug, PartialEq)]
struct Profile {
    gait: NominalGait,
    duration: f64,
    dt: f64,
    force: Vec<f64>,
    rate: Vec<f64>,
}

/// Intervals of the replayed force: with cubic Hermite interpolation its error is of order
/// `(T/n)^4 K^3 / 384`, below 1e-13 body weights for the stiffnesses of running.
const PROFILE_INTERVALS: usize = 4000;

/// The profiles in use, each once.
static PROFILES: Mutex<Vec<&'static Profile>> = Mutex::new(Vec::new());

impl Profile {
    /// The profile of `gait`, computed once.
    fn of(gait: NominalGait) -> Result<&'static Profile, DaslipError> {
        let mut known = PROFILES.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(&p) = known.iter().find(|p| p.gait == gait) {
            return Ok(p);
        }
        let p: &'static Profile = Box::leak(Box::new(Profile::new(gait)?));
        known.push(p);
        Ok(p)
    }

    fn new(gait: NominalGait) -> Result<Profile, DaslipError> {
        let k = gait.k;
        if !(k > 0.0 && k.is_finite()) {
            return Err(DaslipError::NominalStiffness(k));
        }
        let td_height = gait.alpha.cos();
        if !(gait.apex.height > td_height) {
            return Err(DaslipError::NominalBelowTouchdown(
                gait.apex.height,
                td_height,
            ));
        }
        let td = Touchdown::new(
            gait.apex.speed,
            (2.0 * (gait.apex.height - td_height)).sqrt(),
            gait.alpha,
        );
        let stance = IntegratedStance {
            tolerances: crate::integrate::Tolerances {
                rtol: 1e-13,
                atol: 1e-13,
            },
            law: LinearSpring,
            ..IntegratedStance::default()
        };
        let lo = stance
            .rest_length_return(k, &td)
            .map_err(DaslipError::NominalStance)?;
        let n = PROFILE_INTERVALS;
        let dt = lo.duration / n as f64;
        let times: Vec<f64> = (0..=n).map(|i| i as f64 * dt).collect();
        let states = stance.sample(k, &td, &times);
        let (mut force, mut rate) = (Vec::with_capacity(n + 1), Vec::with_capacity(n + 1));
        for s in &states {
            let l = s.leg_length();
            force.push(k * (1.0 - l));
            rate.push(-k * s.leg_rate());
        }
        // The stance begins and ends at the rest length: no force there.
        force[0] = 0.0;
        force[n] = 0.0;
        Ok(Profile {
            gait,
            duration: lo.duration,
            dt,
            force,
            rate,
        })
    }

    /// The replayed force at time `t` since touchdown (zero outside the nominal stance).
    #[inline(always)]
    fn at(&self, t: f64) -> f64 {
        if !(t > 0.0 && t < self.duration) {
            return 0.0;
        }
        let u = t / self.dt;
        let i = (u as usize).min(self.force.len() - 2);
        let s = u - i as f64;
        let (f0, f1) = (self.force[i], self.force[i + 1]);
        let (d0, d1) = (self.rate[i] * self.dt, self.rate[i + 1] * self.dt);
        let s2 = s * s;
        let s3 = s2 * s;
        (2.0 * s3 - 3.0 * s2 + 1.0) * f0
            + (s3 - 2.0 * s2 + s) * d0
            + (-2.0 * s3 + 3.0 * s2) * f1
            + (s3 - s2) * d1
    }
}

impl DaslipLeg {
    /// The leg with actuator fraction `fraction` of the leg (in (0, 1)), damping time
    /// `damping` (`D = c / k`, dimensionless, positive) and the nominal gait whose stance
    /// the actuator replays.
    pub fn new(fraction: f64, damping: f64, nominal: NominalGait) -> Result<Self, DaslipError> {
        if !(fraction > 0.0 && fraction < 1.0) {
            return Err(DaslipError::Fraction(fraction));
        }
        if !(damping > 0.0 && damping.is_finite()) {
            return Err(DaslipError::Damping(damping));
        }
        Ok(DaslipLeg {
            fraction,
            damping,
            profile: Profile::of(nominal)?,
        })
    }

    /// The actuator's fraction `f` of the leg's rest length.
    #[inline]
    pub fn fraction(&self) -> f64 {
        self.fraction
    }

    /// The damping time `D = c / k` (dimensionless).
    #[inline]
    pub fn damping(&self) -> f64 {
        self.damping
    }

    /// The nominal gait.
    #[inline]
    pub fn nominal(&self) -> NominalGait {
        self.profile.gait
    }

    /// The nominal contact time, over which the actuator's force is replayed.
    #[inline]
    pub fn nominal_contact_time(&self) -> f64 {
        self.profile.duration
    }

    /// The actuator's force at time `t` since touchdown (body weights).
    #[inline]
    pub fn actuator_force(&self, t: f64) -> f64 {
        self.profile.at(t)
    }
}

impl PartialEq for DaslipLeg {
    fn eq(&self, o: &Self) -> bool {
        self.fraction == o.fraction
            && self.damping == o.damping
            && self.profile.gait == o.profile.gait
    }
}

/// What a damper-actuator leg is written and read as: its parameters.
#[derive(serde::Serialize, serde::Deserialize)]
struct DaslipParameters {
    actuator_fraction: f64,
    damping: f64,
    nominal: NominalGait,
}

impl serde::Serialize for DaslipLeg {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        DaslipParameters {
            actuator_fraction: self.fraction,
            damping: self.damping,
            nominal: self.profile.gait,
        }
        .serialize(s)
    }
}

impl<'de> serde::Deserialize<'de> for DaslipLeg {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let p = DaslipParameters::deserialize(d)?;
        DaslipLeg::new(p.actuator_fraction, p.damping, p.nominal).map_err(serde::de::Error::custom)
    }
}

impl LegForce for DaslipLeg {
    fn name(&self) -> &'static str {
        "daslip"
    }

    /// The spring force with the actuator at its rest length (the plain spring, `K c`).
    #[inline]
    fn force(&self, k: f64, c: f64) -> f64 {
        LinearSpring.force(k, c)
    }

    #[inline]
    fn stiffness(&self, k: f64, c: f64) -> f64 {
        LinearSpring.stiffness(k, c)
    }

    #[inline]
    fn potential(&self, k: f64, c: f64) -> f64 {
        LinearSpring.potential(k, c)
    }
}

/// The stance equations in the state `(X, Y, X', Y', t, la, W_a, W_d)`: the body, the time
/// since touchdown, the actuator's length and the work of actuator and damper.
#[derive(Debug, Clone, Copy)]
struct DaslipRhs {
    k: f64,
    fraction: f64,
    /// The damper's coefficient `c = D K`.
    c: f64,
    profile: &'static Profile,
}

impl DaslipRhs {
    /// The spring's force.
    #[inline(always)]
    fn spring_force(&self, y: &[f64; 8]) -> f64 {
        let l = (y[0] * y[0] + y[1] * y[1]).sqrt();
        self.k * ((1.0 - self.fraction) - (l - y[5]))
    }
}

impl Rhs<8> for DaslipRhs {
    #[inline(always)]
    fn rhs(&self, y: &[f64; 8]) -> [f64; 8] {
        let l = (y[0] * y[0] + y[1] * y[1]).sqrt();
        let fs = self.k * ((1.0 - self.fraction) - (l - y[5]));
        let fa = self.profile.at(y[4]);
        let la_rate = -(fs - fa) / self.c;
        let q = fs / l;
        [
            y[2],
            y[3],
            q * y[0],
            q * y[1] - 1.0,
            1.0,
            la_rate,
            fa * la_rate,
            (fs - fa) * la_rate,
        ]
    }

    #[inline]
    fn step_hint(&self) -> Option<f64> {
        // The spring's time scale, or the damper's relaxation time `D` if shorter.
        Some((0.3 / (self.k + 1.0).sqrt()).min(self.c / self.k))
    }
}

/// Lift-off: the spring regains its rest length, `(L - la) - (1 - f)` rising through zero.
struct SpringAtRest {
    fraction: f64,
}

impl Event<8> for SpringAtRest {
    #[inline(always)]
    fn value(&self, y: &[f64; 8]) -> f64 {
        (y[0] * y[0] + y[1] * y[1]).sqrt() - y[5] - (1.0 - self.fraction)
    }
    #[inline(always)]
    fn rate(&self, y: &[f64; 8], f: &[f64; 8]) -> f64 {
        let l = (y[0] * y[0] + y[1] * y[1]).sqrt();
        (y[0] * y[2] + y[1] * y[3]) / l - f[5]
    }
}

impl LossyLeg for DaslipLeg {
    fn lossy_stance(
        &self,
        settings: &LossySettings,
        k: f64,
        td: &Touchdown,
        times: Option<&dyn Fn(f64) -> Vec<f64>>,
    ) -> (Result<LiftOff, Failure>, Trace) {
        if !(k > 0.0 && k.is_finite()) || td.l_d() <= 0.0 {
            return (Err(Failure::NoFlight), Vec::new());
        }
        let sys = DaslipRhs {
            k,
            fraction: self.fraction,
            c: self.damping * k,
            profile: self.profile,
        };
        let s0 = td.state();
        let y0 = [s0.x, s0.y, s0.vx, s0.vy, 0.0, self.fraction, 0.0, 0.0];
        let mut steps: Vec<StepView<8>> = Vec::new();
        let record = times.is_some();
        let (mut min_l2, mut peak, mut fell) = (1.0f64, 0.0f64, false);
        let out = integrate_dop853_to_event(
            &sys,
            &SpringAtRest {
                fraction: self.fraction,
            },
            0.0,
            y0,
            settings.max_duration,
            &settings.tolerances,
            |step| {
                let y = &step.y1;
                min_l2 = min_l2.min(y[0] * y[0] + y[1] * y[1]);
                peak = peak.max(sys.spring_force(y));
                if record {
                    steps.push(*step);
                }
                fell = fallen(y);
                if fell {
                    Control::Abort
                } else {
                    Control::Continue
                }
            },
        );
        let trace = match times {
            Some(times) => trace_steps(&sys, &steps, &times(out.t), |y| sys.spring_force(y)),
            None => Vec::new(),
        };
        let result = match out.ending {
            Ending::Event => lossy_lift_off(
                &s0,
                body(&out.y),
                out.t,
                min_l2.sqrt(),
                EnergyFlow {
                    damper: out.y[7],
                    actuator: out.y[6],
                    peak_force: peak,
                },
                out.stats,
            ),
            Ending::Aborted if fell => Err(Failure::Fall),
            Ending::Aborted | Ending::TimeLimit => Err(Failure::NoLiftOff),
            Ending::Failed => Err(Failure::IntegrationFailed),
        };
        (result, trace)
    }
}
