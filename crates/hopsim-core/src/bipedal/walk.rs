//! Steps of the bipedal model: from a configuration to the next crossing of a Poincare
//! section, through flights (in closed form), single and double supports (integrated to their
//! events), with each step's phase times, forces and gait; runs of many steps (from VLO to
//! VLO) with trajectory samples; the return map on a section.

use super::phases::{Integrate, Landing, PhaseEnd, PhaseSpec, Trigger};
use super::{Biped, BipedPhase, Config, Gait, Section};
use crate::integrate::{single_step, StepView};
use crate::model::Failure;
use crate::stance::force::LawVisitor;
use serde::Serialize;

/// Largest number of steps of a run.
pub const MAX_RUN_STEPS: usize = 100_000;

/// Touchdowns a step may take without reaching its section.
const MAX_TOUCHDOWNS: usize = 3;

/// Phases a step may take.
const MAX_PHASES: usize = 64;

/// How close (in leg lengths) the body must be to the landing height, moving down, at the
/// start of a single support for the swing leg to land at once.
const LANDING_SLACK: f64 = 1e-12;

/// A crossing of a Poincare section.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Crossing {
    /// Which section.
    pub section: Section,
    /// Time.
    pub t: f64,
    /// Forward position of the body.
    pub x: f64,
    /// Height.
    pub height: f64,
    /// Forward speed.
    pub vx: f64,
    /// Vertical speed (zero at an apex).
    pub vy: f64,
    /// The single-support leg at a VLO; the leg that lands next at an apex.
    pub leg: usize,
    /// The single-support leg's force at a VLO (body weights); zero at an apex.
    pub force: f64,
}

impl Crossing {
    /// The section's state: `(height, vertical speed)` at a VLO, `(height, forward speed)` at
    /// an apex.
    pub fn state(&self) -> [f64; 2] {
        match self.section {
            Section::Vlo => [self.height, self.vy],
            Section::Apex => [self.height, self.vx],
        }
    }
}

/// One step: from a section crossing (or the start) to the next crossing of the section.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BipedStep {
    /// 1-based.
    pub step: usize,
    /// Its gait.
    pub gait: Gait,
    /// Time at the start.
    pub t0: f64,
    /// Time at the end.
    pub t1: f64,
    /// Time in single support.
    pub single_support: f64,
    /// Time in double support.
    pub double_support: f64,
    /// Time in flight.
    pub flight: f64,
    /// Touchdowns in the step.
    pub touchdowns: usize,
    /// The foot placed last in the step.
    pub foot: Option<f64>,
    /// The distance from the foot on the ground before that touchdown to it.
    pub step_length: Option<f64>,
    /// Forward distance of the body over the step.
    pub distance: f64,
    /// The largest force of each leg (at accepted steps), body weights.
    pub peak_force: [f64; 2],
    /// The largest vertical ground force (both legs), body weights.
    pub peak_vertical_force: f64,
    /// The apex of the step's flight, if it had one.
    pub apex: Option<Crossing>,
    /// The step's VLO, if it passed one (its end, for a step to the VLO).
    pub vlo: Option<Crossing>,
    /// The crossing that ends it.
    pub end: Crossing,
    /// `|e_end - e_start| / e_start`.
    pub energy_drift: f64,
}

impl BipedStep {
    /// Mean forward speed over the step.
    pub fn mean_speed(&self) -> f64 {
        self.distance / (self.t1 - self.t0)
    }
}

/// A trajectory sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BipedSample {
    /// Time.
    pub t: f64,
    /// `(x, y, x', y')`.
    pub s: [f64; 4],
    /// The phase.
    pub phase: BipedPhase,
    /// Each leg's force, body weights (zero off the ground).
    pub force: [f64; 2],
    /// The ground reaction force on the body, `(horizontal, vertical)`, body weights.
    pub ground: [f64; 2],
    /// Each leg's foot, when on the ground.
    pub feet: [Option<f64>; 2],
}

/// Samples of a trajectory at a fixed interval.
#[derive(Debug, Clone, PartialEq)]
pub struct StepTrace {
    /// The interval.
    pub interval: f64,
    /// The time of the next sample.
    next: f64,
    /// The samples so far.
    pub samples: Vec<BipedSample>,
    /// Most samples kept (further ones are dropped and counted).
    pub limit: usize,
    /// Samples dropped beyond the limit.
    pub dropped: usize,
}

