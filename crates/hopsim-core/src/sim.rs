//! Multi-step simulation: flight and stance alternate for a number of apex-to-apex steps or
//! until a failure, with per-step measures and a trajectory sampled at a fixed rate, held in
//! the run ([`simulate`]) or handed to a [`SampleSink`] as it is produced ([`simulate_into`]).
//! Everything here is dimensionless (see [`crate::model`]); [`crate::report`] converts to SI.

use crate::apex::ApexMap;
use crate::flight::{ballistic, rise_time};
use crate::integrate::Stats;
use crate::leg::LegPolicy;
use crate::model::{Apex, State};
use crate::stance::{Failure, StanceModel};
use crate::terrain::Terrain;
use serde::Serialize;

pub use crate::model::Leg;

pub use crate::apex::Hop;

/// Per-step measures of a completed apex-to-apex step (dimensionless).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepRecord {
    /// 1-based step number.
    pub index: usize,
    /// Time of the touchdown.
    pub touchdown_time: f64,
    /// Time of the lift-off.
    pub lift_off_time: f64,
    /// Time of the apex that ends the step.
    pub apex_time: f64,
    /// Foot position of this stance.
    pub foot_x: f64,
    /// Forward Froude number at touchdown.
    pub touchdown_vx: f64,
    /// Downward Froude number at touchdown (positive when falling).
    pub touchdown_vy: f64,
    /// Contact time `T_c`.
    pub contact_time: f64,
    /// Flight from this lift-off to the next touchdown; `None` when the next apex is too low
    /// to place the leg.
    pub aerial_time: Option<f64>,
    /// Foot-to-foot distance to the next touchdown (`None` as for `aerial_time`).
    pub step_length: Option<f64>,
    /// Height of the apex reached by this step.
    pub apex_height: f64,
    /// Forward speed at that apex.
    pub apex_speed: f64,
    /// Leg angle from vertical at lift-off (rad).
    pub lift_off_angle: f64,
    /// Forward velocity at lift-off.
    pub lift_off_vx: f64,
    /// Vertical velocity at lift-off, positive upward.
    pub lift_off_vy: f64,
    /// Largest compression `1 - L_min`.
    pub max_compression: f64,
    /// Largest leg force `K (1 - L_min)`, in body weights.
    pub peak_force: f64,
    /// Relative energy change over the stance.
    pub energy_drift: f64,
    /// Angle of attack at this touchdown, from the vertical (rad): the policy's choice.
    pub touchdown_alpha: f64,
    /// Height of this stance's ground above the ground under the start apex (`l0`); the
    /// step's apex height is measured from it.
    pub ground_height: f64,
    /// Deadbeat placement: whether this touchdown reached the target apex; `None` for the
    /// other policies.
    pub target_reached: Option<bool>,
    /// A leg that loses or gains energy: the work of its damper and actuator over the stance
    /// (`None` for an elastic leg).
    pub work: Option<crate::stance::EnergyFlow>,
    /// The body's energy change over the step (lift-off minus touchdown, which the flights
    /// keep: the apex energy after the step minus before, on the stance's ground).
    pub energy_change: f64,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum RunOutcome {
    /// All requested steps were completed.
    Completed,
    /// Step `step` (1-based) failed.
    Failed {
        /// Why.
        failure: Failure,
        /// The step that failed, 1-based.
        step: usize,
    },
}

impl RunOutcome {
    /// `"completed"` or the failure's name.
    #[inline]
    pub fn name(&self) -> &'static str {
        match self {
            RunOutcome::Completed => "completed",
            RunOutcome::Failed { failure, .. } => failure.name(),
        }
    }
}

crate::choice! {
    /// Phase of a trajectory sample.
    pub enum Phase: "phase" {
        /// Ballistic flight, the leg off the ground.
        Flight = "flight": "ballistic flight, the leg off the ground",
        /// Contact, the foot on the ground.
        Stance = "stance": "contact, the foot on the ground",
    }
}

