//! Integration of autonomous 4-dimensional systems with zero-crossing events: a
//! Dormand–Prince 8(5,3) stepper (Hairer's DOP853 coefficients, ode_solvers' step-size
//! controller), and a driver through ode_solvers' own `Dop853`. Both locate events by Newton
//! iteration on re-taken single steps from the start of the step that crossed the event.

use crate::dop853_tableau as tab;
use ode_solvers::{Dop853, OutputType, System, Vector4};
use serde::{Deserialize, Serialize};

/// A state vector.
pub type Vec4 = [f64; 4];

/// An autonomous right-hand side `y' = f(y)`.
pub trait Rhs {
    fn rhs(&self, y: &Vec4) -> Vec4;

    /// True when `y = (q0, q1, q0', q1')` and `f = (q0', q1', q0'', q1'')`: events are then
    /// first located on a quintic Hermite interpolant of the positions.
    const SECOND_ORDER: bool = false;

    /// A first step size that suits the problem, instead of Hairer's estimate.
    fn step_hint(&self) -> Option<f64> {
        None
    }
}

/// Hairer's step-size controller for DOP853 (order 8, PI coefficient beta = 0), the same rule
/// as ode_solvers' `Controller` written without `powf` (`err^(1/8)` by three square roots).
struct StepControl {
    h_max: f64,
    reject: bool,
}

impl StepControl {
    const SAFETY: f64 = 0.9;
    const FAC_MIN: f64 = 0.333;
    const FAC_MAX: f64 = 6.0;

    /// Accept or reject a step of size `h` with scaled error `err`; returns the next size.
    #[inline(always)]
    fn accept(&mut self, err: f64, h: f64) -> (bool, f64) {
        let fac11 = err.sqrt().sqrt().sqrt();
        let fac = (fac11 / Self::SAFETY).clamp(1.0 / Self::FAC_MAX, 1.0 / Self::FAC_MIN);
        let mut h_new = h / fac;
        if err <= 1.0 {
            h_new = h_new.min(self.h_max);
            if self.reject {
                h_new = h_new.min(h);
            }
            self.reject = false;
            (true, h_new)
        } else {
            self.reject = true;
            (false, h / (1.0 / Self::FAC_MIN).min(fac11 / Self::SAFETY))
        }
    }
}

/// A scalar function of the state whose rising zero crossing is an event.
pub trait Event {
    /// `g(y)`.
    fn value(&self, y: &Vec4) -> f64;
    /// `dg/dt = grad g . f` at `y`, given `f = y'`.
    fn rate(&self, y: &Vec4, f: &Vec4) -> f64;
}

/// Which integration driver takes the adaptive steps (event location is the same for both).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Backend {
    /// The allocation-free stepper of this module (same tableau and controller as ode_solvers).
    #[default]
    Native,
    /// ode_solvers' `Dop853::integrate` with `OutputType::Sparse`.
    OdeSolvers,
}

impl Backend {
    pub fn name(&self) -> &'static str {
        match self {
            Backend::Native => "native",
            Backend::OdeSolvers => "ode_solvers",
        }
    }
}

/// Error tolerances of the adaptive step control.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tolerances {
    /// Relative tolerance (default 1e-10).
    pub rtol: f64,
    /// Absolute tolerance (default 1e-10).
    pub atol: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Self {
            rtol: 1e-10,
            atol: 1e-10,
        }
    }
}

/// Work done by one integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Stats {
    /// Right-hand-side evaluations, event location included.
    pub evaluations: u32,
    pub accepted_steps: u32,
    pub rejected_steps: u32,
    /// Single steps re-taken to locate events.
    pub event_iterations: u32,
}

impl Stats {
    pub fn add(&mut self, o: &Stats) {
        self.evaluations += o.evaluations;
        self.accepted_steps += o.accepted_steps;
        self.rejected_steps += o.rejected_steps;
        self.event_iterations += o.event_iterations;
    }
}

/// One accepted step, as seen by a step observer.
#[derive(Debug, Clone, Copy)]
pub struct StepView {
    pub t0: f64,
    pub y0: Vec4,
    pub f0: Vec4,
    pub t1: f64,
    pub y1: Vec4,
    pub f1: Vec4,
}

