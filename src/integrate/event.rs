//! Events: detecting a rising zero crossing over an accepted step, locating it by Newton
//! iteration on re-taken single steps ([`locate`]), and ending an integration there. Both
//! drivers end at an event through [`finish_at_event`].

use super::step::dop853_step;
use super::{Control, Ending, Event, Outcome, Rhs, Stats, StepView, Vec4};

/// Whether `g` rises through zero between two consecutive values.
#[inline(always)]
pub(super) fn rises(g0: f64, g1: f64) -> bool {
    g0 < 0.0 && g1 >= 0.0
}

/// The end of an integration whose accepted `step` crossed the event: locates the crossing,
/// shows the observer the step cut there, and returns the state at the event with `stats`
/// plus the work of locating it.
pub(super) fn finish_at_event<S, E, O>(
    sys: &S,
    event: &E,
    step: &StepView,
    mut stats: Stats,
    observer: &mut O,
) -> Outcome
where
    S: Rhs + ?Sized,
    E: Event + ?Sized,
    O: FnMut(&StepView) -> Control,
{
    let (te, ye) = locate(sys, event, step, &mut stats);
    let fe = sys.rhs(&ye);
    observer(&StepView {
        t1: te,
        y1: ye,
        f1: fe,
        ..*step
    });
    Outcome::new(Ending::Event, te, ye, stats)
}

/// Locates the rising zero of `event` inside an accepted step by Newton iteration on the step
/// size, each iterate a re-taken single step from `step.y0`. Starts from the root of the cubic
/// Hermite interpolant of `g`, and keeps a bracket so that it falls back to bisection.
pub fn locate<S: Rhs + ?Sized, E: Event + ?Sized>(
    sys: &S,
    event: &E,
    step: &StepView,
    stats: &mut Stats,
) -> (f64, Vec4) {
    let s = interpolated_root::<S, E>(event, step);
    newton_on_steps(sys, event, step, s, stats)
}

/// An interval known to hold the root of a rising function: `g < 0` at `lo`, `g >= 0` at `hi`.
struct Bracket {
    lo: f64,
    hi: f64,
}

impl Bracket {
    /// Narrows the bracket with the value `g` at `x`.
    #[inline(always)]
    fn narrow(&mut self, x: f64, g: f64) {
        if g < 0.0 {
            self.lo = x
        } else {
            self.hi = x
        }
    }

    /// The iterate `next` if it lies strictly inside the bracket, the midpoint otherwise.
    #[inline(always)]
    fn inside_or_midpoint(&self, next: f64) -> f64 {
        if next > self.lo && next < self.hi && next.is_finite() {
            next
        } else {
            0.5 * (self.lo + self.hi)
        }
    }
}

/// A first guess of the crossing, as a fraction `s` of the step: the root of an interpolant of
/// the step (quintic Hermite of the positions for second-order systems, cubic Hermite of `g`
/// otherwise) by safeguarded Newton in `s`. Costs no evaluation.
#[inline(always)]
fn interpolated_root<S: Rhs + ?Sized, E: Event + ?Sized>(event: &E, step: &StepView) -> f64 {
    let h1 = step.t1 - step.t0;
    let g0 = event.value(&step.y0);
    let g1 = event.value(&step.y1);
    let d0 = event.rate(&step.y0, &step.f0) * h1;
    let d1 = event.rate(&step.y1, &step.f1) * h1;
    let interpolant = |s: f64| -> (f64, f64) {
        if S::SECOND_ORDER {
            let (y, f) = quintic(step, s);
            (event.value(&y), event.rate(&y, &f) * h1)
        } else {
            cubic_g(g0, d0, g1, d1, s)
        }
    };
    let mut bracket = Bracket { lo: 0.0, hi: 1.0 };
    let mut s = g0 / (g0 - g1);
    for _ in 0..30 {
        let (v, dv) = interpolant(s);
        let newton = s - v / dv;
        // On the root, or a correction below the resolution of `s`: done. (Narrowing the
        // bracket with `s` first would make `s` its end and turn the Newton iterate into a
        // bisection step away from the root.)
        if newton == s {
            return s;
        }
        bracket.narrow(s, v);
        let n = bracket.inside_or_midpoint(newton);
        if (n - s).abs() < 1e-15 {
            return n;
        }
        s = n;
    }
    s
}

