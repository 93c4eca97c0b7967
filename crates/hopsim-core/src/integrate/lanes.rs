//! A batch of independent integrations run side by side in lanes: every round takes one
//! adaptive step in each lane, with the stages of all lanes interleaved (the method's
//! `trial_lanes`), so that their dependent chains of evaluations overlap; a lane whose
//! integration has ended takes the next one of the batch. Each integration makes exactly the
//! decisions and the arithmetic of the native driver, so its outcome is the same to the bit.

use super::control::StepControl;
use super::event::{crossing_step, finish_at_event};
use super::method::{Dop853, LaneMethod, Rkn12};
use super::native::{ending_after_step, first_step, step_underflows};
use super::step::LaneStages;
use super::{Backend, Control, Ending, Event, Outcome, Rhs, Stats, StepView, Tolerances, Vec4};

/// Lanes of a batch.
const LANES: usize = 4;

/// One integration in progress.
struct Lane<S> {
    /// Index of its integration in the batch.
    job: usize,
    sys: S,
    t: f64,
    y: Vec4,
    f: Vec4,
    h: f64,
    g: f64,
    ctl: StepControl,
    stats: Stats,
    /// Steps tried (accepted or rejected).
    tried: u32,
    /// Whether the step being taken ends at `t_max`.
    last: bool,
}

/// [`integrate_to_event`](super::integrate_to_event) with the native stepper of `backend`
/// (DOP853 for [`Backend::OdeSolvers`], whose steps are the same) for each of `jobs` (system
/// and start state, all from `t0`), observed by `observers[i]` for job `i`; the outcomes in the
/// order of `jobs`, each equal to the bit to that of the native driver.
#[inline]
pub fn integrate_batch<S, E, O>(
    backend: Backend,
    jobs: &[(S, Vec4)],
    event: &E,
    t0: f64,
    t_max: f64,
    tol: &Tolerances,
    observers: &mut [O],
) -> Vec<Outcome>
where
    S: Rhs + Copy,
    E: Event + ?Sized,
    O: FnMut(&StepView) -> Control,
{
    if backend.rkn12_for::<S>() {
        batch::<Rkn12, S, E, O>(jobs, event, t0, t_max, tol, observers)
    } else {
        batch::<Dop853, S, E, O>(jobs, event, t0, t_max, tol, observers)
    }
}

