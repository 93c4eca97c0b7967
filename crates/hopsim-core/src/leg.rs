//! Leg placement: the angle of attack at touchdown as a function of the flight state (the
//! apex, the time since the apex, the previous step), behind one interface, [`LegPolicy::place`].
//!
//! Three policies (dimensionless units of [`crate::model`]; `alpha` is from the VERTICAL, the
//! scenario's `alpha0 = 90 deg - alpha` from the HORIZONTAL):
//!
//! - [`LegPolicy::Fixed`]: the leg waits at the angle of attack `alpha`; touchdown when
//!   `y = cos(alpha)`, `V_Y = sqrt(2 (y_a - cos(alpha)))`.
//! - [`LegPolicy::Retraction`]: swing-leg retraction (Seyfarth, Geyer & Herr 2003): from the
//!   apex on, the leg's angle from the horizontal grows at the constant rate `omega_R`,
//!   `alpha0(t) = alpha_R + omega_R t` (`t` since the apex), capped at 90 deg (vertical leg) and,
//!   for protraction (`omega_R < 0`), at 0 deg (horizontal leg). Touchdown at the first `t > 0`
//!   with `y(t) = y_a - t^2 / 2 = sin(alpha0(t))`, a scalar root of the closed-form flight (see
//!   [`retraction_touchdown`]). With `omega_R = 0` it is the fixed policy, bit for bit.
//! - [`LegPolicy::Deadbeat`]: per step, the touchdown angle whose stance brings the next apex to
//!   a target height, by a scan of the angles and a bracketing root solve on the stance map (see
//!   [`deadbeat_touchdown`]); when no angle reaches the target, the angle of the closest
//!   reachable apex, and the step records that it missed.
//!
//! The three policies depend on the apex alone (not on the previous step), so the apex map stays
//! a map of the apex state and energy is conserved by it as by the stance.

use crate::flight::{apex_after, touchdown_after};
use crate::model::{Apex, Failure, Leg, Touchdown};
use crate::stance::StanceModel;
use std::f64::consts::FRAC_PI_2;

crate::choice! {
    /// The names of the leg-placement policies (the scenario key `leg.policy`).
    pub enum PolicyKind: "leg policy" {
        /// The leg waits at the angle of attack.
        Fixed = "fixed": "the leg waits at the angle of attack (the default)",
        /// Swing-leg retraction at a constant rate from the apex.
        Retraction = "retraction": "the leg rotates from the angle alpha_R at the apex at the constant rate omega_R",
        /// Per step, the angle that brings the next apex to a target height.
        Deadbeat = "deadbeat": "per step, the touchdown angle that brings the next apex to the target height",
    }
}

/// A leg-placement policy (dimensionless). The angle of attack at the apex (`alpha_R` of the
/// retraction, the reference angle of the deadbeat policy) is the [`Leg`]'s `alpha`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
#[serde(tag = "policy", rename_all = "snake_case")]
pub enum LegPolicy {
    /// The leg waits at `alpha`.
    #[default]
    Fixed,
    /// Swing-leg retraction: `alpha0(t) = alpha_R + rate t`.
    Retraction {
        /// `omega_R`: the rate of the angle from the horizontal, in radians per unit of time
        /// `sqrt(l0 / g)` (positive: retraction, the leg steepens; negative: protraction).
        rate: f64,
    },
    /// Deadbeat placement onto a target apex height.
    Deadbeat {
        /// The target apex height (units of `l0`).
        target: f64,
    },
}

/// What a policy gives for one flight: the touchdown and, for the deadbeat policy, whether its
/// target was reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    /// The touchdown: the angle of attack at touchdown and the velocities. Its `vy` is also the
    /// time from the apex to touchdown (the flight is ballistic with `g = 1`).
    pub touchdown: Touchdown,
    /// Deadbeat policy: whether the chosen angle reaches the target apex (`false`: the closest
    /// reachable apex was taken); `None` for the other policies.
    pub target_reached: Option<bool>,
}