/// One trajectory sample: global position, velocity, leg length, leg force and its
/// horizontal and vertical components (the ground reaction force on the body), in body
/// weights.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sample {
    /// Time.
    pub t: f64,
    /// Forward position.
    pub x: f64,
    /// Height.
    pub y: f64,
    /// Forward velocity.
    pub vx: f64,
    /// Vertical velocity, positive upward.
    pub vy: f64,
    /// Leg length (1 in flight).
    pub leg_length: f64,
    /// Leg force, body weights.
    pub leg_force: f64,
    /// Horizontal ground reaction force on the body (positive forward), body weights.
    pub force_x: f64,
    /// Vertical ground reaction force on the body, body weights.
    pub force_y: f64,
    /// Flight or stance.
    pub phase: Phase,
    /// The angle of the leg's joint (the segmented leg's knee), radians, for a leg that has
    /// one (at its rest angle in flight).
    pub joint_angle: Option<f64>,
}

/// Options of a multi-step run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// Number of apex-to-apex steps.
    pub steps: usize,
    /// Trajectory sampling interval (dimensionless); `None` records no trajectory.
    pub sample_interval: Option<f64>,
    /// Time of the start apex; negative to start the record at a touchdown that follows it
    /// (samples before `t = 0` are not recorded).
    pub start_time: f64,
}

/// The result of a multi-step run.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// The leg.
    pub leg: Leg,
    /// The start apex.
    pub start: Apex,
    /// One record per completed step.
    pub steps: Vec<StepRecord>,
    /// How the run ended.
    pub outcome: RunOutcome,
    /// The samples at the fixed rate (empty when none were asked for).
    pub trajectory: Vec<Sample>,
    /// Integration work over all stances.
    pub stats: Stats,
}

impl Run {
    /// Largest relative energy change from the start over the run's lift-offs (the energy
    /// measured from the ground under the start apex, so that a step down or up is no drift).
    #[inline]
    pub fn max_energy_drift(&self) -> f64 {
        let e0 = self.start.energy();
        self.steps
            .iter()
            .map(|s| {
                let apex = Apex {
                    height: s.apex_height,
                    speed: s.apex_speed,
                };
                ((apex.energy() + s.ground_height - e0) / e0).abs()
            })
            .fold(0.0, f64::max)
    }
}

/// Sample times of the grid `j dt` (`j >= 0`) inside `[a, b)`, produced one at a time (a long
/// flight has many).
#[inline]
fn grid_times(opts: &RunOptions, a: f64, b: f64) -> impl Iterator<Item = f64> {
    let dt = opts.sample_interval;
    let lo = a.max(0.0);
    let first = dt.map_or(0, |dt| (lo / dt).ceil() as u64);
    (first..)
        .map_while(move |j| {
            let t = j as f64 * dt?;
            (t < b).then_some(t)
        })
        .filter(move |&t| t >= lo)
}

/// Where the trajectory samples of a run go, one at a time and in time order, as the run
/// produces them: a `Vec<Sample>` holds them all ([`simulate`]); a sink of one's own can write
/// them out, keep a few, or refuse one (which ends the run with its error, see
/// [`simulate_into`]).
pub trait SampleSink {
    /// Why the sink refused a sample.
    type Error;

    /// Takes the next sample.
    fn push(&mut self, sample: Sample) -> Result<(), Self::Error>;

    /// How many more samples the sink takes before it refuses one, if it has a limit; a run
    /// then computes no more of a stance's states than that and one more. `None` (the
    /// default): no limit.
    #[inline]
    fn room(&self) -> Option<u64> {
        None
    }
}

impl SampleSink for Vec<Sample> {
    type Error = std::convert::Infallible;

    #[inline]
    fn push(&mut self, sample: Sample) -> Result<(), Self::Error> {
        Vec::push(self, sample);
        Ok(())
    }
}

/// A sink that gives flight samples the joint's rest angle (a leg with a joint has it in
/// flight) and passes every sample on.
struct JointAtRest<'a, S> {
    rest: Option<f64>,
    sink: &'a mut S,
}

impl<S: SampleSink> SampleSink for JointAtRest<'_, S> {
    type Error = S::Error;

    #[inline]
    fn push(&mut self, mut sample: Sample) -> Result<(), S::Error> {
        if sample.phase == Phase::Flight {
            sample.joint_angle = self.rest;
        }
        self.sink.push(sample)
    }

    #[inline]
    fn room(&self) -> Option<u64> {
        self.sink.room()
    }
}

#[inline]
fn flight_samples<S: SampleSink>(
    opts: &RunOptions,
    from: &State,
    t_from: f64,
    t_to: f64,
    ground: f64,
    out: &mut S,
) -> Result<(), S::Error> {
    for t in grid_times(opts, t_from, t_to) {
        out.push(lifted(
            flight_sample(&ballistic(from, t - t_from), t),
            ground,
        ))?;
    }
    Ok(())
}

