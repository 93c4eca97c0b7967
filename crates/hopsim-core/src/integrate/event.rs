//! Events: detecting a rising zero crossing over an accepted step, also one hidden inside it
//! ([`crossing_step`]), locating it by Newton iteration on re-taken single steps
//! ([`locate`]), and ending an integration there. All drivers end at an event through
//! [`finish_at_event`].

use super::method::{Dop853, Rkn12, Stepper};
use super::{Backend, Control, Ending, Event, Outcome, Rhs, Stats, StepView, Vec4};

/// Whether `g` rises through zero between two consecutive values.
#[inline(always)]
fn rises(g0: f64, g1: f64) -> bool {
    g0 < 0.0 && g1 >= 0.0
}

/// The step to end an integration at, if the accepted `step` of method `M` (event function
/// `g0`, `g1` at its ends) crosses the event: the step itself when `g` rises across it, or the
/// step cut at a crossing hidden inside it ([`hidden_crossing`], whose work is added to
/// `stats`).
#[inline(always)]
pub(super) fn crossing_step<M, S, E, const N: usize>(
    sys: &S,
    event: &E,
    step: &StepView<N>,
    (g0, g1): (f64, f64),
    stats: &mut Stats,
) -> Option<StepView<N>>
where
    M: Stepper<N>,
    S: Rhs<N> + ?Sized,
    E: Event<N> + ?Sized,
{
    if rises(g0, g1) {
        Some(*step)
    } else {
        hidden_crossing::<M, S, E, N>(sys, event, step, (g0, g1), stats)
    }
}

/// Largest value of the event function, at its peak in a step, below which no hidden crossing
/// is looked for (see [`hidden_crossing`]): the interpolant is trusted to this much.
const PEAK_MARGIN: f64 = 1e-3;