/// The flight state a policy sees: the apex the flight falls from and the previous step's
/// touchdown (`None` before the first step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlightState<'a> {
    /// The apex of this flight.
    pub apex: &'a Apex,
    /// The touchdown of the previous step.
    pub previous: Option<&'a Touchdown>,
}

impl LegPolicy {
    /// The policy's name.
    #[inline]
    pub fn kind(&self) -> PolicyKind {
        match self {
            LegPolicy::Fixed => PolicyKind::Fixed,
            LegPolicy::Retraction { .. } => PolicyKind::Retraction,
            LegPolicy::Deadbeat { .. } => PolicyKind::Deadbeat,
        }
    }

    /// The touchdown that follows the flight state `state` with the leg `leg` (stance model
    /// `model`, used by the deadbeat policy only): `stumble` when the leg cannot be placed,
    /// `bounce_backwards` when the apex has no forward speed. The shipped policies do not use
    /// `state.previous`.
    #[inline]
    pub fn place<M: StanceModel>(
        &self,
        model: &M,
        leg: Leg,
        state: &FlightState<'_>,
    ) -> Result<Placement, Failure> {
        let apex = state.apex;
        match *self {
            LegPolicy::Fixed => Ok(Placement {
                touchdown: touchdown_after(apex, leg.alpha)?,
                target_reached: None,
            }),
            LegPolicy::Retraction { rate } => Ok(Placement {
                touchdown: retraction_touchdown(apex, leg.alpha, rate)?,
                target_reached: None,
            }),
            LegPolicy::Deadbeat { target } => deadbeat_touchdown(model, leg, apex, target),
        }
    }

    /// The lowest apex height from which the leg can be placed: `cos(alpha)` for the fixed
    /// and retraction policies (the retraction starts at `alpha_R` at the apex), `0` for the
    /// deadbeat policy (any angle may be chosen).
    #[inline]
    pub fn lowest_apex(&self, alpha: f64) -> f64 {
        match self {
            LegPolicy::Deadbeat { .. } => 0.0,
            _ => alpha.cos(),
        }
    }
}

/// The leg angle from the VERTICAL at time `t` after the apex under retraction at `rate` (of
/// the angle from the horizontal, rad per unit time) from `alpha` (from the vertical) at the
/// apex: `alpha - rate t`, within `[0, pi/2]`.
#[inline]
pub fn retraction_angle(alpha: f64, rate: f64, t: f64) -> f64 {
    (alpha - rate * t).clamp(0.0, FRAC_PI_2)
}

/// The touchdown under swing-leg retraction: the leg at `alpha` from the vertical at the apex,
/// its angle from the horizontal growing at `rate` (rad per unit time, may be 0 or negative).
///
/// The foot's height `f(t) = y_a - t^2/2 - cos(alpha(t))` is positive at the apex (else
/// `stumble`) and `-cos(alpha(t)) <= 0` at `t_max = sqrt(2 y_a)`, where the body would reach the
/// ground. It has exactly one root in `(0, t_max]`, the first crossing: for `rate > 0`,
/// `f' = -t - rate sin(alpha(t)) < 0` (strictly decreasing); for `rate < 0`,
/// `f'' = -1 + rate^2 cos(alpha(t))` decreases with `t` (alpha grows), so `f` is first convex
/// with `f' >= f'(0) = |rate| sin(alpha) >= 0` (increasing, still positive) and then concave,
/// where a function positive at the start crosses zero once; the caps keep both arguments (at
/// `alpha = 0`, `f' = -t`; at `alpha = pi/2`, `f'` jumps down, keeping the concavity). The root
/// is found by Halley's method (cubic convergence; the sine and cosine of one iteration give
/// `f`, `f'` and `f''`) from the root of its expansion to second order in `rate t`, kept inside the shrinking bracket
/// `[a, b]` (`f(a) > 0 >= f(b)`; a step leaving it is replaced by bisection), and ends after a
/// step below 1e-7, which leaves an error of order 1e-21: the foot lies on the ground to
/// rounding (about 1e-16). `rate = 0` is the fixed
/// policy's closed form, bit for bit.
#[inline]
pub fn retraction_touchdown(apex: &Apex, alpha: f64, rate: f64) -> Result<Touchdown, Failure> {
    if rate == 0.0 {
        return touchdown_after(apex, alpha);
    }
    if !(apex.speed > 0.0) {
        return Err(Failure::BounceBackwards);
    }
    let y = apex.height;
    if !(y - alpha.cos() > 0.0) {
        return Err(Failure::Stumble);
    }
    let t = retraction_root(y, alpha, rate);
    Ok(Touchdown::new(
        apex.speed,
        t,
        retraction_angle(alpha, rate, t),
    ))
}