/// The position and time of a run between hops.
struct Clock {
    /// Time of the current apex.
    t: f64,
    /// Forward position of the current apex.
    x: f64,
    /// Height of the ground of the last stance (above the start's).
    ground: f64,
}

#[inline]
fn flight_sample(s: &State, t: f64) -> Sample {
    Sample {
        t,
        x: s.x,
        y: s.y,
        vx: s.vx,
        vy: s.vy,
        leg_length: 1.0,
        leg_force: 0.0,
        force_x: 0.0,
        force_y: 0.0,
        phase: Phase::Flight,
        joint_angle: None,
    }
}

/// A stance state (foot-centred) with its leg force `f` as a global trajectory sample.
#[inline]
fn stance_sample<M: StanceModel>(model: &M, s: &State, f: f64, t: f64, foot: f64) -> Sample {
    let l = s.leg_length();
    // The leg pushes the body away from the foot, along (X, Y) / L.
    Sample {
        t,
        x: s.x + foot,
        y: s.y,
        vx: s.vx,
        vy: s.vy,
        leg_length: l,
        leg_force: f,
        force_x: f * s.x / l,
        force_y: f * s.y / l,
        phase: Phase::Stance,
        joint_angle: model.joint_angle(1.0 - l),
    }
}

/// Runs `opts.steps` apex-to-apex steps from the apex `start` with the model as configured
/// (its every stance measure recorded), through the apex map's hop iterator, with the fixed
/// leg-placement policy on flat ground (see [`simulate_with`]).
#[inline]
pub fn simulate<M: StanceModel + Copy>(model: &M, leg: Leg, start: Apex, opts: &RunOptions) -> Run {
    simulate_with(model, leg, LegPolicy::Fixed, &Terrain::Flat, start, opts)
}

/// Runs `opts.steps` apex-to-apex steps from the apex `start` with the leg-placement policy
/// `policy` over `terrain` (heights in units of `l0`). At touchdown `i` the ground changes by
/// the terrain's `i`-th change `dy`: the apex before it is `dy` lower above the new ground, and a
/// step whose apex is not above the new touchdown height is a `stumble`. Apex heights are
/// measured from the ground of the stance before them, trajectory heights from the ground under
/// the start apex (each step's ground is [`StepRecord::ground_height`]).
#[inline]
pub fn simulate_with<M: StanceModel + Copy>(
    model: &M,
    leg: Leg,
    policy: LegPolicy,
    terrain: &Terrain,
    start: Apex,
    opts: &RunOptions,
) -> Run {
    let mut trajectory = Vec::new();
    let run = simulate_into(model, leg, policy, terrain, start, opts, &mut trajectory);
    match run {
        Ok(run) => Run { trajectory, ..run },
        Err(never) => match never {},
    }
}