/// [`integrate_batch`] with steps of method `M`.
#[inline]
fn batch<M, S, E, O>(
    jobs: &[(S, Vec4)],
    event: &E,
    t0: f64,
    t_max: f64,
    tol: &Tolerances,
    observers: &mut [O],
) -> Vec<Outcome>
where
    M: LaneMethod,
    S: Rhs + Copy,
    E: Event + ?Sized,
    O: FnMut(&StepView) -> Control,
{
    assert_eq!(jobs.len(), observers.len(), "one observer per integration");
    let mut out: Vec<Option<Outcome>> = vec![None; jobs.len()];
    if jobs.is_empty() {
        return Vec::new();
    }
    let span = t_max - t0;
    let start = |job: usize| {
        let (sys, y) = jobs[job];
        let mut stats = Stats::default();
        let f = sys.rhs(&y);
        stats.evaluations += 1;
        let h = first_step::<M, S, 4>(&sys, &y, &f, tol, span, &mut stats);
        Lane {
            job,
            sys,
            t: t0,
            y,
            f,
            h,
            g: event.value(&y),
            ctl: StepControl::new(span),
            stats,
            tried: 0,
            last: false,
        }
    };
    let mut lanes: [Option<Lane<S>>; LANES] = std::array::from_fn(|_| None);
    let mut next = 0;
    let mut room: LaneStages<LANES> = [[[0.0; 4]; 17]; LANES];
    loop {
        // Each lane ready for a step: refilled when idle, ended when it cannot step.
        for slot in lanes.iter_mut() {
            loop {
                if slot.is_none() {
                    if next == jobs.len() {
                        break;
                    }
                    *slot = Some(start(next));
                    next += 1;
                }
                let lane = slot.as_mut().expect("a lane in use");
                if lane.tried >= StepControl::MAX_STEPS || step_underflows(lane.h, lane.t) {
                    out[lane.job] = Some(Outcome::new(Ending::Failed, lane.t, lane.y, lane.stats));
                    *slot = None;
                    continue;
                }
                lane.last = lane.t + 1.01 * lane.h - t_max > 0.0;
                if lane.last {
                    lane.h = t_max - lane.t;
                }
                break;
            }
        }
        if lanes.iter().all(Option::is_none) {
            break;
        }
        // One trial step in every lane in use, interleaved in as few lanes as hold them.
        let mut live = [0usize; LANES];
        let mut m = 0;
        for (l, slot) in lanes.iter().enumerate() {
            if slot.is_some() {
                live[m] = l;
                m += 1;
            }
        }
        let live = &live[..m];
        let mut results = [([0.0; 4], 0.0); LANES];
        match m {
            1 => results[..1].copy_from_slice(&trials::<M, S, 1>(&lanes, live, tol, &mut room)),
            2 => results[..2].copy_from_slice(&trials::<M, S, 2>(&lanes, live, tol, &mut room)),
            3 => results[..3].copy_from_slice(&trials::<M, S, 3>(&lanes, live, tol, &mut room)),
            _ => results = trials::<M, S, LANES>(&lanes, live, tol, &mut room),
        }
        for (&l, &(y_new, err)) in live.iter().zip(&results) {
            let lane = lanes[l].as_mut().expect("a lane in use");
            if let Some(outcome) =
                after_trial::<M, _, _, _>(lane, y_new, err, event, &mut observers[lane.job])
            {
                out[lane.job] = Some(outcome);
                lanes[l] = None;
            }
        }
    }
    out.into_iter()
        .map(|o| o.expect("every integration ends"))
        .collect()
}

/// The trial steps of the lanes `live` (at most `L`, at least one) side by side in `L` lanes,
/// the lanes beyond them repeating the first one's step; the first `L` of `room` hold the
/// stages.
#[inline(always)]
fn trials<M: LaneMethod, S: Rhs + Copy, const L: usize>(
    lanes: &[Option<Lane<S>>; LANES],
    live: &[usize],
    tol: &Tolerances,
    room: &mut LaneStages<LANES>,
) -> [(Vec4, f64); L] {
    let lane = |i: usize| {
        lanes[live[i.min(live.len() - 1)]]
            .as_ref()
            .expect("a lane in use")
    };
    let sys = std::array::from_fn(|i| lane(i).sys);
    let y = std::array::from_fn(|i| lane(i).y);
    let f = std::array::from_fn(|i| lane(i).f);
    let h = std::array::from_fn(|i| lane(i).h);
    let k: &mut LaneStages<L> = (&mut room[..L])
        .try_into()
        .expect("no more lanes than room for");
    M::trial_lanes::<S, L>(&sys, &y, &f, &h, tol, k)
}

/// The native driver's handling of one trial step: acceptance, the event, the observer, the
/// next step size. Returns the outcome when the integration ends.
#[inline(always)]
fn after_trial<M, S, E, O>(
    lane: &mut Lane<S>,
    y_new: Vec4,
    err: f64,
    event: &E,
    observer: &mut O,
) -> Option<Outcome>
where
    M: LaneMethod,
    S: Rhs,
    E: Event + ?Sized,
    O: FnMut(&StepView) -> Control,
{
    lane.tried += 1;
    lane.stats.evaluations += M::TRIAL_EVALUATIONS;
    let (accepted, h_new) = lane.ctl.accept::<M>(err, lane.h);
    if accepted {
        lane.stats.accepted_steps += 1;
        let f_new = lane.sys.rhs(&y_new);
        lane.stats.evaluations += 1;
        let step = StepView {
            t0: lane.t,
            y0: lane.y,
            f0: lane.f,
            t1: lane.t + lane.h,
            y1: y_new,
            f1: f_new,
        };
        let g_new = event.value(&y_new);
        let ends = (lane.g, g_new);
        if let Some(end) =
            crossing_step::<M, _, _, 4>(&lane.sys, event, &step, ends, &mut lane.stats)
        {
            return Some(finish_at_event::<M, _, _, _, 4>(
                &lane.sys, event, &end, lane.stats, observer,
            ));
        }
        let control = observer(&step);
        (lane.t, lane.y, lane.f, lane.g) = (lane.t + lane.h, y_new, f_new, g_new);
        if let Some(ending) = ending_after_step(control, lane.last) {
            return Some(Outcome::new(ending, lane.t, lane.y, lane.stats));
        }
    } else if lane.stats.accepted_steps >= 1 {
        lane.stats.rejected_steps += 1;
    }
    lane.h = h_new;
    None
}