/// What an observer tells the driver after an accepted step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    Continue,
    /// Stop now; the last accepted point is the result.
    Abort,
}

/// Why an integration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ending {
    /// The event was located; the result is the state at the crossing.
    Event,
    /// The observer asked to stop.
    Aborted,
    /// The time limit was reached without the event.
    TimeLimit,
    /// The step size underflowed or too many steps were needed.
    Failed,
}

/// Result of an integration.
#[derive(Debug, Clone, Copy)]
pub struct Outcome {
    pub ending: Ending,
    pub t: f64,
    pub y: Vec4,
    pub stats: Stats,
}

#[inline(always)]
fn axpy(y: &Vec4, h: f64, k: &Vec4) -> Vec4 {
    [
        y[0] + h * k[0],
        y[1] + h * k[1],
        y[2] + h * k[2],
        y[3] + h * k[3],
    ]
}

/// `y + h * sum(c_j k_j)` over the listed stages, written out so that the coefficients are
/// constants in the generated code.
macro_rules! lin {
    ($y:expr, $h:expr, $k:expr, $s:literal; $($j:literal),+) => {{
        let mut out = [0.0; 4];
        for d in 0..4 {
            let mut acc = 0.0;
            $( acc += tab::A[$s][$j] * $k[$j][d]; )+
            out[d] = $y[d] + $h * acc;
        }
        out
    }};
}

/// The twelve stages of one step of size `h` from `y0` with `f0 = f(y0)` (11 evaluations).
#[inline(always)]
fn stages<S: Rhs + ?Sized>(sys: &S, y0: &Vec4, f0: &Vec4, h: f64) -> [Vec4; 12] {
    let mut k = [[0.0; 4]; 12];
    k[0] = *f0;
    k[1] = sys.rhs(&lin!(y0, h, k, 1; 0));
    k[2] = sys.rhs(&lin!(y0, h, k, 2; 0, 1));
    k[3] = sys.rhs(&lin!(y0, h, k, 3; 0, 2));
    k[4] = sys.rhs(&lin!(y0, h, k, 4; 0, 2, 3));
    k[5] = sys.rhs(&lin!(y0, h, k, 5; 0, 3, 4));
    k[6] = sys.rhs(&lin!(y0, h, k, 6; 0, 3, 4, 5));
    k[7] = sys.rhs(&lin!(y0, h, k, 7; 0, 3, 4, 5, 6));
    k[8] = sys.rhs(&lin!(y0, h, k, 8; 0, 3, 4, 5, 6, 7));
    k[9] = sys.rhs(&lin!(y0, h, k, 9; 0, 3, 4, 5, 6, 7, 8));
    k[10] = sys.rhs(&lin!(y0, h, k, 10; 0, 3, 4, 5, 6, 7, 8, 9));
    k[11] = sys.rhs(&lin!(y0, h, k, 11; 0, 3, 4, 5, 6, 7, 8, 9, 10));
    k
}

/// The 8th-order increment `sum(b_i k_i)`.
#[inline(always)]
fn combine(k: &[Vec4; 12]) -> Vec4 {
    let mut s = [0.0; 4];
    for d in 0..4 {
        s[d] = tab::B[0] * k[0][d]
            + tab::B[5] * k[5][d]
            + tab::B[6] * k[6][d]
            + tab::B[7] * k[7][d]
            + tab::B[8] * k[8][d]
            + tab::B[9] * k[9][d]
            + tab::B[10] * k[10][d]
            + tab::B[11] * k[11][d];
    }
    s
}

/// The two error estimates of DOP853 (5th- and 3rd-order), per component.
#[inline(always)]
fn error_terms(k: &[Vec4; 12], bsum: &Vec4) -> (Vec4, Vec4) {
    let mut e5 = [0.0; 4];
    let mut e3 = [0.0; 4];
    for d in 0..4 {
        e5[d] = tab::E[0] * k[0][d]
            + tab::E[5] * k[5][d]
            + tab::E[6] * k[6][d]
            + tab::E[7] * k[7][d]
            + tab::E[8] * k[8][d]
            + tab::E[9] * k[9][d]
            + tab::E[10] * k[10][d]
            + tab::E[11] * k[11][d];
        e3[d] = bsum[d] - tab::BHH[0] * k[0][d] - tab::BHH[1] * k[8][d] - tab::BHH[2] * k[11][d];
    }
    (e5, e3)
}