/// Runs as [`simulate_with`] does, but hands every trajectory sample to `sink` as it is
/// produced instead of holding them (the returned run's `trajectory` is empty), so that a long
/// trajectory can go to a file in bounded memory. The samples are those `simulate_with`
/// records, in the same order. When the sink refuses a sample the run stops there and returns
/// the sink's error.
#[inline]
pub fn simulate_into<M: StanceModel + Copy, S: SampleSink>(
    model: &M,
    leg: Leg,
    policy: LegPolicy,
    terrain: &Terrain,
    start: Apex,
    opts: &RunOptions,
    sink: &mut S,
) -> Result<Run, S::Error> {
    let map = ApexMap::with_model_as_given(*model, leg, start.energy()).with_policy(policy);
    let sink = &mut JointAtRest {
        rest: model.joint_angle(0.0),
        sink,
    };
    let mut run = Run {
        leg,
        start,
        steps: Vec::with_capacity(opts.steps),
        outcome: RunOutcome::Completed,
        trajectory: Vec::new(),
        stats: Stats::default(),
    };
    let mut hops = map.hops(start);
    let mut changes = terrain.changes();
    let mut clock = Clock {
        t: opts.start_time,
        x: 0.0,
        ground: 0.0,
    };
    for index in 1..=opts.steps {
        // The ground of this touchdown.
        let dy = changes.next().unwrap_or(0.0);
        let ground = clock.ground + dy;
        hops.change_ground(dy);
        let apex = hops.apex();
        let placed = hops.placement();
        // The flight down to this touchdown (the hop fails before it if the leg cannot be
        // placed, and then nothing is sampled, as no touchdown time exists).
        let (t_fall, alpha_td) = placed
            .map(|p| (p.touchdown.vy, p.touchdown.alpha))
            .unwrap_or((0.0, leg.alpha));
        let t_td = clock.t + t_fall;
        let foot = clock.x + apex.speed * t_fall + alpha_td.sin();
        // Stance sample times: the grid inside this stance, relative to its touchdown.
        // No more than the sink takes (and one more, for it to refuse).
        let most = sink.room().map_or(usize::MAX, |r| {
            usize::try_from(r.saturating_add(1)).unwrap_or(usize::MAX)
        });
        let local_times = |duration: f64| -> Vec<f64> {
            grid_times(opts, t_td, t_td + duration)
                .take(most)
                .map(|g| g - t_td)
                .collect()
        };
        let down = Flight {
            apex,
            t_td,
            foot,
            ground,
        };
        let (hop, states) = match hops.next_traced(&local_times) {
            Some(Ok(v)) => v,
            Some(Err(failure)) => {
                // A failed stance follows a flight down to its touchdown.
                if placed.is_ok() {
                    record_flight_down(&mut run, opts, &clock, &down, sink)?;
                }
                run.outcome = RunOutcome::Failed {
                    failure,
                    step: index,
                };
                break;
            }
            None => break,
        };
        record_flight_down(&mut run, opts, &clock, &down, sink)?;
        let lo = hop.lift_off;
        run.stats.add(&lo.stats);
        // The same grid points, as global times.
        for (g, (s, f)) in grid_times(opts, t_td, t_td + lo.duration).zip(states) {
            sink.push(lifted(stance_sample(model, &s, f, g, foot), ground))?;
        }
        let t_lo = t_td + lo.duration;
        let t_apex = t_lo + rise_time(&lo.state);
        let lo_global = State {
            x: lo.state.x + foot,
            ..lo.state
        };
        flight_samples(opts, &lo_global, t_lo, t_apex, ground, sink)?;
        let mut record = step_record(
            index,
            &hop,
            t_td,
            t_lo,
            t_apex,
            foot,
            match hop.lift_off.work {
                Some(w) => w.peak_force,
                None => model.leg_force(leg.k, hop.lift_off.max_compression),
            },
        );
        record.ground_height = ground;
        run.steps.push(record);
        clock = Clock {
            t: t_apex,
            x: lo_global.x + lo.state.vx * rise_time(&lo.state),
            ground,
        };
    }
    if run.outcome == RunOutcome::Completed {
        // The last apex, above the ground it was reached from; the touchdown that would
        // follow it, on the next ground.
        let last = hops.apex();
        hops.change_ground(changes.next().unwrap_or(0.0));
        let next = hops.placement().ok().map(|p| p.touchdown);
        finish_run(&mut run, opts, &clock, last, hops.apex(), next, sink)?;
    }
    Ok(run)
}

/// A sample `dy` higher (the ground of a stance above the start's).
#[inline]
fn lifted(mut p: Sample, dy: f64) -> Sample {
    p.y += dy;
    p
}

/// The flight from an apex down to the touchdown: the apex (above the new ground), the
/// touchdown time and foot, and the new ground's height.
struct Flight {
    apex: Apex,
    t_td: f64,
    foot: f64,
    ground: f64,
}

/// The flight from the current apex down to the touchdown at `t_td`, and the aerial time and
/// step length of the previous step, which end at this touchdown.
#[inline]
fn record_flight_down<S: SampleSink>(
    run: &mut Run,
    opts: &RunOptions,
    clock: &Clock,
    down: &Flight,
    sink: &mut S,
) -> Result<(), S::Error> {
    let apex_state = State {
        x: clock.x,
        y: down.apex.height,
        vx: down.apex.speed,
        vy: 0.0,
    };
    flight_samples(opts, &apex_state, clock.t, down.t_td, down.ground, sink)?;
    if let Some(p) = run.steps.last_mut() {
        p.aerial_time = Some(down.t_td - p.lift_off_time);
        p.step_length = Some(down.foot - p.foot_x);
    }
    Ok(())
}

