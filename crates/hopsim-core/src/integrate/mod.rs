//! Integration of autonomous 4-dimensional systems with zero-crossing events: a
//! Dormand–Prince 8(5,3) stepper (Hairer's DOP853 coefficients, ode_solvers' step-size
//! controller), a Runge–Kutta–Nyström 12(10) stepper for second-order systems with
//! position-only forces, and a driver through ode_solvers' own `Dop853`. All locate events by
//! Newton iteration on re-taken single steps from the start of the step that crossed the event.
//!
//! Its parts: `step`, one DOP853 step (stages, error estimate, first step size); `rkn` and
//! `rkn12_tableau`, one RKN12(10) step and its coefficients; `method`, the two behind one
//! interface; `control`, the step-size controller, whose constants all drivers use; `event`,
//! event location ([`locate`]) and the end of an integration at its event, shared by all
//! drivers; `native` and `ode_solvers_driver`, the drivers that [`integrate_to_event`] chooses
//! from; `lanes`, the native driver for a batch of integrations run side by side
//! ([`integrate_batch`]).

mod control;
mod dop853_tableau;
mod event;
mod lanes;
mod method;
mod native;
mod ode_solvers_driver;
mod rkn;
mod rkn12_tableau;
mod step;

pub use event::locate;
pub use lanes::integrate_batch;
pub use rkn::rkn12_step;
pub use step::dop853_step;

use serde::{Deserialize, Serialize};

/// A state vector.
pub type Vec4 = [f64; 4];

/// An autonomous right-hand side `y' = f(y)` of an `N`-dimensional system (by default the
/// 4-dimensional body state; RKN12(10), the ode_solvers driver and the batches are for those,
/// DOP853 with the native driver for any `N`, [`integrate_dop853_to_event`]).
pub trait Rhs<const N: usize = 4> {
    /// `f(y)`.
    fn rhs(&self, y: &[f64; N]) -> [f64; N];

    /// True when `y = (q0, q1, q0', q1')` and `f = (q0', q1', q0'', q1'')`: events are then
    /// first located on a quintic Hermite interpolant of the positions.
    const SECOND_ORDER: bool = false;

    /// True when the system is second-order ([`SECOND_ORDER`](Self::SECOND_ORDER)) and its
    /// accelerations depend on the positions only: it can then be integrated by RKN12(10).
    const POSITION_FORCES: bool = false;

    /// A first step size that suits the problem (for DOP853), instead of Hairer's estimate.
    #[inline]
    fn step_hint(&self) -> Option<f64> {
        None
    }

    /// For a second-order system, the jerk `q'''` at `y` (given `f = f(y)`), if the system
    /// knows it: lets an event located with long steps end with a third-order Taylor step.
    #[inline]
    fn jerk(&self, _y: &[f64; N], _f: &[f64; N]) -> Option<[f64; 2]> {
        None
    }
}

/// A scalar function of the state whose rising zero crossing is an event.
pub trait Event<const N: usize = 4> {
    /// `g(y)`.
    fn value(&self, y: &[f64; N]) -> f64;
    /// `dg/dt = grad g . f` at `y`, given `f = y'`.
    fn rate(&self, y: &[f64; N], f: &[f64; N]) -> f64;
}

crate::choice! {
    /// Which integration driver and method take the adaptive steps (event location is the same
    /// for all).
    pub enum Backend: "integrator" {
        /// The allocation-free DOP853 stepper of this module (same tableau and controller as
        /// ode_solvers).
        Native = "native": "the allocation-free DOP853 stepper of hopsim",
        /// ode_solvers' `Dop853::integrate` with `OutputType::Sparse`.
        OdeSolvers = "ode_solvers": "ode_solvers' Dop853 driver (same tableau and controller)",
        /// The allocation-free RKN12(10) stepper of this module, for second-order systems with
        /// position-only forces (others are integrated with DOP853).
        Rkn12 = "rkn12": "the allocation-free Runge-Kutta-Nystrom 12(10) stepper of hopsim",
    }
}