#[cfg(test)]
mod tests {
    use super::super::{integrate_to_event, Backend};
    use super::*;
    use crate::stance::numerical::{LegAtRest, SlipRhs};
    use crate::stance::LinearSpring;

    /// Every outcome of a batch is bit for bit that of the native driver on its own, with the
    /// same observed steps, for batches shorter and longer than the lanes, with events, aborts
    /// and time limits.
    #[test]
    fn batch_outcomes_are_those_of_the_native_driver() {
        for backend in [Backend::Native, Backend::Rkn12] {
            batch_outcomes_are_those_of(backend);
        }
    }

    fn batch_outcomes_are_those_of(backend: Backend) {
        let tol = Tolerances::default();
        let mut jobs = Vec::new();
        for i in 0..23 {
            let k = 5.0 + 3.7 * i as f64;
            let a = 0.15 + 0.02 * i as f64;
            let (vx, vy) = (0.6 + 0.1 * (i % 7) as f64, 0.1 + 0.15 * (i % 5) as f64);
            jobs.push((
                SlipRhs {
                    k,
                    law: LinearSpring,
                },
                [-f64::sin(a), a.cos(), vx, -vy],
            ));
        }
        // Observers that record the steps and abort the third job after two steps.
        let observe = |job: usize, seen: &mut Vec<StepView>, s: &StepView| {
            seen.push(*s);
            if job == 2 && seen.len() == 2 {
                Control::Abort
            } else {
                Control::Continue
            }
        };
        let key = |o: &Outcome| format!("{:?} {:?} {:?} {:?}", o.ending, o.t, o.y, o.stats);
        for n in [1, 3, 4, 5, 23] {
            for t_max in [10.0, 0.3] {
                let jobs = &jobs[..n];
                let mut seen: Vec<Vec<StepView>> = vec![Vec::new(); n];
                let mut observers: Vec<_> = seen
                    .iter_mut()
                    .enumerate()
                    .map(|(j, v)| move |s: &StepView| observe(j, v, s))
                    .collect();
                let batch =
                    integrate_batch(backend, jobs, &LegAtRest, 0.0, t_max, &tol, &mut observers);
                drop(observers);
                for (j, (sys, y0)) in jobs.iter().enumerate() {
                    let mut alone = Vec::new();
                    let one =
                        integrate_to_event(sys, &LegAtRest, 0.0, *y0, t_max, &tol, backend, |s| {
                            observe(j, &mut alone, s)
                        });
                    assert_eq!(
                        key(&batch[j]),
                        key(&one),
                        "{backend:?}: job {j} of {n}, t_max {t_max}"
                    );
                    assert_eq!(format!("{:?}", seen[j]), format!("{alone:?}"), "job {j}");
                }
                let endings: Vec<_> = batch.iter().map(|o| o.ending).collect();
                if n == 23 && t_max == 10.0 {
                    assert!(endings.contains(&Ending::Event) && endings.contains(&Ending::Aborted));
                }
                if t_max == 0.3 {
                    assert!(endings.contains(&Ending::TimeLimit), "{endings:?}");
                }
            }
        }
        let none: Vec<(SlipRhs, Vec4)> = Vec::new();
        let mut obs: Vec<fn(&StepView) -> Control> = Vec::new();
        assert!(integrate_batch(backend, &none, &LegAtRest, 0.0, 1.0, &tol, &mut obs).is_empty());
    }
}