/// The per-step record of a completed hop.
#[inline]
fn step_record(
    index: usize,
    hop: &Hop,
    t_td: f64,
    t_lo: f64,
    t_apex: f64,
    foot: f64,
    peak_force: f64,
) -> StepRecord {
    let (td, lo) = (&hop.touchdown, &hop.lift_off);
    StepRecord {
        index,
        touchdown_time: t_td,
        lift_off_time: t_lo,
        apex_time: t_apex,
        foot_x: foot,
        touchdown_vx: td.vx,
        touchdown_vy: td.vy,
        contact_time: lo.duration,
        aerial_time: None,
        step_length: None,
        apex_height: hop.apex.height,
        apex_speed: hop.apex.speed,
        lift_off_angle: lo.state.leg_angle(),
        lift_off_vx: lo.state.vx,
        lift_off_vy: lo.state.vy,
        max_compression: lo.max_compression,
        peak_force,
        energy_drift: lo.energy_drift,
        touchdown_alpha: td.alpha,
        ground_height: 0.0,
        target_reached: hop.target_reached,
        work: lo.work,
        energy_change: lo.state.flight_energy() - td.state().flight_energy(),
    }
}

/// After the last hop of a completed run: the last step's flight ends at the touchdown that
/// would follow (`next`, if the leg can be placed from `above_next`, the final apex above that
/// touchdown's ground), and the record closes with the final apex `last` (above the ground of
/// the last stance).
#[inline]
fn finish_run<S: SampleSink>(
    run: &mut Run,
    opts: &RunOptions,
    clock: &Clock,
    last: Apex,
    above_next: Apex,
    next: Option<crate::model::Touchdown>,
    sink: &mut S,
) -> Result<(), S::Error> {
    if let (Some(p), Some(td)) = (run.steps.last_mut(), next) {
        let t_fall = td.vy;
        p.aerial_time = Some(clock.t + t_fall - p.lift_off_time);
        p.step_length = Some(clock.x + above_next.speed * t_fall + td.alpha.sin() - p.foot_x);
    }
    if opts.sample_interval.is_some() && clock.t >= 0.0 {
        let state = State {
            x: clock.x,
            y: last.height,
            vx: last.speed,
            vy: 0.0,
        };
        sink.push(lifted(flight_sample(&state, clock.t), clock.ground))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Touchdown;
    use crate::stance::NumericalStance;

    #[test]
    fn symmetric_gait_step_measures_match_the_paper_formulas() {
        // McMahon & Cheng's example at its K*: contact time T*, aerial time 2 V_Y (5),
        // step length 2 sin(alpha) + V_X t_a (41).
        let td = Touchdown::new(1.60, 0.245, 0.50);
        let leg = Leg {
            k: 15.4929,
            alpha: 0.5,
        };
        let opts = RunOptions {
            steps: 3,
            sample_interval: Some(0.01),
            start_time: 0.0,
        };
        let run = simulate(&NumericalStance::default(), leg, td.apex(), &opts);
        assert_eq!(run.outcome, RunOutcome::Completed);
        let s = &run.steps[1];
        assert!((s.contact_time - 0.6216).abs() < 1e-3);
        assert!((s.aerial_time.unwrap() - 2.0 * 0.245).abs() < 1e-3);
        let ls = 2.0 * 0.5f64.sin() + 1.6 * 0.49;
        assert!((s.step_length.unwrap() - ls).abs() < 2e-3);
        // Samples are on the grid, increasing, and continuous in position.
        let tr = &run.trajectory;
        assert!(tr.windows(2).all(|w| w[1].t > w[0].t));
        assert!(tr.windows(2).all(|w| (w[1].x - w[0].x).abs() < 0.03));
        assert!(tr.iter().any(|p| p.phase == Phase::Stance));
    }

    #[test]
    fn ground_reaction_impulse_balances_momentum() {
        // Over one stance of the symmetric gait: the vertical impulse of the leg is
        // 2 V_Y + T_c body weights x time units (weight over the stance plus the reversal of the
        // vertical velocity), and the horizontal impulse vanishes (lift-off V_X = touchdown V_X).
        let td = Touchdown::new(1.60, 0.245, 0.50);
        let leg = Leg {
            k: 15.493623,
            alpha: 0.5,
        };
        let dt = 1e-4;
        let opts = RunOptions {
            steps: 1,
            sample_interval: Some(dt),
            start_time: 0.0,
        };
        let run = simulate(&NumericalStance::default(), leg, td.apex(), &opts);
        let stance: Vec<&Sample> = run
            .trajectory
            .iter()
            .filter(|p| p.phase == Phase::Stance)
            .collect();
        // Trapezoid rule; the force is zero at both ends of the stance.
        let (mut jx, mut jy) = (0.0, 0.0);
        for w in stance.windows(2) {
            jx += 0.5 * (w[0].force_x + w[1].force_x) * dt;
            jy += 0.5 * (w[0].force_y + w[1].force_y) * dt;
        }
        let tc = run.steps[0].contact_time;
        let want = 2.0 * td.vy + tc;
        assert!(
            (jy - want).abs() < 1e-3 * want,
            "vertical impulse {jy} vs {want}"
        );
        assert!(jx.abs() < 1e-3 * want, "horizontal impulse {jx}");
        // Braking before mid-stance, propulsion after.
        assert!(stance[stance.len() / 4].force_x < 0.0);
        assert!(stance[3 * stance.len() / 4].force_x > 0.0);
    }

    /// A sink that keeps at most `limit` samples and refuses the next one.
    struct Limited {
        kept: Vec<Sample>,
        limit: usize,
    }

    impl SampleSink for Limited {
        type Error = usize;
        fn push(&mut self, sample: Sample) -> Result<(), usize> {
            if self.kept.len() == self.limit {
                return Err(self.kept.len());
            }
            self.kept.push(sample);
            Ok(())
        }
        fn room(&self) -> Option<u64> {
            Some((self.limit - self.kept.len()) as u64)
        }
    }

    #[test]
    fn a_sink_gets_the_samples_of_the_held_trajectory_and_can_stop_the_run() {
        let td = Touchdown::new(1.60, 0.245, 0.50);
        let leg = Leg {
            k: 15.4929,
            alpha: 0.5,
        };
        let opts = RunOptions {
            steps: 4,
            sample_interval: Some(0.01),
            start_time: 0.0,
        };
        let model = NumericalStance::default();
        let held = simulate(&model, leg, td.apex(), &opts);
        let n = held.trajectory.len();
        assert!(n > 300, "{n} samples");
        // Streamed into a Vec: the same samples, and the same run otherwise.
        let mut streamed = Vec::new();
        let run = simulate_into(
            &model,
            leg,
            LegPolicy::Fixed,
            &Terrain::Flat,
            td.apex(),
            &opts,
            &mut streamed,
        )
        .unwrap();
        assert_eq!(streamed, held.trajectory);
        assert!(run.trajectory.is_empty());
        assert_eq!(run.steps, held.steps);
        assert_eq!(run.outcome, held.outcome);
        // A sink that refuses the sample after `limit` stops the run with its error, having
        // been given exactly the first `limit` samples (limits in flight and inside a stance).
        let stance_at = held
            .trajectory
            .iter()
            .position(|p| p.phase == Phase::Stance)
            .unwrap();
        for limit in [0, 1, stance_at + 5, n / 2, n - 1] {
            let mut sink = Limited {
                kept: Vec::new(),
                limit,
            };
            let r = simulate_into(
                &model,
                leg,
                LegPolicy::Fixed,
                &Terrain::Flat,
                td.apex(),
                &opts,
                &mut sink,
            );
            assert_eq!(r.err(), Some(limit), "limit {limit}");
            assert_eq!(sink.kept[..], held.trajectory[..limit], "limit {limit}");
        }
        // At the exact size the run completes.
        let mut sink = Limited {
            kept: Vec::new(),
            limit: n,
        };
        let run = simulate_into(
            &model,
            leg,
            LegPolicy::Fixed,
            &Terrain::Flat,
            td.apex(),
            &opts,
            &mut sink,
        )
        .unwrap();
        assert_eq!(run.outcome, RunOutcome::Completed);
        assert_eq!(sink.kept, held.trajectory);
    }

    #[test]
    fn stumble_is_reported_at_the_failing_step() {
        // A steep leg at low energy: the first apex is already below touchdown height.
        let leg = Leg {
            k: 20.0,
            alpha: 0.1,
        };
        let start = Apex {
            height: 0.99,
            speed: 1.0,
        };
        let opts = RunOptions {
            steps: 5,
            sample_interval: None,
            start_time: 0.0,
        };
        let run = simulate(&NumericalStance::default(), leg, start, &opts);
        assert_eq!(
            run.outcome,
            RunOutcome::Failed {
                failure: Failure::Stumble,
                step: 1
            }
        );
        assert!(run.steps.is_empty());
    }
}
