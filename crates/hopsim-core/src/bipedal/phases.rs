//! The bipedal model's equations of motion in a support phase (the body pulled by each leg on
//! the ground, `F(L_i) / L_i (x - f_i, y)`, and gravity) and the events that can end it, as one
//! event function: the largest of the armed events' functions rises through zero when the
//! first of them does.

use super::Biped;
use crate::integrate::{
    integrate_to_event, single_step, Control, Ending, Event, Rhs, StepView, Vec4,
};
use crate::model::Failure;
use crate::stance::force::{LawVisitor, LegForce};

/// How far past its exact crossing an event fires that a phase can start at: the body's rise
/// above the landing height that arms the swing leg ([`Landing::Waiting`]), and a leg's
/// extension beyond its rest length that lifts it off. The phase that starts there (after the
/// arming, after a touchdown: the new leg at its rest length, after a flight's touchdown: the
/// body at the landing height) then has that event's function at `-EVENT_MARGIN`, not at
/// zero: the largest of the event functions must start below zero for the rising crossing of
/// another event in the first step (the stance leg's take-off just after the arming, the
/// trailing leg's just after a touchdown) to be seen. A leg 1e-12 beyond its rest length pulls
/// with 1e-12 body weights per unit stiffness: the dynamics do not change.
const EVENT_MARGIN: f64 = 1e-12;

/// The support phase's right-hand side: the legs whose feet are on the ground.
#[derive(Debug, Clone, Copy)]
pub(super) struct Legs<F> {
    pub law: F,
    pub k: f64,
    pub feet: [Option<f64>; 2],
}

impl<F: LegForce> Legs<F> {
    /// The leg `i`'s length and force (body weights) at the state `s`.
    #[inline(always)]
    pub fn length_and_force(&self, i: usize, s: &Vec4) -> Option<(f64, f64)> {
        self.feet[i].map(|f| {
            let l = (s[0] - f).hypot(s[1]);
            (l, self.law.force_at_length(self.k, l))
        })
    }
}

impl<F: LegForce> Rhs for Legs<F> {
    const SECOND_ORDER: bool = true;
    const POSITION_FORCES: bool = true;

    #[inline(always)]
    fn rhs(&self, y: &Vec4) -> Vec4 {
        let (mut ax, mut ay) = (0.0, -1.0);
        for f in self.feet.iter().flatten() {
            let (px, py) = self.law.pull(self.k, y[0] - f, y[1]);
            ax += px;
            ay += py;
        }
        [y[2], y[3], ax, ay]
    }

    #[inline]
    fn step_hint(&self) -> Option<f64> {
        Some(0.3 / (self.law.stiffness_scale(self.k) + 1.0).sqrt())
    }

    #[inline(always)]
    fn jerk(&self, y: &Vec4, _f: &Vec4) -> Option<[f64; 2]> {
        let mut j = [0.0, 0.0];
        for f in self.feet.iter().flatten() {
            let r = self.law.pull_rate(self.k, &[y[0] - f, y[1], y[2], y[3]]);
            j[0] += r[0];
            j[1] += r[1];
        }
        Some(j)
    }
}

/// What ended a phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Trigger {
    /// The swing leg reached the ground.
    Touchdown,
    /// The body rose above the landing height: the swing leg may land on the way down.
    Armed,
    /// Leg `i` regained its rest length.
    TakeOff(usize),
    /// The single-support leg became vertical.
    Vlo,
    /// The body reached the fall height.
    Fall,
    /// The forward speed reversed.
    Backwards,
}

/// When the swing leg of a phase may land.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Landing {
    /// No leg swings.
    None,
    /// It lands when the body falls to this height.
    Armed(f64),
    /// The body is below the landing height (this one): the leg lands once it has risen
    /// above it and falls back.
    Waiting(f64),
}

/// The armed events of a phase.
#[derive(Debug, Clone, Copy)]
pub(super) struct Watch<'a, F> {
    pub legs: &'a Legs<F>,
    /// When the swing leg may land.
    pub landing: Landing,
    /// The single-support foot, when the VLO is ahead.
    pub vlo_foot: Option<f64>,
    pub fall_height: f64,
}

impl<F: LegForce> Watch<'_, F> {
    /// Each armed event's value and rate (given `f = y'`).
    #[inline(always)]
    fn each(&self, y: &Vec4, f: Option<&Vec4>) -> impl Iterator<Item = (Trigger, f64, f64)> {
        let rate = |r: &dyn Fn(&Vec4) -> f64| f.map_or(0.0, r);
        let mut out: [Option<(Trigger, f64, f64)>; 6] = [None; 6];
        match self.landing {
            Landing::Armed(h) => out[0] = Some((Trigger::Touchdown, h - y[1], -y[3])),
            Landing::Waiting(h) => out[0] = Some((Trigger::Armed, y[1] - h - EVENT_MARGIN, y[3])),
            Landing::None => {}
        }
        for i in 0..2 {
            if let Some(foot) = self.legs.feet[i] {
                let (dx, l2) = (y[0] - foot, (y[0] - foot).powi(2) + y[1] * y[1]);
                // (L^2 - 1)/2 rises with L: its rate is L L' = dx x' + y y'.
                out[1 + i] = Some((
                    Trigger::TakeOff(i),
                    0.5 * (l2 - 1.0) - EVENT_MARGIN,
                    dx * y[2] + y[1] * y[3],
                ));
            }
        }
        if let Some(foot) = self.vlo_foot {
            out[3] = Some((Trigger::Vlo, y[0] - foot, y[2]));
        }
        out[4] = Some((Trigger::Fall, self.fall_height - y[1], -y[3]));
        out[5] = Some((Trigger::Backwards, -y[2], rate(&|f| -f[2])));
        out.into_iter().flatten()
    }

    /// The event that is largest at `y` (the one that fired, at an event).
    pub fn largest(&self, y: &Vec4) -> Trigger {
        self.each(y, None)
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(Trigger::Fall, |e| e.0)
    }
}