/// Newton on the real step size from the guess `s` (a fraction of the step): each iterate is a
/// single DOP853 step from `step.y0` (12 evaluations). Ends with a Taylor step onto the event
/// once the Newton correction is small enough for it.
fn newton_on_steps<S: Rhs + ?Sized, E: Event + ?Sized>(
    sys: &S,
    event: &E,
    step: &StepView,
    s: f64,
    stats: &mut Stats,
) -> (f64, Vec4) {
    let h1 = step.t1 - step.t0;
    let mut bracket = Bracket { lo: 0.0, hi: h1 };
    let mut h = (s * h1).clamp(0.0, h1);
    let mut y = step.y1;
    let mut best_h = h1;
    let jerk = velocity_curvature_bound(step);
    for _ in 0..12 {
        y = dop853_step(sys, &step.y0, &step.f0, h);
        let f = sys.rhs(&y);
        stats.evaluations += 12;
        stats.event_iterations += 1;
        best_h = h;
        let g = event.value(&y);
        bracket.narrow(h, g);
        let dh = -g / event.rate(&y, &f);
        if dh.is_finite()
            && 0.5 * dh * dh * jerk < 1e-13
            && h + dh > bracket.lo
            && h + dh <= bracket.hi
        {
            return (step.t0 + h + dh, taylor_step(&y, &f, dh));
        }
        let next = bracket.inside_or_midpoint(h + dh);
        let tol = 1e-14 * (1.0 + step.t0.abs());
        if (next - h).abs() <= tol || g == 0.0 {
            break;
        }
        h = next;
    }
    (step.t0 + best_h, y)
}

/// Bound on the second derivative of the velocity components over the step, from the change
/// of acceleration across it.
fn velocity_curvature_bound(step: &StepView) -> f64 {
    let h1 = step.t1 - step.t0;
    (2..4)
        .map(|d| (step.f1[d] - step.f0[d]).abs())
        .fold(0.0, f64::max)
        / h1.abs()
        * 2.0
        + 1e-300
}

/// The state `dt` after `y` (with `f = f(y)`): second-order Taylor in position, first-order in
/// velocity.
fn taylor_step(y: &Vec4, f: &Vec4, dt: f64) -> Vec4 {
    let mut z = *y;
    for d in 0..2 {
        z[d] = y[d] + dt * f[d] + 0.5 * dt * dt * f[d + 2];
        z[d + 2] = y[d + 2] + dt * f[d + 2];
    }
    z
}

/// Cubic Hermite interpolant of a scalar `g` on `s` in `[0, 1]` and its `s`-derivative.
fn cubic_g(g0: f64, d0: f64, g1: f64, d1: f64, s: f64) -> (f64, f64) {
    let s2 = s * s;
    let s3 = s2 * s;
    let v = (2.0 * s3 - 3.0 * s2 + 1.0) * g0
        + (s3 - 2.0 * s2 + s) * d0
        + (-2.0 * s3 + 3.0 * s2) * g1
        + (s3 - s2) * d1;
    let dv = (6.0 * s2 - 6.0 * s) * g0
        + (3.0 * s2 - 4.0 * s + 1.0) * d0
        + (-6.0 * s2 + 6.0 * s) * g1
        + (3.0 * s2 - 2.0 * s) * d1;
    (v, dv)
}