/// The root of `y - t^2/2 - cos(alpha(t))` in `(0, sqrt(2 y)]` (see [`retraction_touchdown`]).
#[inline]
fn retraction_root(y: f64, alpha: f64, rate: f64) -> f64 {
    let (mut a, mut b) = (0.0, (2.0 * y).sqrt());
    // First guess: the root of f with cos(alpha(t)) expanded to second order in `rate t`,
    // `c - rate sin(alpha) t - (1 - rate^2 cos(alpha)) t^2 / 2 = 0` with `c = y - cos(alpha)`
    // (the fixed-angle time `sqrt(2 c)` at `rate = 0`), in the form without cancellation;
    // the fixed-angle time where that has no root in the bracket.
    let (sin_a, cos_a) = alpha.sin_cos();
    let c = y - cos_a;
    let (half_a, b1) = (0.5 * (1.0 - rate * rate * cos_a), rate * sin_a);
    let guess = 2.0 * c / (b1 + (b1 * b1 + 4.0 * half_a * c).sqrt());
    let mut t = if guess > 0.0 && guess < b {
        guess
    } else {
        (2.0 * c).sqrt().min(b)
    };
    for _ in 0..200 {
        // The foot's height and its first two rates from one sine and cosine.
        let raw = alpha - rate * t;
        let angle = raw.clamp(0.0, FRAC_PI_2);
        let (sin, cos) = angle.sin_cos();
        let f = y - 0.5 * t * t - cos;
        if f == 0.0 {
            return t;
        }
        if f > 0.0 {
            a = t;
        } else {
            b = t;
        }
        let (d1, d2) = if raw > 0.0 && raw < FRAC_PI_2 {
            (-t - rate * sin, -1.0 + rate * rate * cos)
        } else {
            (-t, -1.0)
        };
        // Halley's step (cubic convergence), or bisection when it leaves the bracket.
        let halley = t - 2.0 * f * d1 / (2.0 * d1 * d1 - f * d2);
        let inside = halley > a && halley < b;
        let next = if inside { halley } else { 0.5 * (a + b) };
        let step = (next - t).abs();
        t = next;
        // After a Halley step of size s the error is of order s^3: below 1e-7, t is the root
        // to rounding.
        if (inside && step <= 1e-7) || b - a <= 1e-15 {
            break;
        }
    }
    t
}

/// Angles scanned by the deadbeat policy between the lowest admissible angle and pi/2.
pub const DEADBEAT_SCAN_POINTS: usize = 48;