/// One Dormand–Prince 8th-order step of size `h` (no error estimate): 11 evaluations.
pub fn dop853_step<S: Rhs + ?Sized>(sys: &S, y0: &Vec4, f0: &Vec4, h: f64) -> Vec4 {
    let k = stages(sys, y0, f0, h);
    axpy(y0, h, &combine(&k))
}

/// Hairer's initial step-size guess (as in ode_solvers' `hinit`): 1 evaluation.
fn initial_step<S: Rhs + ?Sized>(
    sys: &S,
    y: &Vec4,
    f0: &Vec4,
    tol: &Tolerances,
    h_max: f64,
) -> f64 {
    let (mut d0, mut d1) = (0.0, 0.0);
    for i in 0..4 {
        let sc = tol.atol + y[i].abs() * tol.rtol;
        d0 += (y[i] / sc).powi(2);
        d1 += (f0[i] / sc).powi(2);
    }
    let mut h0 = if d0 < 1e-10 || d1 < 1e-10 {
        1e-6
    } else {
        0.01 * (d0 / d1).sqrt()
    };
    h0 = h0.min(h_max);
    let f1 = sys.rhs(&axpy(y, h0, f0));
    let mut d2 = 0.0;
    for i in 0..4 {
        let sc = tol.atol + y[i].abs() * tol.rtol;
        d2 += ((f1[i] - f0[i]) / sc).powi(2);
    }
    d2 = d2.sqrt() / h0;
    let h1 = if d1.sqrt().max(d2.abs()) <= 1e-15 {
        1e-6_f64.max(h0 * 1e-3)
    } else {
        (0.01 / d1.sqrt().max(d2)).powf(0.125)
    };
    (100.0 * h0).min(h1.min(h_max))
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
/// Returns the interpolated state and its derivative at `s` in `[0, 1]`.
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

/// Locates the rising zero of `event` inside an accepted step by Newton iteration on the step
/// size, each iterate a re-taken single step from `step.y0`. Starts from the root of the cubic
/// Hermite interpolant of `g`, and keeps a bracket so that it falls back to bisection.
pub fn locate<S: Rhs + ?Sized, E: Event + ?Sized>(
    sys: &S,
    event: &E,
    step: &StepView,
    stats: &mut Stats,
) -> (f64, Vec4) {
    let h1 = step.t1 - step.t0;
    let g0 = event.value(&step.y0);
    let g1 = event.value(&step.y1);
    let d0 = event.rate(&step.y0, &step.f0) * h1;
    let d1 = event.rate(&step.y1, &step.f1) * h1;
    // A first guess from an interpolant of the step: quintic Hermite of the positions for
    // second-order systems, cubic Hermite of g otherwise; root by safeguarded Newton in s.
    let guess = |s: f64| -> (f64, f64) {
        if S::SECOND_ORDER {
            let (y, f) = quintic(step, s);
            (event.value(&y), event.rate(&y, &f) * h1)
        } else {
            cubic_g(g0, d0, g1, d1, s)
        }
    };
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    let mut s = g0 / (g0 - g1);
    for _ in 0..30 {
        let (v, dv) = guess(s);
        if v < 0.0 {
            lo = s
        } else {
            hi = s
        }
        let mut n = s - v / dv;
        if !(n > lo && n < hi && n.is_finite()) {
            n = 0.5 * (lo + hi);
        }
        if (n - s).abs() < 1e-15 {
            s = n;
            break;
        }
        s = n;
    }
    // Newton on the real step size.
    let (mut blo, mut bhi) = (0.0_f64, h1);
    let mut h = (s * h1).clamp(0.0, h1);
    let mut y = step.y1;
    let mut best_h = h1;
    // Bound on the second derivative of the velocity components over the step, from the
    // change of acceleration across it.
    let jerk = (2..4)
        .map(|d| (step.f1[d] - step.f0[d]).abs())
        .fold(0.0, f64::max)
        / h1.abs()
        * 2.0
        + 1e-300;
    for _ in 0..12 {
        y = dop853_step(sys, &step.y0, &step.f0, h);
        let f = sys.rhs(&y);
        stats.evaluations += 12;
        stats.event_iterations += 1;
        best_h = h;
        let g = event.value(&y);
        if g < 0.0 {
            blo = h
        } else {
            bhi = h
        }
        let rate = event.rate(&y, &f);
        let dh = -g / rate;
        if dh.is_finite() && 0.5 * dh * dh * jerk < 1e-13 && h + dh > blo && h + dh <= bhi {
            // Close enough for a second-order Taylor step in position, first in velocity.
            let mut z = y;
            for d in 0..2 {
                z[d] = y[d] + dh * f[d] + 0.5 * dh * dh * f[d + 2];
                z[d + 2] = y[d + 2] + dh * f[d + 2];
            }
            return (step.t0 + h + dh, z);
        }
        let mut next = h + dh;
        if !(next > blo && next < bhi && next.is_finite()) {
            next = 0.5 * (blo + bhi);
        }
        let tol = 1e-14 * (1.0 + step.t0.abs());
        if (next - h).abs() <= tol || g == 0.0 {
            break;
        }
        h = next;
    }
    (step.t0 + best_h, y)
}

/// Integrates `y' = f(y)` from `(t0, y0)` until the rising zero crossing of `event`, the time
/// `t_max`, or the observer's abort, whichever comes first.
#[allow(clippy::too_many_arguments)]
pub fn integrate_to_event<S, E, O>(
    sys: &S,
    event: &E,
    t0: f64,
    y0: Vec4,
    t_max: f64,
    tol: &Tolerances,
    backend: Backend,
    observer: O,
) -> Outcome
where
    S: Rhs + ?Sized,
    E: Event + ?Sized,
    O: FnMut(&StepView) -> Control,
{
    match backend {
        Backend::Native => native(sys, event, t0, y0, t_max, tol, observer),
        Backend::OdeSolvers => with_ode_solvers(sys, event, t0, y0, t_max, tol, observer),
    }
}

fn native<S, E, O>(
    sys: &S,
    event: &E,
    t0: f64,
    y0: Vec4,
    t_max: f64,
    tol: &Tolerances,
    mut observer: O,
) -> Outcome
where
    S: Rhs + ?Sized,
    E: Event + ?Sized,
    O: FnMut(&StepView) -> Control,
{
    let span = t_max - t0;
    let mut ctl = StepControl {
        h_max: span,
        reject: false,
    };
    let mut stats = Stats::default();
    let mut t = t0;
    let mut y = y0;
    let mut f = sys.rhs(&y);
    let mut h = match sys.step_hint() {
        Some(h) => h.min(span),
        None => {
            stats.evaluations += 1;
            initial_step(sys, &y, &f, tol, span)
        }
    };
    stats.evaluations += 1;
    let mut g = event.value(&y);
    for _ in 0..100_000 {
        if 0.1 * h.abs() <= f64::EPSILON * t.abs() {
            return Outcome {
                ending: Ending::Failed,
                t,
                y,
                stats,
            };
        }
        let mut last = false;
        if t + 1.01 * h - t_max > 0.0 {
            h = t_max - t;
            last = true;
        }
        let k = stages(sys, &y, &f, h);
        stats.evaluations += 11;
        let bsum = combine(&k);
        let y_new = axpy(&y, h, &bsum);
        let (e5, e3) = error_terms(&k, &bsum);
        let (mut err, mut err2) = (0.0, 0.0);
        for i in 0..4 {
            let sc = tol.atol + y[i].abs().max(y_new[i].abs()) * tol.rtol;
            err += (e5[i] / sc).powi(2);
            err2 += (e3[i] / sc).powi(2);
        }
        let mut deno = err + 0.01 * err2;
        if deno <= 0.0 {
            deno = 1.0;
        }
        let err = h.abs() * err * (1.0 / (deno * 4.0)).sqrt();
        let (accepted, h_new) = ctl.accept(err, h);
        if accepted {
            stats.accepted_steps += 1;
            let f_new = sys.rhs(&y_new);
            stats.evaluations += 1;
            let view = StepView {
                t0: t,
                y0: y,
                f0: f,
                t1: t + h,
                y1: y_new,
                f1: f_new,
            };
            let g_new = event.value(&y_new);
            if g < 0.0 && g_new >= 0.0 {
                let (te, ye) = locate(sys, event, &view, &mut stats);
                // The observer sees the step cut at the event.
                let fe = sys.rhs(&ye);
                let cut = StepView {
                    t1: te,
                    y1: ye,
                    f1: fe,
                    ..view
                };
                observer(&cut);
                return Outcome {
                    ending: Ending::Event,
                    t: te,
                    y: ye,
                    stats,
                };
            }
            let control = observer(&view);
            t += h;
            y = y_new;
            f = f_new;
            g = g_new;
            if control == Control::Abort {
                return Outcome {
                    ending: Ending::Aborted,
                    t,
                    y,
                    stats,
                };
            }
            if last {
                return Outcome {
                    ending: Ending::TimeLimit,
                    t,
                    y,
                    stats,
                };
            }
        } else if stats.accepted_steps >= 1 {
            stats.rejected_steps += 1;
        }
        h = h_new;
    }
    Outcome {
        ending: Ending::Failed,
        t,
        y,
        stats,
    }
}

/// What the ode_solvers wrapper learns while the stepper owns it.
struct Watch<O> {
    observer: O,
    prev: (f64, Vec4, Vec4),
    g_prev: f64,
    crossing: Option<StepView>,
    aborted: bool,
}

/// ode_solvers' system: forwards the right-hand side and watches each accepted step.
struct Watched<'a, 'w, S: ?Sized, E: ?Sized, O> {
    sys: &'a S,
    event: &'a E,
    watch: &'w mut Watch<O>,
}

fn arr(v: &Vector4<f64>) -> Vec4 {
    [v[0], v[1], v[2], v[3]]
}

impl<S, E, O> System<f64, Vector4<f64>> for Watched<'_, '_, S, E, O>
where
    S: Rhs + ?Sized,
    E: Event + ?Sized,
    O: FnMut(&StepView) -> Control,
{
    fn system(&self, _x: f64, y: &Vector4<f64>, dy: &mut Vector4<f64>) {
        let f = self.sys.rhs(&arr(y));
        dy.copy_from_slice(&f);
    }

    fn solout(&mut self, x: f64, y: &Vector4<f64>, dy: &Vector4<f64>) -> bool {
        let w = &mut *self.watch;
        let (y1, f1) = (arr(y), arr(dy));
        let view = StepView {
            t0: w.prev.0,
            y0: w.prev.1,
            f0: w.prev.2,
            t1: x,
            y1,
            f1,
        };
        let g = self.event.value(&y1);
        if w.g_prev < 0.0 && g >= 0.0 {
            w.crossing = Some(view);
            return true;
        }
        w.g_prev = g;
        w.prev = (x, y1, f1);
        if (w.observer)(&view) == Control::Abort {
            w.aborted = true;
            return true;
        }
        false
    }
}

fn with_ode_solvers<S, E, O>(
    sys: &S,
    event: &E,
    t0: f64,
    y0: Vec4,
    t_max: f64,
    tol: &Tolerances,
    observer: O,
) -> Outcome
where
    S: Rhs + ?Sized,
    E: Event + ?Sized,
    O: FnMut(&StepView) -> Control,
{
    let f0 = sys.rhs(&y0);
    let mut watch = Watch {
        observer,
        prev: (t0, y0, f0),
        g_prev: event.value(&y0),
        crossing: None,
        aborted: false,
    };
    let result = {
        let system = Watched {
            sys,
            event,
            watch: &mut watch,
        };
        let mut stepper = Dop853::from_param(
            system,
            t0,
            t_max,
            t_max - t0,
            Vector4::from(y0),
            tol.rtol,
            tol.atol,
            0.9,
            0.0,
            0.333,
            6.0,
            t_max - t0,
            0.0,
            100_000,
            1000,
            OutputType::Sparse,
        );
        let r = stepper.integrate();
        let last = stepper.y_out().last().map(arr).unwrap_or(y0);
        let t_last = stepper.x_out().last().copied().unwrap_or(t0);
        r.map(|s| (s, t_last, last))
    };
    let mut stats = Stats::default();
    let (ode_stats, t_last, y_last) = match result {
        Ok(v) => v,
        Err(_) => {
            return Outcome {
                ending: Ending::Failed,
                t: watch.prev.0,
                y: watch.prev.1,
                stats,
            }
        }
    };
    stats.evaluations = ode_stats.num_eval + 1;
    stats.accepted_steps = ode_stats.accepted_steps;
    stats.rejected_steps = ode_stats.rejected_steps;
    if let Some(view) = watch.crossing {
        let (te, ye) = locate(sys, event, &view, &mut stats);
        let fe = sys.rhs(&ye);
        (watch.observer)(&StepView {
            t1: te,
            y1: ye,
            f1: fe,
            ..view
        });
        return Outcome {
            ending: Ending::Event,
            t: te,
            y: ye,
            stats,
        };
    }
    Outcome {
        ending: if watch.aborted {
            Ending::Aborted
        } else {
            Ending::TimeLimit
        },
        t: t_last,
        y: y_last,
        stats,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Harmonic oscillator `x'' = -x` (with a second, uncoupled copy).
    struct Osc;
    impl Rhs for Osc {
        fn rhs(&self, y: &Vec4) -> Vec4 {
            [y[1], -y[0], y[3], -y[2]]
        }
    }
    /// Rising zero of `x` (x = sin t crosses upward at t = 2 pi).
    struct Up;
    impl Event for Up {
        fn value(&self, y: &Vec4) -> f64 {
            y[0]
        }
        fn rate(&self, _y: &Vec4, f: &Vec4) -> f64 {
            f[0]
        }
    }

    #[test]
    fn single_step_is_eighth_order() {
        // Halving h divides the one-step error by about 2^9 = 512.
        let y0 = [0.0, 1.0, 1.0, 0.0];
        let f0 = Osc.rhs(&y0);
        let err = |h: f64| (dop853_step(&Osc, &y0, &f0, h)[0] - h.sin()).abs();
        let ratio = err(0.4) / err(0.2);
        assert!(ratio > 300.0 && ratio < 900.0, "ratio {ratio}");
    }

    #[test]
    fn event_is_located_on_the_trajectory_with_both_backends() {
        for backend in [Backend::Native, Backend::OdeSolvers] {
            // Start just after the downward crossing at t = pi, so the first rising zero is 2 pi.
            let t0: f64 = 3.2;
            let y0 = [t0.sin(), t0.cos(), 0.0, 0.0];
            let out = integrate_to_event(
                &Osc,
                &Up,
                t0,
                y0,
                10.0,
                &Tolerances {
                    rtol: 1e-13,
                    atol: 1e-13,
                },
                backend,
                |_| Control::Continue,
            );
            assert_eq!(out.ending, Ending::Event);
            // The located state is on the event surface...
            assert!(out.y[0].abs() < 1e-15, "residual {}", out.y[0]);
            // ...and at the exact time, to the integration accuracy.
            let want = 2.0 * std::f64::consts::PI;
            assert!(
                (out.t - want).abs() < 1e-12,
                "{backend:?}: {}",
                out.t - want
            );
            assert!(out.stats.event_iterations <= 4);
        }
    }

    #[test]
    fn time_limit_without_event() {
        let y0 = [0.5, 0.0, 0.0, 0.0];
        for backend in [Backend::Native, Backend::OdeSolvers] {
            // x = 0.5 cos t has no rising zero before 3 pi / 2 = 4.71.
            let out = integrate_to_event(
                &Osc,
                &Up,
                0.0,
                y0,
                4.0,
                &Tolerances::default(),
                backend,
                |_| Control::Continue,
            );
            assert_eq!(out.ending, Ending::TimeLimit);
            assert!((out.t - 4.0).abs() < 1e-12);
            assert!((out.y[0] - 0.5 * 4f64.cos()).abs() < 1e-9);
        }
    }
}