impl StepTrace {
    /// Samples every `interval` from `t0`, at most `limit`.
    pub fn new(interval: f64, t0: f64, limit: usize) -> StepTrace {
        StepTrace {
            interval,
            next: t0,
            samples: Vec::new(),
            limit,
            dropped: 0,
        }
    }

    /// The sample times in `[t0, t1)` not yet taken.
    fn times_before(&mut self, t1: f64) -> Vec<f64> {
        let mut out = Vec::new();
        while self.next < t1 {
            out.push(self.next);
            let n = ((self.next / self.interval).round() + 1.0) * self.interval;
            self.next = if n > self.next {
                n
            } else {
                self.next + self.interval
            };
        }
        out
    }

    fn push(&mut self, s: BipedSample) {
        if self.samples.len() < self.limit {
            self.samples.push(s);
        } else {
            self.dropped += 1;
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum RunEnd {
    /// Every step was taken.
    Completed,
    /// A step failed.
    Failed {
        /// The 1-based step.
        step: usize,
        /// Why.
        failure: Failure,
    },
}

/// A run of many steps, each from VLO to VLO (the first from the start).
#[derive(Debug, Clone, PartialEq)]
pub struct BipedRun {
    /// The start.
    pub start: Config,
    /// The steps taken.
    pub steps: Vec<BipedStep>,
    /// How it ended.
    pub end: RunEnd,
    /// The samples, when asked for.
    pub trace: Option<StepTrace>,
    /// The largest energy drift of a step.
    pub max_energy_drift: f64,
}

/// The step under way.
struct Stats {
    t0: f64,
    x0: f64,
    e0: f64,
    single: f64,
    double: f64,
    flight: f64,
    touchdowns: usize,
    foot: Option<f64>,
    step_length: Option<f64>,
    peaks: [f64; 3],
    apex: Option<Crossing>,
    vlo: Option<Crossing>,
}

impl Biped {
    /// The step from `c` to the next crossing of `section` (not `c` itself); `c` is moved
    /// there. Samples go to `trace`.
    pub fn step_to(
        &self,
        c: &mut Config,
        section: Section,
        mut trace: Option<&mut StepTrace>,
    ) -> Result<BipedStep, Failure> {
        let h = self.landing_height();
        let (sin_a, _) = self.alpha.sin_cos();
        let mut st = Stats {
            t0: c.t,
            x0: c.s[0],
            e0: self.energy(c),
            single: 0.0,
            double: 0.0,
            flight: 0.0,
            touchdowns: 0,
            foot: None,
            step_length: None,
            peaks: [0.0; 3],
            apex: None,
            vlo: None,
        };
        if !(c.s[2] > 0.0) {
            return Err(Failure::FallBackwards);
        }
        let land = |c: &mut Config, st: &mut Stats, leg: usize| {
            let foot = c.s[0] + sin_a;
            c.feet[leg] = Some(foot);
            c.next = 1 - leg;
            st.touchdowns += 1;
            st.step_length = c.last_foot.map(|b| foot - b);
            st.foot = Some(foot);
            c.last_foot = Some(foot);
        };
        // The stance leg has just landed from a flight: the body is at the landing height,
        // moving down, but the swing leg (the one that took off before the flight) lands only
        // after the body has risen above that height again.
        let mut from_flight = false;
        for _ in 0..MAX_PHASES {
            if st.touchdowns > MAX_TOUCHDOWNS {
                return Err(match section {
                    Section::Apex => Failure::NoFlight,
                    Section::Vlo => Failure::NoSection,
                });
            }
            match c.phase() {
                BipedPhase::Flight => {
                    let [x, y, vx, vy] = c.s;
                    if vy > 0.0 {
                        let apex = Crossing {
                            section: Section::Apex,
                            t: c.t + vy,
                            x: x + vx * vy,
                            height: y + 0.5 * vy * vy,
                            vx,
                            vy: 0.0,
                            leg: c.next,
                            force: 0.0,
                        };
                        st.apex = Some(apex);
                        if section == Section::Apex {
                            self.fly(c, vy, &mut trace);
                            c.s[3] = 0.0;
                            st.flight += vy;
                            return Ok(self.finish(c, st, apex));
                        }
                    }
                    let d = vy * vy + 2.0 * (y - h);
                    if d < 0.0 || (vy <= 0.0 && y < h) {
                        return Err(Failure::Stumble);
                    }
                    let dt = vy + d.sqrt();
                    self.fly(c, dt, &mut trace);
                    c.s[1] = h;
                    st.flight += dt;
                    let leg = c.next;
                    land(c, &mut st, leg);
                    from_flight = true;
                }
                phase => {
                    let single = phase == BipedPhase::Single;
                    let after_flight = std::mem::take(&mut from_flight);
                    let stance = if single {
                        usize::from(c.feet[0].is_none())
                    } else {
                        0
                    };
                    let [_, y, _, vy] = c.s;
                    let landing = if !single {
                        Landing::None
                    } else if after_flight {
                        Landing::Waiting(h)
                    } else if vy < 0.0 && (y - h).abs() <= LANDING_SLACK {
                        land(c, &mut st, 1 - stance);
                        continue;
                    } else if y > h - LANDING_SLACK {
                        Landing::Armed(h)
                    } else {
                        Landing::Waiting(h)
                    };
                    let vlo_foot = c.feet[stance].filter(|&f| single && c.s[0] < f);
                    let spec = PhaseSpec {
                        t0: c.t,
                        s0: c.s,
                        feet: c.feet,
                        landing,
                        vlo_foot,
                        record: trace.is_some(),
                    };
                    let end = self.law.visit(Integrate { biped: self, spec });
                    if let Some(tr) = trace.as_deref_mut() {
                        self.sample_support(tr, c, &end);
                    }
                    let dt = end.t - c.t;
                    if single {
                        st.single += dt;
                    } else {
                        st.double += dt;
                    }
                    for i in 0..3 {
                        st.peaks[i] = st.peaks[i].max(end.peaks[i]);
                    }
                    c.t = end.t;
                    c.s = end.s;
                    match end.result? {
                        Trigger::Touchdown => land(c, &mut st, 1 - stance),
                        Trigger::TakeOff(i) => c.feet[i] = None,
                        Trigger::Armed => {}
                        Trigger::Vlo => {
                            let [x, y, vx, vy] = c.s;
                            let vlo = Crossing {
                                section: Section::Vlo,
                                t: c.t,
                                x,
                                height: y,
                                vx,
                                vy,
                                leg: stance,
                                force: self.leg_force(y),
                            };
                            st.vlo = Some(vlo);
                            if section == Section::Vlo {
                                return Ok(self.finish(c, st, vlo));
                            }
                        }
                        Trigger::Fall => return Err(Failure::Fall),
                        Trigger::Backwards => return Err(Failure::FallBackwards),
                    }
                }
            }
        }
        Err(Failure::NoSection)
    }

    /// The step's record at its end `end`.
    fn finish(&self, c: &Config, st: Stats, end: Crossing) -> BipedStep {
        let e1 = self.energy(c);
        BipedStep {
            step: 0,
            gait: Gait::classify(st.flight, st.double, st.vlo.map(|v| v.force)),
            t0: st.t0,
            t1: c.t,
            single_support: st.single,
            double_support: st.double,
            flight: st.flight,
            touchdowns: st.touchdowns,
            foot: st.foot,
            step_length: st.step_length,
            distance: c.s[0] - st.x0,
            peak_force: [st.peaks[0], st.peaks[1]],
            peak_vertical_force: st.peaks[2],
            apex: st.apex,
            vlo: st.vlo,
            end,
            energy_drift: ((e1 - st.e0) / st.e0).abs(),
        }
    }

    /// A flight of `dt` from `c` (moved to its end, height not snapped), sampled.
    fn fly(&self, c: &mut Config, dt: f64, trace: &mut Option<&mut StepTrace>) {
        let [x, y, vx, vy] = c.s;
        let at = |t: f64| [x + vx * t, y + vy * t - 0.5 * t * t, vx, vy - t];
        if let Some(tr) = trace.as_deref_mut() {
            for t in tr.times_before(c.t + dt) {
                tr.push(BipedSample {
                    t,
                    s: at(t - c.t),
                    phase: BipedPhase::Flight,
                    force: [0.0, 0.0],
                    ground: [0.0, 0.0],
                    feet: [None, None],
                });
            }
        }
        c.s = at(dt);
        c.t += dt;
    }

    /// The samples of a support phase from `c` to `end`.
    fn sample_support(&self, tr: &mut StepTrace, c: &Config, end: &PhaseEnd) {
        let times = tr.times_before(end.t);
        if times.is_empty() || end.steps.is_empty() {
            return;
        }
        let sampler = Sampler {
            biped: self,
            feet: c.feet,
            steps: &end.steps,
            times: &times,
        };
        for s in self.law.visit(sampler) {
            tr.push(s);
        }
    }

    /// A sample of the state `s` with the feet `feet`.
    pub fn sample(&self, t: f64, s: [f64; 4], feet: [Option<f64>; 2]) -> BipedSample {
        let mut force = [0.0; 2];
        let mut ground = [0.0; 2];
        for i in 0..2 {
            if let Some(f) = feet[i] {
                let (dx, y) = (s[0] - f, s[1]);
                let l = dx.hypot(y);
                force[i] = self.leg_force(l);
                ground[0] += force[i] * dx / l;
                ground[1] += force[i] * y / l;
            }
        }
        let phase = match feet.iter().flatten().count() {
            0 => BipedPhase::Flight,
            1 => BipedPhase::Single,
            _ => BipedPhase::Double,
        };
        BipedSample {
            t,
            s,
            phase,
            force,
            ground,
            feet,
        }
    }

    /// `steps` steps from `start`, each to the next VLO, sampled every `sample_interval`
    /// (at most `sample_limit` samples).
    pub fn run(
        &self,
        start: Config,
        steps: usize,
        sample_interval: Option<f64>,
        sample_limit: usize,
    ) -> BipedRun {
        let steps = steps.min(MAX_RUN_STEPS);
        let mut c = start;
        let mut trace = sample_interval.map(|dt| StepTrace::new(dt, start.t, sample_limit));
        let mut out = Vec::new();
        let mut end = RunEnd::Completed;
        let mut drift = 0.0f64;
        for i in 1..=steps {
            match self.step_to(&mut c, Section::Vlo, trace.as_mut()) {
                Ok(mut s) => {
                    s.step = i;
                    drift = drift.max(s.energy_drift);
                    out.push(s);
                }
                Err(failure) => {
                    end = RunEnd::Failed { step: i, failure };
                    break;
                }
            }
        }
        if let Some(tr) = trace.as_mut() {
            // The last sample, at the end.
            if tr.samples.last().is_none_or(|s| s.t < c.t) && end == RunEnd::Completed {
                let s = self.sample(c.t, c.s, c.feet);
                tr.push(s);
            }
        }
        BipedRun {
            start,
            steps: out,
            end,
            trace,
            max_energy_drift: drift,
        }
    }
}

/// Samples of a support phase from its recorded steps: each a single step re-taken from the
/// start of the step that holds it.
struct Sampler<'a> {
    biped: &'a Biped,
    feet: [Option<f64>; 2],
    steps: &'a [StepView],
    times: &'a [f64],
}

impl LawVisitor for Sampler<'_> {
    type Output = Vec<BipedSample>;

    fn visit<F: crate::stance::force::LegForce>(self, law: F) -> Vec<BipedSample> {
        let b = self.biped;
        let legs = super::phases::Legs {
            law,
            k: b.k,
            feet: self.feet,
        };
        self.times
            .iter()
            .map(|&t| {
                let i = self
                    .steps
                    .partition_point(|s| s.t1 < t)
                    .min(self.steps.len() - 1);
                let s = &self.steps[i];
                let h = (t - s.t0).clamp(0.0, s.t1 - s.t0);
                let y = if h == 0.0 {
                    s.y0
                } else {
                    single_step(b.settings.backend, &legs, &s.y0, &s.f0, h)
                };
                b.sample(t, y, self.feet)
            })
            .collect()
    }
}

/// The return map on a section at a fixed energy (VLO: `(height, vertical speed)`, the
/// forward speed from the energy) or of the full state (apex: `(height, forward speed)`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SectionMap {
    /// The model.
    pub biped: Biped,
    /// The section.
    pub section: Section,
    /// The energy of the VLO map's states.
    pub energy: f64,
}

impl SectionMap {
    /// The configuration at the section state `x`, if the energy reaches it.
    pub fn config(&self, x: [f64; 2]) -> Option<Config> {
        match self.section {
            Section::Vlo => {
                let vx = self.biped.vlo_speed(self.energy, x[0], x[1])?;
                Some(Config::at_vlo(x[0], vx, x[1]))
            }
            Section::Apex => (x[0] > self.biped.landing_height()
                && x[1] > 0.0
                && x[0].is_finite()
                && x[1].is_finite())
            .then(|| Config::at_apex(x[0], x[1])),
        }
    }

    /// The next section state after `x` and the step there.
    pub fn next(&self, x: [f64; 2]) -> Result<([f64; 2], BipedStep), Failure> {
        let mut c = self.config(x).ok_or(Failure::Stumble)?;
        let step = self.biped.step_to(&mut c, self.section, None)?;
        Ok((step.end.state(), step))
    }
}