/// The deadbeat touchdown from `apex`: the angle of attack `alpha` (from the vertical) whose
/// stance brings the next apex to `target`.
///
/// The admissible angles are those that place the foot below the apex, `cos(alpha) < y_a`,
/// i.e. `(acos(min(y_a, 1)), pi/2)`. [`DEADBEAT_SCAN_POINTS`] angles are evaluated (next apex
/// minus target; undefined where the step fails): one next to the grazing end and the others at
/// the midpoints of equal parts of the touchdown's vertical speed `sqrt(2 (y_a - cos(alpha)))`
/// over that interval; every sign change between neighbouring defined angles is refined by regula
/// falsi (Illinois) to a bracket of 1e-14 rad, and the root closest to the leg's own angle
/// `leg.alpha` is taken (`target_reached = Some(true)`). With no sign change, the scanned angle
/// of the closest next apex is refined by golden-section search on `|next apex - target|`
/// between its neighbours (to 1e-12 rad), and `target_reached = Some(false)`. When every
/// scanned angle fails, the step fails as the fixed policy's would at `leg.alpha` (`stumble`
/// when even that is placed).
#[inline]
pub fn deadbeat_touchdown<M: StanceModel>(
    model: &M,
    leg: Leg,
    apex: &Apex,
    target: f64,
) -> Result<Placement, Failure> {
    if !(apex.speed > 0.0) {
        return Err(Failure::BounceBackwards);
    }
    if !(apex.height > 0.0) {
        return Err(Failure::Stumble);
    }
    let y = apex.height;
    let lo = y.min(1.0).acos();
    let hi = FRAC_PI_2;
    let miss = |alpha: f64| -> Option<f64> {
        let td = touchdown_after(apex, alpha).ok()?;
        let lo = model.stance(leg.k, &td).ok()?;
        Some(apex_after(&lo.state).height - target)
    };
    // Scan points evenly spaced in the touchdown's vertical speed `sqrt(2 (y - cos(alpha)))`
    // (the map has a square root at a grazing touchdown), and one next to the grazing end.
    let n = DEADBEAT_SCAN_POINTS;
    let (v_lo, v_hi) = ((2.0 * (y - lo.cos())).max(0.0).sqrt(), (2.0 * y).sqrt());
    let angle_of = |v: f64| (y - 0.5 * v * v).clamp(0.0, 1.0).acos().clamp(lo, hi);
    let angles: Vec<f64> = (0..n)
        .map(|i| {
            let f = if i == 0 {
                1e-6
            } else {
                (i as f64 - 0.5) / (n - 1) as f64
            };
            angle_of(v_lo + (v_hi - v_lo) * f)
        })
        .collect();
    let values: Vec<Option<f64>> = angles.iter().map(|&a| miss(a)).collect();
    let mut best: Option<f64> = None;
    for i in 0..n - 1 {
        let (Some(fa), Some(fb)) = (values[i], values[i + 1]) else {
            continue;
        };
        let root = if fa == 0.0 {
            Some(angles[i])
        } else if (fa > 0.0) != (fb > 0.0) && fb != 0.0 {
            illinois(&miss, angles[i], angles[i + 1], fa, fb, 1e-14)
        } else {
            None
        };
        if let Some(r) = root {
            if best.is_none_or(|b| (r - leg.alpha).abs() < (b - leg.alpha).abs()) {
                best = Some(r);
            }
        }
    }
    if let Some(last) = values[n - 1] {
        if last == 0.0 && best.is_none() {
            best = Some(angles[n - 1]);
        }
    }
    if let Some(alpha) = best {
        return Ok(Placement {
            touchdown: touchdown_after(apex, alpha)?,
            target_reached: Some(true),
        });
    }
    // Unreachable: the closest reachable apex.
    let Some(i) = (0..n).filter(|&i| values[i].is_some()).min_by(|&i, &j| {
        let (a, b) = (values[i].unwrap().abs(), values[j].unwrap().abs());
        a.total_cmp(&b)
    }) else {
        let td = touchdown_after(apex, leg.alpha)?;
        model.stance(leg.k, &td)?;
        return Err(Failure::Stumble);
    };
    let (a, b) = (
        if i == 0 { lo } else { angles[i - 1] },
        if i + 1 == n { hi } else { angles[i + 1] },
    );
    let cost = |x: f64| miss(x).map_or(f64::INFINITY, f64::abs);
    let mut alpha = golden_min(&cost, a, b, 1e-12);
    if !(cost(alpha) <= values[i].unwrap().abs()) {
        alpha = angles[i];
    }
    Ok(Placement {
        touchdown: touchdown_after(apex, alpha)?,
        target_reached: Some(false),
    })
}