/// Quintic Hermite interpolant of a second-order system's step (`y = (q, q')`,
/// `f = (q', q'')`): positions from their values, velocities and accelerations at both ends.
/// Returns the interpolated state and its derivative at `s` in `[0, 1]`. (Inlined, so that
/// what an event does not use, such as the accelerations for the leg-length event, is not
/// computed.)
#[inline(always)]
fn quintic(step: &StepView, s: f64) -> (Vec4, Vec4) {
    let h = step.t1 - step.t0;
    let (s2, s3, s4, s5) = (s * s, s * s * s, s * s * s * s, s * s * s * s * s);
    let b = [
        1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5,
        s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5,
        0.5 * (s2 - 3.0 * s3 + 3.0 * s4 - s5),
        10.0 * s3 - 15.0 * s4 + 6.0 * s5,
        -4.0 * s3 + 7.0 * s4 - 3.0 * s5,
        0.5 * (s3 - 2.0 * s4 + s5),
    ];
    let d = [
        -30.0 * s2 + 60.0 * s3 - 30.0 * s4,
        1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4,
        0.5 * (2.0 * s - 9.0 * s2 + 12.0 * s3 - 5.0 * s4),
        30.0 * s2 - 60.0 * s3 + 30.0 * s4,
        -12.0 * s2 + 28.0 * s3 - 15.0 * s4,
        0.5 * (3.0 * s2 - 8.0 * s3 + 5.0 * s4),
    ];
    let dd = [
        -60.0 * s + 180.0 * s2 - 120.0 * s3,
        -36.0 * s + 96.0 * s2 - 60.0 * s3,
        0.5 * (2.0 - 18.0 * s + 36.0 * s2 - 20.0 * s3),
        60.0 * s - 180.0 * s2 + 120.0 * s3,
        -24.0 * s + 84.0 * s2 - 60.0 * s3,
        0.5 * (6.0 * s - 24.0 * s2 + 20.0 * s3),
    ];
    let mut y = [0.0; 4];
    let mut f = [0.0; 4];
    for q in 0..2 {
        let c = [
            step.y0[q],
            h * step.y0[q + 2],
            h * h * step.f0[q + 2],
            step.y1[q],
            h * step.y1[q + 2],
            h * h * step.f1[q + 2],
        ];
        let (mut p, mut v, mut acc) = (0.0, 0.0, 0.0);
        for i in 0..6 {
            p += b[i] * c[i];
            v += d[i] * c[i];
            acc += dd[i] * c[i];
        }
        y[q] = p;
        y[q + 2] = v / h;
        f[q] = v / h;
        f[q + 2] = acc / (h * h);
    }
    (y, f)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `y' = (2, 0, 0, 0)`, a first-order system (the event's guess uses the cubic of `g`).
    struct Drift;
    impl Rhs for Drift {
        fn rhs(&self, _y: &Vec4) -> Vec4 {
            [2.0, 0.0, 0.0, 0.0]
        }
    }

    /// `g = y0`.
    struct First;
    impl Event for First {
        fn value(&self, y: &Vec4) -> f64 {
            y[0]
        }
        fn rate(&self, _y: &Vec4, f: &Vec4) -> f64 {
            f[0]
        }
    }

    fn step(y0: f64, y1: f64) -> StepView {
        StepView {
            t0: 0.0,
            y0: [y0, 0.0, 0.0, 0.0],
            f0: [2.0, 0.0, 0.0, 0.0],
            t1: 1.0,
            y1: [y1, 0.0, 0.0, 0.0],
            f1: [2.0, 0.0, 0.0, 0.0],
        }
    }

    #[test]
    fn a_guess_on_the_root_is_kept() {
        // g = 2 s - 1: the secant guess 1/2 is the root itself (g = 0 there exactly). It must
        // be returned, not replaced by bisection steps away from it.
        let s = interpolated_root::<Drift, First>(&First, &step(-1.0, 1.0));
        assert_eq!(s, 0.5);
    }

    #[test]
    fn the_guess_converges_to_the_interpolant_root() {
        // g = 2 s - 0.6 on [0, 1]: root 0.3, reached to the resolution of s.
        let s = interpolated_root::<Drift, First>(&First, &step(-0.6, 1.4));
        assert!((s - 0.3).abs() <= 2e-16, "{s}");
        let (t, y) = locate(&Drift, &First, &step(-0.6, 1.4), &mut Stats::default());
        assert!((t - 0.3).abs() <= 1e-15 && y[0].abs() <= 1e-15, "{t} {y:?}");
    }
}
