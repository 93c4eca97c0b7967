//! The ode_solvers driver: `Dop853::integrate` (sparse output) takes the adaptive steps with
//! the controller constants of [`StepControl`]; a wrapper system watches each accepted step
//! for the event and the observer's abort, and the event is then located as in the native
//! driver.

use super::control::StepControl;
use super::event::{crossing_step, finish_at_event};
use super::method;
use super::{Control, Ending, Event, Outcome, Rhs, Stats, StepView, Tolerances, Vec4};
use ode_solvers::dop_shared::{IntegrationError, Stats as OdeStats};
use ode_solvers::{Dop853, OutputType, System, Vector4};

/// ode_solvers' stiffness test runs every this many steps (its usual value; the native driver
/// has no such test).
const STIFFNESS_CHECK_STEPS: u32 = 1000;

/// What the ode_solvers wrapper learns while the stepper owns it.
struct Watch<O> {
    observer: O,
    /// `(t, y, f)` at the last accepted point.
    prev: (f64, Vec4, Vec4),
    /// The event function there.
    g_prev: f64,
    /// The step that crossed the event (an accepted one, or one cut at a crossing hidden in
    /// it), if one did.
    crossing: Option<StepView>,
    /// Work of looking for hidden crossings.
    extra: Stats,
    /// The observer asked to stop.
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
        let step = StepView {
            t0: w.prev.0,
            y0: w.prev.1,
            f0: w.prev.2,
            t1: x,
            y1,
            f1,
        };
        let g = self.event.value(&y1);
        let ends = (w.g_prev, g);
        w.crossing = crossing_step::<method::Dop853, _, _, 4>(
            self.sys,
            self.event,
            &step,
            ends,
            &mut w.extra,
        );
        if w.crossing.is_some() {
            return true;
        }
        w.g_prev = g;
        w.prev = (x, y1, f1);
        if (w.observer)(&step) == Control::Abort {
            w.aborted = true;
            return true;
        }
        false
    }
}

/// [`integrate_to_event`](super::integrate_to_event) with ode_solvers' `Dop853`.
pub(super) fn integrate<S, E, O>(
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
        extra: Stats::default(),
        aborted: false,
    };
    let system = Watched {
        sys,
        event,
        watch: &mut watch,
    };
    let (ode_stats, t_last, y_last) = match run_dop853(system, t0, y0, t_max, tol) {
        Ok(v) => v,
        Err(_) => {
            return Outcome::new(Ending::Failed, watch.prev.0, watch.prev.1, Stats::default())
        }
    };
    let mut stats = Stats {
        // The evaluation at the start, made here for the observer.
        evaluations: ode_stats.num_eval + 1,
        accepted_steps: ode_stats.accepted_steps,
        rejected_steps: ode_stats.rejected_steps,
        event_iterations: 0,
    };
    stats.add(&watch.extra);
    if let Some(step) = watch.crossing {
        return finish_at_event::<method::Dop853, _, _, _, 4>(
            sys,
            event,
            &step,
            stats,
            &mut watch.observer,
        );
    }
    let ending = if watch.aborted {
        Ending::Aborted
    } else {
        Ending::TimeLimit
    };
    Outcome::new(ending, t_last, y_last, stats)
}

/// Runs `Dop853::integrate` on `system` from `(t0, y0)` to `t_max` (or until `system` stops
/// it), with the controller constants of [`StepControl`] and ode_solvers' own first step;
/// returns its statistics and the last point it output.
fn run_dop853<F: System<f64, Vector4<f64>>>(
    system: F,
    t0: f64,
    y0: Vec4,
    t_max: f64,
    tol: &Tolerances,
) -> Result<(OdeStats, f64, Vec4), IntegrationError> {
    let span = t_max - t0;
    let mut stepper = Dop853::from_param(
        system,
        t0,
        t_max,
        span,
        Vector4::from(y0),
        tol.rtol,
        tol.atol,
        StepControl::SAFETY,
        StepControl::BETA,
        StepControl::FAC_MIN,
        StepControl::FAC_MAX,
        span,
        0.0, // ode_solvers' own first step estimate
        StepControl::MAX_STEPS,
        STIFFNESS_CHECK_STEPS,
        OutputType::Sparse,
    );
    let stats = stepper.integrate()?;
    let y_last = stepper.y_out().last().map(arr).unwrap_or(y0);
    let t_last = stepper.x_out().last().copied().unwrap_or(t0);
    Ok((stats, t_last, y_last))
}
