//! The native driver: adaptive steps of one of this crate's allocation-free steppers (DOP853
//! or RKN12(10)), with ode_solvers' step-size rules (first step, last step, underflow), so that
//! with DOP853 it takes the same steps as the ode_solvers driver.

use super::control::StepControl;
use super::event::{crossing_step, finish_at_event};
use super::method::{Method, Stepper};
use super::step::initial_step;
use super::{Control, Ending, Event, Outcome, Rhs, Stats, StepView, Tolerances};

/// [`integrate_to_event`](super::integrate_to_event) with the native stepper of method `M`.
#[inline]
pub(super) fn integrate<M, S, E, O, const N: usize>(
    sys: &S,
    event: &E,
    t0: f64,
    y0: [f64; N],
    t_max: f64,
    tol: &Tolerances,
    mut observer: O,
) -> Outcome<N>
where
    M: Stepper<N>,
    S: Rhs<N> + ?Sized,
    E: Event<N> + ?Sized,
    O: FnMut(&StepView<N>) -> Control,
{
    let span = t_max - t0;
    let mut ctl = StepControl::new(span);
    let mut stats = Stats::default();
    let (mut t, mut y) = (t0, y0);
    let mut f = sys.rhs(&y);
    stats.evaluations += 1;
    let mut h = first_step::<M, S, N>(sys, &y, &f, tol, span, &mut stats);
    let mut g = event.value(&y);
    for _ in 0..StepControl::MAX_STEPS {
        if step_underflows(h, t) {
            return Outcome::new(Ending::Failed, t, y, stats);
        }
        let last = t + 1.01 * h - t_max > 0.0;
        if last {
            h = t_max - t;
        }
        let (y_new, err) = M::trial(sys, &y, &f, h, tol);
        stats.evaluations += M::TRIAL_EVALUATIONS;
        let (accepted, h_new) = ctl.accept::<M>(err, h);
        if accepted {
            stats.accepted_steps += 1;
            let f_new = sys.rhs(&y_new);
            stats.evaluations += 1;
            let step = StepView {
                t0: t,
                y0: y,
                f0: f,
                t1: t + h,
                y1: y_new,
                f1: f_new,
            };
            let g_new = event.value(&y_new);
            if let Some(end) =
                crossing_step::<M, _, _, N>(sys, event, &step, (g, g_new), &mut stats)
            {
                return finish_at_event::<M, _, _, _, N>(sys, event, &end, stats, &mut observer);
            }
            let control = observer(&step);
            (t, y, f, g) = (t + h, y_new, f_new, g_new);
            if let Some(ending) = ending_after_step(control, last) {
                return Outcome::new(ending, t, y, stats);
            }
        } else if stats.accepted_steps >= 1 {
            stats.rejected_steps += 1;
        }
        h = h_new;
    }
    Outcome::new(Ending::Failed, t, y, stats)
}

/// The first step size: the system's hint scaled for method `M` (capped at `span`), or
/// Hairer's estimate, whose evaluation is counted in `stats`.
#[inline(always)]
pub(super) fn first_step<M: Method, S: Rhs<N> + ?Sized, const N: usize>(
    sys: &S,
    y: &[f64; N],
    f: &[f64; N],
    tol: &Tolerances,
    span: f64,
    stats: &mut Stats,
) -> f64 {
    match sys.step_hint() {
        Some(h) => (M::HINT_SCALE * h).min(span),
        None => {
            stats.evaluations += 1;
            initial_step(sys, y, f, tol, span)
        }
    }
}

/// The step size is too small to advance from `t` (ode_solvers' underflow test).
#[inline(always)]
pub(super) fn step_underflows(h: f64, t: f64) -> bool {
    0.1 * h.abs() <= f64::EPSILON * t.abs()
}

/// How the integration ends after an accepted step without the event, if it does: the
/// observer's abort, or the time limit after the `last` step.
#[inline(always)]
pub(super) fn ending_after_step(control: Control, last: bool) -> Option<Ending> {
    if control == Control::Abort {
        Some(Ending::Aborted)
    } else if last {
        Some(Ending::TimeLimit)
    } else {
        None
    }
}