/// Regula falsi with the Illinois modification on `[a, b]` (`f(a) fa` and `f(b) fb` of
/// opposite signs) until the bracket is narrower than `tol`; `None` where `f` is undefined.
#[inline]
fn illinois(
    f: &impl Fn(f64) -> Option<f64>,
    mut a: f64,
    mut b: f64,
    mut fa: f64,
    mut fb: f64,
    tol: f64,
) -> Option<f64> {
    let mut side = 0i8;
    for _ in 0..200 {
        if (b - a).abs() <= tol {
            break;
        }
        let mut c = (a * fb - b * fa) / (fb - fa);
        if !(c > a.min(b) && c < a.max(b)) {
            c = 0.5 * (a + b);
        }
        let fc = f(c)?;
        if fc == 0.0 {
            return Some(c);
        }
        if (fc > 0.0) == (fb > 0.0) {
            b = c;
            fb = fc;
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        } else {
            a = c;
            fa = fc;
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        }
    }
    Some(if fa.abs() < fb.abs() { a } else { b })
}

/// Golden-section search for a minimum of `f` on `[a, b]` to a bracket of `tol`.
#[inline]
fn golden_min(f: &impl Fn(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> f64 {
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    while (b - a).abs() > tol {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    if fc < fd {
        c
    } else {
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flight::ballistic;
    use crate::model::{alpha_from_horizontal_deg, Body, State};
    use crate::stance::NumericalStance;

    fn seyfarth() -> (Body, Leg, Apex) {
        let body = Body::new(80.0, 1.0);
        let leg = Leg {
            k: body.dimensionless_stiffness(20_000.0),
            alpha: alpha_from_horizontal_deg(68.0),
        };
        (
            body,
            leg,
            Apex {
                height: 1.0,
                speed: body.froude(5.0),
            },
        )
    }

    #[test]
    fn retraction_touchdown_is_on_the_ground_and_the_first_crossing() {
        let (body, leg, _) = seyfarth();
        // From +400 to -400 deg/s, apexes from just above the touchdown height to 1.6 l0.
        for deg_s in [-400.0, -120.0, -25.0, 5.0, 25.0, 50.0, 120.0, 400.0, 3000.0] {
            let rate = f64::to_radians(deg_s) * body.time_scale();
            for y in [leg.alpha.cos() + 1e-6, 0.95, 1.0, 1.2, 1.6] {
                let apex = Apex {
                    height: y,
                    speed: 1.5,
                };
                let td = retraction_touchdown(&apex, leg.alpha, rate).unwrap();
                let t = td.vy;
                // On the ground: the body's height is the leg's vertical extent.
                let body_y = ballistic(
                    &State {
                        x: 0.0,
                        y,
                        vx: 1.5,
                        vy: 0.0,
                    },
                    t,
                )
                .y;
                assert!(
                    (body_y - td.alpha.cos()).abs() < 1e-15,
                    "{deg_s} deg/s, y {y}: foot at {}",
                    body_y - td.alpha.cos()
                );
                assert_eq!(td.alpha, retraction_angle(leg.alpha, rate, t));
                // The first crossing: the foot is above the ground at every earlier time
                // of a fine scan (independent of the root finder).
                for i in 0..2000 {
                    let s = t * i as f64 / 2000.0;
                    let foot = y - 0.5 * s * s - retraction_angle(leg.alpha, rate, s).cos();
                    assert!(foot > 0.0, "{deg_s} deg/s, y {y}: foot {foot} at {s} < {t}");
                }
            }
        }
    }

    #[test]
    fn retraction_steepens_the_leg_and_caps_at_vertical() {
        let (body, leg, _) = seyfarth();
        let apex = Apex {
            height: 1.2,
            speed: 1.5,
        };
        let fixed = touchdown_after(&apex, leg.alpha).unwrap();
        let r =
            retraction_touchdown(&apex, leg.alpha, 50f64.to_radians() * body.time_scale()).unwrap();
        // A steeper leg reaches lower: touchdown comes earlier, at a lower downward speed.
        assert!(r.alpha < fixed.alpha && r.vy < fixed.vy);
        // A huge rate reaches the vertical leg: touchdown at y = 1.
        let v = retraction_touchdown(&apex, leg.alpha, 1e6).unwrap();
        assert_eq!(v.alpha, 0.0);
        assert!((v.vy - (2.0f64 * 0.2).sqrt()).abs() < 1e-14);
        // Stumble when the apex is not above l0 sin(alpha_R).
        let low = Apex {
            height: leg.alpha.cos(),
            speed: 1.5,
        };
        assert_eq!(
            retraction_touchdown(&low, leg.alpha, 0.5),
            Err(Failure::Stumble)
        );
    }

    #[test]
    fn zero_rate_is_the_fixed_policy_bit_for_bit() {
        let (_, leg, start) = seyfarth();
        for y in [0.95, 1.0, 1.3] {
            let apex = Apex { height: y, ..start };
            assert_eq!(
                retraction_touchdown(&apex, leg.alpha, 0.0),
                touchdown_after(&apex, leg.alpha)
            );
        }
    }

    #[test]
    fn deadbeat_reaches_the_target_in_one_step() {
        let (_, leg, start) = seyfarth();
        let model = NumericalStance::default().for_maps();
        let e = start.energy();
        let next_at = |apex: &Apex, a: f64| {
            touchdown_after(apex, a)
                .and_then(|td| model.stance(leg.k, &td))
                .map(|lo| apex_after(&lo.state).height)
                .ok()
        };
        let mut checked = 0;
        for y in [0.9, 0.95, 1.0, 1.05, 1.1, 1.2, 1.4] {
            let apex = Apex::at_energy(y, e).unwrap();
            // The reachable next apexes by an independent scan of 400 angles.
            let reach: Vec<f64> = (1..400)
                .filter_map(|i| next_at(&apex, FRAC_PI_2 * i as f64 / 400.0))
                .collect();
            let lo = reach.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = reach.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            for target in [0.95, 1.0, 1.3, 1.8] {
                if !(target > lo + 0.01 && target < hi - 0.01) {
                    continue;
                }
                let policy = LegPolicy::Deadbeat { target };
                let p = policy
                    .place(
                        &model,
                        leg,
                        &FlightState {
                            apex: &apex,
                            previous: None,
                        },
                    )
                    .unwrap();
                assert_eq!(p.target_reached, Some(true), "from {y} to {target}");
                let next = next_at(&apex, p.touchdown.alpha).unwrap();
                assert!((next - target).abs() < 1e-9, "from {y} to {target}: {next}");
                checked += 1;
            }
        }
        assert!(checked >= 15, "{checked}");
        // An unreachable target: the closest apex, recorded as missed.
        let apex = Apex::at_energy(1.0, e).unwrap();
        let far = LegPolicy::Deadbeat { target: 5.0 };
        let p = far
            .place(
                &model,
                leg,
                &FlightState {
                    apex: &apex,
                    previous: None,
                },
            )
            .unwrap();
        assert_eq!(p.target_reached, Some(false));
        let next = apex_after(&model.stance(leg.k, &p.touchdown).unwrap().state).height;
        // No scanned angle gets closer.
        for i in 0..200 {
            let a = 0.01 + 1.55 * i as f64 / 200.0;
            if let Ok(td) = touchdown_after(&apex, a) {
                if let Ok(lo) = model.stance(leg.k, &td) {
                    assert!(apex_after(&lo.state).height <= next + 1e-9);
                }
            }
        }
    }

    #[test]
    fn policy_names() {
        assert_eq!(LegPolicy::default().kind(), PolicyKind::Fixed);
        assert_eq!(
            "retraction".parse::<PolicyKind>(),
            Ok(PolicyKind::Retraction)
        );
        assert_eq!(
            LegPolicy::Deadbeat { target: 1.0 }.kind().name(),
            "deadbeat"
        );
        assert_eq!(LegPolicy::Deadbeat { target: 1.0 }.lowest_apex(0.3), 0.0);
    }
}