impl<F: LegForce> Event for Watch<'_, F> {
    #[inline(always)]
    fn value(&self, y: &Vec4) -> f64 {
        self.each(y, None)
            .fold(f64::NEG_INFINITY, |m, e| m.max(e.1))
    }

    #[inline(always)]
    fn rate(&self, y: &Vec4, f: &Vec4) -> f64 {
        self.each(y, Some(f))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(0.0, |e| e.2)
    }
}

/// The landing height of a landing that waits or is armed.
fn h_of(l: Landing) -> f64 {
    match l {
        Landing::Armed(h) | Landing::Waiting(h) => h,
        Landing::None => f64::INFINITY,
    }
}

/// The rise of the body above the landing height, on its own.
struct Rise(f64);

impl Event for Rise {
    #[inline(always)]
    fn value(&self, y: &Vec4) -> f64 {
        y[1] - self.0 - EVENT_MARGIN
    }
    #[inline(always)]
    fn rate(&self, y: &Vec4, _f: &Vec4) -> f64 {
        y[3]
    }
}

/// Whether the body, below the landing height `h` at both ends of the step `st`, may rise
/// above it inside: its height peaks inside the step (rising at the start, falling at the
/// end) and the cubic Hermite of the height peaks within 1e-3 of `h`.
fn hidden_rise(st: &StepView, h: f64) -> bool {
    let (y0, y1) = (st.y0[1], st.y1[1]);
    if !(y0 < h && y1 < h && st.y0[3] > 0.0 && st.y1[3] < 0.0) {
        return false;
    }
    let dt = st.t1 - st.t0;
    let (d0, d1) = (st.y0[3] * dt, st.y1[3] * dt);
    // The cubic's largest value on [0, 1], at the root of its derivative (by bisection).
    let cubic = |s: f64| {
        let (s2, s3) = (s * s, s * s * s);
        (2.0 * s3 - 3.0 * s2 + 1.0) * y0
            + (s3 - 2.0 * s2 + s) * d0
            + (-2.0 * s3 + 3.0 * s2) * y1
            + (s3 - s2) * d1
    };
    let slope = |s: f64| {
        let s2 = s * s;
        (6.0 * s2 - 6.0 * s) * y0
            + (3.0 * s2 - 4.0 * s + 1.0) * d0
            + (-6.0 * s2 + 6.0 * s) * y1
            + (3.0 * s2 - 2.0 * s) * d1
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if slope(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    cubic(0.5 * (lo + hi)) >= h - 1e-3
}

/// Golden-section iterations of a peak inside a step.
const PEAK_ITERATIONS: usize = 24;

/// The largest value of `g` over the re-taken steps from the start of `st` (fractions of it
/// in `[0, 1]`), by golden-section search.
fn peak_in_step<F: LegForce>(
    legs: &Legs<F>,
    backend: crate::integrate::Backend,
    st: &StepView,
    g: impl Fn(&Vec4) -> f64,
) -> f64 {
    let dt = st.t1 - st.t0;
    let at = |s: f64| g(&single_step(backend, legs, &st.y0, &st.f0, s * dt));
    let r = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (0.0, 1.0);
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut gc, mut gd) = (at(c), at(d));
    for _ in 0..PEAK_ITERATIONS {
        if gc > gd {
            b = d;
            (d, gd) = (c, gc);
            c = b - r * (b - a);
            gc = at(c);
        } else {
            a = c;
            (c, gc) = (d, gd);
            d = a + r * (b - a);
            gd = at(d);
        }
    }
    gc.max(gd)
}

/// Raises `peaks` (each leg's force, the vertical ground force) to their largest values inside
/// the accepted step `st`, where one peaks there: a leg that stops shortening inside it (its
/// force, which grows with the compression, peaks there), a vertical force whose rate falls
/// through zero (from the jerk).
fn refine_peaks<F: LegForce>(
    legs: &Legs<F>,
    backend: crate::integrate::Backend,
    st: &StepView,
    peaks: &mut [f64; 3],
) {
    for (peak, foot) in peaks.iter_mut().zip(legs.feet) {
        let Some(foot) = foot else { continue };
        let rate = |y: &Vec4| (y[0] - foot) * y[2] + y[1] * y[3];
        if rate(&st.y0) < 0.0 && rate(&st.y1) >= 0.0 {
            let f = peak_in_step(legs, backend, st, |y| {
                legs.law.force_at_length(legs.k, (y[0] - foot).hypot(y[1]))
            });
            *peak = peak.max(f);
        }
    }
    let jerk = |y: &Vec4, f: &Vec4| legs.jerk(y, f).map_or(0.0, |j| j[1]);
    if jerk(&st.y0, &st.f0) > 0.0 && jerk(&st.y1, &st.f1) <= 0.0 {
        // The vertical ground force is the vertical acceleration plus the weight.
        let f = peak_in_step(legs, backend, st, |y| legs.rhs(y)[3] + 1.0);
        peaks[2] = peaks[2].max(f);
    }
}

/// The end of a support phase.
#[derive(Debug, Clone)]
pub(super) struct PhaseEnd {
    pub t: f64,
    pub s: Vec4,
    /// The event, or the failure.
    pub result: Result<Trigger, Failure>,
    /// The accepted steps (when asked for), for samples.
    pub steps: Vec<StepView>,
    /// The largest force of each leg and the largest vertical ground force, seen at the
    /// accepted steps.
    pub peaks: [f64; 3],
}

/// What a support phase is asked.
#[derive(Debug, Clone, Copy)]
pub(super) struct PhaseSpec {
    pub t0: f64,
    pub s0: Vec4,
    pub feet: [Option<f64>; 2],
    pub landing: Landing,
    pub vlo_foot: Option<f64>,
    pub record: bool,
}

/// Integrates a support phase to its first event.
pub(super) struct Integrate<'a> {
    pub biped: &'a Biped,
    pub spec: PhaseSpec,
}

