//! The damped, thrusting leg: a linear spring and a damper in parallel,
//! `F = K (l_r - L) - c L'`, with energy put back by a thrust: the rest length `l_r` is `l0`
//! until the largest compression and then grows with the leg's extension, linearly, by
//! `thrust` where the leg is back at `l0`: `l_r = 1 + thrust (L - L_min) / (1 - L_min)` for
//! `L >= L_min` (smooth, so that the integration sees no kink; the leg lifts off once the
//! spring no longer pushes harder than the damper holds). A damper can pull, so lift-off is where the
//! leg force falls to zero, not where the leg regains a length; a stance where it never does
//! ends as `no_lift_off`. At lift-off the spring still holds `(K (l_r - L))^2 / (2 K)`, which
//! the massless leg's damper dissipates as it relaxes in flight: the damper's work includes
//! it, so that the body's energy change is the actuator's work plus the damper's.
//! Dimensionless: `c` in `m sqrt(g / l0)`, the thrust in leg lengths.

use super::lossy::{body, fallen, lossy_lift_off, trace_steps, LossyLeg, LossySettings, Trace};
use super::{LegForce, LinearSpring};
use crate::integrate::{integrate_dop853_to_event, Control, Ending, Event, Rhs, Stats, StepView};
use crate::model::{Failure, Touchdown};
use crate::stance::{EnergyFlow, LiftOff};

/// The damped, thrusting leg.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DampedLeg {
    /// The damper's coefficient `c` (dimensionless).
    pub damping: f64,
    /// The growth of the rest length from the largest compression to `l0` (leg lengths).
    pub thrust: f64,
}

/// Why parameters do not make a damped leg.
#[derive(Debug, Clone, PartialEq)]
pub enum DampedError {
    /// The damping is not a number at least zero.
    Damping(f64),
    /// The thrust is not a number at least zero.
    Thrust(f64),
}

impl std::fmt::Display for DampedError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use crate::text::fmt_num;
        match self {
            DampedError::Damping(c) => write!(
                f,
                "the damping must be a finite number of at least 0, got {}",
                fmt_num(*c)
            ),
            DampedError::Thrust(t) => write!(
                f,
                "the thrust must be a finite length of at least 0 and less than the leg, got {} leg lengths",
                fmt_num(*t)
            ),
        }
    }
}

impl std::error::Error for DampedError {}

impl DampedLeg {
    /// The leg with damper coefficient `damping` and `thrust` (both dimensionless, at least 0;
    /// the thrust less than the leg).
    pub fn new(damping: f64, thrust: f64) -> Result<Self, DampedError> {
        if !(damping >= 0.0 && damping.is_finite()) {
            return Err(DampedError::Damping(damping));
        }
        if !(0.0..1.0).contains(&thrust) {
            return Err(DampedError::Thrust(thrust));
        }
        Ok(DampedLeg { damping, thrust })
    }
}

impl LegForce for DampedLeg {
    fn name(&self) -> &'static str {
        "damped"
    }

    /// The spring's force at rest length `l0` (the plain spring, `K c`; the damper's force
    /// needs the leg's rate).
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

/// The stance equations in the state `(X, Y, X', Y', W_a, W_d)`; `l_min` is the largest
/// compression's leg length once it is passed (the rest length is `l0` before).
#[derive(Debug, Clone, Copy)]
struct DampedRhs {
    k: f64,
    c: f64,
    thrust: f64,
    l_min: Option<f64>,
}

/// The leg's length, rate and rest length with its rate, and the spring's and the leg's
/// force, at a state.
struct Leg {
    l: f64,
    rate: f64,
    rest_rate: f64,
    spring: f64,
    force: f64,
}

impl DampedRhs {
    #[inline(always)]
    fn leg(&self, y: &[f64; 6]) -> Leg {
        let l = (y[0] * y[0] + y[1] * y[1]).sqrt();
        let rate = (y[0] * y[2] + y[1] * y[3]) / l;
        let (rest, rest_rate) = match self.l_min {
            Some(lm) if self.thrust > 0.0 => {
                let s = (l - lm) / (1.0 - lm);
                if s <= 0.0 {
                    (1.0, 0.0)
                } else {
                    (1.0 + self.thrust * s, self.thrust * rate / (1.0 - lm))
                }
            }
            _ => (1.0, 0.0),
        };
        let spring = self.k * (rest - l);
        Leg {
            l,
            rate,
            rest_rate,
            spring,
            force: spring - self.c * rate,
        }
    }
}

impl Rhs<6> for DampedRhs {
    #[inline(always)]
    fn rhs(&self, y: &[f64; 6]) -> [f64; 6] {
        let g = self.leg(y);
        let q = g.force / g.l;
        [
            y[2],
            y[3],
            q * y[0],
            q * y[1] - 1.0,
            g.spring * g.rest_rate,
            -self.c * g.rate * g.rate,
        ]
    }

    #[inline]
    fn step_hint(&self) -> Option<f64> {
        Some(0.3 / (self.k + 1.0).sqrt())
    }
}