// (A choice! enum cannot derive Default.)
#[allow(clippy::derivable_impls)]
impl Default for Backend {
    #[inline]
    fn default() -> Self {
        Backend::Rkn12
    }
}

impl Backend {
    /// Whether this backend integrates the system `S` with RKN12(10).
    #[inline]
    pub(crate) fn rkn12_for<S: Rhs + ?Sized>(self) -> bool {
        self == Backend::Rkn12 && S::SECOND_ORDER && S::POSITION_FORCES
    }
}

/// One step of size `h` from `y` (with `f = f(y)`) of the method that `backend` integrates the
/// system `sys` with, no error estimate: DOP853 or RKN12(10).
#[inline]
pub fn single_step<S: Rhs + ?Sized>(backend: Backend, sys: &S, y: &Vec4, f: &Vec4, h: f64) -> Vec4 {
    if backend.rkn12_for::<S>() {
        rkn12_step(sys, y, f, h)
    } else {
        dop853_step(sys, y, f, h)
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
    #[inline]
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
    /// Steps whose error estimate was accepted.
    pub accepted_steps: u32,
    /// Steps rejected after the first accepted one (as ode_solvers counts them).
    pub rejected_steps: u32,
    /// Single steps re-taken to locate events.
    pub event_iterations: u32,
}

impl Stats {
    /// Adds the work of another integration (or event location) to this one.
    #[inline]
    pub fn add(&mut self, o: &Stats) {
        self.evaluations += o.evaluations;
        self.accepted_steps += o.accepted_steps;
        self.rejected_steps += o.rejected_steps;
        self.event_iterations += o.event_iterations;
    }
}

/// One accepted step, as seen by a step observer.
#[derive(Debug, Clone, Copy)]
pub struct StepView<const N: usize = 4> {
    /// Time at the start of the step.
    pub t0: f64,
    /// State at the start of the step.
    pub y0: [f64; N],
    /// `f(y0)`.
    pub f0: [f64; N],
    /// Time at the end of the step.
    pub t1: f64,
    /// State at the end of the step.
    pub y1: [f64; N],
    /// `f(y1)`.
    pub f1: [f64; N],
}

/// What an observer tells the driver after an accepted step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Go on stepping.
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
pub struct Outcome<const N: usize = 4> {
    /// Why the integration ended.
    pub ending: Ending,
    /// Time of the result.
    pub t: f64,
    /// State of the result.
    pub y: [f64; N],
    /// Work done.
    pub stats: Stats,
}

impl<const N: usize> Outcome<N> {
    #[inline]
    fn new(ending: Ending, t: f64, y: [f64; N], stats: Stats) -> Self {
        Self {
            ending,
            t,
            y,
            stats,
        }
    }
}

/// Integrates `y' = f(y)` from `(t0, y0)` until the rising zero crossing of `event`, the time
/// `t_max`, or the observer's abort, whichever comes first.
#[allow(clippy::too_many_arguments)]
#[inline]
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
        Backend::Rkn12 if backend.rkn12_for::<S>() => {
            native::integrate::<method::Rkn12, _, _, _, 4>(sys, event, t0, y0, t_max, tol, observer)
        }
        Backend::Native | Backend::Rkn12 => native::integrate::<method::Dop853, _, _, _, 4>(
            sys, event, t0, y0, t_max, tol, observer,
        ),
        Backend::OdeSolvers => {
            ode_solvers_driver::integrate(sys, event, t0, y0, t_max, tol, observer)
        }
    }
}

/// [`integrate_to_event`] for a system of any dimension `N`: DOP853 with the native driver
/// (the same steps, controller and event location as for the body state).
#[inline]
pub fn integrate_dop853_to_event<S, E, O, const N: usize>(
    sys: &S,
    event: &E,
    t0: f64,
    y0: [f64; N],
    t_max: f64,
    tol: &Tolerances,
    observer: O,
) -> Outcome<N>
where
    S: Rhs<N> + ?Sized,
    E: Event<N> + ?Sized,
    O: FnMut(&StepView<N>) -> Control,
{
    native::integrate::<method::Dop853, _, _, _, N>(sys, event, t0, y0, t_max, tol, observer)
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