/// A rising crossing of `event` hidden inside an accepted step of method `M` whose ends are
/// both below zero (`g0`, `g1`): when `g` rises at the start and falls at the end, and the
/// step's interpolant peaks above `-PEAK_MARGIN`, the step is re-taken up to the peak; if `g`
/// is not negative there, the step cut at the peak is returned (it crosses at its end). Long
/// steps would otherwise step over a leg that just regains its rest length and shortens again.
/// The re-taken step's work is added to `stats`.
#[inline]
fn hidden_crossing<M, S, E, const N: usize>(
    sys: &S,
    event: &E,
    step: &StepView<N>,
    (g0, g1): (f64, f64),
    stats: &mut Stats,
) -> Option<StepView<N>>
where
    M: Stepper<N>,
    S: Rhs<N> + ?Sized,
    E: Event<N> + ?Sized,
{
    if !(g0 < 0.0 && g1 < 0.0) {
        return None;
    }
    let h1 = step.t1 - step.t0;
    let d0 = event.rate(&step.y0, &step.f0) * h1;
    let d1 = event.rate(&step.y1, &step.f1) * h1;
    if !(d0 > 0.0 && d1 < 0.0) {
        return None;
    }
    let interpolant = |s: f64| -> (f64, f64) {
        if S::SECOND_ORDER {
            let (y, f) = quintic(step, s);
            (event.value(&y), event.rate(&y, &f) * h1)
        } else {
            cubic_g(g0, d0, g1, d1, s)
        }
    };
    // The peak: the falling zero of the interpolant's derivative, by bisection.
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..40 {
        let mid = 0.5 * (lo + hi);
        if interpolant(mid).1 > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let s = 0.5 * (lo + hi);
    if !(interpolant(s).0 >= -PEAK_MARGIN) {
        return None;
    }
    let h = s * h1;
    let y1 = M::step(sys, &step.y0, &step.f0, h);
    let f1 = sys.rhs(&y1);
    stats.evaluations += M::TRIAL_EVALUATIONS + 1;
    stats.event_iterations += 1;
    (event.value(&y1) >= 0.0).then_some(StepView {
        t1: step.t0 + h,
        y1,
        f1,
        ..*step
    })
}

/// The end of an integration whose accepted `step` of method `M` crossed the event: locates
/// the crossing, shows the observer the step cut there, and returns the state at the event
/// with `stats` plus the work of locating it.
#[inline]
pub(super) fn finish_at_event<M, S, E, O, const N: usize>(
    sys: &S,
    event: &E,
    step: &StepView<N>,
    mut stats: Stats,
    observer: &mut O,
) -> Outcome<N>
where
    M: Stepper<N>,
    S: Rhs<N> + ?Sized,
    E: Event<N> + ?Sized,
    O: FnMut(&StepView<N>) -> Control,
{
    let (te, ye) = locate_with::<M, S, E, N>(sys, event, step, &mut stats);
    let fe = sys.rhs(&ye);
    observer(&StepView {
        t1: te,
        y1: ye,
        f1: fe,
        ..*step
    });
    Outcome::new(Ending::Event, te, ye, stats)
}

/// Locates the rising zero of `event` inside an accepted step of the native driver of
/// `backend` by Newton iteration on the step size, each iterate a re-taken single step from
/// `step.y0`. Starts from the root of an interpolant of the step, and keeps a bracket so that
/// it falls back to bisection.
#[inline]
pub fn locate<S: Rhs + ?Sized, E: Event + ?Sized>(
    backend: Backend,
    sys: &S,
    event: &E,
    step: &StepView,
    stats: &mut Stats,
) -> (f64, Vec4) {
    if backend.rkn12_for::<S>() {
        locate_with::<Rkn12, S, E, 4>(sys, event, step, stats)
    } else {
        locate_with::<Dop853, S, E, 4>(sys, event, step, stats)
    }
}

/// [`locate`] with steps of method `M`.
#[inline]
fn locate_with<M: Stepper<N>, S: Rhs<N> + ?Sized, E: Event<N> + ?Sized, const N: usize>(
    sys: &S,
    event: &E,
    step: &StepView<N>,
    stats: &mut Stats,
) -> (f64, [f64; N]) {
    // The jerk at both ends, for the septic interpolant and the third-order finish.
    let jerks = if M::JERK_FINISH && S::SECOND_ORDER {
        sys.jerk(&step.y0, &step.f0)
            .zip(sys.jerk(&step.y1, &step.f1))
    } else {
        None
    };
    let s = interpolated_root::<S, E, N>(event, step, jerks);
    newton_on_steps::<M, S, E, N>(sys, event, step, s, jerks, stats)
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
/// the step (for second-order systems Hermite of the positions, septic with the `jerks` at
/// both ends when given, quintic otherwise; cubic Hermite of `g` for others) by safeguarded
/// Newton in `s`. Costs no evaluation.
#[inline(always)]
fn interpolated_root<S: Rhs<N> + ?Sized, E: Event<N> + ?Sized, const N: usize>(
    event: &E,
    step: &StepView<N>,
    jerks: Option<([f64; 2], [f64; 2])>,
) -> f64 {
    let h1 = step.t1 - step.t0;
    let g0 = event.value(&step.y0);
    let g1 = event.value(&step.y1);
    let d0 = event.rate(&step.y0, &step.f0) * h1;
    let d1 = event.rate(&step.y1, &step.f1) * h1;
    let septic_coefficients = jerks.map(|(j0, j1)| septic(step, &j0, &j1));
    let interpolant = |s: f64| -> (f64, f64) {
        if let Some(c) = &septic_coefficients {
            let (y, f) = septic_at(c, h1, s);
            (event.value(&y), event.rate(&y, &f) * h1)
        } else if S::SECOND_ORDER {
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
/// single step of method `M` from `step.y0` (and one evaluation at its end). Ends with a Taylor
/// step onto the event once the Newton correction is small enough for it: of second order, or
/// with a method whose steps are long ([`Method::JERK_FINISH`]) and a system that gives its
/// jerk, of third order, its length the root of `g` along it ([`onto_event`]).
fn newton_on_steps<M: Stepper<N>, S: Rhs<N> + ?Sized, E: Event<N> + ?Sized, const N: usize>(
    sys: &S,
    event: &E,
    step: &StepView<N>,
    s: f64,
    jerks: Option<([f64; 2], [f64; 2])>,
    stats: &mut Stats,
) -> (f64, [f64; N]) {
    let h1 = step.t1 - step.t0;
    let mut bracket = Bracket { lo: 0.0, hi: h1 };
    let mut h = (s * h1).clamp(0.0, h1);
    let mut y = step.y1;
    let mut best_h = h1;
    let jerk = velocity_curvature_bound(step);
    let snap = jerks.map(|(j0, j1)| jerk_change_bound(step, &j0, &j1));
    for _ in 0..12 {
        y = M::step(sys, &step.y0, &step.f0, h);
        let f = sys.rhs(&y);
        stats.evaluations += M::TRIAL_EVALUATIONS + 1;
        stats.event_iterations += 1;
        best_h = h;
        let g = event.value(&y);
        bracket.narrow(h, g);
        let dh = -g / event.rate(&y, &f);
        let third_order = snap.and_then(|snap| sys.jerk(&y, &f).map(|j| (snap, j)));
        if let Some((snap, j)) = third_order {
            if let Some((dt, ye)) = onto_event(event, &y, &f, &j, dh) {
                // The third-order step's velocity error, dt^3 / 6 times the jerk's rate.
                if dt.abs().powi(3) / 6.0 * snap < 1e-13
                    && h + dt > bracket.lo
                    && h + dt <= bracket.hi
                {
                    return (step.t0 + h + dt, ye);
                }
            }
        } else if dh.is_finite()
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
#[inline]
fn velocity_curvature_bound<const N: usize>(step: &StepView<N>) -> f64 {
    let h1 = step.t1 - step.t0;
    (2..4)
        .map(|d| (step.f1[d] - step.f0[d]).abs())
        .fold(0.0, f64::max)
        / h1.abs()
        * 2.0
        + 1e-300
}

/// Bound on the rate of change of a second-order system's jerk over the step, from the change
/// of the jerk across it (`j0` at its start, `j1` at its end).
#[inline]
fn jerk_change_bound<const N: usize>(step: &StepView<N>, j0: &[f64; 2], j1: &[f64; 2]) -> f64 {
    let h1 = step.t1 - step.t0;
    (j1[0] - j0[0]).abs().max((j1[1] - j0[1]).abs()) / h1.abs() * 2.0 + 1e-300
}

/// The septic Hermite interpolant of a second-order system's step in `s` in `[0, 1]`: for each
/// position, the coefficients of `s^0 ... s^7` that match its value, velocity, acceleration and
/// jerk (`j0`, `j1`) at both ends.
#[inline]
fn septic<const N: usize>(step: &StepView<N>, j0: &[f64; 2], j1: &[f64; 2]) -> [[f64; 8]; 2] {
    // BASIS[i][k]: the coefficient of s^k of the basis polynomial of datum i (value, h q',
    // h^2 q'', h^3 q''' at s = 0, then at s = 1).
    const BASIS: [[f64; 8]; 8] = [
        [1.0, 0.0, 0.0, 0.0, -35.0, 84.0, -70.0, 20.0],
        [0.0, 1.0, 0.0, 0.0, -20.0, 45.0, -36.0, 10.0],
        [0.0, 0.0, 0.5, 0.0, -5.0, 10.0, -7.5, 2.0],
        [
            0.0,
            0.0,
            0.0,
            1.0 / 6.0,
            -2.0 / 3.0,
            1.0,
            -2.0 / 3.0,
            1.0 / 6.0,
        ],
        [0.0, 0.0, 0.0, 0.0, 35.0, -84.0, 70.0, -20.0],
        [0.0, 0.0, 0.0, 0.0, -15.0, 39.0, -34.0, 10.0],
        [0.0, 0.0, 0.0, 0.0, 2.5, -7.0, 6.5, -2.0],
        [0.0, 0.0, 0.0, 0.0, -1.0 / 6.0, 0.5, -0.5, 1.0 / 6.0],
    ];
    let h = step.t1 - step.t0;
    let (h2, h3) = (h * h, h * h * h);
    let mut out = [[0.0; 8]; 2];
    for q in 0..2 {
        let data = [
            step.y0[q],
            h * step.y0[q + 2],
            h2 * step.f0[q + 2],
            h3 * j0[q],
            step.y1[q],
            h * step.y1[q + 2],
            h2 * step.f1[q + 2],
            h3 * j1[q],
        ];
        for k in 0..8 {
            out[q][k] = (0..8).map(|i| data[i] * BASIS[i][k]).sum();
        }
    }
    out
}

/// The state and its time derivative at `s` of the septic interpolant with coefficients `c`
/// of a step of length `h`.
#[inline]
fn septic_at<const N: usize>(c: &[[f64; 8]; 2], h: f64, s: f64) -> ([f64; N], [f64; N]) {
    let mut y = [0.0; N];
    let mut f = [0.0; N];
    for q in 0..2 {
        let (mut p, mut dp, mut ddp) = (0.0, 0.0, 0.0);
        for k in (0..8).rev() {
            ddp = ddp * s + 2.0 * dp;
            dp = dp * s + p;
            p = p * s + c[q][k];
        }
        y[q] = p;
        y[q + 2] = dp / h;
        f[q] = dp / h;
        f[q + 2] = ddp / (h * h);
    }
    (y, f)
}

/// The state `dt` after `y` of a second-order system (`f = f(y)`, jerk `j`) by third-order
/// Taylor in position, second-order in velocity, and its time derivative.
#[inline]
fn taylor3<const N: usize>(
    y: &[f64; N],
    f: &[f64; N],
    j: &[f64; 2],
    dt: f64,
) -> ([f64; N], [f64; N]) {
    let mut z = *y;
    let mut dz = *f;
    for d in 0..2 {
        let (v, a) = (f[d], f[d + 2]);
        z[d] = y[d] + dt * (v + dt * (0.5 * a + dt * j[d] / 6.0));
        z[d + 2] = y[d + 2] + dt * (a + 0.5 * dt * j[d]);
        dz[d] = z[d + 2];
        dz[d + 2] = a + dt * j[d];
    }
    for d in 4..N {
        z[d] = y[d] + dt * f[d];
    }
    (z, dz)
}

/// The root `dt` of `g` along the third-order Taylor step from `y` ([`taylor3`]), by Newton
/// from `dt0`, and the state there; `None` if Newton does not settle in a few iterations.
fn onto_event<E: Event<N> + ?Sized, const N: usize>(
    event: &E,
    y: &[f64; N],
    f: &[f64; N],
    j: &[f64; 2],
    dt0: f64,
) -> Option<(f64, [f64; N])> {
    let mut dt = dt0;
    for _ in 0..6 {
        if !dt.is_finite() {
            return None;
        }
        let (z, dz) = taylor3(y, f, j, dt);
        let step = -event.value(&z) / event.rate(&z, &dz);
        if step.abs() <= 1e-16 * (1.0 + dt.abs()) || step == 0.0 {
            return Some((dt, z));
        }
        dt += step;
    }
    None
}

/// The state `dt` after `y` (with `f = f(y)`): second-order Taylor in position, first-order in
/// velocity and in any further state.
#[inline]
fn taylor_step<const N: usize>(y: &[f64; N], f: &[f64; N], dt: f64) -> [f64; N] {
    let mut z = *y;
    for d in 0..2 {
        z[d] = y[d] + dt * f[d] + 0.5 * dt * dt * f[d + 2];
        z[d + 2] = y[d + 2] + dt * f[d + 2];
    }
    // The states beyond the body's (a lossy leg's), to first order.
    for d in 4..N {
        z[d] = y[d] + dt * f[d];
    }
    z
}

/// Cubic Hermite interpolant of a scalar `g` on `s` in `[0, 1]` and its `s`-derivative.
#[inline]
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
fn quintic<const N: usize>(step: &StepView<N>, s: f64) -> ([f64; N], [f64; N]) {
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
    let mut y = [0.0; N];
    let mut f = [0.0; N];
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
        let s = interpolated_root::<Drift, First, 4>(&First, &step(-1.0, 1.0), None);
        assert_eq!(s, 0.5);
    }

    #[test]
    fn the_guess_converges_to_the_interpolant_root() {
        // g = 2 s - 0.6 on [0, 1]: root 0.3, reached to the resolution of s.
        let s = interpolated_root::<Drift, First, 4>(&First, &step(-0.6, 1.4), None);
        assert!((s - 0.3).abs() <= 2e-16, "{s}");
        let (t, y) = locate(
            Backend::Native,
            &Drift,
            &First,
            &step(-0.6, 1.4),
            &mut Stats::default(),
        );
        assert!((t - 0.3).abs() <= 1e-15 && y[0].abs() <= 1e-15, "{t} {y:?}");
    }
}