/// The largest compression: `X X' + Y Y'` rising through zero.
struct Bottom;

impl Event<6> for Bottom {
    #[inline(always)]
    fn value(&self, y: &[f64; 6]) -> f64 {
        y[0] * y[2] + y[1] * y[3]
    }
    #[inline(always)]
    fn rate(&self, y: &[f64; 6], f: &[f64; 6]) -> f64 {
        y[2] * y[2] + y[3] * y[3] + y[0] * f[2] + y[1] * f[3]
    }
}

/// Lift-off: the leg force falls through zero (`-F` rising).
struct ForceGone<'a>(&'a DampedRhs);

impl Event<6> for ForceGone<'_> {
    #[inline(always)]
    fn value(&self, y: &[f64; 6]) -> f64 {
        -self.0.leg(y).force
    }
    #[inline(always)]
    fn rate(&self, y: &[f64; 6], f: &[f64; 6]) -> f64 {
        let g = self.0.leg(y);
        // L'' = (X'^2 + Y'^2 + X X'' + Y Y'') / L - L'^2 / L.
        let acc = (y[2] * y[2] + y[3] * y[3] + y[0] * f[2] + y[1] * f[3] - g.rate * g.rate) / g.l;
        -(self.0.k * (g.rest_rate - g.rate) - self.0.c * acc)
    }
}

impl LossyLeg for DampedLeg {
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
        let s0 = td.state();
        let mut sys = DampedRhs {
            k,
            c: self.damping,
            thrust: self.thrust,
            l_min: None,
        };
        let record = times.is_some();
        let mut steps: Vec<(DampedRhs, StepView<6>)> = Vec::new();
        let (mut min_l2, mut peak, mut fell) = (1.0f64, 0.0f64, false);
        let mut stats = Stats::default();
        let mut observe = |sys: &DampedRhs, step: &StepView<6>| {
            let y = &step.y1;
            min_l2 = min_l2.min(y[0] * y[0] + y[1] * y[1]);
            peak = peak.max(sys.leg(y).force);
            if record {
                steps.push((*sys, *step));
            }
            fell = fallen(y);
            if fell {
                Control::Abort
            } else {
                Control::Continue
            }
        };
        // Compression, to the largest compression.
        let y0 = [s0.x, s0.y, s0.vx, s0.vy, 0.0, 0.0];
        let tol = &settings.tolerances;
        let down =
            integrate_dop853_to_event(&sys, &Bottom, 0.0, y0, settings.max_duration, tol, |s| {
                observe(&sys, s)
            });
        stats.add(&down.stats);
        let end = if down.ending == Ending::Event {
            // Extension, with the thrust, until the force is gone.
            let bottom = down.y;
            // (The observer saw the step cut at the bottom: the smallest length is known.)
            let lm = (bottom[0] * bottom[0] + bottom[1] * bottom[1]).sqrt();
            sys.l_min = Some(lm);
            let up_sys = sys;
            let up = integrate_dop853_to_event(
                &up_sys,
                &ForceGone(&up_sys),
                down.t,
                bottom,
                settings.max_duration,
                tol,
                |s| observe(&up_sys, s),
            );
            stats.add(&up.stats);
            up
        } else {
            down
        };
        let trace = match times {
            Some(times) => {
                let t = times(end.t);
                // Each phase's steps with its own equations.
                let split = steps.partition_point(|(s, _)| s.l_min.is_none());
                let (a, b) = steps.split_at(split);
                let views = |v: &[(DampedRhs, StepView<6>)]| -> Vec<StepView<6>> {
                    v.iter().map(|(_, s)| *s).collect()
                };
                let t_split = b.first().map_or(f64::INFINITY, |(_, s)| s.t0);
                let (ta, tb): (Vec<f64>, Vec<f64>) = (
                    t.iter().copied().filter(|&x| x < t_split).collect(),
                    t.iter().copied().filter(|&x| x >= t_split).collect(),
                );
                let phase = |v: &[(DampedRhs, StepView<6>)], times: &[f64]| match v.first() {
                    Some((s, _)) => trace_steps(s, &views(v), times, |y| s.leg(y).force),
                    None => Vec::new(),
                };
                let mut out = phase(a, &ta);
                out.extend(phase(b, &tb));
                out
            }
            None => Vec::new(),
        };
        let result = match end.ending {
            Ending::Event => {
                // The spring's energy left at lift-off goes to the damper.
                let g = sys.leg(&end.y);
                let left = 0.5 * g.spring * g.spring / k;
                lossy_lift_off(
                    &s0,
                    body(&end.y),
                    end.t,
                    min_l2.sqrt(),
                    EnergyFlow {
                        damper: end.y[5] - left,
                        actuator: end.y[4],
                        peak_force: peak,
                    },
                    stats,
                )
            }
            Ending::Aborted if fell => Err(Failure::Fall),
            Ending::Aborted | Ending::TimeLimit => Err(Failure::NoLiftOff),
            Ending::Failed => Err(Failure::IntegrationFailed),
        };
        (result, trace)
    }
}