impl LawVisitor for Integrate<'_> {
    type Output = PhaseEnd;

    fn visit<F: LegForce>(self, law: F) -> PhaseEnd {
        let b = self.biped;
        let sp = self.spec;
        let legs = Legs {
            law,
            k: b.k,
            feet: sp.feet,
        };
        let watch = Watch {
            legs: &legs,
            landing: sp.landing,
            vlo_foot: sp.vlo_foot,
            fall_height: b.settings.fall_height,
        };
        let mut steps = Vec::new();
        let mut peaks = [0.0f64; 3];
        let mut limit: Option<Failure> = None;
        let t_max = sp.t0 + b.settings.max_phase_time;
        let (tol, backend) = (&b.settings.tolerances, b.settings.backend);
        let (mut t0, mut s0) = (sp.t0, sp.s0);
        loop {
            // A step inside which the body may rise above the landing height and fall back
            // below it (its ends both below): the combined event function sees no crossing
            // there when another event is the largest at the step's ends.
            let mut rise: Option<StepView> = None;
            let out = integrate_to_event(&legs, &watch, t0, s0, t_max, tol, backend, |st| {
                let y = &st.y1;
                let mut fy = 0.0;
                for (i, peak) in peaks.iter_mut().take(2).enumerate() {
                    if let Some((l, f)) = legs.length_and_force(i, y) {
                        *peak = peak.max(f);
                        fy += f * y[1] / l;
                        if let Some(fail) = law.limit(l * l) {
                            limit = Some(fail);
                        }
                    }
                }
                peaks[2] = peaks[2].max(fy);
                if b.settings.exact_peaks {
                    refine_peaks(&legs, backend, st, &mut peaks);
                }
                if sp.record {
                    steps.push(*st);
                }
                if let Landing::Waiting(h) = sp.landing {
                    if hidden_rise(st, h) {
                        rise = Some(*st);
                        return Control::Abort;
                    }
                }
                if limit.is_some() {
                    Control::Abort
                } else {
                    Control::Continue
                }
            });
            if let (Ending::Aborted, Some(st), None) = (out.ending, rise, limit) {
                // The step again, watching the rise alone (a single event function, whose
                // crossing hidden inside a step the integrator finds).
                let arm = integrate_to_event(
                    &legs,
                    &Rise(h_of(sp.landing)),
                    st.t0,
                    st.y0,
                    st.t1,
                    tol,
                    backend,
                    |_| Control::Continue,
                );
                if arm.ending == Ending::Event {
                    if sp.record {
                        // The steps past the rise are not this phase's.
                        steps.retain(|s: &StepView| s.t0 < arm.t);
                    }
                    return PhaseEnd {
                        t: arm.t,
                        s: arm.y,
                        result: Ok(Trigger::Armed),
                        steps,
                        peaks,
                    };
                }
                (t0, s0) = (st.t1, st.y1);
                continue;
            }
            let result = match out.ending {
                Ending::Event => Ok(watch.largest(&out.y)),
                Ending::Aborted => Err(limit.unwrap_or(Failure::IntegrationFailed)),
                Ending::TimeLimit => Err(Failure::NoLiftOff),
                Ending::Failed => Err(Failure::IntegrationFailed),
            };
            return PhaseEnd {
                t: out.t,
                s: out.y,
                result,
                steps,
                peaks,
            };
        }
    }
}
